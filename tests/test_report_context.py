"""``sweep.report_context``: one plan (plain CMA-ES) against the best contextual line, per push
size of Figure 5b-start."""

from __future__ import annotations

import numpy as np

from sweep import report_context as rc
from sweep.report_lines import Context, Line


def _e(name, learner, force, counted, costs, ramp_from=None):
    costs = np.asarray(costs, dtype=float)
    n = costs.size
    cost_line = Line(name, np.arange(2), {}, (1.0,) * 3, n, 3, "60000 ep x 30", 60.0, [name])
    return rc.Entry(name, learner, force, tuple(counted), costs, cost_line, ramp_from)


ENTRIES = [
    _e("CMA 15", "cmaes", 15.0, [16, 16, 15], [600, 580, 700]),
    _e("VIP 15", "vip-i", 15.0, [16, 13, 15], [1700, 3700, 3900]),
    _e("C-REPS 15", "creps", 15.0, [7], [8600]),
    _e("CMA 25", "cmaes", 25.0, [1, 2], [20000, 21000]),
    _e("VIP 25 a", "vip-i", 25.0, [3], [30000]),
    _e("VIP 25 b", "vip-i", 25.0, [3], [25000]),  # as many counted, cheaper: the best
    _e("VIP 20", "vip-i", 20.0, [7, 7, 7], [12600] * 3),  # no one-plan line at 20: no row
]
RAMPED = [  # the push-size ramp: set beside each other only
    _e("CMA 25 ramp", "cmaes", 25.0, [0], [30000], 0.6),
    _e("VIP 25 ramp", "vip-i", 25.0, [9], [9000], 0.6),
]


def test_ramped_lines_get_a_row_of_their_own_and_stay_out_of_the_figure(monkeypatch, tmp_path):
    pairs = rc.by_push_size(ENTRIES + RAMPED)
    assert [(f, one.name, best.name) for f, one, best in pairs] == [
        (15.0, "CMA 15", "VIP 15"),
        (25.0, "CMA 25", "VIP 25 b"),  # the ramped VIP line counts more, but is not this row's
        (25.0, "CMA 25 ramp", "VIP 25 ramp"),
    ]
    monkeypatch.setattr(rc, "entries", lambda ctx: ENTRIES + RAMPED)
    drawn = {}
    monkeypatch.setattr(rc.plots, "counts_by_push", lambda sides, *a: drawn.update(sides))
    monkeypatch.setattr(rc.plots, "save", lambda fig, path: None)
    text = rc.context_section(Context(reader=None, out=tmp_path, png_dir=""))
    assert "| 25 N s, ramped from 0.6 | 0 (1 trial) | 3e+04 | `VIP 25 ramp` | 9 (1 trial) |" in text
    assert drawn["one plan (CMA-ES)"] == [(15.0, (16, 16, 15)), (25.0, (1, 2))]


def test_each_push_size_with_both_sides_gets_one_plan_and_the_best_contextual_line():
    pairs = rc.by_push_size(ENTRIES)
    assert [(f, one.name, best.name) for f, one, best in pairs] == [
        (15.0, "CMA 15", "VIP 15"),
        (25.0, "CMA 25", "VIP 25 b"),
    ]
    assert rc.reading(pairs[0][1], pairs[0][2]) == "one plan is enough (one plan balances 1 more)"
    assert rc.reading(pairs[1][1], pairs[1][2]) == "the context balances 1.5 more"


def test_the_section_compares_the_costs_and_adds_a_summary_row(monkeypatch, tmp_path):
    monkeypatch.setattr(rc, "entries", lambda ctx: ENTRIES)
    ctx = Context(reader=None, out=tmp_path, png_dir="")
    text = rc.context_section(ctx)
    # one plan's median 600 against VIP's 3700: cheaper by 83.8 %, all 3 below all 3
    assert (
        "| 15 N s | 16 (3 trials) | 600 | `VIP 15` | 15 (3 trials) | 3.7e+03 | 83.8 % (p = 0.05)"
        in text
    )
    assert "| 25 N s | 1.5 (2 trials) | 2.05e+04 | `VIP 25 b` | 3 (1 trial) | 2.5e+04 | - |" in text
    summary = ctx.rows[0]
    assert summary["ours"].endswith("15 N s: 16 (3) vs 15 (3); 25 N s: 1.5 (2) vs 3 (1)")
    # the summary names the trials, budget and commits of the four lines it compares
    assert summary["trials"] == "CMA 15 3/3, VIP 15 3/3, CMA 25 2/3, VIP 25 b 1/3"
    assert summary["budget"] == "60000 ep x 30"
    assert summary["commit"] == "CMA 15, CMA 25, VIP 15, VIP 25 b"
    # the figure: counted pushes against the push size, drawn and linked
    assert "![](/figure5b_start_context.png)" in text
    assert (tmp_path / "figure5b_start_context.png").stat().st_size > 0
    monkeypatch.setattr(rc, "entries", lambda ctx: ENTRIES[1:3])
    assert rc.context_section(Context(reader=None, out=None, png_dir="")) == ""
