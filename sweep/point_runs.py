"""A sweep point's runs in the store: its parent, the trials it has, claiming the rest.

Several drivers may work on one store at once (issue 10, item 3), so nothing here deletes
a run another driver may still be writing: only runs whose lease is dead (``sweep.leases``)
or that an earlier run left behind (aggregated parents, later duplicates) are cleaned up.
"""

from __future__ import annotations

from dataclasses import dataclass

from sweep import leases
from sweep import stale as stale_trials
from sweep.checkpoint import TAG as CHECKPOINT_TAG
from sweep.tracking import (
    PARENT,
    POINT_KEY,
    ROLE,
    TRIAL_KEY,
    create_trial_run,
    log_batch,
    param_list,
    point_params,
    provenance_tags,
    search,
    trial_key,
)


def _point_filter(key: str, role: str) -> str:
    return f"tags.`{POINT_KEY}` = '{key}' and tags.`{ROLE}` = '{role}'"


def ensure_parent(client, exp_id: str, config, point, owner: str) -> str:
    """The point's parent run, shared by every driver of the point.

    A parent that holds aggregates from an earlier run, or was made for another number of
    trials, is replaced rather than appended to (no metric history is duplicated). Of the
    rest, one is claimed (:func:`sweep.leases.claim`, a held parent never expires) and the
    point's trials are moved to it.
    """
    key = config.point_key(point)

    def current():
        return search(client, [exp_id], _point_filter(key, "point"))

    for run in current():
        if run.data.tags.get(leases.LEASE) == "claiming":
            continue  # a rival between create_run and its params: claim() settles it
        if run.data.metrics or run.data.params.get("trials") != str(config.trials):
            client.delete_run(run.info.run_id)

    def create(lease_tags) -> str:
        tags = {ROLE: "point", POINT_KEY: key, "vip.config": config.path, **lease_tags}
        run_id = client.create_run(
            exp_id, tags={**tags, **provenance_tags()}, run_name=point.label
        ).info.run_id
        log_batch(client, run_id, params=param_list(point_params(config, point)))
        return run_id

    got = leases.claim(client, current, create, owner, expires=False)
    for run in got.stale:  # claimants that died before they settled
        client.delete_run(run.info.run_id)
    run_id = got.run_id or got.holder.info.run_id
    for child in search(client, [exp_id], _point_filter(key, "trial")):
        if child.data.tags.get(PARENT) != run_id:
            client.set_tag(child.info.run_id, PARENT, run_id)
    return run_id


def finished_trials(client, exp_id: str, config, point) -> dict[int, object]:
    """Trial index -> its FINISHED child run (the earliest, later duplicates are deleted).

    Unfinished children are deleted only when no live lease holds them and they are of no
    use: FAILED, half-written, or dead without a checkpoint to resume (of several dead
    ones with a checkpoint, the latest is kept)."""
    children = search(client, [exp_id], _point_filter(config.point_key(point), "trial"))
    children.sort(key=lambda r: r.info.start_time)
    done: dict[int, object] = {}
    resumable: dict[int, object] = {}
    for run in children:
        index = int(run.data.tags.get("vip.trial", -1))
        if run.info.status == "FINISHED":
            if index in done:
                client.delete_run(run.info.run_id)
            else:
                done[index] = run
        elif leases.is_live(run):
            continue  # another driver's trial, running now
        elif _resumable(run):
            if index in resumable:
                client.delete_run(resumable[index].info.run_id)
            resumable[index] = run
        else:
            client.delete_run(run.info.run_id)
    for index, run in resumable.items():
        if index in done:
            client.delete_run(run.info.run_id)
    return done


def _resumable(run) -> bool:
    # Whatever the config's checkpoint_every: a config run without checkpoints still
    # resumes a dead trial's checkpoint rather than deleting it (sweep.runner).
    return bool(run.info.status != "FINISHED" and run.data.tags.get(CHECKPOINT_TAG))


@dataclass
class TrialClaim:
    run_id: str | None  # the trial's run, ours to run and log into
    holder: object | None  # else the run of the driver that holds or finished the trial
    refused: str | None = None  # else why the trial is not run (its checkpoint is kept)
    adopted: bool = False  # run_id is a dead claimant's, holding a checkpoint to resume


def claim_trial(
    client, exp_id, parent_id, config, point, index, owner, stale="refuse"
) -> TrialClaim:
    """Claim trial ``index`` of ``point`` before running it.

    The claim is the trial's child run (RUNNING, leased). Won: the dead claimants' runs of
    the trial are deleted, except the latest one holding a checkpoint, which is adopted
    instead of our new run so that the trial resumes from it. A checkpoint written under
    other code (a driver of other code died while this one waited) is handled by ``stale``
    as :func:`sweep.stale.check` handles one found before the sweep: ``"reuse"`` resumes it
    under this code, ``"rerun"`` deletes it (the trial starts over), ``"refuse"`` withdraws
    our claim and keeps it (``refused`` says why)."""
    key = trial_key(config, point, index)

    def current():
        return search(client, [exp_id], f"tags.`{TRIAL_KEY}` = '{key}'")

    def create(lease_tags) -> str:
        return create_trial_run(client, exp_id, parent_id, config, point, index, lease_tags)

    got = leases.claim(client, current, create, owner)
    if got.run_id is None:
        return TrialClaim(None, got.holder)
    run_id = got.run_id
    dead = sorted(got.stale, key=lambda r: r.info.start_time)
    keep = next((r for r in reversed(dead) if _resumable(r)), None)
    refused = None
    if keep is not None and stale_trials.other_code(keep):
        version = stale_trials.code_version()
        if stale == "reuse":
            stale_trials.resume_under(client, [keep], version)
        elif stale == "rerun":
            keep = None
        else:
            refused = (
                f"{config.path}: sweep point '{point.label}', trial {index}: its checkpoint "
                f"(run {keep.info.run_id}) was written under code version "
                f"{keep.data.tags.get(stale_trials.CODE_TAG)}, now {version}; not resumed, "
                "kept: pass --reuse-stale to resume it under this code or --rerun-stale to "
                "start the trial over"
            )
    if keep is not None and refused is None:
        leases.adopt(client, keep.info.run_id, owner)
        client.set_tag(keep.info.run_id, PARENT, parent_id)
    if keep is not None:
        client.delete_run(run_id)  # our new run: the trial is the kept one's
        run_id = keep.info.run_id
    for run in dead:
        if run is not keep:
            client.delete_run(run.info.run_id)
    if refused is not None:
        return TrialClaim(None, None, refused)
    return TrialClaim(run_id, None, adopted=keep is not None)
