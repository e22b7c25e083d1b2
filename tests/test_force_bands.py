"""``sweep.force_bands``: pushes pooled by band, the bands' width-weighted means and the
cluster bootstrap, on hand-made trials whose answers are known. The end-to-end run on a
real 2-link store is in tests/test_report_5a.py."""

from __future__ import annotations

import numpy as np
import pytest

from sweep.force_bands import _agrees, band_means, bootstrap, compare_bands, matched


def trial(forces, costs, success=None, final_cost=None):
    return {
        "context": list(forces),
        "cost": list(costs),
        "success": None if success is None else list(success),
        "final_cost": final_cost,
    }


def test_a_push_on_an_inner_edge_belongs_to_the_next_band_and_the_last_edge_is_in():
    bands = [(0.0, 1.0), (1.0, 2.0)]
    pushes = [trial([0.5, 1.0, 2.0, 2.5], [1.0, 10.0, 20.0, 99.0])]
    means, counts = band_means(pushes, bands)
    assert counts == [1, 2]  # 1.0 in the second band, 2.0 (its upper edge) too, 2.5 out
    np.testing.assert_array_equal(means, [1.0, 15.0])
    means, counts = band_means([trial([0.5], [3.0])], bands)
    assert counts == [1, 0] and np.isnan(means[1])


def test_the_band_matched_cost_weighs_the_bands_by_their_widths_and_skips_empty_ones():
    bands = [(0.0, 2.0), (2.0, 3.0), (3.0, 4.0)]
    line = [trial([1.0, 2.5], [1.0, 4.0])]  # nothing in the third band
    single = [trial([1.0, 2.5, 3.5], [2.0, 8.0, 100.0])]
    c_line, c_single = matched(line, single, bands)
    assert c_line == pytest.approx((2 * 1.0 + 1 * 4.0) / 3)
    assert c_single == pytest.approx((2 * 2.0 + 1 * 8.0) / 3)  # its third band left out too


def test_identical_trials_give_a_degenerate_interval_and_different_ones_a_wider_one():
    bands = [(0.0, 1.0), (1.0, 2.0)]
    same = [trial([0.5, 1.5], [1.0, 3.0])] * 4
    single = [trial([0.5, 1.5], [2.0, 2.0])] * 3
    low, high = bootstrap(same, single, bands, n_boot=200)
    assert low == pytest.approx(0.0) and high == pytest.approx(0.0)  # (2 - 2) / 2
    spread = [trial([0.5, 1.5], [c, c]) for c in (0.5, 1.0, 3.0, 4.0)]
    low, high = bootstrap(spread, single, bands, n_boot=500, seed=3)
    assert low < 0.0 < high
    assert bootstrap(spread, single, bands, n_boot=500, seed=3) == (low, high)  # seeded


def test_compare_bands_cuts_the_bands_to_the_lines_range_and_counts_complete_trials():
    single = {
        "f=1": {"box": (0.0, 2.0), "trials": {0: trial([1.0], [2.0], [1.0], 2.0),
                                              1: trial([1.5], [4.0], [1.0], 4.0)}},
        "f=3": {"box": (2.0, 4.0), "trials": {0: trial([3.8], [6.0], [1.0], 6.0)}},
    }  # fmt: skip
    lines = {
        "ctx": {"pt": {"box": (0.5, 3.0), "trials": {
            0: trial([1.0, 2.5, 0.2], [1.0, 3.0, 50.0], [1.0, 1.0, 0.0], 18.0),
            1: trial([1.2, 2.9], [2.0, 5.0], [1.0, 0.0], 3.5),
        }}}
    }  # fmt: skip
    out = compare_bands(lines, single, n_boot=100)
    assert out["bands"] == [[0.5, 2.0], [2.0, 3.0]] and out["line_box"] == [0.5, 3.0]
    assert out["single"]["trials"] == [0]  # trial 1 is missing at f=3
    # the single line's push at 3.8 is beyond the lines' range: its second band is empty
    assert out["single"]["pushes"] == [1, 0]
    mean = out["single"]["mean"]["bands"]  # shaped as a line's: {"bands": [...]}
    assert mean[0] == 2.0 and np.isnan(mean[1])
    stats = out["lines"]["ctx"]
    assert stats["pushes"] == [2, 2]  # the push at 0.2 is below the first band
    assert stats["mean"]["bands"] == [1.5, 4.0] and stats["success"] == [1.0, 0.5]
    # only the first band has both lines' pushes: C_line 1.5 against C_single 2.0
    assert stats["mean"]["matched"] == 1.5 and stats["mean"]["margin"] == pytest.approx(0.25)
    assert out["final_cost_checked"] == 5 and out["final_cost_agrees"] == 5


def test_a_replayed_plan_agrees_with_its_curve_to_rounding_only():
    row = trial([1.0, 2.0], [100.0, 300.0], final_cost=200.0 * (1 + 1e-8))
    assert _agrees(row) is True
    assert _agrees({**row, "final_cost": 201.0}) is False
    assert _agrees({**row, "final_cost": None}) is None


def test_trials_whose_kept_plans_are_not_the_evaluated_ones_are_counted_and_named():
    from sweep.force_bands import _agreement
    from sweep.report_force_bands import _disagreements

    rows = [
        trial([1.0], [10.0], final_cost=10.0),
        trial([1.0], [15.0], final_cost=10.0),  # 50 % off: another plan than the curve's
        trial([1.0], [10.0], final_cost=None),  # nothing to check against
    ]
    a = _agreement(rows)
    assert a == {"agrees": 1, "checked": 2, "max_rel_diff": pytest.approx(0.5)}
    summary = {
        "single_line": "single",
        "single": {"agreement": {"agrees": 3, "checked": 3, "max_rel_diff": 0.0}},
        "lines": {"ctx": {"agreement": a}},
    }
    said = _disagreements(summary)
    assert "1 of the 2 trials of ctx (up to 50.0 % off)" in said and "single" not in said
    summary["lines"]["ctx"]["agreement"] = summary["single"]["agreement"]
    assert _disagreements(summary) == ""
