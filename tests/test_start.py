"""``mean0`` (ours): where every learner's search starts, and the plant's start plan that
the sweep hands to it (``start_params``, ``sweep.trial.plant_given``)."""

from __future__ import annotations

import numpy as np
import pytest

import plants
import vip
from sweep.trial import plant_given, run_trial, trial_seeds
from vip.params import ParamError

MEAN0 = [0.3, 0.5, 0.7]
STARTING = ("vip-i", "vip-m", "rwr", "crkr", "cmaes", "ccmaes", "creps")


@pytest.mark.parametrize("name", STARTING)
def test_every_learner_starts_at_mean0(name):
    extra = {"init_action_var": 0.01} if name.startswith("vip") else {}
    learner = vip.make_learner(name, context_dim=1, param_dim=3, seed=0, mean0=MEAN0, **extra)
    params = learner.ask(np.linspace(0, 1, 300)[:, None])
    mean, _ = learner.policy(np.array([0.5]))  # nothing told yet: still the start
    np.testing.assert_allclose(mean, MEAN0, atol=1e-12)
    assert np.all((params >= 0) & (params <= 1))
    np.testing.assert_allclose(params.mean(axis=0), MEAN0, atol=0.06)
    if name.startswith("vip"):  # VIP's spread is its init_action_var
        np.testing.assert_allclose(params.std(axis=0), 0.1, rtol=0.2)


def test_without_mean0_the_history_learners_start_uniform_as_before():
    learner = vip.make_learner("vip-i", context_dim=1, param_dim=3, seed=4)
    np.testing.assert_array_equal(
        learner.ask(np.zeros((7, 1))), np.random.default_rng(4).uniform(size=(7, 3))
    )
    mean, cov = learner.policy(np.zeros(1))
    np.testing.assert_array_equal(mean, 0.5)
    np.testing.assert_allclose(cov, np.eye(3) / 12)


@pytest.mark.parametrize(
    "value, message",
    [
        ([0.5, 0.5], "mean0 must have 3 entries"),
        (1.5, "mean0 must lie in the parameter box"),
        ("high", "mean0 must be a number or a list of numbers"),
    ],
)
def test_a_bad_mean0_names_itself(value, message):
    with pytest.raises(ParamError, match=message) as info:
        vip.make_learner("cmaes", context_dim=1, param_dim=3, mean0=value)
    assert info.value.name == "mean0"


def test_the_plants_start_plan_becomes_mean0_of_every_learner_that_takes_it():
    stiff = plants.make("four_link", start_kp=0.7, start_kd=1.0)
    for name in STARTING:
        given = plant_given(name, stiff, {})
        np.testing.assert_allclose(given["mean0"], stiff.start_params)
    assert "mean0" not in plant_given("fd-pg", stiff, {})  # FD-PG has no starting mean
    assert plant_given("cmaes", stiff, {"mean0": 0.5}) == {}  # the config's wins
    assert plant_given("cmaes", plants.make("four_link"), {}) == {}


def test_a_trial_from_the_start_plan_begins_there():
    """A real 4-link trial of CMA-ES from the stiff upright hold: its first evaluation (at
    the start mean, one push of 5 N s) balances, as the plan does."""
    spec = {
        "learner": "cmaes",
        "hyper": {"popsize": 4},
        "plant": "four_link",
        "plant_options": {
            "n_forces": 1,
            "force_norm": 5.0,
            "force_noise": 0.0,
            "start_kp": 0.7,
            "start_kd": 1.0,
        },  # fmt: skip
        "actors": 0,
        "episodes": 8,
        "batch_size": 4,
        "eval_every": 4,
        "n_eval": 1,
    }
    curve = run_trial(spec, trial_seeds(0, 0))["curve"]
    assert curve["metrics"]["success"][0] == 1.0 and curve["metrics"]["fall_time"][0] == 5.0
    spec["plant_options"] = {**spec["plant_options"], "start_kp": None, "start_kd": None}
    assert run_trial(spec, trial_seeds(0, 0))["curve"]["metrics"]["fall_time"][0] < 5.0
