"""The experiment loop of Section 5, and learning on the Cannon task."""

import numpy as np
import pytest

import plants
import vip
from vip.history import History


def test_history_keeps_the_last_N_in_order():
    h = History(1, 1, capacity=5)
    for start in range(0, 12, 3):
        idx = np.arange(start, start + 3, dtype=float)
        h.add(idx[:, None], idx[:, None] / 100, idx)
    s, w, C = h.arrays()
    np.testing.assert_array_equal(C, [7, 8, 9, 10, 11])
    np.testing.assert_array_equal(s[:, 0], C)
    assert h.total == 12 and len(h) == 5
    h.add(np.zeros((9, 1)), np.zeros((9, 1)), np.arange(9.0))  # more than fit at once
    np.testing.assert_array_equal(h.arrays()[2], [4, 5, 6, 7, 8])


def test_evaluation_schedule_and_determinism():
    plant = plants.make("cannon")

    def curve(seed):
        learner = vip.make_learner("rwr", context_dim=2, param_dim=2, seed=seed, bandwidth=2.0)
        return vip.run_experiment(learner, plant, 230, batch_size=30, eval_every=50, seed=seed)

    a, b, c = curve(1), curve(1), curve(2)
    # evaluated before learning, at the first batch past every multiple of 50, and at the end
    assert a.episodes.tolist() == [0, 60, 120, 150, 210, 230]
    np.testing.assert_array_equal(a.cost, b.cost)
    assert not np.array_equal(a.cost, c.cost)
    assert a.train_cost.shape == (230,)
    assert set(a.metrics) == {"distance"}
    assert a.to_dict()["episodes"] == a.episodes.tolist()


def test_bad_budget_is_refused():
    with pytest.raises(ValueError, match="n_episodes"):
        vip.run_experiment(None, plants.make("cannon"), 0)


def test_vip_i_learns_the_cannon_task():
    """A fast, seeded check: VIP-I improves a lot on its initial policy in 300 episodes."""
    plant = plants.make("cannon")
    learner = vip.make_learner("vip-i", context_dim=2, param_dim=2, seed=0)
    curve = vip.run_experiment(learner, plant, 300, batch_size=10, eval_every=100, seed=0)
    assert curve.metrics["distance"][-1] < 0.3 * curve.metrics["distance"][0]
    assert curve.metrics["distance"][-1] < 0.6
