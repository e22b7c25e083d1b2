"""``sigma2_action``: VIP-diag's exploration spread apart from ``Sigma_0`` (Algorithm 1,
line 2; Section 4.2's ``C_0``). See the decision in :mod:`vip.vip_learner`."""

from __future__ import annotations

import numpy as np

import vip
from sweep.schema import full_hyper
from vip.batch_policy import vip_policies
from vip.vip_learner import VIP, vip_policy

D_W = 39  # the 4-link plan


def window(seed=0):
    """Samples around a plan away from the centre of the box, cheaper farther out."""
    rng = np.random.default_rng(seed)
    plan = np.full(D_W, 0.75)
    w = np.clip(plan + rng.normal(0.0, 0.05, size=(300, D_W)), 0.0, 1.0)
    C = -100.0 * (w - 0.5).sum(axis=1) + rng.normal(0.0, 1.0, 300)
    s = rng.normal(size=(300, 1))
    return s, w, C


OPTIONS = dict(projection="I", L=3, n_act=10, P_z=1e5, learn_sigma=False)


def test_unset_it_is_init_action_var_bit_for_bit():
    s, w, C = window()
    a = vip_policy(s, w, C, np.zeros(1), init_action_var=0.002, **OPTIONS)
    b = vip_policy(s, w, C, np.zeros(1), init_action_var=0.002, sigma2_action=0.002, **OPTIONS)
    np.testing.assert_array_equal(a.mean, b.mean)
    np.testing.assert_array_equal(a.cov, b.cov)


def test_a_flat_sigma_0_fits_the_cost_model_to_the_window_not_to_the_centre_of_the_box():
    """Tied to a small spread, line 2's ``v_i = N(w_i | 0.5, 0.002 I)`` weights the few
    samples nearest the centre, so the cost model's ``rho`` (line 4) is theirs, tiny, and
    lines 8-10 temper ``p_R`` many times; a flat ``Sigma_0`` with the same fixed spread
    fits it to the whole window. Both policies still move towards the cheap samples."""
    s, w, C = window()
    one = {**OPTIONS, "L": 1}
    tied = vip_policy(s, w, C, np.zeros(1), init_action_var=0.002, **one)
    apart = vip_policy(s, w, C, np.zeros(1), init_action_var=1.0, sigma2_action=0.002, **one)
    assert tied.rho[0] < 1e-3 * apart.rho[0]
    assert 0.5 * C.std() < apart.rho[0] < 2.0 * C.std()
    assert tied.tempering[0] > 50 and apart.tempering[0] < 5
    mean_w = w.mean(axis=0).sum()
    assert tied.mean.sum() > mean_w and apart.mean.sum() > mean_w
    # the batched path agrees
    batch = vip_policies(s, w, C, np.zeros((1, 1)), init_action_var=1.0, sigma2_action=0.002,
                         **one)[0]  # fmt: skip
    np.testing.assert_allclose(batch.mean, apart.mean, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(batch.rho, apart.rho, rtol=1e-12)


def test_the_start_at_mean0_uses_it_and_stored_keys_stay():
    learner = VIP(context_dim=1, param_dim=3, seed=0, init_action_var=1.0, sigma2_action=0.01,
                  mean0=[0.5, 0.5, 0.5])  # fmt: skip
    np.testing.assert_array_equal(learner._start_var(), np.full(3, 0.01))
    assert learner.get_params()["sigma2_action"] == 0.01
    assert "sigma2_action" not in full_hyper("vip-i", {"n_act": 5})  # keys as before
    assert full_hyper("vip-i", {"sigma2_action": 0.01})["sigma2_action"] == 0.01
    assert (
        vip.make_learner("vip-i", context_dim=1, param_dim=3, seed=0).get_params()["sigma2_action"]
        is None
    )
