"""Resume keys from the resolved settings; stale trials refused, reused or rerun (issue 10.1).

Real sweeps on the session's Ray and a real SQLite store. "Other code" is made by
re-tagging stored trials with another code version, "an older store" by giving them the
key older stores used (the config's written settings only) and no code version.
"""

from __future__ import annotations

import pytest
import yaml
from mlflow.tracking import MlflowClient

from sweep import config as cfg
from sweep import point_runs, stale, tracking
from sweep.checkpoint import EPISODE_TAG as CHECKPOINT_EPISODE
from sweep.checkpoint import TAG as CHECKPOINT_TAG
from sweep.code_version import TAG as CODE_TAG
from sweep.code_version import code_version
from sweep.report_data import StoreReader
from sweep.report_lines import line
from sweep.schema import keyed_hyper
from tests.conftest import ROOT, run_cli
from tests.test_sweep import sweep  # the real runner on a tmp store

BASE = {
    "name": "stale",
    "seed": 1,
    "trials": 2,
    "plant": {"name": "cannon"},
    "budget": {"episodes": 20, "batch_size": 10},
    "evaluation": {"every": 10, "n_eval": 3},
    "learner": {"name": "vip-m", "hyper": {"n_act": 3, "L": 2}},
}


def load(tmp_path, **hyper):
    data = yaml.safe_load(yaml.safe_dump(BASE))
    data["learner"]["hyper"].update(hyper)
    path = tmp_path / "stale.yaml"
    path.write_text(yaml.safe_dump(data))
    return cfg.load(path)


def finished(client, exp_id):
    return tracking.search(
        client, [exp_id], "tags.`vip.role` = 'trial' and attributes.status = 'FINISHED'"
    )


def test_the_key_is_the_resolved_settings(tmp_path):
    config = load(tmp_path)
    point = config.points[0]
    assert point.resolved()["hyper"]["warm_start"] == "target"  # defaults filled in
    assert point.resolved()["plant_options"]["max_wind"] == 1.0
    explicit = load(tmp_path, warm_start="target", N=1000)  # the defaults, written out
    assert explicit.point_key(explicit.points[0]) == config.point_key(point)
    assert explicit.written_key(explicit.points[0]) != config.written_key(point)
    other = load(tmp_path, min_var=1e-6)
    assert other.point_key(other.points[0]) != config.point_key(point)
    # checkpointing does not change a result, so it is not in the key
    path = tmp_path / "ck.yaml"
    data = yaml.safe_load(yaml.safe_dump(BASE))
    data["budget"]["checkpoint_every"] = 10
    path.write_text(yaml.safe_dump(data))
    ck = cfg.load(path)
    assert ck.point_key(ck.points[0]) == config.point_key(point)


def test_a_config_round_trips_through_the_learner_it_builds(tmp_path):
    import vip

    config = load(tmp_path, warm_start="weights")
    point = config.points[0]
    learner = vip.make_learner(point.learner, context_dim=2, param_dim=2, **point.hyper)
    params = {k: v for k, v in learner.get_params().items() if k != "projection"}
    assert keyed_hyper(point.learner, params) == point.resolved()["hyper"]
    assert learner.get_params()["sigma2_action"] is None


def test_code_version_ignores_docstrings_and_comments_only(tmp_path):
    for name in ("vip", "plants", "sweep"):
        (tmp_path / name).mkdir()
    (tmp_path / "vip" / "a.py").write_text('"""doc"""\nX = 1  # why\n')
    (tmp_path / "sweep" / "trial.py").write_text("def f():\n    return 1\n")
    first = code_version.__wrapped__(tmp_path)
    (tmp_path / "vip" / "a.py").write_text('"""other doc"""\n\nX = 1  # other why\n')
    assert code_version.__wrapped__(tmp_path) == first
    (tmp_path / "vip" / "a.py").write_text('"""doc"""\nX = 2\n')
    assert code_version.__wrapped__(tmp_path) != first


def test_other_code_is_refused_then_reused(tmp_path, ray_client):
    config = load(tmp_path)
    report, client = sweep(config, tmp_path)
    assert report.ran == 2
    for run in finished(client, report.experiment_id):
        assert run.data.tags[CODE_TAG] == code_version()
        client.set_tag(run.info.run_id, CODE_TAG, "0123456789abcdef")
    with pytest.raises(stale.StaleError) as info:
        sweep(config, tmp_path)
    message = str(info.value)
    assert "'vip-m' (2 finished trials)" in message and "code version 0123456789abcdef" in message
    assert "--reuse-stale" in message and "--rerun-stale" in message
    report, client = sweep(config, tmp_path, stale="reuse")
    assert report.ran == 0 and report.skipped == 2
    for run in finished(client, report.experiment_id):
        assert run.data.tags[CODE_TAG] == code_version()
        assert "0123456789abcdef" in run.data.tags[stale.REUSED]
    assert sweep(config, tmp_path)[0].ran == 0  # and it stays reused
    # reused a second time, a trial still names the code it was computed under first
    for run in finished(client, report.experiment_id):
        client.set_tag(run.info.run_id, CODE_TAG, "fedcba9876543210")
    sweep(config, tmp_path, stale="reuse")
    for run in finished(client, report.experiment_id):
        was = run.data.tags[stale.REUSED]
        assert was.index("0123456789abcdef") < was.index("fedcba9876543210"), was
        assert stale.recorded_code(run) == "0123456789abcdef"
    # the report counts them beside the line's trials
    (point,) = StoreReader(tmp_path).experiment("stale").points
    assert point.reused == 2
    assert line(point.label, [point], "cost").trials_text == "2/2 (2 reused)"


def test_a_changed_setting_is_named_and_rerun(tmp_path, ray_client):
    report, client = sweep(load(tmp_path), tmp_path)
    changed = load(tmp_path, min_var=1e-6)  # as a changed default would
    with pytest.raises(stale.StaleError, match="min_var: stored 1e-08, now 1e-06"):
        sweep(changed, tmp_path)
    report, client = sweep(changed, tmp_path, stale="rerun")
    assert report.ran == 2
    runs = finished(client, report.experiment_id)
    assert len(runs) == 2
    assert {r.data.tags[tracking.POINT_KEY] for r in runs} == {changed.point_key(changed.points[0])}


def test_an_older_store_is_refused_and_migrated_with_reuse_stale(tmp_path, ray_client):
    config = load(tmp_path)
    report, client = sweep(config, tmp_path)
    old_key = config.written_key(config.points[0])
    runs = tracking.search(client, [report.experiment_id], "tags.`vip.role` != ''")
    for run in runs:  # as stores written before resolved keys look
        client.set_tag(run.info.run_id, tracking.POINT_KEY, old_key)
        client.delete_tag(run.info.run_id, CODE_TAG)
        if run.data.tags[tracking.ROLE] == "trial":
            index = int(run.data.tags["vip.trial"])
            client.set_tag(run.info.run_id, tracking.TRIAL_KEY, f"{old_key}-{index:04d}")
    with pytest.raises(stale.StaleError, match="older format.*code version not recorded"):
        sweep(config, tmp_path)
    report, client = sweep(config, tmp_path, stale="reuse")
    assert report.ran == 0 and report.skipped == 2


def test_cli_refuses_stale_trials_with_exit_2_and_takes_the_flags(tmp_path, ray_client):
    config = load(tmp_path)
    report, client = sweep(config, tmp_path)  # in-process; the commands below start no Ray
    for run in finished(client, report.experiment_id):
        client.set_tag(run.info.run_id, CODE_TAG, "feedfeedfeedfeed")
    path = str(config.path)
    out = run_cli(["run", path, "--no-progress"], tmp_path)
    assert out.returncode == 2 and "code version feedfeedfeedfeed" in out.stderr, out.stderr
    out = run_cli(["run", path, "--reuse-stale", "--rerun-stale"], tmp_path)
    assert out.returncode == 2 and "exclude each other" in out.stderr
    out = run_cli(["run", path, "--no-progress", "--reuse-stale"], tmp_path)
    assert out.returncode == 0 and "2 stale trials reused" in out.stderr, out.stderr
    assert "2 already finished in MLflow, running 0" in out.stderr


def test_the_shipped_store_needs_reuse_stale_once(tmp_path):
    """The committed results/ store predates resolved keys: refused, then reused as is."""
    import shutil

    shutil.copy(ROOT / "results" / "mlflow.db", tmp_path / "mlflow.db")  # tags are enough
    client = MlflowClient(tracking.default_tracking_uri(tmp_path))
    config = cfg.load(ROOT / "configs" / "cannon_target_weights.yaml", dry_run=False)
    exp_id = client.get_experiment_by_name(config.name).experiment_id
    with pytest.raises(stale.StaleError, match="older format") as info:
        stale.check(client, exp_id, config)
    assert info.value.args[0].count("(20 finished trials)") == 4
    assert stale.check(client, exp_id, config, "reuse", echo=lambda m: None) == 80
    for point in config.points:
        assert set(point_runs.finished_trials(client, exp_id, config, point)) == set(range(20))
    assert stale.check(client, exp_id, config) == 0  # migrated once, nothing stale left


def test_one_situation_a_batch_is_another_point_not_a_stale_copy(tmp_path, ray_client):
    """The same label with ``budget.situations_per_batch`` set runs its own trials: the
    stored ones (one situation an episode) are neither refused nor reused for it."""
    report, client = sweep(load(tmp_path), tmp_path)
    data = yaml.safe_load(yaml.safe_dump(BASE))
    data["budget"]["situations_per_batch"] = 1
    path = tmp_path / "stale.yaml"
    path.write_text(yaml.safe_dump(data))
    one = cfg.load(path)
    report, client = sweep(one, tmp_path)  # no StaleError
    assert report.ran == 2
    parents = tracking.search(client, [report.experiment_id], "tags.`vip.role` = 'point'")
    logged = [p.data.params.get("situations_per_batch") for p in parents]
    assert sorted(logged, key=str) == ["1", None]
    assert len(finished(client, report.experiment_id)) == 4
    points = StoreReader(tmp_path).experiment("stale").points
    (point,) = [p for p in points if p.param("situations_per_batch")]
    assert line("one", [point], "cost").budget == "20 ep x 10 (1 situation a batch)"


def halfway_under_other_code(client, run) -> None:
    """Make a finished trial look like a killed driver's, with a checkpoint of other code
    (the artifact itself is absent: resuming then starts over, :mod:`sweep.checkpoint`)."""
    client.set_terminated(run.info.run_id, "KILLED")
    client.set_tag(run.info.run_id, CHECKPOINT_TAG, "checkpoint-00000010.pkl.gz")
    client.set_tag(run.info.run_id, CHECKPOINT_EPISODE, "10")
    client.set_tag(run.info.run_id, CODE_TAG, "0123456789abcdef")


def swept_with_checkpoints(tmp_path):
    """BASE with ``checkpoint_every``, swept once: the config and ``sweep``'s result."""
    data = yaml.safe_load(yaml.safe_dump(BASE))
    data["budget"]["checkpoint_every"] = 10
    path = tmp_path / "stale.yaml"
    path.write_text(yaml.safe_dump(data))
    config = cfg.load(path)
    return config, sweep(config, tmp_path)


def test_a_checkpoint_of_other_code_is_refused_then_resumed_or_started_over(tmp_path, ray_client):
    config, (report, client) = swept_with_checkpoints(tmp_path)
    exp_id = report.experiment_id
    first, second = sorted(finished(client, exp_id), key=lambda r: r.data.tags["vip.trial"])
    halfway_under_other_code(client, first)
    with pytest.raises(stale.StaleError) as info:
        sweep(config, tmp_path)
    message = str(info.value)
    assert "(1 unfinished trials with a checkpoint): code version 0123456789abcdef" in message
    assert "a checkpoint resumes under this code" in message
    assert client.get_run(first.info.run_id).info.status == "KILLED"  # nothing lost
    report, client = sweep(config, tmp_path, stale="reuse")
    assert report.ran == 1
    resumed = client.get_run(first.info.run_id)  # the same run, adopted and finished
    assert resumed.info.status == "FINISHED"
    assert resumed.data.tags[CODE_TAG] == code_version()
    assert resumed.data.tags[stale.RESUMED_FROM] == "0123456789abcdef at episode 10"
    halfway_under_other_code(client, second)
    report, client = sweep(config, tmp_path, stale="rerun")
    assert report.ran == 1
    assert client.get_run(second.info.run_id).info.lifecycle_stage == "deleted"
    assert len(finished(client, exp_id)) == 2
    assert stale.check(client, exp_id, config) == 0


def test_a_checkpoint_of_other_code_met_at_a_claim_follows_the_stale_mode(tmp_path, ray_client):
    """The driver of other code died while this one waited: its checkpoint is met when the
    trial is claimed, after the check before the sweep (:func:`sweep.point_runs.claim_trial`)."""
    from sweep import leases

    config, (report, client) = swept_with_checkpoints(tmp_path)
    exp_id, point = report.experiment_id, config.points[0]
    (parent,) = tracking.search(client, [exp_id], "tags.`vip.role` = 'point'")
    first = next(r for r in finished(client, exp_id) if r.data.tags["vip.trial"] == "0")
    halfway_under_other_code(client, first)

    def claim(mode):
        return point_runs.claim_trial(client, exp_id, parent.info.run_id, config, point, 0,
                                      leases.new_owner(), mode)  # fmt: skip

    got = claim("refuse")
    assert got.run_id is None and "code version 0123456789abcdef" in got.refused
    assert "--reuse-stale" in got.refused and first.info.run_id in got.refused
    kept = client.get_run(first.info.run_id)
    assert kept.info.lifecycle_stage == "active" and kept.info.status == "KILLED"
    got = claim("reuse")
    assert got.run_id == first.info.run_id  # adopted, to resume under this code
    assert client.get_run(got.run_id).data.tags[stale.RESUMED_FROM].startswith("0123456789")
    leases.release(client, got.run_id)
    client.set_terminated(got.run_id, "KILLED")
    client.set_tag(got.run_id, CODE_TAG, "0123456789abcdef")
    got = claim("rerun")
    assert got.run_id not in (None, first.info.run_id)  # a new run: the trial starts over
    assert client.get_run(first.info.run_id).info.lifecycle_stage == "deleted"


def test_a_config_without_checkpoints_keeps_a_checkpoint_of_other_code(tmp_path, ray_client):
    """A run of the config without ``checkpoint_every`` resumes a dead trial's checkpoint
    too (:mod:`sweep.runner`; before 2026-12-24's fifth session it deleted it), so it meets
    other code's checkpoint as the checkpointed config does: refused, kept, then reused."""
    _, (report, client) = swept_with_checkpoints(tmp_path)
    first = next(
        r for r in finished(client, report.experiment_id) if r.data.tags["vip.trial"] == "0"
    )
    halfway_under_other_code(client, first)
    plain = load(tmp_path)
    assert plain.checkpoint_every is None
    with pytest.raises(stale.StaleError, match="0123456789abcdef"):
        sweep(plain, tmp_path)
    assert client.get_run(first.info.run_id).info.status == "KILLED"  # nothing lost
    report, client = sweep(plain, tmp_path, stale="reuse")
    assert report.ran == 1
    resumed = client.get_run(first.info.run_id)  # the same run, adopted and finished
    assert resumed.info.status == "FINISHED"
    assert resumed.data.tags[stale.RESUMED_FROM] == "0123456789abcdef at episode 10"
