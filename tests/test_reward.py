"""The cost model and the n_act tempering loop of Algorithm 1 (lines 4-10)."""

import numpy as np
import pytest

from vip.reward import clamp_log_target, gaussian_cost_model, log_target, temper


def test_cost_model_recovers_a_linear_baseline():
    rng = np.random.default_rng(0)
    s = rng.normal(size=(2000, 2))
    C = 3.0 + s @ np.array([1.0, -2.0]) + 0.5 * rng.normal(size=2000)
    V, rho = gaussian_cost_model(s, C, np.ones(2000))
    np.testing.assert_allclose(V, 3.0 + s @ np.array([1.0, -2.0]), atol=0.1)
    assert rho == pytest.approx(0.5, rel=0.05)


def test_cost_model_in_one_situation_is_the_weighted_mean_and_std():
    s = np.zeros((4, 1))
    C = np.array([1.0, 2.0, 3.0, 10.0])
    v = np.array([1.0, 1.0, 1.0, 0.0])
    V, rho = gaussian_cost_model(s, C, v)
    np.testing.assert_allclose(V, 2.0)
    assert rho == pytest.approx(np.std([1.0, 2.0, 3.0]), rel=1e-4)


def test_cost_model_with_equal_and_infinite_costs_stays_finite():
    s = np.random.default_rng(1).normal(size=(5, 1))
    V, rho = gaussian_cost_model(s, np.full(5, 7.0), np.ones(5))
    assert rho > 0 and np.allclose(V, 7.0)
    C = np.array([1.0, np.inf, 2.0, 3.0, np.inf])
    V, rho = gaussian_cost_model(s, C, np.ones(5))
    assert np.isfinite(rho) and rho > 0
    assert np.all(np.isinf(V[[1, 4]])) and np.all(np.isfinite(V[[0, 2, 3]]))
    lp = log_target(np.zeros(5), C, V, rho)
    assert np.all(lp[[1, 4]] == -np.inf) and np.all(np.isfinite(lp[[0, 2, 3]]))


@pytest.mark.parametrize("n_act", [1, 5, 15])
def test_tempering_reaches_n_act(n_act):
    lp = -np.random.default_rng(2).exponential(50.0, 200)
    out, n = temper(lp, n_act)
    assert out.max() == 0.0
    assert np.exp(out).sum() >= n_act * (1 - 1e-9)
    if n:  # one step less would not have been enough
        assert np.exp(out / 0.9).sum() < n_act
    # the tempering is exactly p_R^(0.9^n)
    np.testing.assert_allclose(out, (lp - lp.max()) * 0.9**n)


@pytest.mark.parametrize(
    "lp",
    [
        np.zeros(10),  # all equal
        np.full(10, -np.inf),  # all zero
        np.array([-3.0]),  # a single sample
        np.array([0.0, -np.inf, -np.inf]),  # one sample with p_R > 0
        np.array([-1e308, 0.0]),  # extreme range
    ],
)
def test_tempering_always_ends_with_a_finite_target(lp):
    out, n = temper(lp, n_act=5)
    assert n < 100_000
    assert not np.isnan(out).any()
    assert np.isfinite(out).any()
    assert out.max() == 0.0


def test_clamp_uses_minus_P_z_for_zero_probability():
    lp = np.array([0.0, -3.0, -50.0, -np.inf])
    np.testing.assert_array_equal(clamp_log_target(lp, 10.0), [0.0, -3.0, -10.0, -10.0])
