"""A plant whose rollouts run in a pool of Ray actors, each holding one plant instance.

For expensive (Drake) plants, one trial's ``evaluate`` batch is split into contiguous chunks,
one per actor, and put back together in order, so the result equals the local plant's.
Each actor builds its simulator once (the plants build it lazily on first ``evaluate``) and
keeps it. Ray restarts a killed actor and retries the call (``max_restarts`` /
``max_task_retries``); a rollout is a pure function of (context, params), so a retry gives
the same numbers.
"""

from __future__ import annotations

import numpy as np
import ray
from ray.util.scheduling_strategies import PlacementGroupSchedulingStrategy

import plants
from plants.base import EvaluationResult


@ray.remote(max_restarts=3, max_task_retries=3)
class PlantActor:
    """One plant instance living in its own worker process."""

    def __init__(self, name: str, options: dict):
        self.plant = plants.make(name, **options)

    def evaluate(self, contexts, params):
        result = self.plant.evaluate(contexts, params)
        return np.asarray(result.cost), {k: np.asarray(v) for k, v in result.metrics.items()}


class ActorPlant:
    """Same interface as a plant (``context_dim``, ``param_dim``, ``sample_contexts``,
    ``evaluate``); ``sample_contexts`` runs locally on a plant that never simulates."""

    def __init__(self, name: str, options: dict, n_actors: int, placement_group=None):
        if n_actors < 1:
            raise ValueError(f"n_actors must be >= 1, got {n_actors}")
        self.local = plants.make(name, **options)  # cheap: Drake plants build lazily
        self.context_dim = self.local.context_dim
        self.param_dim = self.local.param_dim
        self.context_low = getattr(self.local, "context_low", None)
        self.context_high = getattr(self.local, "context_high", None)
        self.start_params = getattr(self.local, "start_params", None)
        self.actors = []
        for i in range(n_actors):
            opts = {"num_cpus": 1}
            if placement_group is not None:
                opts["scheduling_strategy"] = PlacementGroupSchedulingStrategy(
                    placement_group, placement_group_bundle_index=i + 1
                )
            self.actors.append(PlantActor.options(**opts).remote(name, options))

    def sample_contexts(self, n, rng):
        return self.local.sample_contexts(n, rng)

    def evaluate(self, contexts, params) -> EvaluationResult:
        contexts = np.atleast_2d(np.asarray(contexts, dtype=float))
        params = np.atleast_2d(np.asarray(params, dtype=float))
        n = len(contexts)
        if n != len(params):
            raise ValueError(f"contexts and params differ in length: {n} != {len(params)}")
        bounds = np.linspace(0, n, min(n, len(self.actors)) + 1).astype(int)
        refs = [
            actor.evaluate.remote(contexts[a:b], params[a:b])
            for actor, a, b in zip(self.actors, bounds[:-1], bounds[1:], strict=False)
        ]
        parts = ray.get(refs)
        cost = np.concatenate([c for c, _ in parts])
        metrics = {k: np.concatenate([m[k] for _, m in parts]) for k in parts[0][1]}
        return EvaluationResult(cost=cost, metrics=metrics)

    def close(self):
        for actor in self.actors:
            ray.kill(actor)
        self.actors = []
