"""vip: Variational Inference for Policy Search in changing situations (Neumann, ICML 2011).

``vip.make_learner(name, context_dim=..., param_dim=..., seed=..., **hyperparameters)``
builds any learner behind the ask/tell interface of :mod:`vip.base`:

========  ===============================================================
``vip-i``  VIP with the I-projection ``KL(q || p_R)`` (Algorithm 1)
``vip-m``  the same loop with the M-projection ``KL(p_R || q)``
``crkr``   cost-regularised kernel regression (Kober et al. 2010)
``rwr``    locally weighted reward-weighted regression (Kober et al. 2010)
``cmaes``  CMA-ES through the ``cma`` package (ignores the context)
``creps``  contextual REPS (Kupcsik et al. 2013/2017)
``ccmaes`` contextual CMA-ES (Abdolmaleki et al. 2017/2019)
``fd-pg``  finite-difference policy gradient on Gaussian state features
========  ===============================================================
"""

from __future__ import annotations

import importlib

from vip import params
from vip.base import Learner
from vip.experiment import LearningCurve, evaluation_contexts, run_experiment, shown_contexts

__version__ = "0.1.0"

# name -> ("module:Class", fixed keyword arguments)
_LEARNERS = {
    "vip-i": ("vip.vip_learner:VIP", {"projection": "I"}),
    "vip-m": ("vip.vip_learner:VIP", {"projection": "M"}),
    "crkr": ("vip.crkr:CRKR", {}),
    "rwr": ("vip.rwr:RWR", {}),
    "cmaes": ("vip.cmaes:CMAES", {}),
    "creps": ("vip.creps:CREPS", {}),
    "ccmaes": ("vip.ccmaes:ContextualCMAES", {}),
    "fd-pg": ("vip.fd_pg:FiniteDifferencePG", {}),
}


def learner_names() -> list[str]:
    return sorted(_LEARNERS)


def learner_class(name: str):
    """The class behind a learner name (for introspecting its hyperparameters)."""
    if name not in _LEARNERS:
        raise ValueError(f"unknown learner {name!r}; known learners: {', '.join(learner_names())}")
    path, _ = _LEARNERS[name]
    module_name, class_name = path.split(":")
    return getattr(importlib.import_module(module_name), class_name)


def learner_parameters(name: str) -> dict:
    """The declared hyperparameters of a learner name (``vip.params``), without the ones the
    name fixes (``projection`` of ``vip-i``/``vip-m``)."""
    fixed = _LEARNERS[name][1] if name in _LEARNERS else {}
    return {k: p for k, p in learner_class(name).parameters.items() if k not in fixed}


def resolve_hyper(name: str, hyper: dict) -> dict:
    """``hyper`` with the declared defaults filled in: what a learner of that name runs with."""
    return params.resolve(learner_parameters(name), hyper)


def effective_hyper(name: str, hyper: dict, max_samples: int) -> dict:
    """The resolved hyperparameters that can change a run of ``max_samples`` episodes."""
    cls = learner_class(name)
    values = {**params.resolve(learner_parameters(name), hyper), **_LEARNERS[name][1]}
    return params.effective(cls.parameters, values, max_samples)


def make_learner(name: str, *, context_dim: int, param_dim: int, seed: int | None = None, **hyper):
    """Build the learner called ``name``; hyperparameters go in as keyword arguments."""
    cls = learner_class(name)
    fixed = _LEARNERS[name][1]
    clash = set(fixed) & set(hyper)
    if clash:
        raise ValueError(f"learner {name!r} fixes {sorted(clash)}; use the other learner name")
    return cls(context_dim=context_dim, param_dim=param_dim, seed=seed, **fixed, **hyper)


__all__ = [
    "Learner",
    "LearningCurve",
    "learner_class",
    "learner_names",
    "learner_parameters",
    "make_learner",
    "resolve_hyper",
    "evaluation_contexts",
    "run_experiment",
    "shown_contexts",
]
