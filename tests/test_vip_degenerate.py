"""VIP on degenerate data: a clear error or a finite policy, never a silent NaN."""

import logging

import numpy as np
import pytest

import vip
from vip.vip_learner import vip_policy


def finite_policy(result):
    return (
        np.all(np.isfinite(result.mean))
        and np.all(np.isfinite(result.cov))
        and np.all(np.linalg.eigvalsh(result.cov) > 0)
    )


@pytest.mark.parametrize("projection", ["I", "M"])
def test_all_costs_equal(projection):
    rng = np.random.default_rng(0)
    s, w = rng.normal(size=(40, 2)), rng.uniform(size=(40, 3))
    r = vip_policy(s, w, np.full(40, 3.0), np.zeros(2), projection=projection, L=3)
    assert finite_policy(r)


@pytest.mark.parametrize("projection", ["I", "M"])
def test_fewer_samples_than_dimensions(projection):
    rng = np.random.default_rng(1)
    s, w = rng.normal(size=(6, 2)), rng.uniform(size=(6, 19))
    r = vip_policy(s, w, rng.uniform(size=6), np.zeros(2), projection=projection, L=3)
    assert finite_policy(r)


@pytest.mark.parametrize("projection", ["I", "M"])
def test_duplicated_samples(projection):
    rng = np.random.default_rng(2)
    s, w = np.repeat(rng.normal(size=(5, 1)), 8, 0), np.repeat(rng.uniform(size=(5, 2)), 8, 0)
    r = vip_policy(s, w, np.repeat(rng.uniform(size=5), 8), np.zeros(1), projection=projection)
    assert finite_policy(r)


@pytest.mark.parametrize("projection", ["I", "M"])
def test_single_situation(projection):
    """Fig. 4a: every sample in one situation, so the state block of S is zero."""
    rng = np.random.default_rng(3)
    w = rng.uniform(size=(60, 4))
    C = np.sum((w - 0.3) ** 2, axis=1)
    r = vip_policy(np.zeros((60, 1)), w, C, np.zeros(1), projection=projection, L=4)
    assert finite_policy(r)
    assert np.linalg.norm(r.mean - 0.3) < np.linalg.norm(w.mean(0) - 0.3)


@pytest.mark.parametrize("projection", ["I", "M"])
def test_every_cost_infinite_is_a_flat_target_and_a_warning(projection, caplog):
    rng = np.random.default_rng(4)
    s, w = rng.normal(size=(20, 1)), rng.uniform(size=(20, 2))
    with caplog.at_level(logging.WARNING):
        r = vip_policy(s, w, np.full(20, np.inf), np.zeros(1), projection=projection, L=2)
    assert finite_policy(r)
    assert "p_R is zero for every sample" in caplog.text


def test_nan_cost_is_refused_and_nothing_is_lost():
    learner = vip.make_learner("vip-i", context_dim=1, param_dim=2, seed=0, L=2)
    contexts = np.linspace(0, 1, 10)[:, None]
    params = learner.ask(contexts)
    learner.tell(contexts, params, np.arange(10.0))
    before = learner.history.arrays()
    with pytest.raises(ValueError, match="NaN at episodes \\[2\\]"):
        learner.tell(contexts[:3], params[:3], [1.0, 2.0, np.nan])
    after = learner.history.arrays()
    for a, b in zip(before, after, strict=True):
        np.testing.assert_array_equal(a, b)


def test_a_learner_with_one_sample_returns_the_uniform_policy():
    learner = vip.make_learner("vip-i", context_dim=1, param_dim=2, seed=0)
    learner.tell([[0.5]], [[0.1, 0.9]], [1.0])
    mean, cov = learner.policy([0.5])
    np.testing.assert_allclose(mean, 0.5)
    np.testing.assert_allclose(cov, np.eye(2) / 12)
