"""Two drivers of one config on one store at once (issue 10, item 3): every trial finishes
exactly once, on SQLite and on a real ``mlflow server``; a dead claimant's lease expires and
its trial is taken over."""

from __future__ import annotations

import re
import subprocess
import time

import pytest
import yaml
from mlflow.entities import ViewType
from mlflow.tracking import MlflowClient

from sweep import config as cfg
from sweep import leases, tracking
from sweep.point_runs import ensure_parent
from sweep.runner import run_sweep
from sweep.trial import run_trial, trial_seeds
from tests.conftest import VENV_BIN, MlflowServer, sweep_env


def two_point_config(tmp_path, name, trials=3):
    """2 points x 3 trials of VIP-I, about 3 s each (20 policies): long enough to overlap."""
    data = {
        "name": name,
        "seed": 5,
        "trials": trials,
        "plant": {"name": "cannon"},
        "learner": {"name": "vip-i", "hyper": {"n_act": 5, "P_z": 10, "N": 300}},
        "sweep": {"n_act": [3, 5]},
        "budget": {"episodes": 40, "batch_size": 2},
        "evaluation": {"every": 20, "n_eval": 5},
        "metric": "distance",
    }
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return cfg.load(path), path


def start_driver(path, cwd, address, *store_args):
    return subprocess.Popen(
        [str(VENV_BIN / "vip-sweep"), "run", str(path), "--ray-address", address,
         "--workers", "1", "--no-progress", *store_args],
        cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=sweep_env(),
    )  # fmt: skip


def check_exactly_once(uri, config, outs):
    client = MlflowClient(uri)
    exp = client.get_experiment_by_name(config.name)
    children = tracking.search(client, [exp.experiment_id], "tags.`vip.role` = 'trial'")
    keys = sorted(c.data.tags["vip.trial_key"] for c in children)
    expected = sorted(
        tracking.trial_key(config, p, i) for p in config.points for i in range(config.trials)
    )
    assert keys == expected, keys  # each trial once, none twice, none missing
    assert all(c.info.status == "FINISHED" for c in children)
    parents = tracking.search(client, [exp.experiment_id], "tags.`vip.role` = 'point'")
    assert len(parents) == len(config.points)
    for parent in parents:
        assert parent.info.status == "FINISHED"
        assert parent.data.metrics["trials_finished"] == config.trials
        # aggregated once: one value per evaluation, not two
        assert len(client.get_metric_history(parent.info.run_id, "cost_median")) == 3
    ids = {p.info.run_id for p in parents}
    assert {c.data.tags["mlflow.parentRunId"] for c in children} <= ids
    # both drivers worked, and together ran each trial once
    ran = [int(re.search(r"trials: (\d+) run here", err).group(1)) for _, err in outs]
    assert sum(ran) == len(expected) and min(ran) >= 1, ran
    for out, _ in outs:  # both tables list every trial of both points
        assert out.count(f"{config.trials}/{config.trials}") == len(config.points), out
    # the same curves as one driver alone (bitwise): trial 0 of the first point
    point = config.points[0]
    (run,) = [c for c in children if c.data.tags["vip.trial_key"].endswith("-0000")
              and c.data.tags["vip.point_key"] == config.point_key(point)]  # fmt: skip
    reference = run_trial({**point.spec(), "actors": 0}, trial_seeds(config.seed, 0))["curve"]
    assert tracking.load_result(client, run)["curve"]["cost"] == reference["cost"]
    withdrawn = tracking.search(
        client, [exp.experiment_id], "tags.`vip.lease` = 'claiming'", view=ViewType.DELETED_ONLY
    )
    print(f"{len(withdrawn)} claims withdrawn after a race; trials run per driver: {ran}")


def run_two(path, cwd, address, *store_args):
    a = start_driver(path, cwd, address, *store_args)
    b = start_driver(path, cwd, address, *store_args)
    outs = []
    for proc in (a, b):
        try:
            out, err = proc.communicate(timeout=400)
        finally:
            if proc.poll() is None:
                proc.kill()
        assert proc.returncode == 0, err[-3000:]
        outs.append((out, err))
    return outs


def test_two_drivers_on_one_sqlite_store_run_each_trial_once(ray_cluster, tmp_path):
    config, path = two_point_config(tmp_path, "two-drivers")
    outs = run_two(path, tmp_path, ray_cluster.address)
    check_exactly_once(tracking.default_tracking_uri(tmp_path), config, outs)


def test_two_drivers_on_one_mlflow_server_run_each_trial_once(ray_cluster, tmp_path):
    server = MlflowServer(tmp_path)
    try:
        server.wait()
        config, path = two_point_config(tmp_path, "two-drivers-server")
        outs = run_two(path, tmp_path, ray_cluster.address, "--tracking-uri", server.uri)
        check_exactly_once(server.uri, config, outs)
        assert not (tmp_path / "mlflow.db").exists()
    finally:
        server.stop()


def test_a_dead_claimants_lease_expires_and_its_trial_is_taken_over(
    ray_client, tmp_path, monkeypatch
):
    """A trial held by a driver on another host that stops beating: this driver waits for
    the lease to expire (VIP_LEASE_S), deletes the dead claim and runs the trial."""
    monkeypatch.setenv("VIP_LEASE_S", "4")
    config, _ = two_point_config(tmp_path, "stale", trials=1)
    uri = tracking.default_tracking_uri(tmp_path)
    client = MlflowClient(uri)
    exp_id = tracking.experiment_id(client, config.name, artifact_root=tmp_path / "mlruns")
    point = config.points[0]
    dead = "elsewhere.example/4242/1/deadbeef"  # another host: only the heartbeat tells
    parent_id = ensure_parent(client, exp_id, config, point, dead)
    beat = time.time()
    stale = tracking.create_trial_run(
        client, exp_id, parent_id, config, point, 0,
        {leases.LEASE: "held", leases.OWNER: dead, leases.HEARTBEAT: repr(beat)},
    )  # fmt: skip
    messages = []
    report = run_sweep(
        config,
        tracking_uri=uri,
        artifact_root=tmp_path / "mlruns",
        output_dir=tmp_path / "outputs",
        store_dir=tmp_path,
        echo=messages.append,
        show_progress=False,
    )
    assert any("is run by elsewhere.example/4242" in m for m in messages), messages
    assert (report.ran, report.failed) == (2, 0)
    assert client.get_run(stale).info.lifecycle_stage == "deleted"
    children = tracking.search(client, [exp_id], "tags.`vip.role` = 'trial'")
    assert sorted(c.data.tags["vip.trial_key"] for c in children) == sorted(
        tracking.trial_key(config, p, 0) for p in config.points
    )
    assert all(c.info.status == "FINISHED" for c in children)
    (taken,) = [c for c in children if c.data.tags["vip.trial_key"].endswith("-0000")
                and c.data.tags["vip.point_key"] == config.point_key(point)]  # fmt: skip
    assert taken.info.start_time >= (beat + 4) * 1000  # claimed once the lease had expired


def test_a_live_claim_is_not_taken_and_a_lost_race_withdraws(tmp_path):
    """The protocol itself on a real store: a held lease stops a second claimant; two
    claimants that see each other both withdraw, and the next attempt settles."""
    client = MlflowClient(tracking.default_tracking_uri(tmp_path))
    exp_id = client.create_experiment("protocol")

    def current():
        return tracking.search(client, [exp_id], "tags.`k` = 'x'")

    def create(tags):
        return client.create_run(exp_id, tags={"k": "x", **tags}).info.run_id

    first = leases.claim(client, current, create, "a")
    assert first.run_id is not None and first.holder is None
    second = leases.claim(client, current, create, "b")
    assert second.run_id is None and second.holder.info.run_id == first.run_id
    assert len(current()) == 1  # the loser left no run behind
    # a rival that is still claiming: we wait for it to settle (and give up after `timeout`)
    client.set_tag(first.run_id, leases.LEASE, "claiming")
    with pytest.raises(RuntimeError, match="no claim settled"):
        leases.claim(client, current, create, "b", timeout=1)
    assert [r.info.run_id for r in current()] == [first.run_id]
    # its owner died (lease expired): the next claimant takes over
    client.set_tag(first.run_id, leases.HEARTBEAT, "0")
    third = leases.claim(client, current, create, "c")
    assert third.run_id not in (None, first.run_id)
    assert [r.info.run_id for r in third.stale] == [first.run_id]
