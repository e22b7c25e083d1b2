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
