"""Run a validated config: plan from MLflow, run the missing trials on Ray, log, aggregate.

Why Ray core tasks and not Ray Tune: a trial here is one plain function call with no
intermediate reporting or early stopping, and resuming must be decided by what MLflow holds
(the store users look at), not by a second experiment state in Tune's directory that can
disagree with it. So Ray does the scheduling and retries (``max_retries`` on the task: a
killed worker re-runs the trial; ``retry_exceptions=False``: a trial that raises is
reported, not retried), ``ray.wait`` drives the progress bar, and the "scheduler" below is
only a submission loop. Resume = "run the trials that have no FINISHED child run".
"""

from __future__ import annotations

import logging
import os
import signal
import traceback
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

import ray
from mlflow.tracking import MlflowClient

from sweep import local_ray, tracking
from sweep import stale as stale_trials
from sweep.checkpoint import TrialCheckpoints
from sweep.config import Config, Point
from sweep.progress import Progress
from sweep.trial import run_trial, trial_seeds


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


@dataclass
class Job:
    point: Point
    index: int
    seeds: dict
    parent_id: str
    run_id: str | None = None  # the trial's child run, created at submission (checkpoints)


@dataclass
class PointState:
    parent_id: str
    curves: dict = field(default_factory=dict)  # trial index -> curve (finished trials)
    failed: set = field(default_factory=set)
    pending: int = 0
    finalized: bool = False


@dataclass
class Report:
    experiment_id: str
    rows: list
    ran: int
    skipped: int
    failed: int
    errors: list
    plot: str | None
    table: str | None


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


def _echo_default(msg: str) -> None:
    print(msg, flush=True)


def run_sweep(
    config: Config,
    *,
    tracking_uri: str,
    artifact_root=None,
    output_dir="outputs",
    store_dir=".",
    ray_address: str | None = None,
    workers: int | None = None,
    echo=_echo_default,
    show_progress: bool = True,
    stale: str = "refuse",
) -> Report:
    # what the local Ray of an earlier, killed run left behind (its driver is gone)
    local_ray.cleanup_dead_sessions(echo)
    client = MlflowClient(tracking_uri)
    exp_id = tracking.experiment_id(
        client,
        config.name,
        artifact_root=artifact_root,
        tags={"vip.config": config.path, "vip.description": config.description},
    )
    # trials stored under other code or resolved settings (sweep.stale): refuse, reuse, rerun
    stale_trials.check(client, exp_id, config, stale, echo)
    states, jobs, skipped = _plan(client, exp_id, config)
    total = len(config.points) * config.trials
    echo(
        f"{config.name}: {len(config.points)} sweep points x {config.trials} trials = {total}; "
        f"{skipped} already finished in MLflow, running {len(jobs)}"
    )
    errors: list[str] = []
    # points whose trials all finished earlier but whose parent was never aggregated
    for point in config.points:
        _maybe_finalize(client, config, point, states[config.point_key(point)])
    if jobs:
        disconnect = connect_ray(ray_address, workers)
        cap = workers if (workers and (ray_address or os.environ.get("RAY_ADDRESS"))) else None
        try:
            _execute(
                client, exp_id, config, states, jobs, errors, cap, echo, show_progress, tracking_uri
            )
        finally:
            if disconnect is not None:
                disconnect()
    rows = tracking.summary_rows(client, exp_id, config.metric)
    plot, table = _summary(client, exp_id, config, states, rows, output_dir, store_dir)
    return Report(exp_id, rows, len(jobs), skipped, len(errors), errors, plot, table)


def _plan(client, exp_id, config):
    states, jobs, skipped = {}, [], 0
    for point in config.points:
        key = config.point_key(point)
        done = tracking.finished_trials(client, exp_id, config, point)
        parents = tracking.search(
            client,
            [exp_id],
            f"tags.`{tracking.POINT_KEY}` = '{key}' and tags.`{tracking.ROLE}` = 'point'",
        )
        complete = [
            p
            for p in parents
            if p.info.status == "FINISHED"
            and p.data.metrics.get("trials_finished") == config.trials
            and p.data.metrics.get("trials_failed") == 0
        ]
        wanted = set(range(config.trials))
        have = wanted & set(done)
        skipped += len(have)
        if complete and have == wanted:
            state = PointState(parent_id=complete[0].info.run_id, finalized=True)
            state.curves = {i: None for i in have}  # loaded lazily for the summary figure
            states[key] = state
            continue
        parent_id = tracking.ensure_parent(client, exp_id, config, point)
        state = PointState(parent_id=parent_id)
        for i in have:
            state.curves[i] = tracking.load_result(client, done[i])["curve"]
        for i in sorted(wanted - have):
            jobs.append(Job(point, i, trial_seeds(config.seed, i), parent_id))
            state.pending += 1
        states[key] = state
    return states, jobs, skipped


def _maybe_finalize(client, config, point, state: PointState) -> None:
    if state.finalized or state.pending:
        return
    curves = [state.curves[i] for i in sorted(state.curves)]
    if curves:
        tracking.finalize_point(client, state.parent_id, config, point, curves, len(state.failed))
    state.finalized = True


def _spec(point: Point) -> dict:
    return {**point.spec(), "actors": point.actors}


def _execute(client, exp_id, config, states, jobs, errors, cap, echo, show_progress, uri=None):
    from ray.util.placement_group import placement_group, remove_placement_group
    from ray.util.scheduling_strategies import PlacementGroupSchedulingStrategy

    trial_cpus = config.trial_cpus
    needs = max((p.actors for p in config.points), default=0) + (trial_cpus or 0)
    available = ray.cluster_resources().get("CPU", 0)
    if needs > available:
        raise RuntimeError(
            f"{config.path}: a trial needs {needs} CPUs (plant.actors + ray.trial_cpus) but the "
            f"Ray cluster has {available}"
        )
    progress = Progress(len(jobs)) if show_progress else None
    board = ProgressBoard.remote() if show_progress else None
    queue = deque(jobs)
    running: dict = {}  # ObjectRef -> (job, placement group)

    def submit(job: Job) -> None:
        options = {
            "num_cpus": trial_cpus,
            "max_retries": config.max_retries,
            "retry_exceptions": False,
            "name": "run_trial_task",
        }
        pg = None
        if job.point.actors:
            bundles = [{"CPU": max(trial_cpus, 0.01)}] + [{"CPU": 1}] * job.point.actors
            pg = placement_group(bundles, strategy="SPREAD")
            options["scheduling_strategy"] = PlacementGroupSchedulingStrategy(
                pg, placement_group_bundle_index=0
            )
            options["num_cpus"] = max(trial_cpus, 0.01)
        key = tracking.trial_key(config, job.point, job.index)
        checkpoints = None
        if config.checkpoint_every:
            job.run_id = tracking.start_trial_run(
                client, exp_id, job.parent_id, config, job.point, job.index, job.seeds
            )
            checkpoints = TrialCheckpoints(uri, job.run_id, config.checkpoint_every)
        ref = run_trial_task.options(**options).remote(
            _spec(job.point), job.seeds, pg, board, key, checkpoints
        )
        running[ref] = (job, pg)

    def fill() -> None:
        while queue and (cap is None or len(running) < cap):
            submit(queue.popleft())

    previous = signal.getsignal(signal.SIGTERM)
    signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        fill()
        while running:
            ready, _ = ray.wait(list(running), num_returns=1, timeout=2.0)
            if not ready:
                if progress:
                    progress.draw(note=_episodes_note(board))
                continue
            ref = ready[0]
            job, pg = running.pop(ref)
            state = states[config.point_key(job.point)]
            ok = _collect(client, exp_id, config, job, ref, state, errors, echo)
            if pg is not None:
                remove_placement_group(pg)
            if board is not None:
                board.drop.remote(tracking.trial_key(config, job.point, job.index))
            state.pending -= 1
            _maybe_finalize(client, config, job.point, state)
            if progress:
                progress.update(ok, note=job.point.label[:40])
            fill()
    except KeyboardInterrupt:
        for ref in running:
            ray.cancel(ref, force=True)
        echo(
            f"\ninterrupted: {len(running) + len(queue)} trials not finished; run the same "
            "command again to resume (finished trials are kept in MLflow)"
        )
        raise
    finally:
        signal.signal(signal.SIGTERM, previous)
        if board is not None:
            ray.kill(board)


def _episodes_note(board) -> str:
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


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


def _collect(client, exp_id, config, job: Job, ref, state: PointState, errors, echo) -> bool:
    """Fetch one trial's result and log it; a trial that raised is reported and kept FAILED."""
    try:
        result = ray.get(ref)
    except ray.exceptions.RayTaskError as exc:
        cause = getattr(exc, "cause", None) or exc
        short = f"{type(cause).__name__}: {cause}".splitlines()[0]
        detail = "".join(traceback.format_exception(cause)) if cause is not exc else str(exc)
    except ray.exceptions.RayError as exc:  # worker died more often than max_retries
        short = f"{type(exc).__name__}: {str(exc).splitlines()[0]}"
        detail = str(exc)
    else:
        tracking.log_trial(
            client,
            exp_id,
            job.parent_id,
            config,
            job.point,
            job.index,
            job.seeds,
            result,
            run_id=job.run_id,
        )
        state.curves[job.index] = result["curve"]
        return True
    message = (
        f"{config.path}: sweep point '{job.point.label}', trial {job.index} "
        f"(learner_seed={job.seeds['learner_seed']}, env_seed={job.seeds['env_seed']}) "
        f"failed: {short}"
    )
    echo(message)
    errors.append(message)
    tracking.log_failed_trial(
        client,
        exp_id,
        job.parent_id,
        config,
        job.point,
        job.index,
        job.seeds,
        detail,
        run_id=job.run_id,
    )
    state.failed.add(job.index)
    return False


def _summary(client, exp_id, config, states, rows, output_dir, store_dir):
    """The config-level run: comparison figure and table, also written to ``output_dir``."""
    import csv
    import io

    import matplotlib.pyplot as plt

    from sweep.plots import comparison_figure

    aggs = {}
    for point in config.points:
        state = states[config.point_key(point)]
        if any(c is None for c in state.curves.values()):
            done = tracking.finished_trials(client, exp_id, config, point)
            for i in state.curves:
                state.curves[i] = tracking.load_result(client, done[i])["curve"]
        curves = [state.curves[i] for i in sorted(state.curves)]
        if curves:
            aggs[point.label] = tracking.aggregate(curves)
    for old in tracking.search(client, [exp_id], f"tags.`{tracking.ROLE}` = 'summary'"):
        client.delete_run(old.info.run_id)
    run_id = client.create_run(
        exp_id,
        tags={tracking.ROLE: "summary", "vip.config": config.path, **tracking.provenance_tags()},
        run_name=f"{config.name} summary",
    ).info.run_id
    buffer = io.StringIO()
    if rows:
        # rows differ in their series (only CMA-ES has best_train_cost): every column once
        fieldnames = list(dict.fromkeys(key for row in rows for key in row))
        writer = csv.DictWriter(buffer, fieldnames=fieldnames)
        writer.writeheader()
        writer.writerows(rows)
    client.log_text(run_id, buffer.getvalue(), "summary.csv")
    output_dir = Path(output_dir)
    # relative paths in the config are relative to the store directory
    plot_path = Path(store_dir, config.plot) if config.plot else output_dir / f"{config.name}.png"
    table_path = (
        Path(store_dir, config.table) if config.table else output_dir / f"{config.name}.csv"
    )
    table_path.parent.mkdir(parents=True, exist_ok=True)
    table_path.write_text(buffer.getvalue())
    if aggs:
        fig = comparison_figure(aggs, config.name, config.metric)
        client.log_figure(run_id, fig, "learning_curves.png")
        plot_path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(plot_path, dpi=120)
        plt.close(fig)
    else:
        plot_path = None
    client.set_terminated(run_id, "FINISHED")
    return (str(plot_path) if plot_path else None), str(table_path)
