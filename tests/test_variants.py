"""The learner variants the reproduction report uses (issue 8): each runs and does what it says.

- FD-PG with ``batch_size: 1`` gets the plant's context box from the sweep and learns;
- VIP's ``target_weights="v"`` and ``warm_start="weights"`` run and change the policy;
- a VIP-I policy computation lowers Eq. 4 below its value at the optimiser's start.
"""

from __future__ import annotations

import numpy as np
import pytest

import plants
import vip
from sweep.trial import plant_given, run_trial, trial_seeds
from vip import i_projection as ip
from vip.gaussian import log_gaussian_kernel
from vip.reward import clamp_log_target, gaussian_cost_model, log_target, temper
from vip.vip_learner import standardise, vip_policy


class WideBowl:
    """A contextual quadratic on situations in [0, 4]: the optimum moves with the context."""

    context_dim, param_dim = 1, 2
    context_low, context_high = np.zeros(1), np.full(1, 4.0)

    def sample_contexts(self, n, rng):
        return rng.uniform(0, 4, size=(n, 1))

    def optimum(self, contexts):
        return np.hstack([0.2 + 0.15 * contexts, 0.8 - 0.15 * contexts])

    def evaluate(self, contexts, params):
        return plants.EvaluationResult(
            cost=100 * np.sum((params - self.optimum(contexts)) ** 2, axis=1)
        )


def test_the_sweep_hands_the_plant_box_only_to_learners_that_take_it():
    plant = plants.make("cannon")
    box = plant_given("fd-pg", plant, {})
    np.testing.assert_allclose(box["context_low"], plant.context_low)
    np.testing.assert_allclose(box["context_high"], plant.context_high)
    assert plant_given("fd-pg", plant, {"context_low": [1.0, 0.0]}).keys() == {"context_high"}
    assert plant_given("vip-i", plant, {}) == {}
    assert plant_given("cmaes", plant, {}) == {}


def test_fd_pg_with_batch_size_1_spans_the_box_not_its_first_situation():
    plant = WideBowl()
    box = plant_given("fd-pg", plant, {})
    with_box = vip.make_learner("fd-pg", context_dim=1, param_dim=2, seed=0, **box)
    without = vip.make_learner("fd-pg", context_dim=1, param_dim=2, seed=0)
    first = np.array([[3.0]])
    with_box.ask(first)
    without.ask(first)
    np.testing.assert_allclose(with_box._centres[:, 0], [0.0, 2.0, 4.0])
    # without the box the grid is built around the single first situation
    assert without._centres[:, 0].min() >= 3.0


def test_fd_pg_with_batch_size_1_learns_in_a_sweep_trial():
    spec = {
        "learner": "fd-pg",
        "hyper": {"n_centres": 3, "step": 0.05},
        "plant": "test_variants:WideBowl",
        "plant_options": {},
        "episodes": 4000,
        "batch_size": 1,
        "eval_every": 4000,
        "n_eval": 20,
    }
    curve = run_trial(spec, trial_seeds(0, 0))["curve"]
    # without the box (grid around the first situation) this ends at 0.17 of the start
    assert curve["cost"][-1] < 0.05 * curve["cost"][0], curve["cost"]


@pytest.fixture(scope="module")
def cannon_samples():
    """300 random Cannon episodes, standardised as the VIP learner does."""
    plant = plants.make("cannon")
    rng = np.random.default_rng(3)
    s = plant.sample_contexts(300, rng)
    w = rng.uniform(size=(300, plant.param_dim))
    C = plant.evaluate(s, w).cost
    centre, scale = standardise(s)
    s0 = plant.sample_contexts(1, rng)[0]
    return (s - centre) / scale, w, C, (s0 - centre) / scale


@pytest.mark.parametrize("projection", ["I", "M"])
@pytest.mark.parametrize(
    "option", [{"target_weights": "v"}, {"target_weights": "model"}, {"warm_start": "weights"}]
)
def test_vip_variants_run_and_differ_from_the_default(cannon_samples, projection, option):
    if projection == "M" and "warm_start" in option:
        pytest.skip("the M-projection is closed-form: it has no optimiser to warm-start")
    default_tw = "model" if projection == "I" else "v"
    if option.get("target_weights") == default_tw:
        pytest.skip("this is the default for this projection")
    common = dict(projection=projection, n_act=5, P_z=10, L=5)
    base = vip_policy(*cannon_samples, **common)
    variant = vip_policy(*cannon_samples, **common, **option)
    assert np.all(np.isfinite(variant.mean)) and np.all(np.isfinite(variant.cov))
    assert np.all(np.linalg.eigvalsh(variant.cov) > 0)
    assert np.max(np.abs(variant.mean - base.mean)) > 1e-4, (variant.mean, base.mean)


def test_vip_variants_are_accepted_by_the_learner_and_the_config():
    for option in ({"target_weights": "v"}, {"warm_start": "weights"}):
        learner = vip.make_learner("vip-i", context_dim=2, param_dim=2, seed=0, L=2, **option)
        plant = plants.make("cannon")
        curve = vip.run_experiment(learner, plant, 30, batch_size=10, eval_every=30, n_eval=3)
        assert np.all(np.isfinite(curve.cost))


@pytest.mark.parametrize("learn_sigma", [True, False])
@pytest.mark.parametrize("optimizer", ["gd", "lbfgs"])
def test_a_vip_i_policy_computation_lowers_eq_4(cannon_samples, learn_sigma, optimizer):
    """Iteration 1 of Algorithm 1 rebuilt from its parts: KL after < KL at the start."""
    s, w, C, s0 = cannon_samples
    result = vip_policy(
        s, w, C, s0, projection="I", L=1, n_act=5, P_z=10,
        learn_sigma=learn_sigma, optimizer=optimizer,
    )  # fmt: skip
    X = np.hstack([s, w])
    d_s, d_w = s.shape[1], w.shape[1]
    mu_0 = np.concatenate([s0, np.full(d_w, 0.5)])
    var_0 = np.ones(d_s + d_w)  # the defaults init_state_var = init_action_var = 1
    log_v = log_gaussian_kernel(X, mu_0, var_0)
    log_v -= log_v.max()
    V, rho = gaussian_cost_model(s, C, np.exp(log_v))
    lp, _ = temper(log_target(log_v, C, V, rho), 5)
    problem = ip.ProjectionProblem(
        X=X,
        log_p=clamp_log_target(lp, 10),
        mu_0=mu_0,
        S_0=np.concatenate([np.full(d_s, 1e-6), np.full(d_w, 1e6)]),
        Sigma_prev=np.zeros((0, X.shape[1], X.shape[1])),
        sigma2_fixed=None if learn_sigma else var_0,
    )
    start = ip.MetaParameters(v=np.maximum(np.exp(lp), 1e-300), alpha=1.0, k=1.0,
                              sigma2=var_0, c=np.zeros(0))  # fmt: skip
    theta0 = np.clip(ip.pack(start, problem), *ip.theta_bounds(problem))
    kl_start = ip.kl(theta0, problem)
    assert len(result.kl) == 1 and np.isfinite(kl_start)
    assert result.kl[0] < kl_start - 1e-6 * abs(kl_start), (result.kl, kl_start)
