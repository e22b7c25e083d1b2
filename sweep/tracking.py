"""The MLflow layout, and reading it back: the store is the sweep's only state.

- one experiment per config (its ``name``);
- one parent run per sweep point (tag ``vip.role=point``, ``vip.point_key``): the
  hyperparameters as params; after its trials, the median / 25% / 75% learning curves as
  metrics (``step`` = episode), ``final_cost_median`` etc., and ``config.yaml``,
  ``point.json`` and ``learning_curve.png`` as artifacts;
- one child run per trial (``vip.role=trial``, ``vip.trial_key``, ``mlflow.parentRunId``)
  with its seeds, its curve as metrics and ``curve.json``. The driver writes a child in one
  go and marks it FINISHED last, so a child that is not FINISHED is half-written (or
  failed): resume deletes it and runs the trial again. With ``budget.checkpoint_every``
  the child is created (RUNNING) when the trial is submitted, the trial's task writes its
  checkpoints into it (``sweep.checkpoint``), and a resume keeps an unfinished child that
  holds a checkpoint and continues the trial from there;
- one ``summary`` run per config with the comparison figure and table.

Everything goes through ``MlflowClient.log_batch`` (chunked to MLflow's batch limits).
"""

from __future__ import annotations

import functools
import importlib.metadata
import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml
from mlflow.entities import Metric, Param, RunTag, ViewType
from mlflow.tracking import MlflowClient
from mlflow.utils.validation import MAX_METRICS_PER_BATCH, MAX_PARAMS_TAGS_PER_BATCH

ROLE = "vip.role"
POINT_KEY = "vip.point_key"
TRIAL_KEY = "vip.trial_key"
PARENT = "mlflow.parentRunId"


def default_tracking_uri(store_dir) -> str:
    """SQLite at an absolute path (MLflow 3.18 no longer accepts the plain file store)."""
    return f"sqlite:///{Path(store_dir).resolve() / 'mlflow.db'}"


@functools.cache
def provenance_tags() -> dict[str, str]:
    """The git commit and the versions of the packages a result depends on."""
    tags = {}
    for dist in ("vip", "numpy", "drake", "ray", "mlflow"):
        try:
            tags[f"vip.version.{dist}"] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            tags[f"vip.version.{dist}"] = "not installed"
    root = Path(__file__).resolve().parent.parent
    # no checkout (the Docker image): the commit the image was built from (docker/Dockerfile)
    baked = os.environ.get("VIP_GIT_COMMIT")
    tags["vip.git_commit"] = _git(root, "rev-parse", "HEAD") or baked or "none (no commit)"
    status = _git(root, "status", "--porcelain", "--untracked-files=no")
    dirty = os.environ.get("VIP_GIT_DIRTY", "unknown")
    tags["vip.git_dirty"] = dirty if status is None else str(bool(status.strip())).lower()
    return tags


def _git(root: Path, *args) -> str | None:
    try:
        out = subprocess.run(
            ["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def _chunks(items, size):
    for i in range(0, len(items), size):
        yield items[i : i + size]


def log_batch(client: MlflowClient, run_id: str, metrics=(), params=(), tags=()) -> None:
    """``log_batch`` within MLflow's per-call limits."""
    metrics, params, tags = list(metrics), list(params), list(tags)
    for chunk in _chunks(params, MAX_PARAMS_TAGS_PER_BATCH):
        client.log_batch(run_id, params=chunk)
    for chunk in _chunks(tags, MAX_PARAMS_TAGS_PER_BATCH):
        client.log_batch(run_id, tags=chunk)
    for chunk in _chunks(metrics, MAX_METRICS_PER_BATCH):
        client.log_batch(run_id, metrics=chunk)


def _params(d: dict) -> list[Param]:
    return [Param(str(k), _fmt(v)) for k, v in d.items()]


def _fmt(v) -> str:
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, dict, tuple)):
        return json.dumps(v, default=str)
    return str(v)


def _curve_metrics(curve: dict, prefix: str = "", suffix: str = "") -> list[Metric]:
    now = int(time.time() * 1000)
    out = []
    series = {"cost": curve["cost"], **curve["metrics"]}
    for name, values in series.items():
        for step, value in zip(curve["episodes"], values, strict=True):
            out.append(Metric(f"{prefix}{name}{suffix}", float(value), now, int(step)))
    return out


# -- experiments and runs ---------------------------------------------------------------


def experiment_id(client: MlflowClient, name: str, artifact_root=None, tags=None) -> str:
    exp = client.get_experiment_by_name(name)
    if exp is not None:
        if exp.lifecycle_stage == "deleted":
            client.restore_experiment(exp.experiment_id)
        return exp.experiment_id
    location = None
    if artifact_root is not None:
        location = (Path(artifact_root).resolve() / name.replace("/", "_")).as_uri()
    return client.create_experiment(name, artifact_location=location, tags=tags or {})


def search(client: MlflowClient, exp_ids, filter_string: str, view=ViewType.ACTIVE_ONLY):
    """All runs matching ``filter_string`` (follows pagination)."""
    runs, token = [], None
    while True:
        page = client.search_runs(
            list(exp_ids), filter_string, run_view_type=view, max_results=1000, page_token=token
        )
        runs.extend(page)
        token = page.token
        if not token:
            return runs


def vip_experiments(client: MlflowClient):
    return [
        e
        for e in client.search_experiments(view_type=ViewType.ACTIVE_ONLY)
        if e.tags.get("vip.config") is not None
    ]


def point_params(config, point) -> dict:
    from sweep.config import full_hyper

    params = {
        "label": point.label,
        "variant": point.variant or point.learner,
        "learner": point.learner,
        "plant": point.plant,
        "episodes": point.episodes,
        "batch_size": point.batch_size,
        "eval_every": point.eval_every,
        "n_eval": point.n_eval,
        "actors": point.actors,
        "trials": config.trials,
        "seed": config.seed,
    }
    if point.learner in ("vip-i", "vip-m"):
        params["projection"] = point.learner[-1].upper()
    params.update(full_hyper(point.learner, point.hyper))
    params.update({f"plant.{k}": v for k, v in point.plant_options.items()})
    return params


def ensure_parent(client, exp_id: str, config, point) -> str:
    """The point's parent run: reuse one that holds no aggregates yet, else start afresh.

    A parent that already has aggregate metrics (from an earlier, possibly interrupted or
    smaller run) is replaced rather than appended to, so no metric history is duplicated;
    its finished children are moved to the new parent.
    """
    key = config.point_key(point)
    parents = search(client, [exp_id], f"tags.`{POINT_KEY}` = '{key}' and tags.`{ROLE}` = 'point'")
    parents.sort(key=lambda r: r.info.start_time)
    keep = None
    for run in parents:
        same_trials = run.data.params.get("trials") == str(config.trials)
        if keep is None and not run.data.metrics and same_trials:
            keep = run
        else:
            client.delete_run(run.info.run_id)
    if keep is not None:
        if keep.info.status != "RUNNING":
            client.update_run(keep.info.run_id, status="RUNNING")
        run_id = keep.info.run_id
    else:
        tags = {ROLE: "point", POINT_KEY: key, "vip.config": config.path, **provenance_tags()}
        run_id = client.create_run(exp_id, tags=tags, run_name=point.label).info.run_id
        log_batch(client, run_id, params=_params(point_params(config, point)))
    for child in search(
        client, [exp_id], f"tags.`{POINT_KEY}` = '{key}' and tags.`{ROLE}` = 'trial'"
    ):
        if child.data.tags.get(PARENT) != run_id:
            client.set_tag(child.info.run_id, PARENT, run_id)
    return run_id


def finished_trials(client, exp_id: str, config, point) -> dict[int, object]:
    """Trial index -> FINISHED child run; deletes half-written, failed and duplicate ones."""
    key = config.point_key(point)
    children = search(client, [exp_id], f"tags.`{POINT_KEY}` = '{key}' and tags.`{ROLE}` = 'trial'")
    children.sort(key=lambda r: r.info.start_time)
    done: dict[int, object] = {}
    for run in children:
        index = int(run.data.tags.get("vip.trial", -1))
        if run.info.status == "FINISHED" and index not in done:
            done[index] = run
        elif not _resumable(config, run):
            client.delete_run(run.info.run_id)
    # of several unfinished children with a checkpoint, keep the latest (start_trial_run)
    for run in children:
        index = int(run.data.tags.get("vip.trial", -1))
        if _resumable(config, run) and (
            index in done
            or run is not _latest([r for r in children if _resumable(config, r)], index)
        ):
            client.delete_run(run.info.run_id)
    return done


def _resumable(config, run) -> bool:
    from sweep.checkpoint import TAG

    return bool(
        getattr(config, "checkpoint_every", None)
        and run.info.status != "FINISHED"
        and run.data.tags.get(TAG)
    )


def _latest(children, index: int):
    mine = [r for r in children if int(r.data.tags.get("vip.trial", -1)) == index]
    return max(mine, key=lambda r: r.info.start_time)


def start_trial_run(client, exp_id, parent_id, config, point, index, seeds) -> str:
    """The trial's child run before it runs (checkpointing): the unfinished one holding a
    checkpoint (left by a killed run; ``finished_trials`` kept only that one), else new."""
    from sweep.checkpoint import TAG

    key = trial_key(config, point, index)
    for run in search(client, [exp_id], f"tags.`{TRIAL_KEY}` = '{key}'"):
        if run.info.status != "FINISHED" and run.data.tags.get(TAG):
            client.set_tag(run.info.run_id, PARENT, parent_id)
            client.update_run(run.info.run_id, status="RUNNING")
            return run.info.run_id
    return _create_trial_run(client, exp_id, parent_id, config, point, index, {})


def _create_trial_run(client, exp_id, parent_id, config, point, index, extra_tags) -> str:
    tags = {
        ROLE: "trial",
        PARENT: parent_id,
        POINT_KEY: config.point_key(point),
        TRIAL_KEY: trial_key(config, point, index),
        "vip.trial": str(index),
        **extra_tags,
        **provenance_tags(),
    }
    return client.create_run(exp_id, tags=tags, run_name=f"{point.label} #{index}").info.run_id


def trial_key(config, point, index: int) -> str:
    return f"{config.point_key(point)}-{index:04d}"


def log_trial(client, exp_id, parent_id, config, point, index, seeds, result, run_id=None):
    """Write one finished trial as a child run (``run_id``: the one it checkpointed into);
    FINISHED is the last write."""
    curve = result["curve"]
    tags = {"vip.node_id": str(result.get("node_id")), "vip.host": str(result.get("host"))}
    if "resumed_at" in result:
        tags["vip.resumed_at"] = str(result["resumed_at"])
    if run_id is None:
        run_id = _create_trial_run(client, exp_id, parent_id, config, point, index, tags)
    else:
        from sweep.checkpoint import discard

        log_batch(client, run_id, tags=[RunTag(k, v) for k, v in tags.items()])
        discard(client, run_id)
        if "vip.error" in client.get_run(run_id).data.tags:  # an earlier leg raised
            client.delete_tag(run_id, "vip.error")
    params = {"trial": index, **seeds, "label": point.label, "learner": point.learner}
    now = int(time.time() * 1000)
    finals = [Metric("final_cost", float(curve["cost"][-1]), now, int(curve["episodes"][-1]))]
    finals += [
        Metric(f"final_{k}", float(v[-1]), now, int(curve["episodes"][-1]))
        for k, v in curve["metrics"].items()
    ]
    finals.append(Metric("seconds", float(curve["seconds"]), now, 0))
    if "cpu_seconds" in result:
        finals.append(Metric("cpu_seconds", float(result["cpu_seconds"]), now, 0))
    log_batch(client, run_id, metrics=_curve_metrics(curve) + finals, params=_params(params))
    client.log_dict(run_id, result, "curve.json")
    client.set_terminated(run_id, "FINISHED")
    return run_id


def log_failed_trial(
    client, exp_id, parent_id, config, point, index, seeds, error: str, run_id=None
) -> str:
    """A trial that raised: kept as a FAILED child (with the error) until a resume reruns it
    (from its checkpoint, if it has one)."""
    tags = {"vip.error": error[-5000:]}
    if run_id is None:
        run_id = _create_trial_run(client, exp_id, parent_id, config, point, index, tags)
    else:
        client.set_tag(run_id, "vip.error", tags["vip.error"])
    log_batch(client, run_id, params=_params({"trial": index, **seeds}))
    client.set_terminated(run_id, "FAILED")
    return run_id


def load_result(client, run) -> dict:
    """A finished child's ``curve.json``."""
    with tempfile.TemporaryDirectory() as tmp:
        path = client.download_artifacts(run.info.run_id, "curve.json", tmp)
        return json.loads(Path(path).read_text())


# -- aggregates -------------------------------------------------------------------------


def aggregate(curves: list[dict]) -> dict:
    """Median and quartiles over trials of every series, at the shared evaluation episodes."""
    episodes = curves[0]["episodes"]
    # series every trial has (trials logged before a series was added lack it)
    names = ["cost", *(k for k in curves[0]["metrics"] if all(k in c["metrics"] for c in curves))]
    out = {"episodes": episodes}
    for name in names:
        stack = np.array([c["cost"] if name == "cost" else c["metrics"][name] for c in curves])
        q25, med, q75 = np.percentile(stack, [25, 50, 75], axis=0)
        out[name] = {"median": med.tolist(), "q25": q25.tolist(), "q75": q75.tolist()}
    return out


def finalize_point(client, parent_id, config, point, curves: list[dict], n_failed: int) -> None:
    """Aggregates, config and plot on the parent; FINISHED only if every trial finished."""
    from sweep.plots import point_figure

    agg = aggregate(curves)
    now = int(time.time() * 1000)
    metrics = []
    for name in [k for k in agg if k != "episodes"]:
        for stat in ("median", "q25", "q75"):
            values = agg[name][stat]
            for step, value in zip(agg["episodes"], values, strict=True):
                metrics.append(Metric(f"{name}_{stat}", float(value), now, int(step)))
            metrics.append(Metric(f"final_{name}_{stat}", float(values[-1]), now, 0))
    metrics.append(Metric("trials_finished", float(len(curves)), now, 0))
    metrics.append(Metric("trials_failed", float(n_failed), now, 0))
    log_batch(client, parent_id, metrics=metrics)
    client.log_text(parent_id, yaml.safe_dump(config.raw, sort_keys=False), "config.yaml")
    client.log_dict(
        parent_id, {"point": point.__dict__, "key": config.point_key(point)}, "point.json"
    )
    fig = point_figure(agg, point.label, config.metric)
    client.log_figure(parent_id, fig, "learning_curve.png")
    import matplotlib.pyplot as plt

    plt.close(fig)
    done = n_failed == 0 and len(curves) >= config.trials
    client.set_terminated(parent_id, "FINISHED" if done else "FAILED")


# -- reading back -----------------------------------------------------------------------


def summary_rows(client, exp_id: str, metric: str | None = None) -> list[dict]:
    """Per sweep point: trials and the median / quartiles of the final cost and metric."""
    parents = search(client, [exp_id], f"tags.`{ROLE}` = 'point'")
    children = search(client, [exp_id], f"tags.`{ROLE}` = 'trial'")
    by_key: dict[str, list] = {}
    failed: dict[str, int] = {}
    limit = {p.data.tags.get(POINT_KEY): int(p.data.params.get("trials", 0)) for p in parents}
    for child in children:
        key = child.data.tags.get(POINT_KEY)
        if int(child.data.tags.get("vip.trial", -1)) >= limit.get(key, 0):
            continue  # beyond this config's trials (an earlier, larger run)
        if child.info.status == "FINISHED":
            by_key.setdefault(key, []).append(child)
        elif child.info.status == "FAILED":
            failed[key] = failed.get(key, 0) + 1
    rows = []
    for parent in parents:
        key = parent.data.tags.get(POINT_KEY)
        runs = by_key.get(key, [])
        p = parent.data.params
        row = {
            "point": p.get("label", parent.info.run_name),
            "learner": p.get("learner"),
            "trials": len(runs),
            "of": int(p.get("trials", 0)),
            "failed": failed.get(key, 0),
        }
        names = ["cost"]
        if runs:
            names += sorted(
                k[len("final_") :]
                for k in runs[0].data.metrics
                if k.startswith("final_") and k != "final_cost"
            )
        if metric:
            names = ["cost"] + [metric] + [n for n in names[1:] if n != metric]
        for name in names:
            values = [r.data.metrics.get(f"final_{name}") for r in runs]
            values = [v for v in values if v is not None]
            if values:
                q25, med, q75 = np.percentile(values, [25, 50, 75])
            else:
                q25 = med = q75 = float("nan")
            row[f"{name}_median"], row[f"{name}_q25"], row[f"{name}_q75"] = med, q25, q75
        rows.append(row)
    rows.sort(key=lambda r: (np.isnan(r["cost_median"]), r["cost_median"]))
    return rows
