"""Declared hyperparameters: get_params / set_params / clone round-trip for every learner."""

import pickle

import numpy as np
import pytest

import vip
from tests.test_learners import run  # ask/tell batches on the Cannon
from vip import params as hp
from vip.base import Learner

ALL = ["vip-i", "vip-m", "crkr", "rwr", "cmaes", "fd-pg", "creps", "ccmaes"]
# a non-default value of each kind for every learner, to see it survive the round-trip
CHANGED = {
    "vip-i": {"L": 3, "n_act": 4, "init_action_var": [1.0, 2.0], "target_weights": "v"},
    "vip-m": {"L": 2, "N": 200, "learn_sigma": False},
    "crkr": {"bandwidth": [1.0, 0.5], "lam": 0.5},
    "rwr": {"bandwidth": 2, "temperature": 0.5},
    "cmaes": {"popsize": 10, "report": "best"},
    "fd-pg": {"n_centres": 2, "context_low": [0.0, 0.0], "context_high": [10.0, 1.0]},
    "creps": {"train_freq": 10, "features": "linear", "n_samples_per_update": 30},
    "ccmaes": {"sigma0": 0.3, "n_samples_per_update": 20},
}


def make(name, seed=0, **kw):
    return vip.make_learner(name, context_dim=2, param_dim=2, seed=seed, **kw)


def test_every_learner_declares_its_parameters():
    for name in ALL:
        cls = vip.learner_class(name)
        assert issubclass(cls, Learner) and cls.parameters, name
        for pname, param in cls.parameters.items():
            assert isinstance(param, hp.Param), (name, pname)
            assert param.doc, f"{name}.{pname} has no doc"
            param.validate(pname, param.default)  # every default is valid


@pytest.mark.parametrize("name", ALL)
def test_get_params_stores_arguments_unchanged_and_fills_defaults(name):
    learner = make(name, **CHANGED[name])
    got = learner.get_params()
    assert list(got) == list(type(learner).parameters)
    for key, value in CHANGED[name].items():
        assert got[key] == value and type(got[key]) is type(value), (key, got[key])
    fixed = {"vip-i": "I", "vip-m": "M"}.get(name)
    params = {k: v for k, v in got.items() if k != "projection"}
    assert params == vip.resolve_hyper(name, CHANGED[name])
    if fixed:
        assert got["projection"] == fixed


@pytest.mark.parametrize("name", ALL)
def test_clone_and_set_params_round_trip(name):
    learner = make(name, seed=3, **CHANGED[name])
    reference = run(learner, n_batches=4)
    twin = learner.clone()
    assert twin is not learner and twin.get_params() == learner.get_params()
    # unfitted: learns the same again
    np.testing.assert_array_equal(run(twin, n_batches=4), reference)
    rebuilt = type(learner)(2, 2, 3, **learner.get_params())
    np.testing.assert_array_equal(run(rebuilt, n_batches=4), reference)
    # set_params back and forth: a fresh learner with the new values
    other = make(name, seed=3).set_params(**CHANGED[name])
    assert other.get_params() == learner.get_params()
    np.testing.assert_array_equal(run(other, n_batches=4), reference)
    assert pickle.loads(pickle.dumps(learner)).get_params().keys() == learner.get_params().keys()


@pytest.mark.parametrize("name", ALL)
def test_set_params_checks_and_keeps_the_old_values_on_error(name):
    learner = make(name, **CHANGED[name])
    first = next(iter(type(learner).parameters))
    before = learner.get_params()
    with pytest.raises(ValueError, match=first):
        learner.set_params(**{first: "nonsense"})
    assert learner.get_params() == before
    with pytest.raises(ValueError, match="no hyperparameter 'bogus'"):
        learner.set_params(bogus=1)
    with pytest.raises(ValueError, match="no hyperparameter 'bogus'"):
        make(name, bogus=1)


def test_constraints_between_parameters_name_the_value_at_fault():
    with pytest.raises(hp.ParamError, match="must be >= n_act") as info:
        make("vip-i", N=3, n_act=5)
    assert info.value.name == "N" and info.value.value == 3


@pytest.mark.parametrize(
    ("param", "good"),
    [(hp.Vector(None, "param_dim"), [1.0, 2.0]), (hp.Box(), [0.0, 1.0]), (hp.Start(), 0.5)],
)
def test_number_or_list_params_coerce_alike_and_name_the_key(param, good):
    """Vector, Box and Start share one check: a number or a non-empty list of numbers."""
    assert param.coerce("x", good) == good and param.coerce("x", None) is None
    for bad in ([], ["a"], "0.5", [1.0, True]):
        with pytest.raises(hp.ParamError, match="^x must be a number or a list of numbers") as e:
            param.coerce("x", bad)
        assert (e.value.name, e.value.value) == ("x", bad)
