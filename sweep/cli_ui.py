"""``vip-sweep ui``: the MLflow UI on the store ``run`` uses, with a link per experiment
straight to its sweep points and their comparison (``sweep.ui_view``)."""

from __future__ import annotations

import os
import sys
import time

import click

from sweep.cli_store import existing_store, store_option, uri_option

UI_GRACE_S = 15.0  # SIGTERM to SIGKILL; the huey consumers of mlflow's job runner need ~8 s


@click.command()
@uri_option
@store_option
@click.option("--host", default="127.0.0.1")
@click.option("--port", default=5000, type=int)
@click.option("--workers", default=1, type=int, help="uvicorn workers of the UI server.")
def ui(tracking_uri, store, host, port, workers):
    """The MLflow UI on the store that ``run`` uses, with a link per experiment to its
    sweep points and their comparison; Ctrl-C (or SIGTERM) stops all of it.

    The server runs in its own process group; SIGINT, SIGTERM and SIGHUP are passed on to
    the whole group, which is waited for and SIGKILLed after ``UI_GRACE_S``. If this
    process is SIGKILLed, the server gets SIGTERM from the kernel (PR_SET_PDEATHSIG).
    MLflow's job runner (8 huey consumers, ~1.5 GB, only for GenAI jobs) is off unless
    ``MLFLOW_SERVER_ENABLE_JOB_EXECUTION=true`` is set.
    """
    from sweep import procs

    uri = existing_store(tracking_uri, store)
    if uri.startswith("http"):
        click.echo(f"the tracking server already serves the UI: {uri}")
        _print_links(_with_views(uri), uri.rstrip("/"))
        return
    experiments = _with_views(uri)
    problem = _port_problem(host, port)
    if problem:
        click.echo(f"vip-sweep: cannot serve the UI on {host}:{port}: {problem}", err=True)
        sys.exit(2)
    cmd = [sys.executable, "-m", "mlflow", "ui", "--backend-store-uri", uri]
    cmd += ["--host", host, "--port", str(port), "--workers", str(workers)]
    env = {**os.environ}
    env.setdefault("MLFLOW_SERVER_ENABLE_JOB_EXECUTION", "false")
    server = procs.spawn_group(cmd, env=env)
    with procs.ForwardSignals(server.pid) as forward:
        if _wait_serving(server, forward, host, port):
            click.echo(
                f"MLflow UI for {uri} at http://{host}:{port}  (process group {server.pid}; "
                "Ctrl-C stops it)",
                err=True,
            )
            _print_links(experiments, f"http://{_link_host(host)}:{port}")
        elif server.poll() is None and forward.received is None:
            click.echo(f"vip-sweep: the UI does not answer on {host}:{port} yet", err=True)
        returncode = procs.serve_group(server, forward, UI_GRACE_S)
    if forward.received is not None:
        sys.exit(128 + forward.received)
    if returncode:
        click.echo(f"vip-sweep: mlflow ui exited with status {returncode}", err=True)
        sys.exit(1)


def _port_problem(host: str, port: int) -> str | None:
    """Why ``host:port`` cannot be bound now (None if it can), checked before the server
    starts so that no URL is printed for a port someone else holds. The server binds it
    again a few seconds later; :func:`_wait_serving` catches the rare loser of that race."""
    import socket

    try:
        with socket.create_server((host, port)):  # SO_REUSEADDR, as uvicorn
            return None
    except OSError as exc:
        return exc.strerror or str(exc)


def _wait_serving(server, forward, host: str, port: int, timeout: float = 180.0) -> bool:
    """Poll ``/health`` until our server answers; False if it exits or we are signalled."""
    import urllib.request

    url = f"http://{_link_host(host)}:{port}/health"
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if server.poll() is not None or forward.received is not None:
            return False
        try:
            with urllib.request.urlopen(url, timeout=2) as response:
                if response.status == 200 and server.poll() is None:
                    return True
        except OSError:
            time.sleep(0.3)
    return False


def _link_host(host: str) -> str:
    return "127.0.0.1" if host in ("0.0.0.0", "") else host


def _with_views(uri: str) -> list:
    """The store's vip experiments, each with its comparison view written (an experiment
    tag, refreshed if the sweep points changed; ``sweep.ui_view``)."""
    from mlflow.tracking import MlflowClient

    from sweep import tracking, ui_view

    client = MlflowClient(uri)
    experiments = tracking.vip_experiments(client)
    for exp in experiments:
        ui_view.save_comparison_view(client, exp.experiment_id)
    return sorted(experiments, key=lambda e: e.name)


def _print_links(experiments, base: str) -> None:
    """Per experiment: its sweep points with the swept params (table) and their
    comparison (Chart tab, Parallel Coordinates)."""
    from sweep.ui_view import comparison_urls

    for exp in experiments:
        urls = comparison_urls(base, exp.experiment_id)
        click.echo(f"{exp.name}:", err=True)
        click.echo(f"  sweep points: {urls['table']}", err=True)
        click.echo(f"  compare:      {urls['chart']}", err=True)
