"""``policy_var_max`` (ours): a cap on the eigenvalues of the sampled policy's covariance.
See the decision in :mod:`vip.vip_learner` and :func:`vip.gaussian.clip_eigenvalues`."""

from __future__ import annotations

import numpy as np
import pytest

import vip
from sweep.schema import full_hyper
from vip.base import UNIFORM_VAR
from vip.gaussian import clip_eigenvalues

D_W = 39  # the 4-link plan


def test_the_cap_lowers_only_the_high_eigenvalues_and_keeps_their_directions():
    rng = np.random.default_rng(0)
    V, _ = np.linalg.qr(rng.normal(size=(4, 4)))
    cov = V @ np.diag([1e-6, 0.01, 3.0, 1e8]) @ V.T
    capped = clip_eigenvalues(cov, var_max=UNIFORM_VAR)
    got, V_got = np.linalg.eigh(capped)
    np.testing.assert_allclose(got[:2], [1e-6, 0.01], atol=1e-7)  # rounding of the 1e8
    np.testing.assert_allclose(got[2:], [UNIFORM_VAR] * 2, rtol=1e-9)
    np.testing.assert_allclose(np.abs(V_got[:, 1]), np.abs(V[:, 1]), atol=1e-6)
    np.testing.assert_array_equal(capped, capped.T)
    narrow = V @ np.diag([1e-3, 2e-3, 3e-3, 4e-3]) @ V.T
    assert clip_eigenvalues(narrow, var_max=UNIFORM_VAR) is narrow  # bit for bit
    both = clip_eigenvalues(cov, 1e-4, UNIFORM_VAR)
    np.testing.assert_allclose(
        np.linalg.eigvalsh(both), [1e-4, 0.01] + [UNIFORM_VAR] * 2, atol=1e-8
    )


def learner(**hyper):
    """VIP-diag as on the 4-link line "no rho ... N 3000 torque x1.25", its window short."""
    return vip.make_learner("vip-i", context_dim=1, param_dim=D_W, seed=0, n_act=10, P_z=1e5,
                            learn_sigma=False, init_action_var=0.002, N=300, use_rho=False,
                            **hyper)  # fmt: skip


def told_one_batch(**hyper):
    """30 plans (fewer than the 40 dimensions of ``[s0; w]``) with costs of 1e4 and falls:
    Eq. 4 sees ``q`` only at these samples, so along the directions they do not span it
    leaves ``Sigma`` as wide as ``C_0`` lets it, and the policy widens past the box."""
    one, rng = learner(**hyper), np.random.default_rng(0)
    S = rng.uniform(-1.0, 1.0, size=(30, 1))
    W = one.ask(S)
    C = 1e4 * ((W - 0.5 - 0.05 * S) ** 2).sum(axis=1) + 1e4 * (rng.random(30) < 0.3)
    one.tell(S, W, C)
    return one


def test_the_cap_holds_a_policy_wider_than_the_box():
    free, capped = told_one_batch(), told_one_batch(policy_var_max=UNIFORM_VAR)
    _, cov_free = free.policy(np.zeros(1))
    mean_cap, cov_cap = capped.policy(np.zeros(1))
    lam_free, lam_cap = np.linalg.eigvalsh(cov_free), np.linalg.eigvalsh(cov_cap)
    assert lam_free.max() > 2 * UNIFORM_VAR  # the widening the cap is for
    assert lam_cap.max() <= UNIFORM_VAR * (1 + 1e-9)
    inside = lam_free < UNIFORM_VAR  # the narrower directions are left as they were
    np.testing.assert_allclose(lam_cap[: inside.sum()], lam_free[inside], rtol=1e-6, atol=1e-12)
    means, covs = capped.policies(np.zeros((2, 1)))  # the batched path caps the same
    np.testing.assert_allclose(means[0], mean_cap, rtol=1e-8)
    np.testing.assert_allclose(covs[0], cov_cap, rtol=1e-6, atol=1e-12)


def test_the_learner_declares_it_and_stored_keys_stay():
    assert learner(policy_var_max=0.5).get_params()["policy_var_max"] == 0.5
    assert learner().get_params()["policy_var_max"] is None
    assert "policy_var_max" not in full_hyper("vip-i", {"n_act": 5})  # keys as before
    assert full_hyper("vip-i", {"policy_var_max": 0.5})["policy_var_max"] == 0.5
    with pytest.raises(vip.params.ParamError, match="policy_var_max"):
        vip.make_learner("vip-i", context_dim=1, param_dim=D_W, policy_var_max=-1.0)
    with pytest.raises(vip.params.ParamError, match="policy_var_min must be <= policy_var_max"):
        vip.make_learner("vip-i", context_dim=1, param_dim=D_W, policy_var_min=0.5,
                         policy_var_max=0.1)  # fmt: skip
    learner(policy_var_min=0.1, policy_var_max=0.1)  # equal bounds: a fixed spread, allowed
    with pytest.raises(ValueError, match="var_min 0.5 is above var_max 0.1"):
        clip_eigenvalues(np.eye(2), 0.5, 0.1)


def test_a_learner_pickled_before_the_cap_existed_resumes_without_it():
    import pickle

    old = told_one_batch()
    del old.policy_var_max, old._hp["policy_var_max"]  # as pickled by the older code
    back = pickle.loads(pickle.dumps(old))
    assert back.get_params()["policy_var_max"] is None
    np.testing.assert_array_equal(
        back.ask(np.zeros((5, 1))), told_one_batch().ask(np.zeros((5, 1)))
    )
