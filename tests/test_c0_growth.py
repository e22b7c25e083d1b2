"""``c0_growth_max`` (ours): bounds on how far Section 4.2's ``k`` and ``c_j`` may widen
``C_0``. See the decision in :mod:`vip.vip_learner` and :func:`vip.i_projection.theta_bounds`."""

from __future__ import annotations

import numpy as np

import vip
import vip.i_projection as ip
from sweep.schema import full_hyper
from vip.batch_policy import vip_policies
from vip.experiment import policy_spread
from vip.vip_learner import vip_policy

D_W = 39  # the 4-link plan
OPTIONS = dict(projection="I", L=10, n_act=10, P_z=1e5, learn_sigma=False, init_action_var=0.002)


def flat_window(seed=0, n=600):
    """Samples at VIP-diag's spread (sd 0.0447) around a plan, with nearly equal costs: a
    broad ``p_R``, where Eq. 4 cannot see how wide ``Sigma`` is beyond the samples."""
    rng = np.random.default_rng(seed)
    plan = np.full(D_W, 0.6)
    w = np.clip(plan + rng.normal(0.0, 0.002**0.5, size=(n, D_W)), 0.0, 1.0)
    C = 1000.0 + rng.normal(0.0, 1.0, n) + 5.0 * ((w - plan) ** 2).sum(axis=1)
    return np.zeros((n, 1)), w, C


def test_unbounded_c_0_widens_the_policy_beyond_the_samples_and_the_bound_holds_it():
    s, w, C = flat_window()
    sample_sd = float(np.sqrt(np.mean(w.var(axis=0))))
    free = vip_policy(s, w, C, np.zeros(1), **OPTIONS)
    held = vip_policy(s, w, C, np.zeros(1), c0_growth_max=1.0, **OPTIONS)
    assert policy_spread(free.cov) > 1.8 * sample_sd  # the drift the bound is for
    assert policy_spread(held.cov) < 0.8 * policy_spread(free.cov)
    # k <= 1 and c_j <= c_init: C_0 <= sigma^2 + 0.1 sum_j Sigma_j, at most (1.1)^9 x sigma^2
    assert policy_spread(held.cov) < 1.1**4.5 * 0.002**0.5
    assert held.kl[-1] <= free.kl[-1]  # and the bounded optimiser found no worse an Eq. 4
    # unset it is the paper's, bit for bit
    same = vip_policy(s, w, C, np.zeros(1), c0_growth_max=None, **OPTIONS)
    np.testing.assert_array_equal(same.cov, free.cov)
    batch = vip_policies(s, w, C, np.zeros((1, 1)), c0_growth_max=1.0, **OPTIONS)[0]
    np.testing.assert_allclose(batch.cov, held.cov, rtol=1e-8, atol=1e-12)


def test_the_bounds_are_on_log_k_and_every_log_c_j():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(20, 3))
    base = dict(X=X, log_p=np.zeros(20), mu_0=np.zeros(3), S_0=np.ones(3),
                Sigma_prev=np.stack([np.eye(3)] * 2), sigma2_fixed=np.ones(3))  # fmt: skip
    low, high = ip.theta_bounds(ip.ProjectionProblem(**base))
    assert np.all(high[20:] == ip.LOG_PRIOR_BOUNDS[1])
    low_b, high_b = ip.theta_bounds(ip.ProjectionProblem(**base, k_max=2.0, c_max=0.1))
    np.testing.assert_array_equal(low_b, low)  # they may still shrink
    assert high_b[20] == ip.LOG_PRIOR_BOUNDS[1]  # alpha is free
    assert high_b[21] == np.log(2.0)
    np.testing.assert_array_equal(high_b[22:], np.log([0.1, 0.1]))


def test_the_learner_declares_it_and_stored_keys_stay():
    learner = vip.make_learner("vip-i", context_dim=1, param_dim=3, seed=0, c0_growth_max=1.0)
    assert learner.get_params()["c0_growth_max"] == 1.0
    assert (
        vip.make_learner("vip-i", context_dim=1, param_dim=3, seed=0).get_params()["c0_growth_max"]
        is None
    )
    assert "c0_growth_max" not in full_hyper("vip-i", {"n_act": 5})  # keys as before
    assert full_hyper("vip-i", {"c0_growth_max": 1.0})["c0_growth_max"] == 1.0
