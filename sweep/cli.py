"""``vip-sweep``: run a config on Ray, log to MLflow, compare the results.

Exit status: 0 done, 1 some trials failed, 2 a bad config or bad arguments, 130 interrupted.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import sys
import time
from pathlib import Path

import click
from mlflow.tracking import MlflowClient

from sweep import tracking
from sweep.aggregates import summary_rows
from sweep.config import ConfigError


def _store_dir(store) -> Path:
    return Path(store or os.environ.get("VIP_STORE") or ".").resolve()


def _tracking_uri(uri, store) -> str:
    return (
        uri
        or os.environ.get("MLFLOW_TRACKING_URI")
        or tracking.default_tracking_uri(_store_dir(store))
    )


def _local_store_path(uri: str) -> Path | None:
    """The file or directory a local tracking URI names (None for a server or a database)."""
    if uri.startswith("sqlite:"):
        rest = uri[len("sqlite:") :].split("?", 1)[0]
        if not rest.startswith("///") or rest == "///:memory:" or rest == "//":
            return None
        return Path(rest[3:]).resolve()  # sqlite:///rel.db or sqlite:////abs.db
    if uri.startswith("file:"):
        return Path(uri[len("file:") :].removeprefix("//")).resolve()
    if "://" not in uri:
        return Path(uri).resolve()
    return None


def _existing_store(tracking_uri, store) -> str:
    """The tracking URI of a store that must exist already; exit 2 without creating it if
    not. For the read-only commands (status, compare, report, ui): MLflow would create an
    empty SQLite file on first contact. A server URI is not checked here (the client says
    so if it is unreachable)."""
    uri = _tracking_uri(tracking_uri, store)
    path = _local_store_path(uri)
    if path is not None and not path.exists():
        where = "no such directory" if not path.parent.exists() else "no such file"
        click.echo(
            f"vip-sweep: no MLflow store at {path} ({where}); run `vip-sweep run` first, "
            "or pass --store DIR / --tracking-uri URI of an existing store",
            err=True,
        )
        sys.exit(2)
    return uri


_uri_option = click.option(
    "--tracking-uri",
    default=None,
    help="MLflow tracking URI (default: $MLFLOW_TRACKING_URI, else sqlite in --store).",
)
_store_option = click.option(
    "--store",
    default=None,
    help="Directory of the default store: mlflow.db, mlruns/, outputs/ (default: $VIP_STORE or .).",
)


@click.group()
def cli():
    """vip-sweep: parameter sweeps of vip learners on Ray, tracked in MLflow."""


@cli.command()
@click.argument("config_path", metavar="CONFIG", type=click.Path(dir_okay=False))
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE", help="Override a key.")
@click.option("--ray-address", envvar="RAY_ADDRESS", default=None, help="Join this Ray cluster.")
@_uri_option
@_store_option
@click.option("--workers", type=int, default=None, help="CPUs of the local Ray (default: all).")
@click.option(
    "--output-dir", default=None, help="Where the PNG and CSV go (default: STORE/outputs)."
)
@click.option("--progress/--no-progress", default=True)
def run(config_path, overrides, ray_address, tracking_uri, store, workers, output_dir, progress):
    """Run every (sweep point, seed) trial of CONFIG that MLflow does not hold yet."""
    from sweep import config as config_mod

    try:
        config = config_mod.load(config_path, list(overrides))
    except ConfigError as exc:
        click.echo(f"vip-sweep: invalid config: {exc}", err=True)
        sys.exit(2)
    if workers is not None and workers < 1:
        click.echo(f"vip-sweep: --workers must be >= 1, got {workers}", err=True)
        sys.exit(2)
    from sweep.runner import run_sweep

    store_dir = _store_dir(store)
    uri = _tracking_uri(tracking_uri, store)
    artifact_root = store_dir / "mlruns" if uri.startswith("sqlite:") else None
    store_dir.mkdir(parents=True, exist_ok=True)
    try:
        report = run_sweep(
            config,
            tracking_uri=uri,
            artifact_root=artifact_root,
            output_dir=output_dir or store_dir / "outputs",
            store_dir=store_dir,
            ray_address=ray_address,
            workers=workers,
            echo=lambda m: click.echo(m, err=True),
            show_progress=progress,
        )
    except KeyboardInterrupt:
        sys.exit(130)
    click.echo(format_rows(report.rows, "table", config.metric))
    click.echo(
        f"trials: {report.ran} run here, {report.by_others} by another driver, "
        f"{report.skipped} finished before",
        err=True,
    )
    click.echo(f"\nMLflow: {uri}  experiment '{config.name}' (id {report.experiment_id})", err=True)
    if report.plot:
        click.echo(f"learning curves: {report.plot}", err=True)
    click.echo(f"table: {report.table}", err=True)
    if report.errors:
        click.echo(f"{len(report.errors)} trials failed:", err=True)
        for message in report.errors:
            click.echo("  " + message, err=True)
        sys.exit(1)


@cli.command()
@click.argument("config_path", metavar="CONFIG", type=click.Path(dir_okay=False))
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE")
def validate(config_path, overrides):
    """Check CONFIG (building every learner once) and list its sweep points."""
    from sweep import config as config_mod

    try:
        config = config_mod.load(config_path, list(overrides))
    except ConfigError as exc:
        click.echo(f"vip-sweep: invalid config: {exc}", err=True)
        sys.exit(2)
    click.echo(f"{config.name}: {len(config.points)} points x {config.trials} trials")
    for point in config.points:
        click.echo(f"  {config.point_key(point)}  {point.label}  {point.learner} {point.hyper}")


def _pick_experiment(client, name):
    if name:
        exp = client.get_experiment_by_name(name)
        if exp is None:
            click.echo(f"vip-sweep: no experiment {name!r} in this store", err=True)
            sys.exit(2)
        return exp
    exps = tracking.vip_experiments(client)
    if not exps:
        click.echo("vip-sweep: no vip experiments in this store (run one first)", err=True)
        sys.exit(2)
    return max(exps, key=lambda e: e.last_update_time or 0)


@cli.command()
@click.option("--experiment", default=None, help="Experiment (config) name; default: the latest.")
@click.option("--format", "fmt", type=click.Choice(["table", "csv", "json"]), default="table")
@_uri_option
@_store_option
def compare(experiment, fmt, tracking_uri, store):
    """Per sweep point: median and quartiles of the final cost and metrics, best first."""
    client = MlflowClient(_existing_store(tracking_uri, store))
    exp = _pick_experiment(client, experiment)
    rows = summary_rows(client, exp.experiment_id)
    if fmt == "table":
        click.echo(f"experiment: {exp.name}")
    click.echo(format_rows(rows, fmt))


@cli.command()
@_uri_option
@_store_option
def status(tracking_uri, store):
    """Every vip experiment in the store: points and trials finished / failed / unfinished."""
    client = MlflowClient(_existing_store(tracking_uri, store))
    exps = tracking.vip_experiments(client)
    if not exps:
        click.echo("no vip experiments in this store")
        return
    for exp in sorted(exps, key=lambda e: e.name):
        parents = tracking.search(client, [exp.experiment_id], f"tags.`{tracking.ROLE}` = 'point'")
        children = tracking.search(client, [exp.experiment_id], f"tags.`{tracking.ROLE}` = 'trial'")
        expected = sum(int(p.data.params.get("trials", 0)) for p in parents)
        counts = {}
        for c in children:
            counts[c.info.status] = counts.get(c.info.status, 0) + 1
        done_points = sum(p.info.status == "FINISHED" for p in parents)
        click.echo(
            f"{exp.name}: {done_points}/{len(parents)} points complete, "
            f"{counts.get('FINISHED', 0)}/{expected} trials finished, "
            f"{counts.get('FAILED', 0)} failed, {counts.get('RUNNING', 0)} unfinished"
            f"  [{exp.tags.get('vip.config', '')}]"
        )


UI_GRACE_S = 15.0  # SIGTERM to SIGKILL; the huey consumers of mlflow's job runner need ~8 s


@cli.command()
@_uri_option
@_store_option
@click.option("--host", default="127.0.0.1")
@click.option("--port", default=5000, type=int)
@click.option("--workers", default=1, type=int, help="uvicorn workers of the UI server.")
def ui(tracking_uri, store, host, port, workers):
    """The MLflow UI on the store that ``run`` uses; Ctrl-C (or SIGTERM) stops all of it.

    The server runs in its own process group; SIGINT, SIGTERM and SIGHUP are passed on to
    the whole group, which is waited for and SIGKILLed after ``UI_GRACE_S``. If this
    process is SIGKILLed, the server gets SIGTERM from the kernel (PR_SET_PDEATHSIG).
    MLflow's job runner (8 huey consumers, ~1.5 GB, only for GenAI jobs) is off unless
    ``MLFLOW_SERVER_ENABLE_JOB_EXECUTION=true`` is set.
    """
    from sweep import procs

    uri = _existing_store(tracking_uri, store)
    if uri.startswith("http"):
        click.echo(f"the tracking server already serves the UI: {uri}")
        return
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

    url = f"http://{'127.0.0.1' if host in ('0.0.0.0', '') else host}:{port}/health"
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


@cli.command()
@click.option("--out", "out_dir", default="docs", show_default=True, help="Where the PNGs go.")
@click.option("--store", default=None, help="Also log them to this store (a directory).")
@_uri_option
def figures(out_dir, store, tracking_uri):
    """Figures 1 and 2 of the paper: densities of the I- and M-projection."""
    from sweep.density_figures import figures as draw

    if store and not tracking_uri:
        _store_dir(store).mkdir(parents=True, exist_ok=True)
    uri = _tracking_uri(tracking_uri, store) if (store or tracking_uri) else None
    numbers = draw(out_dir, uri)
    for p in numbers["figure2"].values():
        click.echo(
            f"figure 2  {p['projection']}  s0={p['s0']}  action {p['action']:.3f}  "
            f"cost at the mean {p['cost_at_mean']:.2f}"
        )
    click.echo(f"wrote {out_dir}/figure1_bimodal.png, figure2_nonconcave.png, figures_1_2.json")


@cli.command()
@click.option("--n", "n_pushes", default=4, show_default=True, help="How many pushes to draw.")
@click.option("--smoke", is_flag=True, help="From the Figure 5b smoke experiment.")
@_uri_option
@_store_option
def figure6(n_pushes, smoke, tracking_uri, store):
    """Figure 6: the learned 4-link strategies of the best Figure 5b trial, logged to MLflow."""
    from sweep.figure6 import figure6 as draw
    from sweep.report_data import StoreReader
    from sweep.report_lines import EXPERIMENTS

    name = EXPERIMENTS["5b"][0] + ("-smoke" if smoke else "")
    reader = StoreReader(_store_for_reading(store, tracking_uri), tracking_uri)
    try:
        summary = draw(reader, name, n_pushes)
    except LookupError as exc:
        click.echo(f"vip-sweep: {exc}", err=True)
        sys.exit(2)
    for push in summary["pushes"]:
        click.echo(f"push {push['index']}: {push['status']}, T = {push['fall_time']:.2f} s")
    click.echo(f"logged to run {summary['run']} of {name}")


@cli.command()
@click.option("--out", "out_dir", default="docs", show_default=True, help="Where it writes.")
@click.option("--feasibility", "feasibility_dir", default=None, help="feasibility_*.json dir.")
@click.option("--smoke", is_flag=True, help="Render the *-smoke experiments instead.")
@_uri_option
@_store_option
def report(out_dir, feasibility_dir, smoke, tracking_uri, store):
    """docs/REPRODUCTION.md and one PNG per figure, from the MLflow store only."""
    from sweep.report import render

    store_dir = _store_for_reading(store, tracking_uri)
    path = render(
        store_dir,
        out_dir,
        tracking_uri=tracking_uri,
        feasibility_dir=feasibility_dir or out_dir,
        smoke=smoke,
    )
    click.echo(f"wrote {path}")


@cli.command()
@click.option("--store", required=True, help="The store to copy (a directory).")
@click.option("--out", "out_dir", required=True, help="Where the slim copy goes (e.g. results).")
def slim(store, out_dir):
    """Copy a store without per-trial metric histories, small enough to commit."""
    from sweep.store_tools import slim as do_slim

    try:
        sizes = do_slim(_store_for_reading(store, None), out_dir)
    except FileExistsError as exc:
        click.echo(f"vip-sweep: {exc}", err=True)
        sys.exit(2)
    mb = 1024 * 1024
    click.echo(
        f"{out_dir}: {sizes['after'] / mb:.1f} MB (was {sizes['before'] / mb:.1f} MB, "
        f"{sizes['rows_deleted']} history rows dropped)"
    )


@cli.command()
@_store_option
def relocate(store):
    """Point a moved store's artifact URIs at STORE/mlruns (so `run` can extend it)."""
    from sweep.store_tools import relocate as do_relocate

    changed = do_relocate(_store_for_reading(store, None))
    click.echo(f"{changed} artifact URIs now under {_store_dir(store) / 'mlruns'}")


def _store_for_reading(store, tracking_uri) -> Path | None:
    """The store directory for a read-only command that reads files beside the database
    (report, figure6, slim, relocate); exits 2 through :func:`_existing_store` if the store
    does not exist. ``None`` when the store is a server given by URI."""
    _existing_store(tracking_uri, store)
    if tracking_uri or os.environ.get("MLFLOW_TRACKING_URI"):
        return None if store is None else _store_dir(store)
    return _store_dir(store)


def _num(x) -> str:
    if isinstance(x, float):
        return "nan" if math.isnan(x) else f"{x:.4g}"
    return str(x)


def format_rows(rows: list[dict], fmt: str, metric: str | None = None) -> str:
    """Rows as an aligned table, CSV or JSON."""
    if fmt == "json":
        return json.dumps(rows, indent=2, default=float)
    if not rows:
        return "" if fmt == "csv" else "(no sweep points)"
    keys = list(dict.fromkeys(k for r in rows for k in r))
    if fmt == "csv":
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=keys)
        writer.writeheader()
        writer.writerows(rows)
        return buffer.getvalue().rstrip("\n")
    stats = [k[: -len("_median")] for k in keys if k.endswith("_median")]
    header = ["point", "trials"] + [f"{s} median [q25, q75]" for s in stats]
    lines = []
    for r in rows:
        line = [
            str(r["point"]),
            f"{r['trials']}/{r['of']}" + (f" ({r['failed']} failed)" if r["failed"] else ""),
        ]
        for s in stats:
            med, q25, q75 = (_num(r.get(f"{s}_{q}")) for q in ("median", "q25", "q75"))
            line.append(f"{med} [{q25}, {q75}]")
        lines.append(line)
    widths = [max(len(h), *(len(x[i]) for x in lines)) for i, h in enumerate(header)]
    fmt_line = lambda cells: "  ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True))  # noqa: E731
    out = [fmt_line(header), fmt_line(["-" * w for w in widths])]
    out += [fmt_line(x) for x in lines]
    return "\n".join(out)


def main():
    cli(prog_name="vip-sweep")


if __name__ == "__main__":
    main()
