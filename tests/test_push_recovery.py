"""Shared push-recovery machinery: movement plan, episode, impulse model, numerics.

Real Drake simulations throughout; both robots where the property is the robot's.
"""

from __future__ import annotations

import logging
import pickle

import numpy as np
import pytest

import plants
from plants import push_recovery as pr


@pytest.fixture(scope="module")
def two():
    return plants.make("two_link")


@pytest.fixture(scope="module")
def four():
    return plants.make("four_link")


@pytest.fixture(params=["two_link", "four_link"])
def robot(request, two, four):
    return {"two_link": two, "four_link": four}[request.param]


# ---------------------------------------------------------------- movement plan (pure)


def test_param_dims_are_the_papers():
    assert pr.param_dim(2, 5, onset=False) == 19
    assert pr.param_dim(4, 6, onset=True) == 39


def test_angles_map_zero_half_one_to_lower_upright_upper():
    lo, hi = np.array([-0.4, -0.1]), np.array([0.8, 1.6])
    a = pr.angles_from_unit(np.array([[0.0, 0.25, 0.5, 1.0]] * 2), lo, hi)
    np.testing.assert_allclose(a[:, 0], lo)
    np.testing.assert_allclose(a[:, 1], lo / 2)
    np.testing.assert_allclose(a[:, 2], 0.0)
    np.testing.assert_allclose(a[:, 3], hi)


def test_decode_layout(two, four):
    plan = two.decode(np.full(19, 0.5))
    np.testing.assert_allclose(plan.knots, 0.0)  # 0.5 everywhere: stand upright
    np.testing.assert_allclose(plan.kp, np.sqrt(two.spec.kp_range.prod(axis=1)))
    np.testing.assert_allclose(np.diff(plan.breaks), 0.525)
    w = np.full(39, 0.5)
    w[:6] = 0.0  # the shortest durations
    w[6] = 1.0  # the longest onset
    w[7:11] = [1.0, 0.75, 0.75, 1.0]  # first via-point: COM 0.11 m forward, knee, hip, arms
    plan = four.decode(w)
    np.testing.assert_allclose(plan.breaks[:4], [0.0, 0.3, 0.35, 0.4])
    np.testing.assert_allclose(plan.knots[:, :2], 0.0)  # upright until the onset
    np.testing.assert_allclose(plan.knots[1:, 2], [0.6, 0.6, 2.5])
    np.testing.assert_allclose(pr.com_xz(four.spec, plan.knots[:, 2:3])[0], 0.11)
    with pytest.raises(ValueError, match="expected 19 parameters"):
        two.decode(np.zeros(18))


@pytest.mark.parametrize("name", ["two_link", "four_link"])
def test_centre_of_mass_closed_form_matches_drake(name):
    robot = plants.make(name)
    sim, rng = robot.simulator, np.random.default_rng(5)
    for _ in range(5):
        q = rng.uniform(-0.8, 0.8, robot.spec.n)
        sim.plant.SetPositions(sim.plant_context, q)
        p = sim.plant.CalcCenterOfMassPositionInWorld(sim.plant_context)
        ankle_height = robot.spec.ankle_height
        np.testing.assert_allclose(
            pr.com_xz(robot.spec, q[:, None])[:, 0], [p[0], p[2] - ankle_height]
        )


def test_planned_postures_are_statically_balanced(two):
    """Every via-point puts the centre of mass at its planned x, inside the foot's support."""
    rng = np.random.default_rng(4)
    for _ in range(50):
        w = rng.uniform(size=19)
        plan = two.decode(w)
        x = pr.com_xz(two.spec, plan.knots[:, 1:])[0]
        planned = pr.angles_from_unit(
            w[5:15].reshape(5, 2).T, two.spec.plan_lower, two.spec.plan_upper
        )[0]
        reachable = np.abs(plan.knots[0, 1:] - np.clip(plan.knots[0, 1:], -0.35, 0.75)) < 1e-12
        np.testing.assert_allclose(x[reachable], planned[reachable], atol=1e-12)


def test_planned_trajectory_stays_inside_the_fall_limits(two):
    rng = np.random.default_rng(3)
    for _ in range(20):
        plan = two.decode(rng.uniform(size=19))
        traj = pr.plan_trajectory(plan)
        q = np.column_stack([traj.value(t) for t in np.linspace(0, 5, 501)])
        assert np.all(q >= two.spec.fall_lower[:, None] - 1e-9)
        assert np.all(q <= two.spec.fall_upper[:, None] + 1e-9)


# ---------------------------------------------------------------- episode (pure)


def test_fall_index_and_cost():
    lo, hi = np.array([-0.4, -0.1]), np.array([0.8, 1.6])
    q = np.array([[0.0, 0.5, 0.9, 0.0], [0.0, 0.0, 0.0, 2.0]])
    assert pr.fall_index(q, np.zeros_like(q), lo, hi) == (2, "fell")
    v = np.zeros_like(q)
    v[1, 1] = 2 * pr.MAX_SPEED
    assert pr.fall_index(q, v, lo, hi) == (1, "diverged")
    assert pr.fall_index(q[:, :2], np.zeros((2, 2)), lo, hi) is None
    np.testing.assert_allclose(pr.episode_cost([5.0, 3.0], [100.0, 0.0]), [1.0, 8000.0])


# ---------------------------------------------------------------- interface and options


def test_bad_params_get_clear_errors(robot):
    c = np.zeros((1, robot.context_dim))
    w = np.full((1, robot.param_dim), 0.5)
    with pytest.raises(ValueError, match="is nan"):
        robot.evaluate(c, np.where(np.arange(robot.param_dim) == 3, np.nan, w))
    with pytest.raises(ValueError, match=r"scaled to \[0, 1\]"):
        robot.evaluate(c, w + 0.6)
    with pytest.raises(ValueError, match="columns"):
        robot.evaluate(c, w[:, :-1])


@pytest.mark.parametrize(
    "name, options, match",
    [
        ("two_link", {"dt": 0.0}, "option dt"),
        ("two_link", {"dt": 0.01, "effort_dt": 0.015}, "option effort_dt"),
        ("two_link", {"force": float("nan")}, "option force"),
        ("two_link", {"force_range": (25, 0)}, "option force_range"),
        ("two_link", {"force_noise": 2.5}, "option force_noise"),
        ("four_link", {"n_forces": 0}, "option n_forces"),
        ("four_link", {"force_noise": -1.0}, "option force_noise"),
    ],
)
def test_options_are_validated(name, options, match):
    with pytest.raises(ValueError, match=match):
        plants.make(name, **options)


def test_pickles_without_simulator_and_evaluates_the_same(two):
    fresh = plants.make("two_link", force=25.0)
    assert fresh._sim is None  # lazy: nothing built yet
    w = np.full((1, 19), 0.5)
    before = two.evaluate([[20.0]], w).cost
    clone = pickle.loads(pickle.dumps(two))
    assert clone._sim is None
    np.testing.assert_array_equal(clone.evaluate([[20.0]], w).cost, before)


def test_evaluate_shapes_and_metrics(robot):
    rng = np.random.default_rng(0)
    c = robot.sample_contexts(4, rng)
    w = rng.uniform(size=(4, robot.param_dim))
    r = robot.evaluate(c, w)
    assert r.cost.shape == r.fall_time.shape == r.effort.shape == r.success.shape == (4,)
    np.testing.assert_allclose(r.cost, pr.episode_cost(r.fall_time, r.effort))
    np.testing.assert_array_equal(r.success, (r.fall_time == 5.0).astype(float))


# ---------------------------------------------------------------- physics


def _impulse_by_force_pulse(robot, pushes, pulse):
    """Velocity change from a force ``F / pulse`` held for ``pulse`` s, minus gravity's."""
    from pydrake.multibody.math import SpatialForce
    from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
    from pydrake.systems.analysis import Simulator

    plant = pr.add_robot(MultibodyPlant(0.0), robot.spec)
    n = robot.spec.n

    def run(scale):
        forces = []
        for body, p_BP, F in pushes:
            f = ExternallyAppliedSpatialForce()
            f.body_index = plant.GetBodyByName(body).index()
            f.p_BoBq_B = np.asarray(p_BP)
            f.F_Bq_W = SpatialForce(np.zeros(3), scale * np.asarray(F) / pulse)
            forces.append(f)
        ctx = plant.CreateDefaultContext()
        plant.get_actuation_input_port().FixValue(ctx, np.zeros(n))
        plant.get_applied_spatial_force_input_port().FixValue(ctx, forces)
        sim = Simulator(plant, ctx)
        sim.get_mutable_integrator().set_target_accuracy(1e-10)
        sim.AdvanceTo(pulse)
        return plant.GetVelocities(ctx)

    return run(1.0) - run(0.0)


@pytest.mark.parametrize("context", [[25.0], [10.0, 5.0, 20.0, 8.0]])
def test_impulse_model_matches_a_short_large_force(two, four, context):
    """dv = M^-1 J^T F agrees with a force F / 1 ms held for 1 ms within 0.1 % (measured
    1e-5 and 5e-5; the difference shrinks as the pulse's length squared)."""
    robot = two if len(context) == 1 else four
    q0, dv = robot.start_state(np.array(context))
    pushes = robot.pushes(np.array(context))
    simulated = _impulse_by_force_pulse(robot, pushes, pulse=1e-3)
    assert np.linalg.norm(simulated - dv) <= 1e-3 * np.linalg.norm(dv)


@pytest.mark.parametrize("name", ["two_link", "four_link"])
def test_energy_is_conserved_without_torques_and_damping(name):
    """Passive swing for 1 s hanging below the ankle (bounded speeds).

    The discrete plant's step is semi-implicit Euler, so the drift is first order in dt:
    within 5 % of the largest kinetic energy at dt = 10 ms, within 0.5 % at 1 ms.
    """
    for dt, tol in [(0.01, 0.05), (0.001, 0.005)]:
        robot = plants.make(name, dt=dt)
        n = robot.spec.n
        q0 = np.r_[np.pi - 0.5, np.full(n - 1, 0.3)]
        sim = robot.simulator
        r = sim.rollout(q0, np.zeros(n), np.zeros((n, 4 * n)), duration=1.0, stop_on_fall=False)
        assert r.times[-1] == pytest.approx(1.0)
        energy = sim.energy(r.q, r.v)
        kinetic = energy - sim.energy(r.q, np.zeros_like(r.v))
        assert kinetic.max() > 50.0  # it really swings
        assert np.abs(energy - energy[0]).max() <= tol * kinetic.max()


def test_without_torques_the_robot_falls(robot):
    n = robot.spec.n
    q0, v0 = robot.start_state(np.full(robot.context_dim, 1.0))
    r = robot.simulator.rollout(q0, v0, np.zeros((n, 4 * n)))
    assert r.status == "fell" and r.fall_time < 5.0
    assert r.effort == 0.0


@pytest.mark.parametrize("name", ["two_link", "four_link"])
@pytest.mark.parametrize("gains", ["stiffest", "kp_max_kd_min", "medium"])
def test_default_step_agrees_with_a_1ms_reference(name, gains):
    """The explicit PD is stable and accurate at the default dt (10 ms 2-link, 5 ms 4-link)
    over the gain ranges: joint angles within 0.01 rad of a 1 ms simulation for 5 s."""
    coarse, fine = plants.make(name), plants.make(name, dt=0.001)
    n = coarse.spec.n
    w = np.full(coarse.param_dim, 0.5)
    w[-2 * n :] = {"stiffest": 1.0, "kp_max_kd_min": 1.0, "medium": 0.75}[gains]
    if gains == "kp_max_kd_min":
        w[-n:] = 0.0
    push = np.full((1, coarse.context_dim), 1.0)
    a, b = coarse.rollout(push, w[None]), fine.rollout(push, w[None])
    assert a.status == b.status == "balanced"
    step = int(round(coarse.dt / 0.001))
    assert np.abs(a.q - b.q[:, ::step]).max() < 0.01
    assert a.effort == pytest.approx(b.effort, rel=0.05, abs=1.0)


def test_determinism_after_other_rollouts(robot):
    rng = np.random.default_rng(7)
    c = robot.sample_contexts(3, rng)
    w = rng.uniform(0.3, 0.7, size=(3, robot.param_dim))
    first = robot.evaluate(c, w)
    robot.evaluate(robot.sample_contexts(5, rng), rng.uniform(size=(5, robot.param_dim)))
    robot.lqr_rollout(c[:1])
    again = robot.evaluate(c, w)
    np.testing.assert_array_equal(first.cost, again.cost)
    np.testing.assert_array_equal(first.fall_time, again.fall_time)


# ---------------------------------------------------------------- numerical trouble


def test_diverging_start_is_a_fall_at_zero_and_logged(two, caplog):
    with caplog.at_level(logging.WARNING, logger="plants.push_recovery"):
        r = two.evaluate([[1e7]], np.full((1, 19), 0.5))
    assert r.fall_time[0] == 0.0 and r.cost[0] == pytest.approx(2000 * 25)
    assert "diverged" in caplog.text
    n = 2
    r = two.simulator.rollout(np.zeros(n), np.array([np.inf, 0.0]), np.ones((n, 4 * n)))
    assert r.status == "diverged" and r.fall_time == 0.0


def test_simulator_exception_is_a_fall_and_logged(two, caplog):
    D = np.ones((2, 8))
    D[0, 0] = np.nan  # NaN torque: Drake raises inside AdvanceTo
    with caplog.at_level(logging.WARNING, logger="plants.push_recovery"):
        r = two.simulator.rollout(np.array([0.01, 0.0]), np.zeros(2), D)
    assert r.status == "error" and r.fall_time < 5.0
    assert "simulation failed" in caplog.text
    # The simulator is still usable afterwards.
    ok = two.evaluate([[0.0]], np.full((1, 19), 0.5))
    assert ok.success[0] == 1.0
