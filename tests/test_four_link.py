"""The 4-link robot of Section 5.1: interface, the 16 push vectors, not-trivial task."""

from __future__ import annotations

import numpy as np
import pytest

import plants


@pytest.fixture(scope="module")
def four():
    return plants.make("four_link")


def test_interface(four):
    assert (four.context_dim, four.param_dim) == (4, 39)
    assert four.spec.joints == ("ankle", "knee", "hip", "shoulder")
    np.testing.assert_allclose(four.context_low, -2.5)
    np.testing.assert_allclose(four.context_high, 27.5)


def test_sixteen_fixed_forces_of_norm_25_plus_noise(four):
    assert four.forces.shape == (16, 4)
    np.testing.assert_allclose(np.linalg.norm(four.forces, axis=1), 25.0)
    assert np.all(four.forces >= 0)
    c = four.sample_contexts(2000, np.random.default_rng(1))
    nearest = np.abs(c[:, None, :] - four.forces[None]).max(axis=2).min(axis=1)
    assert nearest.max() <= 2.5 + 1e-12
    assert len({tuple(np.round(f, 6)) for f in four.forces}) == 16
    # Same seed, same forces; another seed, other forces.
    np.testing.assert_array_equal(plants.make("four_link").forces, four.forces)
    assert not np.allclose(plants.make("four_link", force_seed=1).forces, four.forces)
    free = plants.make("four_link", n_forces=None, force_noise=0.0)
    c = free.sample_contexts(100, np.random.default_rng(2))
    np.testing.assert_allclose(np.linalg.norm(c, axis=1), 25.0)


def test_renormalise_turns_the_push_and_keeps_its_size():
    """The other reading of "we always normalized F": noise first, then |F| = 25 N s. By
    default the noisy pushes' sizes spread around 25 N s; renormalised they are all 25,
    and each still lies near its own nominal direction."""
    plain = plants.make("four_link")
    turned = plants.make("four_link", renormalise=True)
    c0 = plain.sample_contexts(500, np.random.default_rng(3))
    c1 = turned.sample_contexts(500, np.random.default_rng(3))
    assert np.ptp(np.linalg.norm(c0, axis=1)) > 3.0
    np.testing.assert_allclose(np.linalg.norm(c1, axis=1), 25.0)
    np.testing.assert_allclose(c1, 25.0 * c0 / np.linalg.norm(c0, axis=1, keepdims=True))
    np.testing.assert_array_equal(turned.forces, plain.forces)  # the nominal pushes
    with pytest.raises(ValueError, match="renormalise"):
        plants.make("four_link", renormalise="yes")


def test_torque_scale_scales_the_limits_and_leaves_the_model_alone(four):
    """``torque_scale`` (ours, a diagnostic): the model's torque limits times a factor, one
    for all joints or one per joint; the class's spec (the model) is untouched, bad values
    name the option, and unset the option is not part of a sweep point's key, so stored
    points keep theirs."""
    strong = plants.make("four_link", torque_scale=1.25)
    np.testing.assert_allclose(strong.spec.torque_lower, 1.25 * four.spec.torque_lower)
    np.testing.assert_allclose(strong.spec.torque_upper, 1.25 * four.spec.torque_upper)
    np.testing.assert_allclose(strong.spec.torque_lower[0], -0.1625 * 70 * 9.81, rtol=1e-3)
    ankle = plants.make("four_link", torque_scale=[1.5, 1, 1, 1])
    assert ankle.spec.torque_upper[0] == pytest.approx(1.5 * four.spec.torque_upper[0])
    np.testing.assert_array_equal(ankle.spec.torque_upper[1:], four.spec.torque_upper[1:])
    model = plants.plant_class("four_link").spec  # the model's limits stay
    assert model.torque_upper[0] == pytest.approx(34.335) and four.spec is model
    assert ankle.simulator.spec is ankle.spec  # the episodes saturate at the new limits
    for bad in (0, -1.0, 11, [1, 1], "big", True, float("nan")):
        with pytest.raises(ValueError, match="torque_scale") as err:
            plants.make("four_link", torque_scale=bad)
        assert repr(bad) in str(err.value)
    assert "torque_scale" in plants.defaults("four_link")
    assert "torque_scale" not in plants.keyed_options("four_link", {})
    assert plants.keyed_options("four_link", {"torque_scale": 1.25})["torque_scale"] == 1.25
    assert "torque_scale" not in plants.keyed_options("two_link", {"torque_scale": None})


def test_larger_torque_limits_let_the_lqr_hold_more_of_the_25_n_s_pushes(four):
    """What the diagnostic lines of four_link_fig5b_start.yaml rest on: with 1.25 times the
    limits the saturated LQR holds more of the 16 nominal pushes (measured: 5, with ours 1)
    but still few, so most pushes still need a strategy; with twice the limits it holds all."""

    def held(plant):
        K = plant.lqr_gain()
        return sum(plant.lqr_rollout([f], K).fall_time >= 5.0 for f in plant.forces)

    ours, x125 = held(four), held(plants.make("four_link", torque_scale=1.25))
    assert ours < x125 <= 8
    assert held(plants.make("four_link", torque_scale=2.0)) == 16


def test_upright_without_push_costs_nothing(four):
    r = four.evaluate(np.zeros((1, 4)), np.full((1, 39), 0.5))
    assert r.success[0] == 1.0 and r.cost[0] == pytest.approx(0.0, abs=1e-6)


def test_lqr_recovers_small_pushes_and_fails_most_large_ones(four):
    """Saturated LQR: every one of the 16 directions is recovered at |F| = 5 and 15 N s; at
    the paper's |F| = 25 N s most of them (measured: 15 of 16) are not."""
    K = four.lqr_gain()
    directions = four.forces / 25.0
    for scale in (5.0, 15.0):
        assert all(four.lqr_rollout([scale * d], K).fall_time == 5.0 for d in directions)
    failed = sum(four.lqr_rollout([25.0 * d], K).fall_time < 5.0 for d in directions)
    assert failed >= 12


def test_the_start_plan_with_stiffer_gains_holds_pushes_the_all_half_plan_does_not(four):
    """``start_kp``/``start_kd`` (ours): the upright hold with Kp at 0.7 and Kd at 1.0 of
    their log ranges balances all 16 default directions at 5 N s (and none at 15 or 20 N s,
    where the 5b-start diagnostics learn), the all-0.5 plan (the learners' default start)
    falls at some of them; the gains decode as asked."""
    stiff = plants.make("four_link", start_kp=0.7, start_kd=1.0)
    assert four.start_params is None
    w = stiff.start_params
    assert w.shape == (39,) and np.all(w[:-8] == 0.5)
    plan = stiff.decode(w)
    lo, hi = np.log(stiff.spec.kp_range).T
    np.testing.assert_allclose(np.log(plan.kp), lo + 0.7 * (hi - lo))
    np.testing.assert_allclose(plan.kd, stiff.spec.kd_range[:, 1])
    pushes = 5.0 * four.forces / 25.0
    held = stiff.evaluate(pushes, np.tile(w, (16, 1)))
    assert np.all(held.fall_time == 5.0)
    assert np.any(four.evaluate(pushes, np.full((16, 39), 0.5)).fall_time < 5.0)
    for norm in (15.0, 20.0):  # the 5b-start diagnostics at 15 and 20 N s must learn
        smaller = plants.make("four_link", start_kp=0.7, start_kd=1.0, force_norm=norm)
        assert np.all(smaller.evaluate(smaller.forces, np.tile(w, (16, 1))).fall_time < 5.0)
    only_kd = plants.make("four_link", start_kd=1.0).start_params
    assert np.all(only_kd[-8:-4] == 0.5) and np.all(only_kd[-4:] == 1.0)
    with pytest.raises(ValueError, match="start_kp must be None or in \\[0, 1\\], got 1.5"):
        plants.make("four_link", start_kp=1.5)
