"""Stored trials from other code or other resolved settings: refuse, reuse or rerun them.

A sweep point's key (:meth:`sweep.schema.Config.point_key`) hashes its resolved settings,
and every run records the code version (:mod:`sweep.code_version`). Before a sweep plans
its trials, :func:`check` looks in the experiment for finished trials of each point that

- have the point's key but another (or no recorded) code version, or
- belong to a point of the same label, learner, plant, budget, evaluation and seed whose
  key differs: its resolved settings differ (a changed default, a changed value), or it
  was written before keys were resolved (stores from before this module, whose key was
  :meth:`~sweep.schema.Config.written_key`).

It also looks for unfinished trials of the point's key that hold a checkpoint
(:mod:`sweep.checkpoint`) written under another code version, and no live lease: resuming
one would finish under this code a trial begun under another. ``"refuse"`` names them too;
``"reuse"`` resumes them under the current code (its tag ``vip.code_version`` moved, the
old one kept in ``vip.resumed_from_code`` with the checkpoint's episode); ``"rerun"``
deletes them, so the trial starts over.

``mode="refuse"`` (the default) raises :class:`StaleError` naming, per point, what differs;
``"reuse"`` re-keys those trials (and their parent) to the current key and code version,
tagging them ``vip.stale_reused`` with what they were recorded under (every earlier key and
code version, oldest first, for a trial reused more than once), so they count as
finished; ``"rerun"`` deletes them (MLflow's soft delete), so they run again.
"""

from __future__ import annotations

from sweep import leases, tracking
from sweep.checkpoint import EPISODE_TAG as CHECKPOINT_EPISODE
from sweep.checkpoint import TAG as CHECKPOINT_TAG
from sweep.code_version import TAG as CODE_TAG
from sweep.code_version import code_version

MODES = ("refuse", "reuse", "rerun")
REUSED = "vip.stale_reused"
RESUMED_FROM = "vip.resumed_from_code"  # a checkpoint of other code, resumed under this
THEN = "; then "  # joins the entries of a trial reused more than once, oldest first
# what makes another point, not a stale copy of this one
STRUCTURE = (
    "learner",
    "plant",
    "episodes",
    "batch_size",
    "situations_per_batch",  # absent (one situation an episode) in stores before it
    "ramp_from",  # absent (no ramp) in stores before it
    "ramp_episodes",
    "hide_context",  # absent (shown) in stores before it
    "eval_every",
    "n_eval",
    "seed",
)


class StaleError(ValueError):
    """Stored trials that do not match the current code or settings (the CLI exits 2)."""


def current_params(config, point) -> dict:
    """The point's resolved settings as MLflow params are written (strings)."""
    resolved = point.resolved()
    flat = {k: resolved[k] for k in STRUCTURE if k in resolved}
    flat["seed"] = config.seed
    flat.update(resolved["hyper"])
    flat.update({f"plant.{k}": v for k, v in resolved["plant_options"].items()})
    return {k: tracking._fmt(v) for k, v in flat.items()}


def differences(stored: dict, now: dict) -> list[str]:
    """``name: stored X, now Y`` for every setting recorded in both that differs."""
    out = []
    for name, value in now.items():
        if name in stored and not _same(stored[name], value):
            out.append(f"{name}: stored {stored[name]}, now {value}")
    return out


def _same(a: str, b: str) -> bool:
    """Equal as strings or as numbers (older stores logged an unconverted ``5`` for ``5.0``)."""
    if a == b:
        return True
    try:
        return float(a) == float(b)
    except ValueError:
        return False


def _stale_runs(config, point, parents, trials, version):
    """(trial runs, their parents, reasons) stored for ``point`` but not matching it."""
    key = config.point_key(point)
    now = current_params(config, point)
    found, reasons = [], []
    same = [r for r in trials.get(key, []) if r.data.tags.get(CODE_TAG) != version]
    if same:
        old = sorted({r.data.tags.get(CODE_TAG, "not recorded") for r in same})
        reasons.append(f"code version {', '.join(old)}, now {version}")
        found += same
    for parent in parents:
        pkey = parent.data.tags.get(tracking.POINT_KEY)
        stored = parent.data.params
        if pkey == key or stored.get("label") != point.label:
            continue
        if any(not _same(stored.get(k, ""), now.get(k, "")) for k in STRUCTURE):
            continue  # another point under the same label (another budget or seed)
        runs = trials.get(pkey, [])
        if not runs:
            continue
        found += runs
        diff = differences(stored, now)
        codes = sorted({r.data.tags.get(CODE_TAG, "not recorded") for r in runs})
        reasons.append(
            f"resolved settings differ ({'; '.join(diff) or 'the key is of an older format'});"
            f" code version {', '.join(codes)}, now {version}"
        )
    return found, reasons


def check(client, exp_id: str, config, mode: str = "refuse", echo=print) -> int:
    """Refuse, reuse or delete stale finished trials; returns how many were reused/deleted."""
    if mode not in MODES:
        raise ValueError(f"stale mode must be one of {MODES}, got {mode!r}")
    version = code_version()
    parents = tracking.search(client, [exp_id], f"tags.`{tracking.ROLE}` = 'point'")
    trials: dict[str, list] = {}
    for run in tracking.search(
        client, [exp_id], f"tags.`{tracking.ROLE}` = 'trial' and attributes.status = 'FINISHED'"
    ):
        trials.setdefault(run.data.tags.get(tracking.POINT_KEY), []).append(run)
    # with or without checkpoint_every, a dead trial's checkpoint is resumed (sweep.runner)
    checkpointed = _checkpointed(client, exp_id, version)
    report, handled, labels = [], 0, set()
    for point in config.points:
        runs, reasons = _stale_runs(config, point, parents, trials, version)
        if runs:
            report.append(f"  '{point.label}' ({len(runs)} finished trials): {' | '.join(reasons)}")
            if mode == "reuse":
                _reuse(client, config, point, runs, parents, version)
            elif mode == "rerun":
                _rerun(client, runs, parents)
            handled += len(runs)
            labels.add(point.label)
        halfway = checkpointed.get(config.point_key(point), [])
        if halfway:
            codes = sorted({r.data.tags.get(CODE_TAG, "not recorded") for r in halfway})
            report.append(
                f"  '{point.label}' ({len(halfway)} unfinished trials with a checkpoint): "
                f"code version {', '.join(codes)}, now {version}"
            )
            if mode == "reuse":
                resume_under(client, halfway, version)
            elif mode == "rerun":
                for run in halfway:
                    client.delete_run(run.info.run_id)
            handled += len(halfway)
            labels.add(point.label)
    if report and mode == "refuse":
        raise StaleError(
            f"{config.path}: the store holds trials of {len(labels)} sweep points recorded "
            "with other code or other resolved settings:\n"
            + "\n".join(report)
            + "\npass --reuse-stale to keep them (they are re-keyed to the current code and "
            "settings; a checkpoint resumes under this code) or --rerun-stale to delete them "
            "and run them again (a checkpointed trial starts over)"
        )
    if report:
        verb = "reused" if mode == "reuse" else "deleted, to run again,"
        echo(f"{handled} stale trials {verb}:\n" + "\n".join(report))
    return handled


def other_code(run, version: str | None = None) -> bool:
    """Whether an unfinished trial run holds a checkpoint written under other code."""
    version = version or code_version()
    return bool(run.data.tags.get(CHECKPOINT_TAG)) and run.data.tags.get(CODE_TAG) != version


def _checkpointed(client, exp_id: str, version: str) -> dict[str, list]:
    """Point key -> unfinished trial runs holding a checkpoint of other code, no live lease
    (a running driver's trial is its own business)."""
    found: dict[str, list] = {}
    unfinished = f"tags.`{tracking.ROLE}` = 'trial' and attributes.status != 'FINISHED'"
    for run in tracking.search(client, [exp_id], unfinished):
        if other_code(run, version) and not leases.is_live(run):
            found.setdefault(run.data.tags.get(tracking.POINT_KEY), []).append(run)
    return found


def resume_under(client, runs, version: str) -> None:
    """Tag checkpointed trials of other code to resume under ``version``."""
    for run in runs:
        tags = run.data.tags
        was = f"{tags.get(CODE_TAG)} at episode {tags.get(CHECKPOINT_EPISODE, '?')}"
        if RESUMED_FROM in tags:
            was = tags[RESUMED_FROM] + THEN + was
        client.set_tag(run.info.run_id, RESUMED_FROM, was)
        client.set_tag(run.info.run_id, CODE_TAG, version)


def recorded_code(run) -> str | None:
    """The code version a trial was computed under: a reused trial's original one (the
    first entry of the ``REUSED`` tag :func:`_reuse` writes), else its own."""
    was = run.data.tags.get(REUSED)
    if was and ", code " in was:
        code = was.split(THEN, 1)[0].split(", code ", 1)[1]
        return None if code == "None" else code
    return run.data.tags.get(CODE_TAG)


def _reuse(client, config, point, runs, parents, version) -> None:
    key = config.point_key(point)
    old_keys = {r.data.tags.get(tracking.POINT_KEY) for r in runs}
    for run in runs:
        was = f"key {run.data.tags.get(tracking.POINT_KEY)}, code {run.data.tags.get(CODE_TAG)}"
        if REUSED in run.data.tags:  # reused before: keep where it was computed, first
            was = run.data.tags[REUSED] + THEN + was
        index = int(run.data.tags.get("vip.trial", -1))
        for name, value in {
            tracking.POINT_KEY: key,
            tracking.TRIAL_KEY: f"{key}-{index:04d}",
            CODE_TAG: version,
            REUSED: was,
        }.items():
            client.set_tag(run.info.run_id, name, value)
    for parent in parents:
        if parent.data.tags.get(tracking.POINT_KEY) in old_keys | {key}:
            client.set_tag(parent.info.run_id, tracking.POINT_KEY, key)
            client.set_tag(parent.info.run_id, CODE_TAG, version)
            client.set_tag(parent.info.run_id, REUSED, "parent of reused trials")


def _rerun(client, runs, parents) -> None:
    keys = {r.data.tags.get(tracking.POINT_KEY) for r in runs}
    for run in runs:
        client.delete_run(run.info.run_id)
    # a parent holds the aggregate of its trials: with them gone it is stale as well
    for parent in parents:
        if parent.data.tags.get(tracking.POINT_KEY) in keys:
            client.delete_run(parent.info.run_id)
