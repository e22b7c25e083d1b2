"""The Cannon task of Section 5 against an ODE integration of the same physics."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import plants


def integrate_flight(alpha, v, f, g=9.81, m=1.0):
    def rhs(t, y):
        return [y[2], y[3], f / m, -g]

    def landed(t, y):
        return y[1]

    landed.terminal, landed.direction = True, -1
    sol = solve_ivp(
        rhs, (0, 10), [0, 0, v * np.cos(alpha), v * np.sin(alpha)], events=landed,
        rtol=1e-10, atol=1e-12, first_step=1e-6,
    )  # fmt: skip
    return sol.y_events[0][-1][0]


def test_closed_form_matches_an_ode_integration():
    cannon = plants.make("cannon")
    rng = np.random.default_rng(0)
    params = rng.uniform(0.05, 1.0, size=(25, 2))
    contexts = cannon.sample_contexts(25, rng)
    x = cannon.impact_position(contexts, params)
    for (_, f), (a, v), xi in zip(contexts, params, x, strict=True):
        assert xi == pytest.approx(integrate_flight(a * np.pi / 2, v * 10.0, f), abs=1e-6)


def test_cost_is_twenty_times_the_squared_miss():
    cannon = plants.make("cannon")
    contexts = np.array([[3.0, 0.0], [8.0, 0.5]])
    params = np.array([[0.5, 0.6], [0.3, 0.9]])
    result = cannon.evaluate(contexts, params)
    miss = cannon.impact_position(contexts, params) - contexts[:, 0]
    np.testing.assert_allclose(result.cost, 20 * miss**2)
    np.testing.assert_allclose(result.distance, np.abs(miss))
    # 45 degrees at 10 m/s without wind: v^2 / g
    assert cannon.impact_position([[0, 0]], [[0.5, 1.0]])[0] == pytest.approx(100 / 9.81)


def test_two_angles_hit_the_same_target():
    """The multi-modality the paper relies on: a flat and a steep shot."""
    cannon = plants.make("cannon")
    angles = np.linspace(0, 1, 20001)
    d, f, speed = 6.0, 0.4, 0.9
    x = cannon.impact_position(
        np.tile([d, f], (angles.size, 1)), np.c_[angles, np.full_like(angles, speed)]
    )
    crossings = np.flatnonzero(np.diff(np.sign(x - d)))
    assert len(crossings) == 2
    flat, steep = angles[crossings]
    assert steep - flat > 0.2
    hits = cannon.evaluate([[d, f], [d, f]], [[flat, speed], [steep, speed]]).distance
    assert np.all(hits < 1e-3)


def test_every_target_is_reachable():
    cannon = plants.make("cannon")
    # the weakest shot that still reaches 10 m with no wind: 45 degrees, full speed
    assert cannon.impact_position([[10, 0]], [[0.5, 1.0]])[0] > 10.0


@pytest.mark.parametrize(
    "params, message",
    [([[0.5, np.nan]], "NaN|nan"), ([[1.2, 0.5]], "scaled to \\[0, 1\\]"), ([[0.5]], "columns")],
)
def test_bad_params_get_a_clear_error(params, message):
    with pytest.raises(ValueError, match=message):
        plants.make("cannon").evaluate([[1.0, 0.5]], params)


def test_bad_options_and_names():
    with pytest.raises(ValueError, match="max_speed"):
        plants.make("cannon", max_speed=-1)
    with pytest.raises(ValueError, match="unknown plant 'canon'"):
        plants.make("canon")
