"""The Cannon sweep's sensitivity table (``sweep.report_cannon.sensitivity``)."""

from __future__ import annotations

from sweep.report_cannon import sensitivity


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
