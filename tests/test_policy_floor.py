"""``policy_var_min`` (ours): a floor on the eigenvalues of the sampled policy's covariance.
See the decision in :mod:`vip.vip_learner` and :func:`vip.gaussian.clip_eigenvalues`."""

from __future__ import annotations

import numpy as np
import pytest

import vip
from sweep.schema import full_hyper
from vip.experiment import policy_spread
from vip.gaussian import clip_eigenvalues

D_W = 6


def test_floor_raises_only_the_low_eigenvalues_and_keeps_their_directions():
    rng = np.random.default_rng(0)
    V, _ = np.linalg.qr(rng.normal(size=(4, 4)))
    lam = np.array([1e-12, 1e-6, 0.01, 0.5])
    cov = V @ np.diag(lam) @ V.T
    floored = clip_eigenvalues(cov, 1e-4)
    got, V_got = np.linalg.eigh(floored)
    np.testing.assert_allclose(got, [1e-4, 1e-4, 0.01, 0.5], rtol=1e-9)
    np.testing.assert_allclose(np.abs(V_got[:, 2:]), np.abs(V[:, 2:]), atol=1e-9)
    np.testing.assert_array_equal(floored, floored.T)
    wide = V @ np.diag([0.2, 0.3, 0.4, 0.5]) @ V.T
    assert clip_eigenvalues(wide, 1e-4) is wide  # nothing below: unchanged, bit for bit


def test_floor_on_a_stack_touches_only_the_covariances_below_it():
    narrow, wide = np.eye(3) * 1e-9, np.diag([0.1, 0.2, 0.3])
    stack = clip_eigenvalues(np.stack([wide, narrow, wide]), 1e-4)
    np.testing.assert_array_equal(stack[0], wide)
    np.testing.assert_array_equal(stack[2], wide)
    np.testing.assert_allclose(stack[1], np.eye(3) * 1e-4, rtol=1e-12, atol=1e-18)


def learner(**hyper):
    return vip.make_learner("vip-i", context_dim=1, param_dim=D_W, seed=0, n_act=10, P_z=1e5,
                            learn_sigma=False, init_action_var=0.002, N=300, **hyper)  # fmt: skip


def learned(rounds=40, **hyper):
    """VIP-diag asked and told 30 plans a round on a quadratic cost: its window fills with
    samples of its own narrowing policy, and the spread collapses (as on the robot)."""
    one = learner(**hyper)
    for _ in range(rounds):
        w = one.ask(np.zeros((30, 1)))
        one.tell(np.zeros((30, 1)), w, 1e3 * ((w - 0.6) ** 2).sum(axis=1))
    return one


def test_the_floor_holds_the_collapsing_spread():
    free, floored = learned(), learned(policy_var_min=1e-4)
    _, cov_free = free.policy(np.zeros(1))
    mean_floor, cov_floor = floored.policy(np.zeros(1))
    assert policy_spread(cov_free) < 0.003  # the collapse the floor is for
    assert np.linalg.eigvalsh(cov_floor).min() >= 1e-4 * (1 - 1e-9)
    assert policy_spread(cov_floor) < 1.01e-2  # held at the floor, not widened beyond it
    means, covs = floored.policies(np.zeros((2, 1)))  # the batched path floors the same
    np.testing.assert_allclose(means[0], mean_floor, rtol=1e-8)
    np.testing.assert_allclose(covs[0], cov_floor, rtol=1e-6, atol=1e-12)
    draws = floored.ask(np.zeros((400, 1)))  # and ask samples from the floored policy
    assert np.sqrt(np.mean(draws.var(axis=0))) > 0.8e-2


def test_above_the_floor_nothing_changes():
    """Before the spread reaches the floor the two learners are the same, draw for draw."""
    free, floored = learned(rounds=8), learned(rounds=8, policy_var_min=1e-4)
    np.testing.assert_array_equal(floored.ask(np.zeros((30, 1))), free.ask(np.zeros((30, 1))))


def test_the_learner_declares_it_and_stored_keys_stay():
    assert learner(policy_var_min=1e-4).get_params()["policy_var_min"] == 1e-4
    assert learner().get_params()["policy_var_min"] is None
    assert "policy_var_min" not in full_hyper("vip-i", {"n_act": 5})  # keys as before
    assert full_hyper("vip-i", {"policy_var_min": 1e-4})["policy_var_min"] == 1e-4
    with pytest.raises(vip.params.ParamError, match="policy_var_min"):
        vip.make_learner("vip-i", context_dim=1, param_dim=D_W, policy_var_min=-1.0)


def test_a_learner_pickled_before_the_option_existed_resumes_without_it():
    """A checkpoint holds the pickled learner: one written before ``policy_var_min`` (or
    any ``added_later`` parameter) was declared comes back with the default, unfloored."""
    import pickle

    old = learned(rounds=3)
    del old.policy_var_min, old._hp["policy_var_min"]  # as pickled by the older code
    back = pickle.loads(pickle.dumps(old))
    assert back.get_params()["policy_var_min"] is None
    np.testing.assert_array_equal(
        back.ask(np.zeros((5, 1))), learned(rounds=3).ask(np.zeros((5, 1)))
    )
