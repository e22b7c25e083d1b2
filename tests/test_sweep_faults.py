"""Faults with real kills: a Ray worker SIGKILLed in the middle of a trial, and the driver
interrupted (SIGINT) and killed (SIGKILL) in the middle of a sweep, then resumed."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import time

import yaml
from mlflow.tracking import MlflowClient

from sweep import config as cfg
from sweep import tracking
from sweep.trial import run_trial, trial_seeds
from tests.conftest import VENV_BIN, sweep_env, trial_workers


def slow_config(tmp_path, name, trials):
    """VIP-I trials of a few seconds each (about 6 s: 45 policies, one an episode): long
    enough to be killed in the middle. They were 90 episodes (14 s) until 2026-12-21; the
    kill tests were the suite's slowest."""
    data = {
        "name": name,
        "seed": 11,
        "trials": trials,
        "plant": {"name": "cannon"},
        "learner": {"name": "vip-i", "hyper": {"n_act": 5, "P_z": 10, "N": 300}},
        "budget": {"episodes": 45},
        "evaluation": {"every": 15, "n_eval": 5},
        "metric": "distance",
    }
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return cfg.load(path), path


def start(path, tmp_path, address):
    return subprocess.Popen(
        [str(VENV_BIN / "vip-sweep"), "run", str(path), "--ray-address", address, "--no-progress"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=sweep_env(),
    )


def trial_runs(tmp_path, name):
    client = MlflowClient(tracking.default_tracking_uri(tmp_path))
    try:
        exp = client.get_experiment_by_name(name)
    except Exception:  # noqa: BLE001 - the store may not exist yet
        return []
    if exp is None:
        return []
    return tracking.search(client, [exp.experiment_id], "tags.`vip.role` = 'trial'")


def count_finished(tmp_path) -> int:
    """FINISHED trial runs, read-only straight from SQLite: an MlflowClient here could race
    the driver's creation of the schema."""
    db = tmp_path / "mlflow.db"
    if not db.exists():
        return 0
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5) as con:
            (n,) = con.execute(
                "SELECT count(*) FROM runs r JOIN tags t ON r.run_uuid = t.run_uuid "
                "WHERE t.key = 'vip.role' AND t.value = 'trial' AND r.status = 'FINISHED' "
                "AND r.lifecycle_stage = 'active'"
            ).fetchone()
    except sqlite3.OperationalError:  # schema not created yet, or locked
        return 0
    return n


def wait_until(predicate, timeout, what, proc):
    """Poll ``predicate``; fail at once (with its stderr) if ``proc`` ends first."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        value = predicate()
        if value:
            return value
        if proc.poll() is not None:
            raise AssertionError(f"vip-sweep exited {proc.returncode} before {what}: "
                                 f"{proc.stderr.read()[-3000:]}")  # fmt: skip
        time.sleep(0.2)
    proc.kill()
    raise AssertionError(f"timed out waiting for {what}: {proc.communicate()[1][-3000:]}")


def check_complete(tmp_path, config, check_indices):
    runs = trial_runs(tmp_path, config.name)
    keys = [r.data.tags["vip.trial_key"] for r in runs]
    assert len(keys) == config.trials and len(set(keys)) == config.trials, keys
    assert all(r.info.status == "FINISHED" for r in runs)
    client = MlflowClient(tracking.default_tracking_uri(tmp_path))
    point = config.points[0]
    for run in runs:
        index = int(run.data.tags["vip.trial"])
        if index in check_indices:
            stored = tracking.load_result(client, run)["curve"]
            spec = {**point.spec(), "actors": 0}
            reference = run_trial(spec, trial_seeds(config.seed, index))["curve"]
            assert stored["cost"] == reference["cost"], f"trial {index} differs"


def test_killed_worker_is_retried_and_the_sweep_finishes(ray_cluster, tmp_path):
    config, path = slow_config(tmp_path, "worker-kill", trials=3)
    proc = start(path, tmp_path, ray_cluster.address)
    try:
        pids = wait_until(lambda: trial_workers(ray_cluster.temp_dir), 120, "a running trial", proc)
        time.sleep(0.5)
        victim = pids[0]
        os.kill(victim, signal.SIGKILL)
        out, err = proc.communicate(timeout=240)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err[-3000:]
    assert not os.path.exists(f"/proc/{victim}")
    check_complete(tmp_path, config, check_indices=range(config.trials))


def test_interrupted_and_killed_driver_resumes_without_duplicates(ray_cluster, tmp_path):
    config, path = slow_config(tmp_path, "driver-kill", trials=6)

    # 1. Ctrl-C: the driver cancels its trials, says how to resume, exits 130
    proc = start(path, tmp_path, ray_cluster.address)
    wait_until(lambda: count_finished(tmp_path) >= 1, 180, "a finished trial", proc)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err[-3000:]
    assert "run the same command again to resume" in err
    a = count_finished(tmp_path)
    assert 1 <= a < config.trials

    # 2. SIGKILL: nothing to clean up, no chance to write anything more
    proc = start(path, tmp_path, ray_cluster.address)
    wait_until(lambda: count_finished(tmp_path) >= a + 1, 180, "one more finished trial", proc)
    proc.kill()
    proc.communicate(timeout=60)
    b = count_finished(tmp_path)
    assert a < b < config.trials, (a, b)

    # 3. the same command again runs only what did not finish
    proc = start(path, tmp_path, ray_cluster.address)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err[-3000:]
    assert f"{b} already finished in MLflow, running {config.trials - b}" in err
    check_complete(tmp_path, config, check_indices={0, config.trials - 1})
    client = MlflowClient(tracking.default_tracking_uri(tmp_path))
    exp = client.get_experiment_by_name(config.name)
    (parent,) = tracking.search(client, [exp.experiment_id], "tags.`vip.role` = 'point'")
    assert parent.info.status == "FINISHED"
    assert parent.data.metrics["trials_finished"] == config.trials
    assert len(client.get_metric_history(parent.info.run_id, "cost_median")) == 4
