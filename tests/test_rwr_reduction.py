"""Section 4.4: the M-projection with L = 1, no rho and no baseline is RWR."""

import numpy as np

import vip
from vip.vip_learner import standardise


def test_vip_m_with_one_iteration_and_no_reward_transformation_is_rwr():
    rng = np.random.default_rng(0)
    n, bandwidth = 300, 1.5
    s = rng.uniform([0, 0], [10, 1], size=(n, 2))
    w = rng.uniform(size=(n, 3))
    C = 0.3 * np.sum((w - 0.1 * s[:, :1]) ** 2, axis=1) * 10
    s0 = np.array([4.0, 0.3])

    rwr = vip.make_learner("rwr", context_dim=2, param_dim=3, bandwidth=bandwidth, min_var=0.0)
    rwr.tell(s, w, C)
    # the same kernel: VIP's states are standardised, so its variance is (bandwidth/scale)^2
    _, scale = standardise(s)
    vip_m = vip.make_learner(
        "vip-m",
        context_dim=2,
        param_dim=3,
        L=1,
        use_rho=False,
        use_baseline=False,
        n_act=1,
        init_action_var=np.inf,  # Sigma_0 flat in the action: v_i is a state kernel
        init_state_var=(bandwidth / scale) ** 2,
        prior_state_var=1e-12,
        prior_action_var=1e12,
        min_var=0.0,
    )
    vip_m.tell(s, w, C)

    mean_rwr, cov_rwr = rwr.policy(s0)
    mean_vip, cov_vip = vip_m.policy(s0)
    np.testing.assert_allclose(mean_vip, mean_rwr, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(cov_vip, cov_rwr, rtol=1e-5, atol=1e-10)
    # and it is not trivially so: the weighting matters
    assert np.linalg.norm(mean_rwr - w.mean(0)) > 1e-2
