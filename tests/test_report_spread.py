"""``sweep.report_spread``: the policy's spread (``policy_sd``) against episodes, per trial,
for the Figure 5b-start lines whose trials logged it."""

from __future__ import annotations

import matplotlib.image
import numpy as np

from sweep import report_spread
from sweep.report_data import Experiment, Point
from sweep.report_lines import Context
from vip.experiment import POLICY_SD


def point(variant, params, spreads):
    """A 5b-start point with one trial per entry of ``spreads`` (None: logged before the
    metric existed)."""
    curves = []
    for s in spreads:
        metrics = {"success": [0.0, 0.1, 0.2]}
        if s is not None:
            metrics[POLICY_SD] = s
        curves.append({"episodes": [0, 600, 1200], "cost": [3e4, 2e4, 1e4], "metrics": metrics})
    n = len(curves)
    return Point("fig5b-four-link-start", variant + " label", variant, "vip-i", params, n,
                 curves, list(range(n)), [60.0] * n, ["c0ffee00"] * n, False)  # fmt: skip


class Reader:
    def __init__(self, exp):
        self.exp = exp

    def experiment(self, name):
        return self.exp if name == self.exp.name else None


def test_only_trials_that_logged_the_spread_are_drawn_and_tabled(tmp_path):
    exp = Experiment("fig5b-four-link-start", "c", [
        point("VIP wide", {"init_action_var": "0.002"}, [None, [0.0447, 0.37, 0.015]]),
        point("CMA-ES", {}, [[0.0447, 0.02, 0.01], [0.0447, 0.03, 0.008]]),
        point("old", {"init_action_var": "0.002"}, [None, None]),
    ])  # fmt: skip
    ctx = Context(reader=Reader(exp), out=tmp_path, png_dir="")
    text = report_spread.spread_section(ctx)
    assert "`VIP wide` | 1 of 2 | 1: 0.0447 -> [0.015, 0.37] -> 0.015" in text
    assert "`CMA-ES` | 2 of 2 | 0: 0.0447 -> [0.01, 0.0447] -> 0.01; 1: 0.0447" in text
    assert "`old`" not in text  # no trial has the metric
    assert "policy_var_min" not in text  # no line sets a floor
    image = matplotlib.image.imread(tmp_path / f"{report_spread.STEM}.png")
    assert image.shape[0] > 100 and np.ptp(image) > 0  # a drawn figure, not a blank


def test_no_section_before_any_trial_logged_the_spread(tmp_path):
    exp = Experiment("fig5b-four-link-start", "c", [point("old", {}, [None])])
    assert report_spread.spread_section(Context(Reader(exp), tmp_path, "")) == ""
    assert report_spread.spread_section(Context(Reader(Experiment("x", "c")), tmp_path, "")) == ""


def test_c0_sigma2_reads_sigma2_action_first_and_skips_what_is_not_one_number():
    assert report_spread.c0_sigma2({"init_action_var": "1.0", "sigma2_action": "0.002"}) == 0.002
    assert report_spread.c0_sigma2({"init_action_var": "0.0005", "sigma2_action": "None"}) == 5e-4
    assert report_spread.c0_sigma2({"init_action_var": "inf"}) is None
    assert report_spread.c0_sigma2({"init_action_var": "[0.1, 0.2]"}) is None
    assert report_spread.c0_sigma2({"sigma0": "0.0447"}) is None


def test_spread_floor_is_the_root_of_policy_var_min_where_set():
    assert report_spread.spread_floor({"policy_var_min": "0.0001"}) == 0.01
    assert report_spread.spread_floor({"policy_var_min": "None"}) is None
    assert report_spread.spread_floor({"init_action_var": "0.002"}) is None  # before it existed


def one_line_section(tmp_path, variant, params, spreads):
    """The spread section of a one-point experiment."""
    exp = Experiment("fig5b-four-link-start", "c", [point(variant, params, spreads)])
    return report_spread.spread_section(Context(Reader(exp), tmp_path, ""))


def bound_lines(variant, params, style):
    """The horizontal lines of one style the figure draws for a one-trial line."""
    fig = report_spread._figure({variant: ([(0, np.zeros(3), np.ones(3))], 1, params)})
    return [line for line in fig.axes[0].lines if line.get_linestyle() == style]


def test_a_floored_line_is_drawn_with_its_floor(tmp_path):
    params = {"init_action_var": "0.002", "policy_var_min": "0.0001"}
    text = one_line_section(tmp_path, "VIP floored", params, [[0.0447, 0.3, 0.01]])
    assert "`VIP floored` | 1 of 1 | 0: 0.0447 -> [0.01, 0.3] -> 0.01" in text
    assert "the policy of `VIP floored` may not shrink below the root of its" in text
    (floor,) = bound_lines("VIP floored", params, "--")
    assert floor.get_ydata()[0] == 0.01  # the dashed line at sqrt(policy_var_min)


def test_a_capped_line_is_drawn_with_its_cap(tmp_path):
    assert report_spread.spread_cap({"policy_var_max": "0.25"}) == 0.5
    assert report_spread.spread_cap({"policy_var_max": "None"}) is None
    assert report_spread.spread_cap({"init_action_var": "0.002"}) is None  # before it existed
    params = {"init_action_var": "0.002", "policy_var_max": "0.25"}
    text = one_line_section(tmp_path, "VIP capped", params, [[0.0447, 0.5, 0.1]])
    assert "the policy of `VIP capped` may not grow above the root of its" in text
    assert "may not shrink below" not in text  # no floor set
    (cap,) = bound_lines("VIP capped", params, "-.")
    assert cap.get_ydata()[0] == 0.5  # the dash-dotted line at sqrt(policy_var_max)
