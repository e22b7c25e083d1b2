"""CMA-ES (Hansen) through the ``cma`` package, behind the ask/tell interface.

A single-situation optimiser: it ignores the context, as the paper points out for
Figure 4 ("CMA-ES is inherently unaware of the state s0"). Solutions are asked for one
per situation. A generation is exactly ``popsize`` draws, handed out over one or more
``ask`` calls and told to ``cma`` once all of them have their costs. The box ``[0, 1]``
is ``cma``'s own bound handling.

Decision: ``popsize=None`` (default) makes the population the first ``ask``'s batch (the
paper: "we always create 30 samples from the currently estimated policy"; ``cma``'s own
default for the batch 1). A generation is never larger than ``popsize``: an ``ask`` that
would need draws beyond the current generation is refused. (Telling ``cma`` more solutions
than its population silently pads the recombination weights with zeros, so 30 episodes
per generation with ``cma``'s default of 12 would learn from the best 6 only, with
learning rates set for 12: a handicapped CMA-ES.)

``cma`` draws from numpy's global generator, seeded (``seed + 1``) when its strategy is
built; a trial is one learner in its process, so its seed fixes it. Two CMA-ES learners
interleaved in one process share that generator (tests run them one after the other).

``policy(context)`` is the search distribution ``N(mean, sigma^2 C)``; with
``report="best"`` its mean is the best solution seen so far instead, as the paper plots
CMA-ES ("we use the maximum value seen so far"). The mean is ``cma``'s ``xfavorite``, the
distribution's mean mapped into the box as ``cma`` maps every solution it hands out
(``BoundTransform``). ``cma``'s ``es.mean`` is the unbounded internal mean: near a face of
the box it lies outside (an optimum at 0.95 puts it at about 1.14), and clipping it gave a
point at the face that none of the generation's solutions is near (fixed 2026-12-16; every
CMA-ES evaluation recorded before is of that point, the search itself is unchanged).
"""

from __future__ import annotations

import cma
import numpy as np

from vip import params as hp
from vip.base import Learner


class CMAES(Learner):
    """CMA-ES; hyperparameters ``sigma0`` (initial step size), ``popsize``, ``report``.

    ``popsize`` None: the first ``ask``'s batch size (``cma``'s default if that is 1).
    """

    name = "cmaes"

    parameters = {
        "sigma0": hp.Real(0.3, "initial step size"),
        "popsize": hp.Int(None, "population (None: the first ask's batch)", minimum=2),
        "report": hp.Choice("mean", ("mean", "best"), "policy() at the mean or the best so far"),
        "mean0": hp.Start("x0, where the search starts (None: 0.5, the box's centre)"),
    }

    def _reset(self) -> None:
        self._popsize = self._hp["popsize"]  # set from the first batch when None
        self._es = None
        self._queue: list[np.ndarray] = []  # drawn from the current distribution, not handed out
        self._out: list[np.ndarray] = []  # handed out, waiting for their cost
        self._told_x: list[np.ndarray] = []  # costs known, waiting for the generation to close
        self._told_f: list[float] = []
        self._best = (np.inf, None)

    @property
    def es(self) -> cma.CMAEvolutionStrategy:
        """``cma``'s strategy. Read before the first ``ask`` with ``popsize`` unset, it is a
        preview of the starting distribution that is not kept: reading it (as ``policy``
        does for the evaluation at episode 0) must not fix ``cma``'s default population
        (14 in 39 dimensions) before the first batch sets it (2026-12-18: it did, and the
        first ``ask`` of 30 was refused)."""
        if self._es is None and self._popsize is None:
            return self._new_strategy(None)
        return self._strategy(None)

    def _strategy(self, batch: int | None) -> cma.CMAEvolutionStrategy:
        """``cma``'s strategy, built on first use; ``batch`` sets an unset ``popsize``."""
        if self._es is None:
            if self._popsize is None and batch is not None and batch >= 2:
                self._popsize = batch
            self._es = self._new_strategy(self._popsize)
        return self._es

    def _new_strategy(self, popsize: int | None) -> cma.CMAEvolutionStrategy:
        options = {
            "bounds": [0.0, 1.0],
            # cma treats seed 0 as "seed from the clock"; keep runs reproducible
            "seed": (0 if self.seed is None else self.seed) + 1,
            "verbose": -9,
        }
        if popsize is not None:
            options["popsize"] = popsize
        return cma.CMAEvolutionStrategy(self._mean0(), self._hp["sigma0"], options)

    def _mean0(self) -> np.ndarray:
        m = self._hp["mean0"]
        return np.full(self.param_dim, 0.5) if m is None else np.array(m, dtype=float)

    def ask(self, contexts) -> np.ndarray:
        contexts = self._check_contexts(contexts)
        n = contexts.shape[0]
        es = self._strategy(n)
        if len(self._queue) < n:
            opening = not (self._queue or self._out or self._told_x)
            if not opening or n > es.popsize:
                left = len(self._queue) if not opening else es.popsize
                raise ValueError(
                    f"CMA-ES: ask for {n} solutions, but the generation of popsize="
                    f"{es.popsize} has only {left} left; use a popsize that is a multiple "
                    "of the batch size (or leave popsize unset: it then follows the batch)"
                )
            self._queue.extend(np.asarray(x, dtype=float) for x in es.ask(es.popsize))
        X, self._queue = self._queue[:n], self._queue[n:]
        self._out.extend(X)
        return np.clip(np.array(X), 0.0, 1.0)

    def tell(self, contexts, params, costs) -> None:
        contexts, params, costs = self._check_tell(contexts, params, costs)
        n = params.shape[0]
        if n > len(self._out):
            raise ValueError(f"tell got {n} solutions but only {len(self._out)} were asked")
        asked, self._out = self._out[:n], self._out[n:]
        if not np.allclose(np.clip(np.array(asked), 0, 1), params, atol=1e-12):
            raise ValueError("CMA-ES must be told the params it asked for, in the same order")
        finite_max = np.max(costs[np.isfinite(costs)], initial=0.0)
        for x, f in zip(asked, costs, strict=True):
            # cma needs finite values; a failed episode ranks below every finite one
            f = float(f) if np.isfinite(f) else 10.0 * abs(finite_max) + 1e6
            self._told_x.append(x)
            self._told_f.append(f)
            if f < self._best[0]:
                self._best = (f, np.clip(x, 0, 1))
        if len(self._told_x) >= self.es.popsize and not self._out:
            self.es.tell(self._told_x, self._told_f)
            self._told_x, self._told_f = [], []

    def policy(self, context) -> tuple[np.ndarray, np.ndarray]:
        self._check_context(context)
        es = self.es
        cov = es.sigma**2 * es.C
        if self._hp["report"] == "best" and self._best[1] is not None:
            return self._best[1].copy(), cov
        mean = np.asarray(es.result.xfavorite, dtype=float)  # the box's view of es.mean
        return np.clip(mean, 0.0, 1.0), cov
