"""The experiment loop of Section 5, and learning on the Cannon task."""

import numpy as np
import pytest

import plants
import vip
from vip.history import History
from vip.vip_learner import VIP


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
    assert set(a.metrics) == {"distance", "policy_sd"}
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


def test_batch_situations_repeats_k_draws_in_runs():
    """``situations_per_batch``: k draws, each repeated for a run of consecutive episodes;
    None is the per-episode draw, bit for bit (every stored result)."""
    plant = plants.make("two_link", force_range=[0.0, 25.0])
    per_episode = vip.experiment.batch_situations(plant, 10, None, np.random.default_rng(3))
    np.testing.assert_array_equal(per_episode, plant.sample_contexts(10, np.random.default_rng(3)))
    assert len(np.unique(per_episode, axis=0)) == 10
    one = vip.experiment.batch_situations(plant, 10, 1, np.random.default_rng(3))
    np.testing.assert_array_equal(one, np.repeat(per_episode[:1], 10, axis=0))
    three = vip.experiment.batch_situations(plant, 10, 3, np.random.default_rng(3))
    np.testing.assert_array_equal(three, np.repeat(per_episode[:3], [4, 4, 2], axis=0))
    short = vip.experiment.batch_situations(plant, 2, 3, np.random.default_rng(3))
    np.testing.assert_array_equal(short, per_episode[:2])  # a short last batch


def test_one_situation_a_batch_computes_one_policy_a_batch():
    """Section 5.1's "30 samples from the currently estimated policy": with
    ``situations_per_batch=1`` every training batch shares one situation, so VIP computes
    one policy for it (resuming: tests/test_checkpoint.py)."""
    plant = plants.make("cannon")
    calls = []

    class Counting(VIP):
        def policies(self, contexts):
            calls.append(len(contexts))
            return super().policies(contexts)

    learner = Counting(context_dim=2, param_dim=2, seed=0, n_act=5)
    curve = vip.run_experiment(
        learner, plant, 60, batch_size=10, situations_per_batch=1, eval_every=30, n_eval=4
    )
    s, _, _ = learner.history.arrays()
    for batch in s.reshape(6, 10, 2):
        assert len(np.unique(batch, axis=0)) == 1
    assert len(np.unique(s, axis=0)) == 6
    # training batches after the first (uniform start) ask for one policy; evaluations for 4
    assert calls.count(1) == 5 and calls.count(4) == len(curve.episodes)
    with pytest.raises(ValueError, match="situations_per_batch"):
        vip.run_experiment(learner, plant, 60, batch_size=10, situations_per_batch=11)


def test_as_many_situations_as_episodes_is_the_per_episode_draw():
    plant = plants.make("four_link")
    a = vip.experiment.batch_situations(plant, 30, 30, np.random.default_rng(5))
    np.testing.assert_array_equal(a, plant.sample_contexts(30, np.random.default_rng(5)))


def recorded_run(plant, n_episodes: int, **run):
    """A small VIP run on ``plant``: ``(learner, curve, told, simulated)``, the situations
    the learner was told of, a batch each, and those the plant simulated, a call each."""
    told, simulated = [], []

    class Recording(VIP):
        def tell(self, contexts, params, costs):
            told.append(np.array(contexts))
            super().tell(contexts, params, costs)

    learner = Recording(plant.context_dim, plant.param_dim, seed=0, n_act=3)
    original = plant.evaluate

    def evaluate(contexts, params):
        simulated.append(np.array(contexts))
        return original(contexts, params)

    plant.evaluate = evaluate
    try:
        curve = vip.run_experiment(learner, plant, n_episodes, **run)
    finally:
        del plant.evaluate
    return learner, curve, told, simulated


def test_ramp_scales_the_training_situations_and_not_the_evaluation():
    """The curriculum (ours): a batch's situations are the unramped draws times
    ``ramp_scale(done)``, from ``ramp_from`` to 1 at ``ramp_episodes``; the evaluation
    situations, and so the curve's meaning, are those of the unramped run."""
    assert vip.experiment.ramp_scale(0, None, None) == 1.0
    assert vip.experiment.ramp_scale(0, 0.6, 100) == 0.6
    assert vip.experiment.ramp_scale(50, 0.6, 100) == pytest.approx(0.8)
    assert vip.experiment.ramp_scale(150, 0.6, 100) == 1.0
    plant = plants.make("four_link", n_forces=4)
    run = {"batch_size": 3, "eval_every": 9, "n_eval": 2}
    *_, plain, plain_eval = recorded_run(plant, 9, **run)
    *_, ramped, ramped_eval = recorded_run(plant, 9, ramp_from=0.5, ramp_episodes=6, **run)
    for batch, (a, b) in enumerate(zip(plain, ramped, strict=True)):
        np.testing.assert_allclose(b, vip.experiment.ramp_scale(3 * batch, 0.5, 6) * a)
    np.testing.assert_allclose(ramped[0], 0.5 * plain[0])
    np.testing.assert_array_equal(ramped[2], plain[2])  # at episode 6 the ramp is done
    np.testing.assert_array_equal(ramped_eval[0], plain_eval[0])  # the episode-0 evaluation
    np.testing.assert_array_equal(ramped_eval[-1], plain_eval[-1])  # the final one


@pytest.mark.parametrize(
    "ramp, match",
    [
        ({"ramp_from": 0.5}, "go together"),
        ({"ramp_episodes": 10}, "go together"),
        ({"ramp_from": 0.0, "ramp_episodes": 10}, r"\(0, 1\]"),
        ({"ramp_from": 1.5, "ramp_episodes": 10}, r"\(0, 1\]"),
        ({"ramp_from": 0.5, "ramp_episodes": 0}, "ramp_episodes be >= 1"),
    ],
)
def test_a_bad_ramp_is_refused(ramp, match):
    with pytest.raises(ValueError, match=match):
        vip.run_experiment(None, plants.make("cannon"), 10, **ramp)


def test_a_hidden_context_shows_the_learner_zeros_and_the_plant_the_real_situations():
    """``hide_context`` (ours, the diagnostic "does the learner use the situation?"): VIP is
    asked, told and evaluated at zeros, the plant runs the situations of the run that shows
    them (the same draws), and VIP learns one plan for every situation."""
    np.testing.assert_array_equal(vip.shown_contexts([[1.0, 2.0]], True), [[0.0, 0.0]])
    np.testing.assert_array_equal(vip.shown_contexts([[1.0, 2.0]]), [[1.0, 2.0]])
    plant = plants.make("cannon")
    run = {"batch_size": 10, "eval_every": 30, "n_eval": 4}
    _, shown_curve, shown_told, shown_sim = recorded_run(plant, 60, **run)
    learner, curve, hidden_told, hidden_sim = recorded_run(plant, 60, hide_context=True, **run)
    assert all(not t.any() for t in hidden_told) and any(t.any() for t in shown_told)
    for a, b in zip(shown_sim, hidden_sim, strict=True):
        np.testing.assert_array_equal(a, b)  # the plant's situations do not change
    assert not np.array_equal(curve.cost, shown_curve.cost)
    means = learner.policies(np.zeros((3, 2)))[0]  # one problem thrice: equal but for rounding
    np.testing.assert_allclose(means, np.repeat(means[:1], 3, axis=0), rtol=1e-12)
    assert np.isfinite(curve.cost).all()


def test_the_evaluation_records_each_learners_spread_of_exploration():
    """``policy_sd`` at every evaluation: VIP-diag's from the uniform start (its fixed
    sigma^2 is one part of ``Sigma_L``, not the policy's spread), at the end that of the
    policies evaluated; CMA-ES's from sigma0, moving as its step size adapts."""
    plant = plants.make("cannon")
    diag = vip.make_learner(
        "vip-i", context_dim=2, param_dim=2, seed=0, learn_sigma=False, init_action_var=0.01
    )
    curve = vip.run_experiment(diag, plant, 60, batch_size=10, eval_every=20, n_eval=3)
    spread = curve.metrics["policy_sd"]
    assert len(spread) == len(curve.episodes)
    assert spread[0] == pytest.approx(12**-0.5)  # the uniform distribution on the box
    contexts = vip.experiment.evaluation_contexts(plant, 3, 0)
    final = vip.experiment.policy_spread(diag.policies(contexts)[1])
    assert spread[-1] == pytest.approx(float(np.mean(final)))
    es = vip.make_learner("cmaes", context_dim=2, param_dim=2, seed=0, sigma0=0.2, popsize=10)
    curve = vip.run_experiment(es, plant, 200, batch_size=10, eval_every=50, n_eval=3)
    assert curve.metrics["policy_sd"][0] == pytest.approx(0.2, rel=1e-4)
    assert abs(curve.metrics["policy_sd"][-1] - 0.2) > 0.02


def test_policy_spread_is_the_root_mean_variance_of_each_policy():
    covs = np.array([np.diag([0.01, 0.03]), [[0.09, 0.01], [0.01, 0.01]]])  # off-diagonals aside
    np.testing.assert_allclose(vip.experiment.policy_spread(covs), [np.sqrt(0.02), np.sqrt(0.05)])
