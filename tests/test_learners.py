"""The ask/tell interface is the same for every learner."""

import numpy as np
import pytest

import plants
import vip

ALL = ["vip-i", "vip-m", "crkr", "rwr", "cmaes", "fd-pg", "creps", "ccmaes"]
FAST = {"vip-i": {"L": 3}, "vip-m": {"L": 3}}


def make(name, seed=0, **kw):
    return vip.make_learner(name, context_dim=2, param_dim=2, seed=seed, **FAST.get(name, {}), **kw)


def test_registry_lists_every_learner():
    assert vip.learner_names() == sorted(ALL)
    with pytest.raises(ValueError, match="unknown learner 'ppo'"):
        vip.make_learner("ppo", context_dim=1, param_dim=1)


def run(learner, n_batches=6, batch=10, seed=0):
    plant = plants.make("cannon")
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n_batches):
        contexts = plant.sample_contexts(batch, rng)
        params = learner.ask(contexts)
        out.append(params)
        learner.tell(contexts, params, plant.evaluate(contexts, params).cost)
    return np.concatenate(out)


@pytest.mark.parametrize("name", ALL)
def test_ask_tell_policy_shapes_and_box(name):
    learner = make(name)
    params = run(learner)
    assert params.shape == (60, 2)
    assert np.all((params >= 0) & (params <= 1))
    mean, cov = learner.policy([5.0, 0.5])
    assert mean.shape == (2,) and cov.shape == (2, 2)
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(cov))
    np.testing.assert_allclose(cov, cov.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(cov) > -1e-12)


@pytest.mark.parametrize("name", ALL)
def test_a_seed_fixes_the_run(name):
    a, b, c = run(make(name, seed=3)), run(make(name, seed=3)), run(make(name, seed=4))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


@pytest.mark.parametrize("name", ALL)
def test_bad_tell_input_names_the_problem(name):
    learner = make(name)
    contexts = np.array([[1.0, 0.2], [2.0, 0.3]])
    params = learner.ask(contexts)
    with pytest.raises(ValueError, match="NaN"):
        learner.tell(contexts, params, [1.0, np.nan])
    with pytest.raises(ValueError, match="shape"):
        learner.tell(contexts, params, [1.0])
    with pytest.raises(ValueError, match="contexts must have shape"):
        learner.ask(np.ones((2, 3)))
    # nothing was lost: the same batch can still be told
    learner.tell(contexts, params, [1.0, 2.0])


@pytest.mark.parametrize(
    "name, kwargs, message",
    [
        ("vip-i", {"n_act": 0}, "n_act"),
        ("vip-i", {"N": 3, "n_act": 5}, "N \\(history window\\) must be >= n_act"),
        ("vip-i", {"P_z": -1}, "P_z"),
        ("vip-i", {"optimizer": "adam"}, "optimizer"),
        ("vip-i", {"learn_sigma": "yes"}, "learn_sigma"),
        ("vip-m", {"L": 0}, "L must be an integer"),
        ("crkr", {"bandwidth": [1.0, 2.0, 3.0]}, "bandwidth"),
        ("rwr", {"bandwidth": -1}, "bandwidth"),
        ("cmaes", {"sigma0": 0}, "sigma0"),
        ("fd-pg", {"n_centres": 0}, "n_centres"),
        ("creps", {"epsilon": -1}, "epsilon"),
        ("ccmaes", {"features": "cubic"}, "features"),
    ],
)
def test_hyperparameters_are_checked_up_front(name, kwargs, message):
    with pytest.raises(ValueError, match=message):
        vip.make_learner(name, context_dim=2, param_dim=2, **kwargs)


def test_the_projection_is_fixed_by_the_name():
    with pytest.raises(ValueError, match="fixes"):
        vip.make_learner("vip-i", context_dim=1, param_dim=1, projection="M")


def test_cmaes_must_be_told_what_it_asked():
    learner = make("cmaes")
    contexts = np.zeros((3, 2))
    params = learner.ask(contexts)
    with pytest.raises(ValueError, match="told the params it asked for"):
        learner.tell(contexts, params[::-1] * 0.5, [1.0, 2.0, 3.0])


def test_cmaes_works_with_batches_that_fill_its_generations():
    learner = make("cmaes", popsize=12)
    for batch in [1, 3, 8, 6, 6, 12, 5]:
        contexts = np.zeros((batch, 2))
        params = learner.ask(contexts)
        learner.tell(contexts, params, np.sum((params - 0.3) ** 2, axis=1))
    assert learner.es.countiter == 3 and learner.es.popsize == 12


def test_cmaes_population_follows_the_batch_by_default():
    learner = make("cmaes")
    contexts = np.zeros((30, 2))
    for _ in range(2):
        params = learner.ask(contexts)
        learner.tell(contexts, params, np.sum((params - 0.3) ** 2, axis=1))
    assert learner.es.popsize == 30 and learner.es.countiter == 2


def test_cmaes_policy_before_the_first_ask_leaves_the_population_to_the_batch():
    """Regression (2026-12-18): the evaluation at episode 0 calls ``policy`` before any
    ``ask``; that fixed cma's default population (6 in 2 dimensions), and the first ask of
    30 was refused. The preview must also leave the search exactly as without it."""
    contexts = np.zeros((30, 2))

    def two_generations(preview):
        # one learner at a time: cma draws from numpy's global generator, seeded when built
        learner = make("cmaes")
        if preview:
            mean, cov = learner.policy([0.0, 0.0])
            np.testing.assert_allclose(mean, 0.5)
            np.testing.assert_allclose(cov, 0.3**2 * np.eye(2), rtol=1e-3, atol=1e-12)
        params = learner.ask(contexts)
        learner.tell(contexts, params, np.sum((params - 0.3) ** 2, axis=1))
        assert learner.es.popsize == 30 and learner.es.countiter == 1
        return learner.ask(contexts)

    np.testing.assert_array_equal(two_generations(preview=True), two_generations(preview=False))


def test_cmaes_refuses_a_generation_larger_than_its_population():
    learner = make("cmaes", popsize=12)
    with pytest.raises(ValueError, match="popsize=12"):
        learner.ask(np.zeros((30, 2)))
    learner = make("cmaes", popsize=12)
    contexts = np.zeros((10, 2))
    learner.tell(contexts, learner.ask(contexts), np.ones(10))
    with pytest.raises(ValueError, match="only 2 left"):
        learner.ask(contexts)


def test_failed_episodes_with_infinite_cost_keep_every_policy_finite():
    for name in ALL:
        learner = make(name)
        contexts = np.random.default_rng(0).uniform(0, 1, size=(20, 2))
        params = learner.ask(contexts)
        costs = np.where(np.arange(20) % 3 == 0, np.inf, np.arange(20.0))
        learner.tell(contexts, params, costs)
        params = learner.ask(contexts)
        mean, cov = learner.policy(contexts[0])
        assert np.all(np.isfinite(params)) and np.all(np.isfinite(mean)), name
        assert np.all(np.isfinite(cov)), name


class Bowl:
    """A contextual quadratic: the best parameters move linearly with the context."""

    context_dim, param_dim = 1, 2
    context_low, context_high = np.zeros(1), np.ones(1)

    def sample_contexts(self, n, rng):
        return rng.uniform(0, 1, size=(n, 1))

    def optimum(self, contexts):
        return np.hstack([0.3 + 0.4 * contexts, 0.7 - 0.4 * contexts])

    def evaluate(self, contexts, params):
        return plants.EvaluationResult(
            cost=100 * np.sum((params - self.optimum(contexts)) ** 2, axis=1)
        )


@pytest.mark.parametrize(
    "name, kwargs, episodes",
    [
        ("vip-i", {"L": 5}, 150),
        ("vip-m", {}, 150),
        ("rwr", {"bandwidth": 0.2, "temperature": 3.0}, 300),
        ("crkr", {"bandwidth": 0.2}, 300),
        ("fd-pg", {"n_centres": 2, "step": 0.05}, 3000),
        ("creps", {"train_freq": 20, "n_samples_per_update": 100}, 300),
        ("ccmaes", {"n_samples_per_update": 30}, 300),
    ],
)
def test_every_contextual_learner_improves_on_a_contextual_bowl(name, kwargs, episodes):
    plant = Bowl()
    learner = vip.make_learner(name, context_dim=1, param_dim=2, seed=0, **kwargs)
    curve = vip.run_experiment(learner, plant, episodes, batch_size=10, eval_every=episodes)
    assert curve.cost[-1] < 0.5 * curve.cost[0], curve.cost


def test_cmaes_reports_the_mean_of_what_it_samples_near_a_face_of_the_box():
    """Regression: ``cma``'s internal mean lies outside the box near a face (optimum 0.95:
    about 1.14); the reported mean is the one its bounded solutions scatter around, not
    that point clipped to the face."""
    optimum = np.array([0.5, 0.95, 0.98])
    learner = vip.make_learner("cmaes", context_dim=1, param_dim=3, seed=0, mean0=[0.5, 1.0, 1.0])
    contexts = np.zeros((30, 1))
    for _ in range(25):
        params = learner.ask(contexts)
        learner.tell(contexts, params, np.sum((params - optimum) ** 2, axis=1))
    assert np.any(learner.es.mean > 1.0)  # the internal mean left the box
    mean, _ = learner.policy([0.0])
    np.testing.assert_allclose(mean, optimum, atol=0.02)
    np.testing.assert_allclose(mean, learner.ask(contexts).mean(axis=0), atol=0.02)


def test_cmaes_finds_the_optimum_of_one_situation():
    plant = Bowl()
    learner = vip.make_learner("cmaes", context_dim=1, param_dim=2, seed=0)
    for _ in range(40):
        contexts = np.full((10, 1), 0.5)
        params = learner.ask(contexts)
        learner.tell(contexts, params, plant.evaluate(contexts, params).cost)
    mean, _ = learner.policy([0.5])
    np.testing.assert_allclose(mean, plant.optimum(np.array([[0.5]]))[0], atol=1e-3)
