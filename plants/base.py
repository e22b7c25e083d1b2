"""The plant interface every task in ``plants/`` implements.

A plant is any object with

- ``context_dim`` and ``param_dim`` (ints),
- ``context_low`` / ``context_high`` (arrays of shape ``(context_dim,)``, natural units),
- ``sample_contexts(n, rng) -> (n, context_dim)`` in natural units,
- ``evaluate(contexts, params) -> EvaluationResult`` with ``params`` scaled to ``[0, 1]``
  and ``result.cost`` of shape ``(n,)``, lower is better,
- optionally ``start_params`` (``(param_dim,)`` in ``[0, 1]``, or None): a nominal plan that
  ``sweep`` hands to learners taking ``mean0`` as where their search starts.

Learners in ``vip/`` only see these attributes, so a user's own plant needs nothing from
this module; :class:`EvaluationResult` is offered for convenience.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class EvaluationResult:
    """Outcome of a batch of episodes.

    ``cost`` is the paper's ``C`` (positive, lower is better). ``metrics`` holds
    plant-specific per-episode figures (``distance`` for the Cannon, ``fall_time`` and
    ``effort`` for the balancing robots), also reachable as attributes.
    """

    cost: np.ndarray
    metrics: dict[str, np.ndarray] = field(default_factory=dict)

    def __getattr__(self, name: str) -> np.ndarray:
        metrics = object.__getattribute__(self, "metrics")
        if name in metrics:
            return metrics[name]
        raise AttributeError(f"EvaluationResult has no metric {name!r}; has {sorted(metrics)}")


def check_batch(
    contexts, params, context_dim: int, param_dim: int
) -> tuple[np.ndarray, np.ndarray]:
    """Validate a batch for ``evaluate``: shapes, finiteness, params inside ``[0, 1]``."""
    contexts = np.atleast_2d(np.asarray(contexts, dtype=float))
    params = np.atleast_2d(np.asarray(params, dtype=float))
    if contexts.shape[1] != context_dim:
        raise ValueError(f"contexts must have {context_dim} columns, got shape {contexts.shape}")
    if params.shape[1] != param_dim:
        raise ValueError(f"params must have {param_dim} columns, got shape {params.shape}")
    if contexts.shape[0] != params.shape[0]:
        raise ValueError(
            f"contexts and params differ in length: {contexts.shape[0]} != {params.shape[0]}"
        )
    if not np.all(np.isfinite(contexts)):
        bad = np.argwhere(~np.isfinite(contexts))[0]
        raise ValueError(f"context row {bad[0]} column {bad[1]} is {contexts[tuple(bad)]}")
    if not np.all(np.isfinite(params)):
        bad = np.argwhere(~np.isfinite(params))[0]
        raise ValueError(f"param row {bad[0]} column {bad[1]} is {params[tuple(bad)]}")
    outside = (params < 0.0) | (params > 1.0)
    if np.any(outside):
        bad = np.argwhere(outside)[0]
        raise ValueError(
            f"params must be scaled to [0, 1]; row {bad[0]} column {bad[1]} is {params[tuple(bad)]}"
        )
    return contexts, params
