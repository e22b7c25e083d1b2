"""Fixtures for the sweep tests: a real Ray head (2 CPUs) shared by the session, and helpers
to start and stop Ray nodes and an ``mlflow server`` on free ports of 127.0.0.1.

Every process these fixtures start is stopped by its own id or by the id of the process
group it leads (never ``ray stop``, which would stop every Ray on the machine), and the
session ends with a check that no descendant of pytest is left (:func:`no_leftover_processes`).
"""

from __future__ import annotations

import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from sweep import procs

ROOT = Path(__file__).resolve().parent.parent
VENV_BIN = Path(sys.executable).parent
LEAK_GRACE_S = 10.0


@pytest.fixture(scope="session", autouse=True)
def no_leftover_processes():
    """Fail the session, naming them, if processes started by the tests outlive it.

    pytest becomes a child subreaper first, so an orphan (an ``mlflow ui`` whose parent
    died, a Ray agent whose raylet died) is re-parented to pytest, not to init, and stays
    in its process tree. Being autouse and session-scoped, this fixture is set up first and
    torn down last, after ``ray_cluster`` and every other fixture. Local Rays of the tests
    keep their sessions in a temp root of their own (``VIP_RAY_TMPDIR``), not the user's.
    """
    procs.become_subreaper()
    # a shell starts a background job (`pytest &`, nohup) with SIGINT ignored, and children
    # inherit that: the tests that press Ctrl-C on vip-sweep need it at its default
    if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    ray_tmp = tempfile.mkdtemp(prefix="vipray-", dir="/tmp")
    os.environ["VIP_RAY_TMPDIR"] = ray_tmp
    # Ray 2.61 clusters use token auth: `ray start` refuses to run without a token, and only
    # `ray.init` makes one (in ~/.ray/auth_token). On a fresh machine the session's head
    # (`ray_cluster`) came first and failed, with every test on it (2026-12-21). One token for
    # the session, in the environment every Ray process and vip-sweep of the tests inherits.
    if not (os.environ.get("RAY_AUTH_TOKEN") or os.environ.get("RAY_AUTH_TOKEN_PATH")):
        os.environ["RAY_AUTH_TOKEN"] = secrets.token_hex(32)
    yield
    ray = sys.modules.get("ray")  # not imported by this session: nothing to shut down
    if ray is not None and ray.is_initialized():
        ray.shutdown()
    me = os.getpid()
    survivors = procs.wait_gone(lambda: procs.descendants(me), LEAK_GRACE_S)
    names = procs.describe(survivors)
    if survivors:
        procs.kill_pids(survivors, grace=2.0)
    procs.reap_zombies()
    shutil.rmtree(ray_tmp, ignore_errors=True)
    if names:
        pytest.fail(
            f"the test run left {len(names)} processes behind (killed now):\n" + "\n".join(names)
        )


_HANDED_OUT: set[int] = set()  # ports given to a process that may not have bound them yet


def free_ports(n: int) -> list[int]:
    """``n`` distinct free ports of 127.0.0.1, none handed out before in this session.

    The sockets are held open together while the ports are chosen: one after the other,
    a released port can come back at once, and Ray refused to start when two of its
    components were given the same one (a CI failure of 2026-12-17)."""
    held, ports = [], []
    try:
        while len(ports) < n:
            s = socket.socket()
            held.append(s)
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
            if port not in _HANDED_OUT:
                ports.append(port)
                _HANDED_OUT.add(port)
    finally:
        for s in held:
            s.close()
    return ports


def free_port() -> int:
    return free_ports(1)[0]


def ray_agent_ports() -> list[str]:
    """The node's agent and metrics ports, distinct (``ray start`` flags)."""
    names = (
        "dashboard-agent-listen",
        "dashboard-agent-grpc",
        "runtime-env-agent",
        "metrics-export",
    )
    return [
        f"--{name}-port={port}" for name, port in zip(names, free_ports(len(names)), strict=True)
    ]


def sweep_env(**extra) -> dict:
    """Environment for ``vip-sweep`` / ``ray`` subprocesses: repo importable, quiet Ray."""
    env = dict(os.environ)
    env.pop("RAY_ADDRESS", None)
    env.pop("MLFLOW_TRACKING_URI", None)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env["RAY_USAGE_STATS_ENABLED"] = "0"
    env["MPLBACKEND"] = "Agg"
    env.update(extra)
    return env


def pids_matching(text: str) -> list[int]:
    """Processes whose command line contains ``text`` (e.g. our Ray temp dir)."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if text in cmdline:
            out.append(int(entry.name))
    return out


def children_of(pids: set[int]) -> list[int]:
    """Direct children of ``pids`` (Ray workers are children of their raylet)."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid in pids:
            out.append(int(entry.name))
    return out


def trial_workers(temp_dir: str) -> list[int]:
    """Ray workers of *our* cluster (children of a raylet under ``temp_dir``) that are
    running a trial right now (Ray titles them ``ray::run_trial_task``)."""
    raylets = {p for p in pids_matching(temp_dir) if _cmdline(p).find("raylet") >= 0}
    return [p for p in children_of(raylets) if _cmdline(p).startswith("ray::run_trial_task")]


def _cmdline(pid: int) -> str:
    try:
        return (
            Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        )
    except OSError:
        return ""


class RayNode:
    """One ``ray start --block`` process; ``stop()`` ends it and what it started."""

    def __init__(self, args: list[str], temp_dir: str, log: Path):
        self.temp_dir = temp_dir
        self.log = open(log, "w")  # noqa: SIM115 - closed in stop()
        self.proc = subprocess.Popen(
            [str(VENV_BIN / "ray"), "start", "--block", "--disable-usage-stats", *args],
            stdout=self.log,
            stderr=subprocess.STDOUT,
            env=sweep_env(),
            cwd=ROOT,
            start_new_session=True,
        )

    def stop(self) -> None:
        """SIGTERM to ``ray start --block`` (it stops its node), its whole group after 20 s."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                pass
        procs.stop_group(self.proc, signal.SIGTERM, grace=5.0)
        self.log.close()


class RayCluster:
    """A Ray head (and optionally more nodes) on this machine, isolated in its own temp dir."""

    def __init__(self, head_cpus: int, head_resources: str | None = None):
        self.temp_dir = tempfile.mkdtemp(prefix="vipray-", dir="/tmp")
        self.port = free_port()
        self.address = f"127.0.0.1:{self.port}"
        self.nodes: list[RayNode] = []
        args = [
            "--head",
            f"--port={self.port}",
            "--node-ip-address=127.0.0.1",
            f"--num-cpus={head_cpus}",
            f"--temp-dir={self.temp_dir}",
            "--include-dashboard=false",
            *ray_agent_ports(),
        ]
        if head_resources:
            args.append(f"--resources={head_resources}")
        self._start(args, "head")
        self.wait_for_nodes(1)

    def _start(self, args, name):
        self.nodes.append(RayNode(args, self.temp_dir, Path(self.temp_dir) / f"{name}.log"))

    def add_node(self, cpus: int, resources: str | None = None) -> None:
        args = [
            f"--address={self.address}",
            "--node-ip-address=127.0.0.1",
            f"--num-cpus={cpus}",
            *ray_agent_ports(),
        ]
        if resources:
            args.append(f"--resources={resources}")
        self._start(args, f"node{len(self.nodes)}")
        self.wait_for_nodes(len(self.nodes))

    def wait_for_nodes(self, n: int, timeout: float = 90) -> None:
        """Poll ``ray status`` until ``n`` nodes are alive."""
        deadline = time.time() + timeout
        script = (
            "import ray, sys; ray.init(address=sys.argv[1], logging_level='ERROR');"
            "print(sum(x['Alive'] for x in ray.nodes()))"
        )
        last = ""
        while time.time() < deadline:
            for node in self.nodes:
                if node.proc.poll() is not None:
                    raise RuntimeError(
                        f"ray start exited: {Path(node.log.name).read_text()[-3000:]}"
                    )
            try:
                out = subprocess.run(
                    [sys.executable, "-c", script, self.address],
                    capture_output=True,
                    text=True,
                    env=sweep_env(),
                    timeout=30,
                )
            except subprocess.TimeoutExpired:
                continue
            last = out.stdout.strip().splitlines()[-1:] or [out.stderr[-500:]]
            if out.returncode == 0 and last and last[0].isdigit() and int(last[0]) >= n:
                return
            time.sleep(1)
        raise RuntimeError(f"Ray cluster did not reach {n} nodes: {last}")

    def stop(self) -> None:
        for node in reversed(self.nodes):
            node.stop()
        # Ray's workers and agents are in groups of their own and rename themselves
        # (ray::IDLE): find them by the files they hold open in our temp dir, stop by id
        left = procs.wait_gone(lambda: procs.processes_using(self.temp_dir), 5.0)
        procs.kill_pids(left, grace=3.0)
        shutil.rmtree(self.temp_dir, ignore_errors=True)


@pytest.fixture(scope="session")
def ray_cluster():
    """One real Ray head with 2 CPUs for the whole session (start-up is slow)."""
    cluster = RayCluster(head_cpus=2)
    yield cluster
    import ray

    if ray.is_initialized():
        ray.shutdown()
    cluster.stop()


@pytest.fixture()
def ray_client(ray_cluster):
    """This process connected to the session's cluster, for in-process ``run_sweep``."""
    import ray

    if not ray.is_initialized():
        ray.init(address=ray_cluster.address, logging_level="ERROR", log_to_driver=False)
    return ray_cluster


def run_cli(args, cwd, timeout=300, **env) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(VENV_BIN / "vip-sweep"), *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        env=sweep_env(**env),
        timeout=timeout,
    )


class MlflowServer:
    """``mlflow server`` on a free port of 127.0.0.1, with its own SQLite and artifacts;
    started at construction, ready after :meth:`wait`."""

    def __init__(self, root: Path):
        self.port = free_port()
        self.uri = f"http://127.0.0.1:{self.port}"
        self.log = open(root / "mlflow-server.log", "w")  # noqa: SIM115
        self.proc = subprocess.Popen(
            [
                str(VENV_BIN / "mlflow"),
                "server",
                "--backend-store-uri",
                f"sqlite:///{root / 'server.db'}",
                "--artifacts-destination",
                str(root / "server-artifacts"),
                "--host",
                "127.0.0.1",
                "--port",
                str(self.port),
                "--workers",
                "1",
            ],
            stdout=self.log,
            stderr=subprocess.STDOUT,
            # a tracking server: MLflow's job runner (GenAI jobs, 8 huey consumers, ~1.5 GB
            # and a directory in /dev/shm it never removes) is of no use here
            env=sweep_env(MLFLOW_SERVER_ENABLE_JOB_EXECUTION="false"),
            start_new_session=True,
        )

    def wait(self, timeout: float = 120) -> MlflowServer:
        """Block until ``/health`` answers (start-up takes 10-25 s: let other work overlap)."""
        import urllib.request

        deadline = time.time() + timeout
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(Path(self.log.name).read_text()[-3000:])
            try:
                with urllib.request.urlopen(self.uri + "/health", timeout=2) as r:
                    if r.status == 200:
                        return self
            except OSError:
                time.sleep(0.5)
        raise RuntimeError(
            "mlflow server did not come up: " + Path(self.log.name).read_text()[-3000:]
        )

    def stop(self) -> None:
        """SIGTERM to the server's whole process group; SIGKILL whatever is left after 20 s."""
        procs.stop_group(self.proc, signal.SIGTERM, grace=20.0)
        self.log.close()


def write_store(ray_cluster, root: Path, configs) -> Path:
    """A real MLflow store at ``root`` holding the sweeps ``configs`` (dicts as in YAML),
    each run to the end by the real runner on the session's Ray cluster."""
    import ray
    import yaml

    from sweep import config as cfg
    from sweep import tracking
    from sweep.runner import run_sweep

    if not ray.is_initialized():
        ray.init(address=ray_cluster.address, logging_level="ERROR", log_to_driver=False)
    for data in configs:
        path = root / f"{data['name']}.yaml"
        path.write_text(yaml.safe_dump(data))
        report = run_sweep(
            cfg.load(path),
            tracking_uri=tracking.default_tracking_uri(root),
            artifact_root=root / "mlruns",
            output_dir=root / "outputs",
            store_dir=root,
            echo=lambda m: None,
            show_progress=False,
        )
        assert report.failed == 0, report.errors
    return root
