"""``sweep.report_stats``: the bootstrap interval and the rank test behind the report's
I-against-M margins."""

from __future__ import annotations

from math import comb

import numpy as np
import pytest

from sweep.report_5a import margin
from sweep.report_stats import compare


def test_separated_lines_give_the_smallest_exact_p_and_an_interval_around_the_margin():
    c_i = [1.0, 2.0, 3.0, 4.0]
    c_m = [10.0, 11.0, 12.0, 13.0]
    sure = compare(c_i, c_m)
    # every I cost below every M cost: the exact one-sided p is 1 / C(8, 4)
    assert sure.p == pytest.approx(1 / comb(8, 4))
    assert sure.margin == pytest.approx(margin(np.median(c_i), np.median(c_m)))
    assert sure.low <= sure.margin <= sure.high
    # a resampled median stays within each line's range
    assert sure.low >= margin(4.0, 10.0) and sure.high <= margin(1.0, 13.0)
    assert (sure.n_i, sure.n_m) == (4, 4)


def test_the_other_way_round_is_no_evidence_and_the_interval_is_negative():
    sure = compare([10.0, 11.0, 12.0], [1.0, 2.0, 3.0])
    assert sure.p > 0.9
    assert sure.high < 0


def test_the_text_is_the_same_every_render_and_overlapping_lines_are_not_sure():
    rng = np.random.default_rng(3)
    c_i, c_m = rng.lognormal(0, 1, 6), rng.lognormal(0.1, 1, 6)
    a, b = compare(c_i, c_m), compare(c_i, c_m)
    assert a == b and a.text() == b.text()
    assert a.p > 0.05 and a.low < 0 < a.high


def test_too_few_or_non_finite_trials_are_no_comparison():
    assert compare([1.0], [2.0, 3.0]) is None
    assert compare([1.0, np.nan], [2.0, 3.0]) is None
    assert compare([1.0, 2.0, np.inf], [2.0, 3.0]).n_i == 2


def _line(name, finals):
    from sweep.report_lines import Line

    f = np.asarray(finals, dtype=float)
    q = tuple(np.percentile(f, [50, 25, 75]))
    return Line(name, np.arange(2), {}, q, f.size, f.size, "b", 1.0, [], per_trial=f)


def test_the_cannon_2x2_compares_the_defaults_and_each_column():
    from sweep.report_cannon import _pairs
    from sweep.report_stats import how_sure_text

    cells = {
        ("vip-i", "model"): _line("I model", [0.05, 0.06, 0.07]),
        ("vip-i", "v"): _line("I v", [0.2, 0.3, 0.4]),
        ("vip-m", "v"): _line("M v", [0.4, 0.5, 0.6]),
    }
    pairs = _pairs(cells)  # "both model" needs VIP-M with model: not there
    assert [(w, i.name, m.name) for w, i, m in pairs] == [
        ("defaults (I model, M v)", "I model", "M v"),
        ("both v", "I v", "M v"),
    ]
    text = how_sure_text(pairs, what="final distances")
    row = next(r for r in text.splitlines() if r.startswith("| defaults"))
    sure = compare([0.05, 0.06, 0.07], [0.4, 0.5, 0.6])
    assert f"| {100 * sure.margin:.1f} % |" in row and f"| {sure.p:.2g} |" in row


def _one_pair(text_fn, twin: str, name: str, orphan: str, header: str) -> None:
    """``text_fn`` compares the line ``name`` (lower costs) with its ``twin`` and leaves
    ``orphan``, which has no twin, out."""
    costs = {twin: [9.0, 10.0, 11.0], name: [1.0, 2.0, 3.0], orphan: [1.0, 2.0]}
    lines = {k: _line(k, v) for k, v in costs.items()}
    text = text_fn(lines)
    rows = [r for r in text.splitlines() if r.startswith(("| " + twin[0], "| " + orphan[0]))]
    assert len(rows) == 1 and rows[0].startswith(f"| {twin} | `{name}`")
    sure = compare(costs[name], costs[twin])
    assert f"| {sure.p:.2g} |" in rows[0] and header in text
    assert text_fn({orphan: lines[orphan]}) == ""


def test_the_5b_start_noise_check_pairs_each_no_noise_line_with_its_noisy_twin():
    from sweep.report_single_push import noise_text

    _one_pair(noise_text, "A 20 N s", "A 20 N s no noise", "B no noise", "| p (no noise lower) |")
    # the marker may sit inside the name: the 60,000-episode lines pair with each other
    lines = {
        "E 60000 episodes": _line("E 60000 episodes", [9.0, 10.0]),
        "E no noise 60000 episodes": _line("E no noise 60000 episodes", [1.0, 2.0]),
        "E no noise": _line("E no noise", [3.0, 4.0]),  # no "E": not compared
    }
    rows = [r for r in noise_text(lines).splitlines() if r.startswith("| E")]
    assert len(rows) == 1 and rows[0].startswith("| E 60000 episodes | `E no noise 60000")


def test_the_5b_start_budget_check_pairs_each_60000_episode_line_with_its_shorter_twin():
    from sweep.report_single_push import budget_text

    twin, name = "F 1 direction", "F 1 direction 60000 episodes"
    _one_pair(budget_text, twin, name, "G 60000 episodes", "60,000 episodes against 15,000")


def test_the_5b_start_ramp_check_pairs_each_ramp_line_with_its_unramped_twin():
    from sweep.report_single_push import ramp_text

    lines = {
        "V N 3000": _line("V N 3000", [9.0, 10.0, 11.0]),
        "V N 3000 ramp 15-25 N s": _line("V N 3000 ramp 15-25 N s", [1.0, 2.0, 3.0]),
        "C 25 N s": _line("C 25 N s", [5.0, 6.0]),
        "C ramp 15-25 N s": _line("C ramp 15-25 N s", [7.0, 8.0]),  # its twin is "C 25 N s"
        "D ramp 15-25 N s": _line("D ramp 15-25 N s", [1.0, 2.0]),  # no twin: not compared
    }
    text = ramp_text(lines)
    rows = [r for r in text.splitlines() if r.startswith("| V") or r.startswith("| C")]
    assert [r.split(" | ")[0] for r in rows] == ["| V N 3000", "| C 25 N s"]
    sure = compare([1.0, 2.0, 3.0], [9.0, 10.0, 11.0])
    assert f"| {sure.p:.2g} |" in rows[0] and "ramp against no ramp" in text
    assert ramp_text({"D ramp 15-25 N s": lines["D ramp 15-25 N s"]}) == ""


def test_the_5b_start_summary_ranks_only_the_lines_over_the_16_directions():
    from sweep.report_single_push import SUMMARY_LINES, summary_lines

    # a line of one direction balancing its one push (1.0) does not stand for Figure 5b
    balanced = [1.0, 0.94, 0.5, 0.94, 0.2, 1.0]
    sixteen = [False, True, True, True, True, True]
    best, text = summary_lines(balanced, sixteen)
    assert SUMMARY_LINES == 3 and best == [5, 1, 3]
    assert text == "balanced at the end (the best 3 of 5 lines over the 16 directions on our robot)"
    best, text = summary_lines(balanced, [True] * 6)  # all over the 16: ranked together
    assert best == [0, 5, 1] and text == "balanced at the end (the best 3 of 6 lines)"
    best, text = summary_lines([0.5, 0.2], [False, False])  # none over the 16: all of them
    assert best == [0, 1] and text == "balanced at the end"
