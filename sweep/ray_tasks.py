"""What the sweep runs on Ray: the trial task, the board its progress goes to, and joining
(or starting) the cluster.

Why Ray core tasks and not Ray Tune: a trial here is one plain function call with no
intermediate reporting or early stopping, and resuming must be decided by what MLflow holds
(the store users look at), not by a second experiment state in Tune's directory that can
disagree with it. So Ray does the scheduling and retries (``max_retries`` on the task: a
killed worker re-runs the trial; ``retry_exceptions=False``: a trial that raises is
reported, not retried) and ``ray.wait`` drives the progress bar.
"""

from __future__ import annotations

import logging
import os

import ray

from sweep import local_ray
from sweep.trial import run_trial


@ray.remote
def run_trial_task(
    spec: dict, seeds: dict, placement_group=None, board=None, key="", checkpoints=None
) -> dict:
    """A trial as Ray work (process title ``ray::run_trial_task``)."""
    report = None
    if board is not None:

        def report(done, total, cost):
            board.report.remote(key, done, total)  # fire and forget

    return run_trial(spec, seeds, placement_group, progress=report, checkpoints=checkpoints)


@ray.remote(num_cpus=0)
class ProgressBoard:
    """Episodes done by each running trial, so a long trial shows progress too."""

    def __init__(self):
        self.state = {}

    def report(self, key, done, total):
        self.state[key] = (done, total)

    def drop(self, key):
        self.state.pop(key, None)

    def snapshot(self):
        return dict(self.state)


def episodes_note(board) -> str:
    """ "running: 1200/6000 episodes" over the trials in flight (best effort)."""
    if board is None:
        return ""
    try:
        state = ray.get(board.snapshot.remote(), timeout=2)
    except ray.exceptions.RayError:
        return ""
    if not state:
        return ""
    done = sum(d for d, _ in state.values())
    total = sum(t for _, t in state.values())
    return f"running: {done}/{total} episodes in {len(state)} trials"


def connect_ray(address: str | None, workers: int | None):
    """Join ``address`` (or ``RAY_ADDRESS``), else start a local Ray (``sweep.local_ray``).
    Returns how to disconnect, or None if Ray was initialised already (by the caller)."""
    if ray.is_initialized():
        return None
    address = address or os.environ.get("RAY_ADDRESS") or None
    common = {"logging_level": logging.WARNING, "log_to_driver": True}
    if address:
        ray.init(address=address, **common)
        return ray.shutdown
    return local_ray.start(workers, **common).stop


def trial_options(config, point) -> tuple[dict, object]:
    """``run_trial_task.options`` for a trial of ``point``, and its placement group (one
    bundle for the trial, one per simulator actor) or None."""
    from ray.util.placement_group import placement_group
    from ray.util.scheduling_strategies import PlacementGroupSchedulingStrategy

    trial_cpus = config.trial_cpus
    options = {
        "num_cpus": trial_cpus,
        "max_retries": config.max_retries,
        "retry_exceptions": False,
        "name": "run_trial_task",
    }
    if not point.actors:
        return options, None
    bundles = [{"CPU": max(trial_cpus, 0.01)}] + [{"CPU": 1}] * point.actors
    pg = placement_group(bundles, strategy="SPREAD")
    options["scheduling_strategy"] = PlacementGroupSchedulingStrategy(
        pg, placement_group_bundle_index=0
    )
    options["num_cpus"] = max(trial_cpus, 0.01)
    return options, pg


def check_capacity(config) -> int:
    """How many trials the cluster runs at once; refuses a config whose trial needs more
    CPUs than the cluster has."""
    needs = max((p.actors for p in config.points), default=0) + (config.trial_cpus or 0)
    available = ray.cluster_resources().get("CPU", 0)
    if needs > available:
        raise RuntimeError(
            f"{config.path}: a trial needs {needs} CPUs (plant.actors + ray.trial_cpus) but the "
            f"Ray cluster has {available}"
        )
    return max(1, int(available // max(needs, 0.01)))
