"""Run a validated config: plan from MLflow, claim and run the missing trials on Ray, log,
aggregate.

The store is the only state. Resume = "run the trials that have no FINISHED child run".
Several drivers may run one config on one store at once (issue 10, item 3): a trial is
claimed in the store just before it is submitted (``sweep.leases``), so each trial runs
once. A trial that another live driver holds is waited for, and its result goes into this
driver's table as well; if that driver dies, its trials are taken over. The "scheduler"
below is only a submission loop over ``ray.wait`` (``sweep.ray_tasks``).

Trials are submitted trial-major: every point's trial 0, then every point's trial 1, and so
on. A sweep stopped part-way (a session's end, a SIGTERM) then leaves whole trial indices
across its points, which is what a comparison across points needs (Figure 5a's VIP-single
averages its 10 forces over the trial indices present at every force); point-major order
left every point one trial short until the very end.
"""

from __future__ import annotations

import os
import signal
import time
import traceback
from collections import deque
from dataclasses import dataclass, field

import ray
from mlflow.exceptions import MlflowException

from sweep import leases, local_ray, tracking, ui_view
from sweep import stale as stale_trials
from sweep.aggregates import finalize_point, summary_rows
from sweep.checkpoint import TrialCheckpoints
from sweep.config import Config, Point
from sweep.point_runs import claim_trial, ensure_parent, finished_trials
from sweep.progress import Progress
from sweep.ray_tasks import (
    ProgressBoard,
    check_capacity,
    connect_ray,
    episodes_note,
    run_trial_task,
    trial_options,
)
from sweep.sweep_outputs import write_outputs
from sweep.trial import trial_seeds

POLL_S = 2.0  # how often the trials other drivers hold are looked at


@dataclass
class Job:
    point: Point
    index: int
    seeds: dict
    parent_id: str
    run_id: str | None = None  # the trial's child run: our claim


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
    by_others: int = 0  # trials of this run that other drivers ran meanwhile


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
    client = tracking.open_store(tracking_uri)
    tags = {"vip.config": config.path, "vip.description": config.description}
    exp_id = tracking.experiment_id(
        client, config.name, artifact_root=artifact_root, tags={**tags, **ui_view.KIND_TAGS}
    )
    # trials stored under other code or resolved settings (sweep.stale): refuse, reuse, rerun
    stale_trials.check(client, exp_id, config, stale, echo)
    for old in tracking.search(client, [exp_id], f"tags.`{tracking.ROLE}` = 'summary'"):
        client.delete_run(old.info.run_id)  # the per-config summary run of earlier versions
    owner = leases.new_owner()
    states, jobs, skipped = _plan(client, exp_id, config, owner)
    total = len(config.points) * config.trials
    echo(
        f"{config.name}: {len(config.points)} sweep points x {config.trials} trials = {total}; "
        f"{skipped} already finished in MLflow, running {len(jobs)}"
    )
    # points whose trials all finished earlier but whose parent was never aggregated
    for point in config.points:
        _maybe_finalize(client, config, point, states[config.point_key(point)], owner)
    execution = None
    if jobs:
        disconnect = connect_ray(ray_address, workers)
        cap = workers if (workers and (ray_address or os.environ.get("RAY_ADDRESS"))) else None
        heartbeat = leases.Heartbeat(tracking_uri)
        execution = _Execution(
            client, exp_id, config, states, owner, heartbeat, tracking_uri, cap, echo, stale
        )
        try:
            execution.run(jobs, show_progress)
        finally:
            heartbeat.stop()
            if disconnect is not None:
                disconnect()
    rows = summary_rows(client, exp_id, config.metric)
    ui_view.save_comparison_view(client, exp_id)
    plot, table = write_outputs(client, exp_id, config, states, rows, output_dir, store_dir)
    errors = execution.errors if execution else []
    by_others = execution.by_others if execution else 0
    ran = execution.ran if execution else 0
    return Report(exp_id, rows, ran, skipped, len(errors), errors, plot, table, by_others)


def _plan(client, exp_id, config, owner):
    states, jobs, skipped = {}, [], 0
    for point in config.points:
        key = config.point_key(point)
        done = finished_trials(client, exp_id, config, point)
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
        parent_id = ensure_parent(client, exp_id, config, point, owner)
        state = PointState(parent_id=parent_id)
        for i in have:
            state.curves[i] = tracking.load_result(client, done[i])["curve"]
        for i in sorted(wanted - have):
            jobs.append(Job(point, i, trial_seeds(config.seed, i), parent_id))
            state.pending += 1
        states[key] = state
    jobs.sort(key=lambda job: job.index)  # trial-major (module docstring); stable: point order
    return states, jobs, skipped


def _maybe_finalize(client, config, point, state: PointState, owner: str) -> None:
    if state.finalized or state.pending:
        return
    curves = [state.curves[i] for i in sorted(state.curves)]
    if curves:
        finalize_point(client, state.parent_id, config, point, curves, len(state.failed), owner)
    state.finalized = True


class _Execution:
    """The submission loop of one driver: claim, submit, collect; wait for the trials
    other drivers hold, and take them over if their driver dies."""

    def __init__(self, client, exp_id, config, states, owner, heartbeat, uri, cap, echo, stale):
        self.client, self.exp_id, self.config, self.states = client, exp_id, config, states
        self.stale = stale  # what a checkpoint of other code met at a claim gets
        self.owner, self.heartbeat, self.uri = owner, heartbeat, uri
        self.cap, self.echo = cap, echo
        self.queue: deque = deque()
        self.running: dict = {}  # ObjectRef -> (job, placement group)
        self.elsewhere: dict = {}  # (point key, index) -> (job, the holder's run)
        self.errors: list[str] = []
        self.ran = self.by_others = 0
        self.progress = self.board = None

    def run(self, jobs, show_progress: bool) -> None:
        # claim no more trials than the cluster runs at once: another driver of the same
        # config shares the rest
        capacity = check_capacity(self.config)  # refuses a trial larger than the cluster
        self.cap = self.cap or capacity
        if show_progress:
            self.progress, self.board = Progress(len(jobs)), ProgressBoard.remote()
        self.queue.extend(jobs)
        previous = signal.getsignal(signal.SIGTERM)
        signal.signal(signal.SIGTERM, _raise_interrupt)
        try:
            self._loop()
        except KeyboardInterrupt:
            # No ray.cancel of the running trials: a cancel racing with a trial's completion
            # aborts the driver inside Ray's core worker ("Check failed: it !=
            # submissible_tasks_.end() Tried to complete task that was not pending", Ray
            # 2.61; ray-project/ray#54798 fixed another path of that race). Ray kills a
            # job's workers when its driver disconnects, and the local Ray's shutdown waits
            # for them (sweep.local_ray), so releasing the leases is all that is needed.
            for job, _ in self.running.values():
                leases.release(self.client, job.run_id)
            left = len(self.running) + len(self.queue) + len(self.elsewhere)
            self.echo(
                f"\ninterrupted: {left} trials not finished; run the same "
                "command again to resume (finished trials are kept in MLflow)"
            )
            raise
        finally:
            signal.signal(signal.SIGTERM, previous)
            if self.board is not None:
                ray.kill(self.board)

    def _loop(self) -> None:
        last_poll = 0.0
        self._fill()
        while self.running or self.elsewhere or self.queue:
            ready = []
            if self.running:
                ready, _ = ray.wait(list(self.running), num_returns=1, timeout=POLL_S)
            else:
                time.sleep(POLL_S)
            if ready:
                self._finish(ready[0])
            elif self.progress:
                self.progress.draw(note=episodes_note(self.board))
            if time.monotonic() - last_poll >= POLL_S:
                self._poll_elsewhere()
                last_poll = time.monotonic()
            self._fill()

    def _fill(self) -> None:
        while self.queue and (self.cap is None or len(self.running) < self.cap):
            self._submit(self.queue.popleft())

    def _submit(self, job: Job) -> None:
        config = self.config
        got = claim_trial(
            self.client, self.exp_id, job.parent_id, config, job.point, job.index, self.owner,
            self.stale,
        )  # fmt: skip
        if got.refused:
            self.echo(got.refused)
            self.errors.append(got.refused)
            self._end(job, None, ok=False)
            return
        if got.run_id is None:
            self._held_elsewhere(job, got.holder)
            return
        job.run_id = got.run_id
        self.heartbeat.add(job.run_id)
        options, pg = trial_options(config, job.point)
        spec = {**job.point.spec(), "actors": job.point.actors}
        checkpoints = None
        every = config.checkpoint_every
        if not every and got.adopted:
            # an adopted run's checkpoint, met by a config without checkpoints: resume it
            # and write no more (none falls due before the end of the budget)
            every = spec["episodes"]
        if every:
            checkpoints = TrialCheckpoints(self.uri, job.run_id, every)
        key = tracking.trial_key(config, job.point, job.index)
        ref = run_trial_task.options(**options).remote(
            spec, job.seeds, pg, self.board, key, checkpoints
        )
        self.running[ref] = (job, pg)

    def _held_elsewhere(self, job: Job, holder) -> None:
        if holder.info.status == "FINISHED":
            self._done_elsewhere(job, holder)
        else:
            owner = holder.data.tags.get(leases.OWNER, "?")
            self.echo(f"trial {job.index} of '{job.point.label}' is run by {owner}; waiting")
            self.elsewhere[(self.config.point_key(job.point), job.index)] = (job, holder)

    def _poll_elsewhere(self) -> None:
        for where, (job, holder) in list(self.elsewhere.items()):
            try:
                run = self.client.get_run(holder.info.run_id)
            except MlflowException:
                run = None  # deleted: withdrawn or taken over; claim again
            if run is not None and run.info.status == "FINISHED":
                del self.elsewhere[where]
                self._done_elsewhere(job, run)
            elif run is not None and run.info.status == "FAILED":
                del self.elsewhere[where]  # reported by its driver; a later run retries it
                self._end(job, None, ok=False)
            elif run is None or not leases.is_live(run):
                del self.elsewhere[where]
                self.queue.append(job)

    def _done_elsewhere(self, job: Job, run) -> None:
        self.by_others += 1
        curve = tracking.load_result(self.client, run)["curve"]
        self._end(job, curve, ok=True)

    def _end(self, job: Job, curve, ok: bool) -> None:
        """A trial of this run is over (here or elsewhere): record, maybe aggregate."""
        state = self.states[self.config.point_key(job.point)]
        if ok:
            state.curves[job.index] = curve
        else:
            state.failed.add(job.index)
        state.pending -= 1
        _maybe_finalize(self.client, self.config, job.point, state, self.owner)
        if self.progress:
            self.progress.update(ok, note=job.point.label[:40])

    def _finish(self, ref) -> None:
        from ray.util.placement_group import remove_placement_group

        job, pg = self.running.pop(ref)
        self.heartbeat.drop(job.run_id)
        outcome = self._fetch(job, ref)
        if pg is not None:
            remove_placement_group(pg)
        if self.board is not None:
            self.board.drop.remote(tracking.trial_key(self.config, job.point, job.index))
        if not leases.still_held(self.client, job.run_id, self.owner):
            # stopped longer than the lease: another driver took the trial over
            self.echo(f"trial {job.index} of '{job.point.label}' was taken over; result dropped")
            self.queue.append(job)
            return
        ok, value = outcome
        self.ran += 1
        if ok:
            tracking.log_trial(self.client, job.run_id, job.point, job.index, job.seeds, value)
            self._end(job, value["curve"], ok=True)
            return
        short, detail = value
        message = (
            f"{self.config.path}: sweep point '{job.point.label}', trial {job.index} "
            f"(learner_seed={job.seeds['learner_seed']}, env_seed={job.seeds['env_seed']}) "
            f"failed: {short}"
        )
        self.echo(message)
        self.errors.append(message)
        tracking.log_failed_trial(self.client, job.run_id, job.index, job.seeds, detail)
        self._end(job, None, ok=False)

    @staticmethod
    def _fetch(job: Job, ref):
        """(True, result) or (False, (one line, traceback)) for a trial that raised."""
        try:
            return True, ray.get(ref)
        except ray.exceptions.RayTaskError as exc:
            cause = getattr(exc, "cause", None) or exc
            short = f"{type(cause).__name__}: {cause}".splitlines()[0]
            detail = "".join(traceback.format_exception(cause)) if cause is not exc else str(exc)
        except ray.exceptions.RayError as exc:  # worker died more often than max_retries
            short = f"{type(exc).__name__}: {str(exc).splitlines()[0]}"
            detail = str(exc)
        return False, (short, detail)


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt
