"""Mid-trial checkpoints: a run interrupted at a checkpoint and resumed from its pickled
snapshot gives bitwise the curve of an uninterrupted run (every learner), and a sweep whose
driver is SIGKILLed after a checkpoint resumes the trial from it (a real kill)."""

from __future__ import annotations

import gzip
import pickle
import sqlite3

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from mlflow.tracking import MlflowClient

import plants
import vip
from sweep import config as cfg
from sweep import tracking
from sweep.checkpoint import TrialCheckpoints, discard
from sweep.cli import cli
from sweep.trial import run_trial, trial_seeds
from tests.test_sweep_faults import count_finished, start, trial_runs, wait_until

FAST = {"vip-i": {"L": 3}, "vip-m": {"L": 3}, "cmaes": {"popsize": 5}}
RUN = {"n_episodes": 60, "batch_size": 5, "eval_every": 10, "n_eval": 5, "seed": 7}


def make(name):
    return vip.make_learner(name, context_dim=2, param_dim=2, seed=3, **FAST.get(name, {}))


class Interrupt(Exception):
    pass


def curve_data(curve) -> dict:
    d = curve.to_dict()
    d.pop("seconds")  # wall clock, the only thing that may differ
    return d


@pytest.mark.parametrize("name", vip.learner_names())
def test_resumed_run_equals_uninterrupted_run(name):
    plant = plants.make("cannon")
    reference = vip.run_experiment(make(name), plant, **RUN)

    saved = []

    def checkpoint(state):
        saved.append(gzip.compress(pickle.dumps(state)))  # serialised at once
        if len(saved) == 2:
            raise Interrupt  # "killed" right after the second checkpoint

    with pytest.raises(Interrupt):
        vip.run_experiment(make(name), plant, checkpoint_every=20, checkpoint=checkpoint, **RUN)
    state = pickle.loads(gzip.decompress(saved[-1]))
    assert state["done"] == 40 and state["episodes"] == [0, 10, 20, 30, 40]

    more = []
    resumed = vip.run_experiment(
        state["learner"],
        plants.make("cannon"),
        checkpoint_every=20,
        checkpoint=more.append,
        resume=state,
        **RUN,
    )
    assert curve_data(resumed) == curve_data(reference)
    assert more == []  # 60 is the end: no checkpoint there
    # and the policy learned is the same object state: same mean at a new situation
    np.testing.assert_array_equal(
        state["learner"].policy([5.0, 0.5])[0], make_and_run(name, plant).policy([5.0, 0.5])[0]
    )


def test_a_snapshot_from_before_policy_sd_resumes_without_it():
    """A checkpoint written before the evaluation recorded ``policy_sd`` resumes with the
    series it has, one value per evaluation each, the rest of the curve as before."""
    plant = plants.make("cannon")
    reference = vip.run_experiment(make("rwr"), plant, **RUN)
    saved = []
    vip.run_experiment(make("rwr"), plant, checkpoint_every=20, checkpoint=lambda s:
                       saved.append(pickle.dumps(s)), **RUN)  # fmt: skip
    state = pickle.loads(saved[0])
    del state["metrics"]["policy_sd"]  # as an older snapshot has it
    resumed = vip.run_experiment(state["learner"], plant, resume=state, **RUN)
    assert set(resumed.metrics) == {"distance"}
    np.testing.assert_array_equal(resumed.cost, reference.cost)
    np.testing.assert_array_equal(resumed.metrics["distance"], reference.metrics["distance"])


def make_and_run(name, plant):
    learner = make(name)
    vip.run_experiment(learner, plant, **RUN)
    return learner


def test_checkpoints_fall_at_multiples_and_not_at_the_end():
    seen = []
    vip.run_experiment(
        make("rwr"),
        plants.make("cannon"),
        checkpoint_every=12,
        checkpoint=lambda s: seen.append(s["done"]),
        **RUN,
    )
    assert seen == [15, 25, 40, 50]  # batches of 5 pass 12, 24, 36, 48


def test_resume_rejects_another_run():
    saved = []
    vip.run_experiment(
        make("rwr"), plants.make("cannon"), checkpoint_every=20, checkpoint=saved.append, **RUN
    )
    state = saved[0]
    with pytest.raises(ValueError, match="snapshot's learner"):
        vip.run_experiment(make("rwr"), plants.make("cannon"), resume=state, **RUN)
    with pytest.raises(ValueError, match="seed"):
        vip.run_experiment(
            state["learner"], plants.make("cannon"), resume=state, **{**RUN, "seed": 8}
        )
    with pytest.raises(ValueError, match="checkpoint_every"):
        vip.run_experiment(make("rwr"), plants.make("cannon"), checkpoint_every=5, **RUN)


@pytest.mark.parametrize("name", plants.names())
def test_plants_hold_no_random_state(name):
    """Why the plant is not in the snapshot: no generator lives in a plant between calls."""
    plant = plants.make(name)
    held = [k for k, v in vars(plant).items() if isinstance(v, np.random.Generator)]
    assert held == []


def test_config_key_checkpoint_every():
    base = {"plant": {"name": "cannon"}, "learner": "rwr", "budget": {"episodes": 100}}
    with_ckpt = {**base, "budget": {"episodes": 100, "checkpoint_every": 20}}
    a, b = cfg.validate(base, dry_run=False), cfg.validate(with_ckpt, dry_run=False)
    assert a.checkpoint_every is None and b.checkpoint_every == 20
    assert a.point_key(a.points[0]) == b.point_key(b.points[0])  # finished trials stay done
    bad = {**base, "budget": {"episodes": 100, "checkpoint_every": 0}}
    with pytest.raises(cfg.ConfigError, match="'budget.checkpoint_every': value 0"):
        cfg.validate(bad, "x.yaml", dry_run=False)
    swept = {**base, "sweep": {"budget.checkpoint_every": [10, 20]}}
    with pytest.raises(cfg.ConfigError, match="sweep.budget.checkpoint_every"):
        cfg.validate(swept, "x.yaml", dry_run=False)


def test_trial_checkpoints_keep_one_file_and_survive_a_torn_one(tmp_path):
    uri = tracking.default_tracking_uri(tmp_path)
    client = MlflowClient(uri)
    exp = client.create_experiment("ckpt", artifact_location=(tmp_path / "art").as_uri())
    run_id = client.create_run(exp).info.run_id
    store = TrialCheckpoints(uri, run_id, every=10)
    assert store.load() is None  # no checkpoint yet: start from the beginning
    store.save({"done": 10, "x": np.arange(3)})
    store.save({"done": 20, "x": np.arange(4)})
    names = [a.path for a in client.list_artifacts(run_id)]
    assert names == ["checkpoint-00000020.pkl.gz"]  # the older one is gone
    np.testing.assert_array_equal(store.load()["x"], np.arange(4))
    artifact = tmp_path / "art" / run_id / "artifacts" / names[0]
    artifact.write_bytes(artifact.read_bytes()[:20])  # torn
    assert store.load() is None  # unreadable: start over, do not fail the trial
    discard(client, run_id)
    assert client.list_artifacts(run_id) == []


# -- a real kill ------------------------------------------------------------------------


def checkpointed_episode(tmp_path) -> int:
    """The episode of the latest checkpoint of any trial, read-only from SQLite (0: none)."""
    db = tmp_path / "mlflow.db"
    if not db.exists():
        return 0
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5) as con:
            rows = con.execute(
                "SELECT value FROM tags WHERE key = 'vip.checkpoint_episode'"
            ).fetchall()
    except sqlite3.OperationalError:  # schema not created yet, or locked
        return 0
    return max((int(v) for (v,) in rows), default=0)


def test_killed_driver_resumes_the_trial_from_its_checkpoint(ray_cluster, tmp_path):
    data = {
        "name": "ckpt-kill",
        "seed": 11,
        "trials": 1,
        "plant": {"name": "cannon"},
        "learner": {"name": "vip-i", "hyper": {"n_act": 5, "P_z": 10, "N": 300}},
        "budget": {"episodes": 60, "checkpoint_every": 20},
        "evaluation": {"every": 20, "n_eval": 5},
    }
    path = tmp_path / "ckpt-kill.yaml"
    path.write_text(yaml.safe_dump(data))
    config = cfg.load(path)
    assert config.checkpoint_every == 20
    no_ckpt = {**data, "budget": {"episodes": 60}}
    assert config.point_key(config.points[0]) == cfg.validate(no_ckpt).point_key(
        config.points[0]
    )  # the new key leaves the sweep point (and so resume) alone

    proc = start(path, tmp_path, ray_cluster.address)
    try:
        wait_until(lambda: checkpointed_episode(tmp_path) >= 20, 120, "a checkpoint", proc)
    finally:
        proc.kill()  # SIGKILL: the driver writes nothing more
        proc.communicate(timeout=60)
    killed_at = checkpointed_episode(tmp_path)
    assert count_finished(tmp_path) == 0 and 20 <= killed_at < 60
    status = CliRunner().invoke(cli, ["status", "--store", str(tmp_path)])
    assert status.exit_code == 0, status.output
    lines = [x for x in status.output.splitlines() if x.startswith("  unfinished ")]
    assert len(lines) == 1 and lines[0].endswith(
        f"#0: checkpoint at {killed_at} of 60 episodes (resumes there)"
    ), status.output  # what the next run resumes, before it is run

    # the resuming run is of the config without checkpoint_every: the dead trial's
    # checkpoint is still resumed, not deleted (sweep.point_runs._resumable, sweep.runner)
    path_no_ckpt = tmp_path / "no-ckpt" / "ckpt-kill.yaml"
    path_no_ckpt.parent.mkdir()
    path_no_ckpt.write_text(yaml.safe_dump(no_ckpt))
    proc = start(path_no_ckpt, tmp_path, ray_cluster.address)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err[-3000:]
    (run,) = trial_runs(tmp_path, config.name)
    assert run.info.status == "FINISHED"
    resumed_at = int(run.data.tags["vip.resumed_at"])
    print(f"checkpoint at {killed_at} when killed; resumed at {resumed_at} of 60")
    assert resumed_at >= killed_at  # the killed trial's work was not done again
    # ... and wrote no checkpoint after it (the config has none)
    assert run.data.tags["vip.checkpoint_episode"] == str(resumed_at)
    # its CPU is of the resumed process only, and the report's CPU column says so
    from sweep.report_data import StoreReader
    from sweep.report_robots import cpu_text

    (point,) = StoreReader(tmp_path).experiment(config.name).points
    assert point.resumed == 1 and "1 resumed: CPU since the last resume only" in cpu_text([point])
    assert "vip.checkpoint" not in run.data.tags  # a finished trial drops its checkpoint
    client = MlflowClient(tracking.default_tracking_uri(tmp_path))
    assert not [a for a in client.list_artifacts(run.info.run_id) if "checkpoint" in a.path]

    stored = tracking.load_result(client, run)["curve"]
    reference = run_trial({**config.points[0].spec(), "actors": 0}, trial_seeds(11, 0))["curve"]
    stored.pop("seconds"), reference.pop("seconds")
    assert stored == reference  # bitwise: JSON floats round-trip exactly


@pytest.mark.parametrize(
    "option",
    [
        {"situations_per_batch": 1},
        {"ramp_from": 0.5, "ramp_episodes": 40},  # the snapshot in the middle of the ramp
        {"hide_context": True},
    ],
    ids=["one situation a batch", "ramp", "context hidden"],
)
def test_a_run_option_resumes_bitwise_and_is_part_of_the_run(option):
    """One situation a batch, the ramp, the hidden context: each changes the run, a snapshot
    resumes it bitwise, and a run without the option refuses that snapshot, naming it."""
    run = {**RUN, **option}
    reference = vip.run_experiment(make("rwr"), plants.make("cannon"), **run)
    assert curve_data(reference) != curve_data(
        vip.run_experiment(make("rwr"), plants.make("cannon"), **RUN)
    )
    saved = []

    def checkpoint(state):
        saved.append(pickle.dumps(state))  # serialised at once: the learner moves on

    vip.run_experiment(
        make("rwr"), plants.make("cannon"), checkpoint_every=20, checkpoint=checkpoint, **run
    )
    state = pickle.loads(saved[0])  # taken at 20 of 60 episodes
    resumed = vip.run_experiment(state["learner"], plants.make("cannon"), resume=state, **run)
    assert curve_data(resumed) == curve_data(reference)
    state = pickle.loads(saved[0])
    with pytest.raises(ValueError, match=next(iter(option))):
        vip.run_experiment(state["learner"], plants.make("cannon"), resume=state, **RUN)
