"""The MLflow layout: the store is the sweep's only state.

- one experiment per config (its ``name``), tagged as a model-training experiment
  (``sweep.ui_view``);
- one parent run per sweep point (tag ``vip.role=point``, ``vip.point_key``): the
  hyperparameters as params; after its trials, the median / 25% / 75% learning curves as
  metrics (``step`` = episode), ``final_cost_median`` etc., and ``config.yaml``,
  ``point.json`` and ``learning_curve.png`` as artifacts (``sweep.aggregates``);
- one child run per trial (``vip.role=trial``, ``vip.trial_key``, ``mlflow.parentRunId``),
  created RUNNING when a driver claims the trial (``sweep.leases``, ``sweep.point_runs``),
  with its seeds, its curve as metrics and ``curve.json``; FINISHED is its last write, so
  a child that is not FINISHED and not held by a live driver is half-written or failed
  and is run again. With ``budget.checkpoint_every`` the trial's task writes checkpoints
  into it (``sweep.checkpoint``), and a dead claimant's child that holds one is resumed
  (by a run of the config with or without ``checkpoint_every``).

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

from mlflow.entities import Metric, Param, RunTag, ViewType
from mlflow.tracking import MlflowClient
from mlflow.utils.validation import MAX_METRICS_PER_BATCH, MAX_PARAMS_TAGS_PER_BATCH

from sweep.checkpoint import EPISODE_TAG as CHECKPOINT_EPISODE
from sweep.checkpoint import TAG as CHECKPOINT
from sweep.code_version import TAG as CODE_TAG
from sweep.code_version import code_version

CODE_PATHS = ("vip", "plants", "sweep", "configs", "pyproject.toml", "requirements.lock")
ROLE = "vip.role"
POINT_KEY = "vip.point_key"
TRIAL_KEY = "vip.trial_key"
PARENT = "mlflow.parentRunId"


def default_tracking_uri(store_dir) -> str:
    """SQLite at an absolute path (MLflow 3.18 no longer accepts the plain file store)."""
    return f"sqlite:///{Path(store_dir).resolve() / 'mlflow.db'}"


def open_store(uri: str) -> MlflowClient:
    """A client of the store, its schema created first under a file lock beside a SQLite
    file: two drivers starting at once on a new store would both migrate it, and one fails
    ("duplicate column name")."""
    if uri.startswith("sqlite:///"):
        import fcntl

        path = Path(uri[len("sqlite:///") :].split("?", 1)[0])
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path.with_name(f".{path.name}.lock"), "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            client = MlflowClient(uri)
            client.search_experiments(max_results=1)  # creates and migrates the schema
            return client
    return MlflowClient(uri)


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
    tags[CODE_TAG] = code_version()  # what resume compares (sweep.stale)
    # dirty means changed code or configs; the committed results store (results/, docs/)
    # changes under every run that writes into it, which says nothing about the code
    status = _git(root, "status", "--porcelain", "--untracked-files=no", "--", *CODE_PATHS)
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


def param_list(d: dict) -> list[Param]:
    return [Param(str(k), _fmt(v)) for k, v in d.items()]


def _fmt(v) -> str:
    if isinstance(v, float):
        # an integral value as an integer ("5", not "5.0": n_act is declared float)
        return str(int(v)) if v.is_integer() and abs(v) < 2**53 else repr(v)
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
    """The experiment of a config, created with ``tags`` if new (two drivers may create it
    at once: the store's unique name decides, the loser reads the winner's)."""
    from mlflow.exceptions import MlflowException

    exp = client.get_experiment_by_name(name)
    if exp is None:
        location = None
        if artifact_root is not None:
            location = (Path(artifact_root).resolve() / name.replace("/", "_")).as_uri()
        try:
            return client.create_experiment(name, artifact_location=location, tags=tags or {})
        except MlflowException:
            exp = client.get_experiment_by_name(name)
            if exp is None:
                raise
    if exp.lifecycle_stage == "deleted":
        client.restore_experiment(exp.experiment_id)
    for key, value in (tags or {}).items():
        if exp.tags.get(key) != value:
            set_experiment_tag(client, exp.experiment_id, key, value)
    return exp.experiment_id


def set_experiment_tag(client: MlflowClient, exp_id: str, key: str, value: str) -> None:
    """Set an experiment tag that a rival driver may be setting at the same moment.

    MLflow's SQL store writes a tag as select-then-insert, so two drivers that both find
    it missing both insert and the second fails on the table's unique key (over a tracking
    server, as an error response). Whatever the backend's error, if the tag exists once the
    write has failed, the rival's row is there and one more write updates it (that one
    cannot race again: it is an update); a failure with the tag still missing is raised."""
    from mlflow.exceptions import MlflowException

    try:
        client.set_experiment_tag(exp_id, key, value)
    except MlflowException:
        if key not in client.get_experiment(exp_id).tags:
            raise
        client.set_experiment_tag(exp_id, key, value)


def log_superseding(client: MlflowClient, experiment: str, role: str, paths, tags=None) -> str:
    """A new FINISHED run of ``role`` in ``experiment`` holding the files ``paths``; the
    experiment's earlier runs of that role are deleted (``vip-sweep figure6`` and
    ``robustness``: the report reads the newest, and ``vip-sweep slim`` leaves deleted
    runs' artifacts out of the committed store). Returns the new run's id."""
    exp = client.get_experiment_by_name(experiment)
    earlier = search(client, [exp.experiment_id], f"tags.`{ROLE}` = '{role}'")
    new = client.create_run(
        exp.experiment_id, tags={ROLE: role, **(tags or {}), **provenance_tags()}, run_name=role
    ).info.run_id
    try:
        for path in paths:
            client.log_artifact(new, str(path))
    except Exception:
        client.set_terminated(new, "FAILED")  # the earlier runs stay
        raise
    client.set_terminated(new, "FINISHED")
    for old in earlier:
        client.delete_run(old.info.run_id)
    return new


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
    if point.situations_per_batch is not None:
        params["situations_per_batch"] = point.situations_per_batch
    if point.ramp_from is not None:
        params["ramp_from"], params["ramp_episodes"] = point.ramp_from, point.ramp_episodes
    if point.hide_context:
        params["hide_context"] = True
    if point.learner in ("vip-i", "vip-m"):
        params["projection"] = point.learner[-1].upper()
    params.update(full_hyper(point.learner, point.hyper))
    params.update({f"plant.{k}": v for k, v in point.plant_options.items()})
    return params


def create_trial_run(client, exp_id, parent_id, config, point, index, extra_tags) -> str:
    """A trial's child run, RUNNING (``extra_tags``: its lease, see ``sweep.point_runs``)."""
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


def log_trial(client, run_id, point, index, seeds, result) -> None:
    """Write one finished trial into its child run; FINISHED is the last write."""
    from sweep.checkpoint import discard

    curve = result["curve"]
    tags = {"vip.node_id": str(result.get("node_id")), "vip.host": str(result.get("host"))}
    if "resumed_at" in result:
        tags["vip.resumed_at"] = str(result["resumed_at"])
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
    log_batch(client, run_id, metrics=_curve_metrics(curve) + finals, params=param_list(params))
    client.log_dict(run_id, result, "curve.json")
    client.set_terminated(run_id, "FINISHED")


def log_failed_trial(client, run_id, index, seeds, error: str) -> None:
    """A trial that raised: kept as a FAILED child (with the error) until a resume reruns it
    (from its checkpoint, if it has one)."""
    client.set_tag(run_id, "vip.error", error[-5000:])
    log_batch(client, run_id, params=param_list({"trial": index, **seeds}))
    client.set_terminated(run_id, "FAILED")


def load_result(client, run) -> dict:
    """A finished child's ``curve.json``."""
    with tempfile.TemporaryDirectory() as tmp:
        path = client.download_artifacts(run.info.run_id, "curve.json", tmp)
        return json.loads(Path(path).read_text())


def progress_lines(parents, children) -> list[str]:
    """Per unfinished trial: how far its checkpoint got (what the next ``run`` resumes).

    ``parents`` and ``children``: an experiment's point and trial runs (``vip-sweep status``
    and the report's long figures print these lines).
    """
    budget = {p.info.run_id: p.data.params.get("episodes", "?") for p in parents}
    lines = []
    for c in sorted(unfinished(parents, children), key=lambda r: r.info.run_name or ""):
        episode = c.data.tags.get(CHECKPOINT_EPISODE)
        of = budget.get(c.data.tags.get(PARENT), "?")
        where = (
            f"checkpoint at {episode} of {of} episodes (resumes there)"
            if episode and c.data.tags.get(CHECKPOINT)
            else f"no checkpoint (starts over; {of} episodes)"
        )
        lines.append(f"{c.info.run_name}: {where}")
    return lines


def unfinished(parents, children) -> list:
    """The trial runs left RUNNING (a stopped driver, or one still running) under the key of
    one of the experiment's point runs: a ``run`` of that point takes them up."""
    return _running(parents, children, current=True)


def abandoned(parents, children) -> list:
    """Trial runs left RUNNING under a point key no point has any more: stopped before
    ``--reuse-stale``/``--rerun-stale`` re-keyed or deleted their point's finished trials
    (:mod:`sweep.stale` handles finished trials only). No ``run`` resumes them, and none
    deletes them (left alone: a driver of the old settings may still hold one)."""
    return _running(parents, children, current=False)


def _running(parents, children, current: bool) -> list:
    keys = {p.data.tags.get(POINT_KEY) for p in parents}
    return [
        c
        for c in children
        if c.info.status == "RUNNING" and (c.data.tags.get(POINT_KEY) in keys) == current
    ]


def without_empty_leftovers(items: list, label, filled) -> list:
    """``items`` (point runs, or what is read from them; in start order) without the empty
    leftovers: one with no finished trial (``filled(item)`` false) whose ``label(item)``
    has another point run, left by a driver stopped before a point's first trial finished
    under a key since replaced. Of several empty ones of a label the latest stays, so a
    point not run yet is still shown, once."""
    with_trials = {label(x) for x in items if filled(x)}
    latest_empty = {label(x): i for i, x in enumerate(items) if not filled(x)}
    return [
        x
        for i, x in enumerate(items)
        if filled(x) or (label(x) not in with_trials and latest_empty[label(x)] == i)
    ]


def current_point_runs(parents: list, children: list) -> list:
    """The point runs in start order without the empty leftovers of old keys
    (:func:`without_empty_leftovers`), as ``status``, ``compare`` and the report count them."""
    done = {c.data.tags.get(POINT_KEY) for c in children if c.info.status == "FINISHED"}
    return without_empty_leftovers(
        sorted(parents, key=lambda p: p.info.start_time or 0),
        lambda p: p.data.params.get("label", p.info.run_name),
        lambda p: p.data.tags.get(POINT_KEY) in done,
    )
