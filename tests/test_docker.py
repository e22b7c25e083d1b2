"""The Docker deployment, run for real: ``docker/compose.yaml`` with ``docker/compose.host.yaml``.

An MLflow server, a Ray head, two Ray worker containers and the sweep container, on a real
``dockerd``; the smoke sweep runs to the end, and the host reads the result through the server.
Also a worker container killed mid-sweep, and a file store written in a container opened on
the host (``vip-sweep relocate``).

Needs a running engine with the image loaded: ``.ci/docker`` (``make docker-test``) builds the
image, starts ``dockerd`` with ../shared/tools/docker-engine and runs this module with
``VIP_DOCKER_TEST=1``; the plain suite skips it (an image build and three deployments take
about ten minutes on 2 cores, see the README's Docker section).
"""

from __future__ import annotations

import json
import os
import re
import secrets
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
VENV_BIN = Path(sys.executable).parent
IMAGE = os.environ.get("VIP_IMAGE", "vip:latest")
PROJECT = "vip-test"
CONFIG = "configs/cannon_fig3_smoke.yaml"  # 5 points x 2 trials, about a minute on 4 CPUs
N_TRIALS = 10
SERVER = "http://127.0.0.1:5000"
HOST_PORTS = (5000, 6379, 10001)  # MLflow, Ray GCS, Ray client: the host's own (host network)
UP_TIMEOUT_S = 600
SWEEP_TIMEOUT_S = 900

pytestmark = [
    pytest.mark.docker,
    pytest.mark.skipif(
        os.environ.get("VIP_DOCKER_TEST") != "1",
        reason="the Docker deployment test runs by .ci/docker (make docker-test)",
    ),
]


def run(*args, check=True, timeout=UP_TIMEOUT_S, env=None) -> subprocess.CompletedProcess:
    out = subprocess.run(
        list(args), capture_output=True, text=True, timeout=timeout, env=env, cwd=ROOT
    )
    if check and out.returncode != 0:
        raise AssertionError(
            f"{' '.join(args)} exited {out.returncode}:\n{out.stdout[-3000:]}\n{out.stderr[-3000:]}"
        )
    return out


class Stack:
    """``docker compose -p vip-test -f compose.yaml -f compose.host.yaml`` with its own
    token and results folder (owned by uid 1000, the image's user, as a user's would be)."""

    def __init__(self, results: Path):
        results.mkdir(parents=True, exist_ok=True)
        os.chown(results, 1000, 1000)
        self.results = results
        self.env = {
            **os.environ,
            "RAY_AUTH_TOKEN": secrets.token_hex(32),
            "VIP_RESULTS": str(results),
            "VIP_IMAGE": IMAGE,
            "VIP_UID": "1000",
            "VIP_GID": "1000",
            "SWEEP_CONFIG": CONFIG,
        }

    def compose(self, *args, **kw):
        files = ("-f", "docker/compose.yaml", "-f", "docker/compose.host.yaml")
        return run("docker", "compose", "-p", PROJECT, *files, *args, env=self.env, **kw)

    def containers(self, all_=True) -> list[str]:
        flags = ["-a"] if all_ else []
        out = run("docker", "ps", *flags, "--filter", f"label=com.docker.compose.project={PROJECT}",
                  "--format", "{{.Names}}")  # fmt: skip
        return sorted(out.stdout.split())

    def down(self):
        self.compose("down", "-v", "--timeout", "10")


def node_id(container: str, wait_s: float = 0.0) -> str:
    """The Ray node of a container: its raylet's ``--node_id`` (``docker top`` runs ps on the
    host, so the image needs no tools for it)."""
    deadline = time.monotonic() + wait_s
    while True:
        out = run("docker", "top", container, "-eo", "pid,args", check=False).stdout
        for word in out.split():
            if word.startswith("--node_id="):
                return word.split("=", 1)[1]
        if time.monotonic() > deadline:
            raise AssertionError(f"no raylet in container {container}:\n{out[:2000]}")
        time.sleep(0.5)


def running_trials(container: str) -> int:
    out = run("docker", "top", container, "-eo", "pid,args", check=False).stdout
    return sum("ray::run_trial" in line for line in out.splitlines())


def image_commit() -> str:
    out = run("docker", "image", "inspect", IMAGE, "--format", "{{json .Config.Labels}}")
    return json.loads(out.stdout)["org.opencontainers.image.revision"]


def ports_free():
    for port in HOST_PORTS:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                pytest.fail(f"port {port} of 127.0.0.1 is in use; the host-network stack needs it")


@pytest.fixture
def stack(tmp_path):
    ports_free()
    stack = Stack(tmp_path / "results")
    stack.down()  # a stack left by an interrupted run
    yield stack
    stack.down()
    left = stack.containers()
    assert left == [], f"docker compose down -v left containers: {left}"
    volumes = run("docker", "volume", "ls", "-q", "--filter", f"name={PROJECT}").stdout.split()
    assert volumes == [], f"docker compose down -v left volumes: {volumes}"


def trial_runs(client):
    exp = client.get_experiment_by_name("fig3-cannon-smoke")
    assert exp is not None, "the sweep created no experiment in the server"
    from sweep import tracking

    return exp, tracking.search(client, [exp.experiment_id], "tags.`vip.role` = 'trial'")


def wait_sweep(stack) -> str:
    """Block until the sweep container ends; its exit code must be 0; returns its log."""
    out = stack.compose("wait", "sweep", check=False, timeout=SWEEP_TIMEOUT_S)
    logs = stack.compose("logs", "--no-color", "sweep", check=False).stdout
    code = re.search(r"exited with status code (\d+)", out.stdout)  # compose 2.40's words
    assert out.returncode == 0 and (code is None or code.group(1) == "0"), (
        f"the sweep container exited {out.stdout.strip()!r}:\n{logs[-4000:]}\n{out.stderr}"
    )
    return logs


def test_sweep_runs_on_the_worker_containers(stack):
    from mlflow.tracking import MlflowClient

    t0 = time.monotonic()
    stack.compose("up", "-d")
    up_s = time.monotonic() - t0
    workers = [f"{PROJECT}-ray-worker-1", f"{PROJECT}-ray-worker-2"]
    assert set(workers) <= set(stack.containers(all_=False)), stack.containers()
    worker_nodes = {node_id(c): c for c in workers}
    others = {node_id(f"{PROJECT}-ray-head-1"), node_id(f"{PROJECT}-sweep-1", wait_s=120)}
    logs = wait_sweep(stack)
    print(f"up -d {up_s:.0f} s, sweep {time.monotonic() - t0 - up_s:.0f} s")
    for label in ("VIP-I", "VIP-M", "CRKR", "C-REPS", "C-CMA-ES"):  # the final table
        assert re.search(rf"\b{label}\s+2/2\s", logs), logs[-2000:]

    client = MlflowClient(SERVER)
    exp, trials = trial_runs(client)
    assert len(trials) == N_TRIALS, [t.data.tags.get("vip.trial_key") for t in trials]
    assert {t.info.status for t in trials} == {"FINISHED"}
    nodes = [t.data.tags["vip.node_id"] for t in trials]
    assert not set(nodes) & others, "a trial ran on the Ray head or the driver's node"
    assert set(nodes) == set(worker_nodes), (
        f"trials ran on {sorted(set(nodes))}, the workers are {worker_nodes}"
    )
    commit = image_commit()
    assert len(commit) == 40, commit
    assert {t.data.tags["vip.git_commit"] for t in trials} == {commit}

    # the parents' artifacts, downloaded through the server (mlflow-artifacts:, not a path
    # inside the mlflow container)
    from sweep import tracking

    points = tracking.search(client, [exp.experiment_id], "tags.`vip.role` = 'point'")
    assert len(points) == 5
    with tempfile.TemporaryDirectory() as tmp:
        for point in points:
            assert point.info.artifact_uri.startswith("mlflow-artifacts:/"), point.info.artifact_uri
            png = Path(client.download_artifacts(point.info.run_id, "learning_curve.png", tmp))
            assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
            png.unlink()
            config = Path(client.download_artifacts(point.info.run_id, "config.yaml", tmp))
            assert yaml.safe_load(config.read_text())["name"] == "fig3-cannon-smoke"
            config.unlink()
    # outputs/ in the bind-mounted folder, written as the folder's owner
    outputs = sorted(p.name for p in (stack.results / "outputs").iterdir())
    assert outputs == ["fig3-cannon-smoke.csv", "fig3-cannon-smoke.png"], outputs
    assert {(stack.results / "outputs" / n).stat().st_uid for n in outputs} == {1000}


def test_killed_worker_container_every_trial_once(stack):
    from mlflow.tracking import MlflowClient

    stack.compose("up", "-d")
    victim, survivor = f"{PROJECT}-ray-worker-1", f"{PROJECT}-ray-worker-2"
    survivor_node = node_id(survivor)
    deadline = time.monotonic() + 300
    while running_trials(victim) == 0:  # kill it while it runs trials
        assert time.monotonic() < deadline, "no trial started on the first worker in 300 s"
        time.sleep(0.5)
    busy = running_trials(victim)
    run("docker", "kill", victim)
    killed_at = time.monotonic()
    state = json.loads(run("docker", "inspect", victim, "--format", "{{json .State}}").stdout)
    assert not state["Running"] and state["ExitCode"] == 137, state
    wait_sweep(stack)

    client = MlflowClient(SERVER)
    _, trials = trial_runs(client)
    keys = sorted(t.data.tags["vip.trial_key"] for t in trials)
    assert len(keys) == N_TRIALS and len(set(keys)) == N_TRIALS, (
        f"expected each of {N_TRIALS} trials exactly once, got {keys}"
    )
    assert {t.info.status for t in trials} == {"FINISHED"}
    on_survivor = sum(t.data.tags["vip.node_id"] == survivor_node for t in trials)
    print(
        f"killed {victim} running {busy} trials; the sweep ended {time.monotonic() - killed_at:.0f}"
        f" s later, {on_survivor} of {N_TRIALS} trials on {survivor}"
    )
    # the trials the victim was running when it died were rerun on the survivor
    assert on_survivor >= busy, (on_survivor, busy)


def test_results_folder_must_exist(tmp_path):
    """Docker would create a missing bind-mount source owned by root, which the sweep (the
    host user) could not write: compose.yaml refuses instead."""
    missing = tmp_path / "no-such-folder"
    stack = Stack(tmp_path / "unused")
    stack.env["VIP_RESULTS"] = str(missing)
    try:
        # (compose 2.40.3 exits 0 here all the same; the container is never started)
        out = stack.compose("up", "--no-deps", "-d", "sweep", check=False)
        assert "bind source path does not exist" in out.stderr, out.stderr
        assert not missing.exists()
        assert stack.containers(all_=False) == []
    finally:
        stack.down()


def test_file_store_from_a_container_opens_on_the_host(tmp_path):
    """A store written at /results in a container opens on the host, artifacts included,
    after ``vip-sweep relocate`` (its artifact URIs were file:///results/...)."""
    from mlflow.exceptions import MlflowException
    from mlflow.tracking import MlflowClient

    from sweep import tracking

    results = tmp_path / "results"
    results.mkdir()
    os.chown(results, 1000, 1000)
    sweep = ["run", CONFIG, "--set", "trials=1", "--set", "budget.episodes=20",
             "--set", "evaluation.every=10", "--workers", "1", "--no-progress"]  # fmt: skip
    run("docker", "run", "--rm", "--network", "host", "--shm-size=1g",
        "-v", f"{results}:/results", IMAGE, *sweep, timeout=SWEEP_TIMEOUT_S)  # fmt: skip
    uri = tracking.default_tracking_uri(results)
    client = MlflowClient(uri)
    exp = client.get_experiment_by_name("fig3-cannon-smoke")
    point = tracking.search(client, [exp.experiment_id], "tags.`vip.role` = 'point'")[0]
    assert point.info.artifact_uri.startswith("file:///results/"), point.info.artifact_uri
    with pytest.raises(MlflowException, match="learning_curve.png"):  # no /results on the host
        client.download_artifacts(point.info.run_id, "learning_curve.png", str(tmp_path))

    out = run(str(VENV_BIN / "vip-sweep"), "relocate", "--store", str(results))
    changed = re.match(r"(\d+) artifact URIs now under", out.stdout)
    assert changed and int(changed.group(1)) >= 3, out.stdout  # experiment, point, trial
    client = MlflowClient(uri)
    point = client.get_run(point.info.run_id)
    assert point.info.artifact_uri.startswith((results / "mlruns").as_uri()), (
        point.info.artifact_uri
    )
    png = Path(client.download_artifacts(point.info.run_id, "learning_curve.png", str(tmp_path)))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    trial = tracking.search(client, [exp.experiment_id], "tags.`vip.role` = 'trial'")[0]
    curve = json.loads(Path(client.download_artifacts(trial.info.run_id, "curve.json")).read_text())
    assert curve["curve"]["episodes"][-1] == 20
    assert trial.data.tags["vip.git_commit"] == image_commit()
