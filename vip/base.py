"""The ask/tell interface shared by every learner (as in pycma and BOLeRo).

``ask(contexts) -> params`` proposes one parameter vector per situation, ``tell(contexts,
params, costs)`` feeds back what happened, ``policy(context) -> (mean, cov)`` returns the
current Gaussian policy ``pi(w | s0)`` for one situation. Parameters live in ``[0, 1]``
(Section 4: "each dimension of the parameter vector has been scaled to [0; 1]");
contexts are in the plant's natural units.

Hyperparameters are keyword arguments declared once per class in ``parameters``
(:mod:`vip.params`). As in scikit-learn, the constructor stores them unchanged;
:meth:`Learner._build` checks them against the declaration, derives what is computed from
them (kept in ``self._hp`` and private attributes) and sets up a fresh learning state. It
runs when the learner is built and after :meth:`Learner.set_params`, so a bad value fails
at once and ``get_params`` / ``clone`` give back exactly what the user passed.
"""

from __future__ import annotations

import numpy as np

from vip import params as hp
from vip.checks import (  # noqa: F401 - re-exported for the learners
    check_bool,
    check_choice,
    check_positive,
    check_positive_int,
    check_positive_vector,
)
from vip.gaussian import sample_gaussian
from vip.history import History

# variance of the uniform distribution on [0, 1]: the policy before there is anything to fit
UNIFORM_VAR = 1.0 / 12.0


class Learner:
    """Base class: declared hyperparameters, input checking and seeding shared by all learners."""

    name = "learner"
    parameters: dict[str, hp.Param] = {}

    def __init__(self, context_dim: int, param_dim: int, seed: int | None = None, **hyper):
        self.context_dim = check_positive_int("context_dim", context_dim, minimum=0)
        self.param_dim = check_positive_int("param_dim", param_dim)
        if seed is not None:
            check_positive_int("seed", seed, minimum=0)
        self.seed = seed
        hp.unknown(self.parameters, hyper, f"learner {self.name!r}")
        for name, param in self.parameters.items():
            setattr(self, name, hyper.get(name, param.default))
        self._build()

    def __setstate__(self, state: dict) -> None:
        """Unpickle (a checkpoint), filling in the parameters declared since it was written
        with their defaults: an ``added_later`` parameter's default is the behaviour before
        it existed, so an older learner resumes as it would have run."""
        self.__dict__.update(state)
        for name, param in self.parameters.items():
            if name not in state:
                setattr(self, name, param.default)
                if "_hp" in state and name not in self._hp:
                    dims = {"context_dim": self.context_dim, "param_dim": self.param_dim}
                    self._hp[name] = param.validate(name, param.default, dims)

    # -- hyperparameters (scikit-learn's get_params / set_params / clone) -----------
    @classmethod
    def check_params(cls, values: dict) -> None:
        """Constraints between hyperparameters (one value's own range is its ``Param``'s)."""

    def get_params(self) -> dict:
        """The hyperparameters as passed (defaults filled in), in declaration order."""
        return {name: getattr(self, name) for name in self.parameters}

    def set_params(self, **hyper) -> Learner:
        """Change hyperparameters; the learner starts afresh (its seed, nothing learned)."""
        hp.unknown(self.parameters, hyper, f"learner {self.name!r}")
        old = self.get_params()
        for name, value in hyper.items():
            setattr(self, name, value)
        try:
            self._build()
        except ValueError:
            for name, value in old.items():
                setattr(self, name, value)
            raise
        return self

    def clone(self, **hyper) -> Learner:
        """A new, unfitted learner of the same class, dimensions, seed and hyperparameters."""
        return type(self)(
            self.context_dim, self.param_dim, self.seed, **{**self.get_params(), **hyper}
        )

    def _build(self) -> None:
        """Check the stored hyperparameters, derive their values, reset the learning state."""
        dims = {"context_dim": self.context_dim, "param_dim": self.param_dim}
        values = self.get_params()
        self._hp = hp.validate_all(self.parameters, values, dims)
        self.check_params(self._hp)
        self._rng = None
        self._reset()

    def _reset(self) -> None:
        """Subclasses set up derived values and the state before any tell here."""

    @property
    def rng(self) -> np.random.Generator:
        if self._rng is None:
            self._rng = np.random.default_rng(self.seed)
        return self._rng

    # -- input checks ---------------------------------------------------------------
    def _check_contexts(self, contexts) -> np.ndarray:
        contexts = np.asarray(contexts, dtype=float)
        if contexts.ndim == 1 and self.context_dim == 1:
            contexts = contexts[:, None]
        contexts = np.atleast_2d(contexts)
        if contexts.ndim != 2 or contexts.shape[1] != self.context_dim:
            raise ValueError(
                f"contexts must have shape (n, {self.context_dim}), got {contexts.shape}"
            )
        if not np.all(np.isfinite(contexts)):
            raise ValueError("contexts contain NaN or inf")
        return contexts

    def _check_context(self, context) -> np.ndarray:
        context = np.asarray(context, dtype=float).reshape(-1)
        if context.shape != (self.context_dim,):
            raise ValueError(f"context must have {self.context_dim} entries, got {context.shape}")
        if not np.all(np.isfinite(context)):
            raise ValueError(f"context contains NaN or inf: {context}")
        return context

    def _check_tell(self, contexts, params, costs):
        contexts = self._check_contexts(contexts)
        params = np.atleast_2d(np.asarray(params, dtype=float))
        costs = np.asarray(costs, dtype=float).reshape(-1)
        n = contexts.shape[0]
        if params.shape != (n, self.param_dim):
            raise ValueError(f"params must have shape ({n}, {self.param_dim}), got {params.shape}")
        if costs.shape != (n,):
            raise ValueError(f"costs must have shape ({n},), got {costs.shape}")
        if np.isnan(costs).any():
            raise ValueError(
                f"costs contain NaN at episodes {np.flatnonzero(np.isnan(costs)).tolist()}; "
                "a plant must report a finite cost (or +inf for a failed episode)"
            )
        if np.isneginf(costs).any():
            raise ValueError("costs contain -inf; costs must be finite or +inf")
        if not np.all(np.isfinite(params)):
            raise ValueError("params contain NaN or inf")
        return contexts, params, costs

    # -- the interface --------------------------------------------------------------
    def ask(self, contexts) -> np.ndarray:
        raise NotImplementedError

    def tell(self, contexts, params, costs) -> None:
        raise NotImplementedError

    def policy(self, context) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def policies(self, contexts) -> tuple[np.ndarray, np.ndarray]:
        """The policies of many situations at once: means ``(n, d)``, covariances ``(n, d, d)``.

        The default asks :meth:`policy` for each; learners that can share work between
        situations (VIP: one batched problem, :mod:`vip.batch_policy`) override it.
        """
        contexts = self._check_contexts(contexts)
        pairs = [self.policy(s0) for s0 in contexts]
        return np.array([m for m, _ in pairs]), np.array([c for _, c in pairs])


class HistoryLearner(Learner):
    """A learner that computes its policy for each situation from the last ``N`` samples.

    Subclasses implement ``_policy(s0, s, w, C) -> (mean, cov)`` on the window. With fewer
    than ``min_samples`` samples there is nothing to fit yet: the policy is the uniform
    distribution on the parameter box (reported as mean 0.5 and covariance ``I / 12``, and
    sampled uniformly), or, where ``mean0`` is given, ``N(mean0, diag(start_var))`` (clipped
    to the box) with the learner's :meth:`_start_var` (``I / 12``; VIP: its
    ``init_action_var``).

    ``mean0`` is ours, not the paper's (which does not say where its search starts): a plant
    may know a nominal plan (``plants`` ``start_params``, e.g. the push-recovery robots'
    upright hold with stiffer gains), and every learner with a starting mean takes it under
    this one name, so a comparison gives them all the same start.
    """

    min_samples = 2
    # the history window; subclasses add their own to a copy of this
    parameters = {
        "N": hp.Int(1000, "history window: the last N samples", window=True),
        "mean0": hp.Start("start of the search before any data (None: uniform on the box)"),
    }

    def _start_var(self) -> np.ndarray:
        """Per-parameter variance of the start ``N(mean0, .)``."""
        return np.full(self.param_dim, UNIFORM_VAR)

    def _start(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The policy before ``min_samples`` samples: means ``(n, d)``, covariances."""
        d = self.param_dim
        if self._hp["mean0"] is None:
            mean, cov = np.full(d, 0.5), np.eye(d) * UNIFORM_VAR
        else:
            mean, cov = self._hp["mean0"], np.diag(self._start_var())
        return np.broadcast_to(mean, (n, d)).copy(), np.broadcast_to(cov, (n, d, d)).copy()

    def _reset(self) -> None:
        self._history = None

    @property
    def history(self) -> History:
        if self._history is None:
            self._history = History(self.context_dim, self.param_dim, self._hp["N"])
        return self._history

    def _policy(self, s0, s, w, C) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def _policies(self, S0, s, w, C) -> tuple[np.ndarray, np.ndarray]:
        """``_policy`` for every row of ``S0``; override to share the work."""
        pairs = [self._policy(s0, s, w, C) for s0 in S0]
        return np.array([m for m, _ in pairs]), np.array([c for _, c in pairs])

    def policy(self, context) -> tuple[np.ndarray, np.ndarray]:
        s0 = self._check_context(context)
        if len(self.history) < self.min_samples:
            means, covs = self._start(1)
            return means[0], covs[0]
        return self._policy(s0, *self.history.arrays())

    def policies(self, contexts) -> tuple[np.ndarray, np.ndarray]:
        contexts = self._check_contexts(contexts)
        if len(self.history) < self.min_samples:
            return self._start(contexts.shape[0])
        return self._policies(contexts, *self.history.arrays())

    def ask(self, contexts) -> np.ndarray:
        """One draw from the policy of each situation, all policies computed in one batch.

        A batch often repeats a situation (Fig. 4a: one force): each distinct one is
        computed once. The draws are made in the order of ``contexts``.
        """
        contexts = self._check_contexts(contexts)
        if len(self.history) < self.min_samples:
            n = contexts.shape[0]
            if self._hp["mean0"] is None:
                return self.rng.uniform(size=(n, self.param_dim))
            cov = np.diag(self._start_var())
            return np.clip(sample_gaussian(self.rng, self._hp["mean0"], cov, n), 0.0, 1.0)
        distinct, first, which = np.unique(contexts, axis=0, return_index=True, return_inverse=True)
        order = np.argsort(first)  # compute in order of first appearance
        means, covs = self.policies(distinct[order])
        slot = np.empty_like(order)
        slot[order] = np.arange(order.size)
        params = np.empty((contexts.shape[0], self.param_dim))
        for i, j in enumerate(slot[which.reshape(-1)]):
            params[i] = sample_gaussian(self.rng, means[j], covs[j], 1)[0]
        return np.clip(params, 0.0, 1.0)

    def tell(self, contexts, params, costs) -> None:
        contexts, params, costs = self._check_tell(contexts, params, costs)
        if np.any((params < 0) | (params > 1)):
            raise ValueError("params must lie in [0, 1] (the scaled parameter box)")
        self.history.add(contexts, params, costs)
