"""What ``vip-sweep report`` reads from an MLflow store, as plain data.

Only the store is read: the SQLite database (runs, params, tags, metrics) and the runs'
``curve.json`` artifacts. MLflow records absolute artifact URIs, and the store is kept in
the repository and cloned anywhere, so an artifact is looked up *relative to the store*
first (the part of its URI after ``mlruns/``, under ``STORE/mlruns``), then at the
recorded URI; a trial whose ``curve.json`` is found nowhere is read from its metric
histories in the database instead.
"""

from __future__ import annotations

import json
import statistics
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import unquote, urlparse

import numpy as np
from mlflow.tracking import MlflowClient

from sweep import tracking
from sweep.stale import REUSED, recorded_code

NOT_SERIES = {"seconds", "cpu_seconds"}  # a trial's one-off metrics (step 0), not curves


# Code versions whose CMA-ES ``policy()`` returned cma's internal mean clipped to the box, not
# its mean in the box (``xfavorite``; fixed in ed057c8, results/README.md): their CMA-ES
# evaluations are of another point than the one searched around. None: recorded before
# code versions were (2026-12-15).
CLIPPED_MEAN = {None, "e755b40a3b444e66", "0e7c01d7af226d8a"}


@dataclass
class Point:
    """One sweep point of one experiment, with its finished trials' curves."""

    experiment: str
    label: str
    variant: str
    learner: str
    params: dict
    trials_expected: int
    curves: list[dict]  # per trial index (sorted): {"episodes", "cost", "metrics"}
    trial_index: list[int]
    seconds: list[float]  # wall time of each trial's experiment loop
    commits: list[str]
    dirty: bool
    failed: int = 0
    cpu_seconds: list[float] = field(default_factory=list)  # the trial process's CPU time
    reused: int = 0  # finished trials recorded under older code or settings (--reuse-stale)
    clipped: int = 0  # CMA-ES trials evaluated at the clipped internal mean (CLIPPED_MEAN)
    resumed: int = 0  # trials resumed from a checkpoint: their cpu_seconds are since then

    @property
    def n_trials(self) -> int:
        return len(self.curves)

    @property
    def seconds_median(self) -> float:
        return statistics.median(self.seconds) if self.seconds else float("nan")

    def param(self, key: str, default=None):
        return self.params.get(key, default)

    def series(self, name: str) -> np.ndarray | None:
        """``(n_trials, n_evals)`` of a series (``cost`` or a metric); None if absent."""
        if not self.curves:
            return None
        rows = []
        for c in self.curves:
            values = c["cost"] if name == "cost" else c["metrics"].get(name)
            if values is None:
                return None
            rows.append(values)
        if len({len(r) for r in rows}) != 1:
            return None
        return np.asarray(rows, dtype=float)

    @property
    def episodes(self) -> np.ndarray:
        return np.asarray(self.curves[0]["episodes"]) if self.curves else np.zeros(0)

    def final_by_trial(self) -> dict[int, float]:
        """Each finished trial's final cost (its curve's last), by trial index (seed)."""
        return {i: float(c["cost"][-1]) for i, c in zip(self.trial_index, self.curves, strict=True)}


@dataclass
class Experiment:
    name: str
    config: str
    points: list[Point] = field(default_factory=list)
    unfinished: list[str] = field(default_factory=list)  # tracking.progress_lines

    def by_variant(self) -> dict[str, list[Point]]:
        out: dict[str, list[Point]] = {}
        for p in self.points:
            out.setdefault(p.variant, []).append(p)
        return out


def current_points(points: list[Point]) -> list[Point]:
    """``points`` (in start order) without the empty leftovers of older keys
    (:func:`sweep.tracking.without_empty_leftovers`)."""
    return tracking.without_empty_leftovers(points, lambda p: p.label, lambda p: bool(p.curves))


def resolve_artifact_dir(artifact_uri: str, store_dir: Path | None) -> Path | None:
    """A run's artifact directory: under ``store_dir/mlruns`` first, then the recorded URI."""
    parsed = urlparse(artifact_uri)
    if parsed.scheme not in ("", "file"):
        return None
    recorded = Path(unquote(parsed.path))
    if store_dir is not None and "mlruns" in recorded.parts:
        parts = recorded.parts
        tail = parts[len(parts) - 1 - parts[::-1].index("mlruns") + 1 :]
        moved = Path(store_dir) / "mlruns" / Path(*tail) if tail else None
        if moved is not None and moved.is_dir():
            return moved
    return recorded if recorded.is_dir() else None


class StoreReader:
    """Reads experiments from one store; ``store_dir`` None for a non-SQLite tracking URI."""

    def __init__(self, store_dir: Path | None, tracking_uri: str | None = None):
        self.store_dir = None if store_dir is None else Path(store_dir)
        if tracking_uri is None:
            tracking_uri = tracking.default_tracking_uri(self.store_dir)
        self.client = MlflowClient(tracking_uri)
        self._cache: dict[str, Experiment | None] = {}

    def experiment_names(self) -> list[str]:
        return sorted(e.name for e in tracking.vip_experiments(self.client))

    def experiment(self, name: str) -> Experiment | None:
        """The experiment's points with their finished trials, or None if not in the store."""
        if name not in self._cache:
            self._cache[name] = self._load(name)
        return self._cache[name]

    def _load(self, name: str) -> Experiment | None:
        exp = self.client.get_experiment_by_name(name)
        if exp is None or exp.lifecycle_stage == "deleted":
            return None
        eid = exp.experiment_id
        parents = tracking.search(self.client, [eid], f"tags.`{tracking.ROLE}` = 'point'")
        children = tracking.search(self.client, [eid], f"tags.`{tracking.ROLE}` = 'trial'")
        if not parents:
            return None
        by_key: dict[str, list] = {}
        for c in children:
            by_key.setdefault(c.data.tags.get(tracking.POINT_KEY), []).append(c)
        out = Experiment(
            name=name,
            config=exp.tags.get("vip.config", ""),
            unfinished=tracking.progress_lines(parents, children),
        )
        points = [
            self._point(name, parent, by_key.get(parent.data.tags.get(tracking.POINT_KEY), []))
            for parent in sorted(parents, key=lambda r: r.info.start_time)
        ]
        out.points = current_points(points)
        return out

    def _point(self, exp_name: str, parent, children) -> Point:
        p = parent.data.params
        expected = int(p.get("trials", 0))
        finished, failed = {}, 0
        for c in sorted(children, key=lambda r: r.info.start_time):
            index = int(c.data.tags.get("vip.trial", -1))
            if not 0 <= index < expected:
                continue  # an earlier, larger run's extra trials
            if c.info.status == "FINISHED" and index not in finished:
                finished[index] = c
            elif c.info.status == "FAILED":
                failed += 1
        curves, seconds, cpu_seconds, commits, dirty = [], [], [], [], False
        reused = clipped = resumed = 0
        indices = sorted(finished)
        for i in indices:
            run = finished[i]
            curves.append(self._curve(run))
            if "seconds" in run.data.metrics:
                seconds.append(float(run.data.metrics["seconds"]))
            if "cpu_seconds" in run.data.metrics:
                cpu_seconds.append(float(run.data.metrics["cpu_seconds"]))
            commit = run.data.tags.get("vip.git_commit", "unknown")
            if commit not in commits:
                commits.append(commit)
            dirty |= run.data.tags.get("vip.git_dirty") == "true"
            reused += REUSED in run.data.tags
            clipped += p.get("learner") == "cmaes" and recorded_code(run) in CLIPPED_MEAN
            resumed += int(run.data.tags.get("vip.resumed_at") or 0) > 0
        return Point(
            experiment=exp_name,
            label=p.get("label", parent.info.run_name),
            variant=p.get("variant", p.get("learner", "")),
            learner=p.get("learner", ""),
            params=dict(p),
            trials_expected=expected,
            curves=curves,
            trial_index=indices,
            seconds=seconds,
            commits=commits,
            dirty=dirty,
            failed=failed,
            cpu_seconds=cpu_seconds,
            reused=reused,
            clipped=clipped,
            resumed=resumed,
        )

    def _curve(self, run) -> dict:
        directory = None
        if self.store_dir is not None:
            directory = resolve_artifact_dir(run.info.artifact_uri, self.store_dir)
        if directory is not None and (directory / "curve.json").is_file():
            curve = json.loads((directory / "curve.json").read_text())["curve"]
            return {k: curve[k] for k in ("episodes", "cost", "metrics")}
        return self._curve_from_history(run)

    def _curve_from_history(self, run) -> dict:
        keys = [k for k in run.data.metrics if not k.startswith("final_") and k not in NOT_SERIES]
        series = {}
        for key in keys:
            history = sorted(
                self.client.get_metric_history(run.info.run_id, key), key=lambda m: m.step
            )
            series[key] = ([m.step for m in history], [m.value for m in history])
        episodes = series.get("cost", ([], []))[0]
        return {
            "episodes": episodes,
            "cost": series.get("cost", ([], []))[1],
            "metrics": {k: v[1] for k, v in series.items() if k != "cost"},
        }

    def artifact_dir(self, run) -> Path | None:
        if self.store_dir is None:
            return None
        return resolve_artifact_dir(run.info.artifact_uri, self.store_dir)

    def runs_with_role(self, experiment: str, role: str) -> list:
        exp = self.client.get_experiment_by_name(experiment)
        if exp is None or exp.lifecycle_stage == "deleted":
            return []
        return tracking.search(
            self.client, [exp.experiment_id], f"tags.`{tracking.ROLE}` = '{role}'"
        )

    def newest_json(self, experiment: str, role: str, filename: str) -> dict | None:
        """The JSON file ``filename`` of the newest finished run of ``role`` (``vip-sweep
        robustness``, ``force-bands``), with ``commit`` (its code's, 8 digits) added; None
        if there is no such run or file."""
        runs = [r for r in self.runs_with_role(experiment, role) if r.info.status == "FINISHED"]
        if not runs:
            return None
        run = max(runs, key=lambda r: r.info.start_time)
        directory = self.artifact_dir(run)
        if directory is None or not (directory / filename).is_file():
            return None
        out = json.loads((directory / filename).read_text())
        out["commit"] = run.data.tags.get("vip.git_commit", "?")[:8]
        return out


def aggregate(curves_stack: np.ndarray) -> dict:
    """Median and quartiles over trials (axis 0)."""
    q25, med, q75 = np.percentile(curves_stack, [25, 50, 75], axis=0)
    return {"median": med, "q25": q25, "q75": q75}


def averaged_over_points(points: list[Point], name: str) -> tuple[np.ndarray, np.ndarray] | None:
    """Per trial index, the mean over ``points`` of a series (Figure 5a's VIP-single).

    Trial ``i`` of every point has the same seeds (common random numbers), so the average
    of trial ``i`` over the points is one trial of "learning each force separately"; only
    trial indices present at every point and curves with the same evaluation episodes are
    used. Returns ``(episodes, (n_trials, n_evals))``.
    """
    if not points or any(not p.curves for p in points):
        return None
    common = set(points[0].trial_index)
    for p in points[1:]:
        common &= set(p.trial_index)
    episodes = points[0].episodes
    if not common or any(not np.array_equal(p.episodes, episodes) for p in points):
        return None
    stacks = []
    for p in points:
        s = p.series(name)
        if s is None:
            return None
        keep = [k for k, i in enumerate(p.trial_index) if i in common]
        stacks.append(s[keep])
    return episodes, np.mean(stacks, axis=0)
