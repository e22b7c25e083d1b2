"""The 2-link robot of Section 5.1: interface, contexts, and that the task is not trivial."""

from __future__ import annotations

import numpy as np
import pytest

import plants


@pytest.fixture(scope="module")
def two():
    return plants.make("two_link")


def test_interface(two):
    assert (two.context_dim, two.param_dim) == (1, 19)
    np.testing.assert_allclose([two.context_low[0], two.context_high[0]], [0.0, 25.0])
    np.testing.assert_allclose(two.spec.fall_lower, [-0.4, -0.1])  # the paper's limits
    np.testing.assert_allclose(two.spec.fall_upper, [0.8, 1.6])
    assert two.spec.joints == ("ankle", "hip")


def test_contexts():
    rng = np.random.default_rng(0)
    c = plants.make("two_link").sample_contexts(1000, rng)
    assert c.shape == (1000, 1) and c.min() >= 0.0 and c.max() <= 25.0 and c.std() > 5
    noisy = plants.make("two_link", force=25.0, force_noise=(-2.5, 0.0))
    c = noisy.sample_contexts(1000, rng)
    assert c.min() >= 22.5 and c.max() <= 25.0 and c.std() > 0.5
    np.testing.assert_allclose([noisy.context_low[0], noisy.context_high[0]], [22.5, 25.0])
    fixed = plants.make("two_link", force=25.0).sample_contexts(3, rng)
    np.testing.assert_array_equal(fixed, 25.0)


def test_push_makes_velocities_jump_in_proportion(two):
    _, v10 = two.start_state(np.array([10.0]))
    _, v20 = two.start_state(np.array([20.0]))
    np.testing.assert_allclose(v20, 2 * v10)
    assert v10[1] > 0  # a push on the upper back flexes the hip


def test_upright_without_push_costs_nothing(two):
    r = two.evaluate([[0.0]], np.full((1, 19), 0.5))
    assert r.success[0] == 1.0 and r.cost[0] == pytest.approx(0.0, abs=1e-6)


def test_torques_saturate_at_the_limits(two):
    r = two.rollout([[25.0]], np.ones((1, 19)))  # stiffest gains, extreme via-points
    assert np.all(r.u <= two.spec.torque_upper[:, None] + 1e-9)
    assert np.all(r.u >= two.spec.torque_lower[:, None] - 1e-9)
    assert np.any(np.isclose(r.u, two.spec.torque_lower[:, None]))


def test_lqr_recovers_small_pushes_and_fails_the_largest(two):
    """Saturated LQR at the upright posture: recovers F <= 20 N s, fails from 22.5 N s on."""
    K = two.lqr_gain()
    for F in (5.0, 10.0, 15.0, 20.0):
        assert two.lqr_rollout([F], K).fall_time == 5.0, F
    for F in (22.5, 25.0):
        assert two.lqr_rollout([F], K).fall_time < 5.0, F
