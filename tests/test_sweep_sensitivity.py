"""The sweeps' sensitivity table (``sweep.report_sweeps.sensitivity``)."""

from __future__ import annotations

from sweep.report_sweeps import TWO_LINK, sensitivity


def test_a_setting_one_projection_does_not_sweep_leaves_its_points_out():
    """P_z is an I-projection option: VIP-M's points carry its default (10) and must not
    be pooled into P_z = 10 (they once made P_z look like the I-projection's worst knob)."""
    recs = [("VIP-I", 300, 5, p, d, 10, None) for p, d in ((10, 0.07), (300, 0.08))]
    recs += [("VIP-M", 300, n, 10, 0.4 + n / 100, 10, None) for n in (5, 10)]
    rows = {r[0]: r for r in sensitivity(recs)}
    assert rows["P_z (VIP-I only)"][1:] == ["10: 0.07, 300: 0.08", "1.14"]
    # n_act is swept by VIP-M only here: VIP-I's points stay out of its row
    assert rows["n_act (VIP-M only)"][1] == "5: 0.45, 10: 0.5"
    assert rows["projection"][1] == "VIP-I: 0.075, VIP-M: 0.475"


def test_the_two_link_sweep_has_no_window_and_reads_its_value_after_p_z():
    """The 2-link sweep's records are (projection, n_act, P_z, value, ...): no N row, and
    the value is read after P_z, not in the Cannon's place (which would read the trials)."""
    recs = [("VIP-I", n, p, 1000.0 * n + p, 3, None) for n in (2, 5) for p in (10, 300)]
    recs += [("VIP-M", n, 300, 5000.0 + n, 3, None) for n in (2, 5)]
    rows = {r[0]: r for r in sensitivity(recs, TWO_LINK)}
    assert list(rows) == ["projection", "n_act", "P_z (VIP-I only)"]
    assert rows["n_act"][1] == "2: 2.3e+03, 5: 5.01e+03"  # medians of 3: I, I and M
    assert rows["P_z (VIP-I only)"][1:] == ["10: 3.51e+03, 300: 3.8e+03", "1.08"]


def _point(label, P_z, costs, n_act=10):
    from sweep.report_data import Point

    params = {"label": label, "trials": "3", "n_act": str(n_act), "P_z": str(P_z)}
    params["vip.aggregated_by"] = label  # bookkeeping, not a setting
    curves = [{"episodes": [0, 1], "cost": c, "metrics": {}} for c in costs]
    return Point("e", label, "VIP-I", "vip-i", params, 3, curves, list(range(len(costs))),
                 [1.0] * len(costs), ["c"] * len(costs), False)  # fmt: skip


def test_points_that_differ_only_in_p_z_and_give_the_same_trials_are_named():
    """At the 2-link sweep's n_act 10, P_z 300 and 1e5 gave one trial to the last digit:
    the report says so instead of leaving two equal rows unexplained."""
    from sweep.report_sweeps import _same_trials_text, same_trials

    a = _point("A", 300, [[5.0, 2.0], [4.0, 1.5]])
    b = _point("B", 1e5, [[5.0, 2.0], [4.0, 1.5], [3.0, 3.0]])  # a third trial A lacks
    c = _point("C", 10, [[5.0, 2.0], [4.0, 1.6]])  # one digit apart in trial 1
    d = _point("D", 10, [[5.0, 2.0], [4.0, 1.5]], n_act=5)  # another n_act: not a pair
    assert [(x.label, y.label, n) for x, y, n in same_trials([a, b, c, d], "P_z")] == [
        ("A", "B", 2)
    ]
    text = _same_trials_text([a, b, c, d], "P_z")
    assert "`A` and `B` over 2 trials" in text and "`C`" not in text and "`D`" not in text
    assert _same_trials_text([a, c, d], "P_z") == ""


def test_figure_5a_beside_its_sweep_point_gives_its_spread_over_all_its_trials():
    """The sweep's point at Figure 5a's setting has fewer trials than Figure 5a's line; the
    line's quartiles over all its trials are printed as one point's seed-to-seed spread."""
    from types import SimpleNamespace

    from sweep.report_sweeps import _against_5a

    mine = _point("VIP-I n_act=10 P_z=300", 300, [[5.0, 2.0]])
    theirs = _point("VIP-I", 300, [[5.0, 2.0], [4.0, 1.0], [4.0, 3.0]])
    fig5a = SimpleNamespace(by_variant=lambda: {"VIP-I": [theirs]})
    ctx = SimpleNamespace(exp=lambda key: fig5a if key == "5a" else None)
    text = _against_5a(ctx, SimpleNamespace(points=[mine]))
    assert "is Figure 5a's VIP-I (final cost here / there): trial 0 2 / 2" in text
    assert "(Figure 5a's VIP-I over its 3 trials: 2 [1.5, 2.5], the seed-to-seed" in text
    # as many trials here as there: nothing to add
    same = _against_5a(ctx, SimpleNamespace(points=[_point("x", 300, [[5.0, 2.0]] * 3)]))
    assert "over its" not in same and "trial 2 2 / 3" in same
