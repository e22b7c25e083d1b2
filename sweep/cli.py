"""``vip-sweep``: run a config on Ray, log to MLflow, compare the results.

Exit status: 0 done, 1 some trials failed, 2 a bad config or bad arguments, 130 interrupted.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click
from mlflow.tracking import MlflowClient

from sweep import tracking
from sweep.aggregates import summary_rows
from sweep.cli_force_bands import force_bands
from sweep.cli_store import (
    existing_store,
    store_for_reading,
    store_option,
    store_path,
    tracking_uri_of,
    uri_option,
)
from sweep.cli_ui import ui
from sweep.config import ConfigError, load
from sweep.rows_format import format_rows


@click.group()
def cli():
    """vip-sweep: parameter sweeps of vip learners on Ray, tracked in MLflow."""


@cli.command()
@click.argument("config_path", metavar="CONFIG", type=click.Path(dir_okay=False))
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE", help="Override a key.")
@click.option("--ray-address", envvar="RAY_ADDRESS", default=None, help="Join this Ray cluster.")
@uri_option
@store_option
@click.option("--workers", type=int, default=None, help="CPUs of the local Ray (default: all).")
@click.option(
    "--output-dir", default=None, help="Where the PNG and CSV go (default: STORE/outputs)."
)
@click.option("--progress/--no-progress", default=True)
@click.option("--reuse-stale", is_flag=True, help="Keep trials stored by other code/settings.")
@click.option("--rerun-stale", is_flag=True, help="Delete such trials and run them again.")
@click.option(
    "--only", "only", multiple=True, metavar="VARIANT", help="Run only this variant's points."
)
def run(
    config_path, overrides, ray_address, tracking_uri, store, workers, output_dir, progress,
    reuse_stale, rerun_stale, only,
):  # fmt: skip
    """Run every (sweep point, seed) trial of CONFIG that MLflow does not hold yet."""
    from sweep import config as config_mod

    try:
        loaded = config_mod.load(config_path, list(overrides), only=only)
        config = config_mod.select_variants(loaded, only)
    except ConfigError as exc:
        click.echo(f"vip-sweep: invalid config: {exc}", err=True)
        sys.exit(2)
    if workers is not None and workers < 1:
        click.echo(f"vip-sweep: --workers must be >= 1, got {workers}", err=True)
        sys.exit(2)
    if reuse_stale and rerun_stale:
        click.echo("vip-sweep: --reuse-stale and --rerun-stale exclude each other", err=True)
        sys.exit(2)
    from sweep.runner import run_sweep
    from sweep.stale import StaleError

    store_dir = store_path(store)
    uri = tracking_uri_of(tracking_uri, store)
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
            stale="reuse" if reuse_stale else "rerun" if rerun_stale else "refuse",
        )
    except StaleError as exc:
        click.echo(f"vip-sweep: {exc}", err=True)
        sys.exit(2)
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
@uri_option
@store_option
def compare(experiment, fmt, tracking_uri, store):
    """Per sweep point: median and quartiles of the final cost and metrics, best first."""
    client = MlflowClient(existing_store(tracking_uri, store))
    exp = _pick_experiment(client, experiment)
    rows = summary_rows(client, exp.experiment_id)
    if fmt == "table":
        click.echo(f"experiment: {exp.name}")
    click.echo(format_rows(rows, fmt))


@cli.command()
@uri_option
@store_option
def status(tracking_uri, store):
    """Every vip experiment in the store: points and trials finished / failed / unfinished
    (each with its checkpoint) / abandoned (left running under an old point key)."""
    client = MlflowClient(existing_store(tracking_uri, store))
    exps = tracking.vip_experiments(client)
    if not exps:
        click.echo("no vip experiments in this store")
        return
    for exp in sorted(exps, key=lambda e: e.name):
        parents = tracking.search(client, [exp.experiment_id], f"tags.`{tracking.ROLE}` = 'point'")
        children = tracking.search(client, [exp.experiment_id], f"tags.`{tracking.ROLE}` = 'trial'")
        gone = len(tracking.abandoned(parents, children))
        parents = tracking.current_point_runs(parents, children)
        expected = sum(int(p.data.params.get("trials", 0)) for p in parents)
        counts = {}
        for c in children:
            counts[c.info.status] = counts.get(c.info.status, 0) + 1
        done_points = sum(p.info.status == "FINISHED" for p in parents)
        click.echo(
            f"{exp.name}: {done_points}/{len(parents)} points complete, "
            f"{counts.get('FINISHED', 0)}/{expected} trials finished, "
            f"{counts.get('FAILED', 0)} failed, "
            f"{len(tracking.unfinished(parents, children))} unfinished"
            + (f", {gone} abandoned under an old point key" if gone else "")
            + f"  [{exp.tags.get('vip.config', '')}]"
        )
        for line in tracking.progress_lines(parents, children):
            click.echo("  unfinished " + line)
        for line in config_gaps(exp.tags.get("vip.config", ""), parents):
            click.echo("  " + line)


def config_gaps(path: str, parents) -> list[str]:
    """What the experiment's config declares beyond what the store holds: its points never
    started, and the stored points run to fewer trials than it declares (``--set
    trials=K``, ``--only``). Read only when the config's path, as the run was given it,
    is a file from here; a config that no longer reads is said, not raised (status must
    not fail on an old store)."""
    if not path or not Path(path).is_file():
        return []
    try:
        config = load(path, dry_run=False)
    except ConfigError as exc:
        return [f"config not read: {exc}"]
    stored = {p.info.run_name for p in parents}
    never = [p.label for p in config.points if p.label not in stored]
    run_to = [int(p.data.params.get("trials", 0)) for p in parents]
    short = [k for k in run_to if k < config.trials]
    lines = []
    if never:
        lines.append(
            f"never started: {len(never)} of the config's {len(config.points)} points: "
            + ", ".join(never)
        )
    if short:
        lines.append(
            f"run to fewer trials than the config's {config.trials}: {len(short)} points "
            f"(to {', '.join(map(str, sorted(set(short))))})"
        )
    return lines


@cli.command()
@click.option("--out", "out_dir", default="docs", show_default=True, help="Where the PNGs go.")
@click.option("--store", default=None, help="Also log them to this store (a directory).")
@uri_option
def figures(out_dir, store, tracking_uri):
    """Figures 1 and 2 of the paper: densities of the I- and M-projection."""
    from sweep.density_figures import figures as draw

    if store and not tracking_uri:
        store_path(store).mkdir(parents=True, exist_ok=True)
    uri = tracking_uri_of(tracking_uri, store) if (store or tracking_uri) else None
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
@click.option("--learner", default="vip-i", show_default=True, help="Whose trials to draw.")
@click.option(
    "--figure",
    "key",
    type=click.Choice(["5b", "5b-start"]),
    default="5b",
    show_default=True,
    help="Figure 5b's run, or Figure 5b from the stiff start (four_link_fig5b_start).",
)
@uri_option
@store_option
def figure6(n_pushes, smoke, learner, key, tracking_uri, store):
    """Figure 6: the learned 4-link strategies of the best Figure 5b trial, logged to MLflow."""
    from sweep.figure6 import figure6 as draw
    from sweep.report_data import StoreReader
    from sweep.report_lines import EXPERIMENTS

    name = EXPERIMENTS[key][0] + ("-smoke" if smoke else "")
    reader = StoreReader(store_for_reading(store, tracking_uri), tracking_uri)
    try:
        summary = draw(reader, name, n_pushes, learner)
    except LookupError as exc:
        click.echo(f"vip-sweep: {exc}", err=True)
        sys.exit(2)
    for push in summary["pushes"]:
        click.echo(f"push {push['index']}: {push['status']}, T = {push['fall_time']:.2f} s")
    click.echo(f"logged to run {summary['run']} of {name}")


@cli.command()
@click.option("--experiment", required=True, help="Experiment (config) name.")
@click.option(
    "--spread",
    "spreads",
    type=float,
    multiple=True,
    help="Perturbation sd in the unit box (repeatable; default 0, 0.01, 0.02, 0.05).",
)
@click.option("--samples", default=50, show_default=True, help="Perturbed plans per situation.")
@click.option("--seed", default=0, show_default=True, help="Seed of the perturbations.")
@uri_option
@store_option
def robustness(experiment, spreads, samples, seed, tracking_uri, store):
    """Perturb every trial's final plans and simulate them; logged to MLflow for the report."""
    from sweep.report_data import StoreReader
    from sweep.robustness import SPREADS, per_line
    from sweep.robustness import robustness as measure

    if any(s < 0 for s in spreads) or samples < 1:
        click.echo(
            f"vip-sweep: --spread must be >= 0 and --samples >= 1, got "
            f"{list(spreads)} and {samples}",
            err=True,
        )
        sys.exit(2)
    reader = StoreReader(store_for_reading(store, tracking_uri), tracking_uri)
    if reader.client.get_experiment_by_name(experiment) is None:
        click.echo(f"vip-sweep: no experiment {experiment!r} in this store", err=True)
        sys.exit(2)
    try:
        summary = measure(reader, experiment, spreads or SPREADS, samples, seed)
    except (LookupError, ValueError) as exc:
        click.echo(f"vip-sweep: {exc}", err=True)
        sys.exit(2)
    for line, by_spread in per_line(summary).items():
        for spread, stats in by_spread.items():
            cost = stats.get("cost", (float("nan"),))[0]
            success = stats.get("success")
            tail = f", success {success[0]:.2f}" if success else ""
            click.echo(f"{line}  spread {spread}: cost {cost:.4g}{tail} ({stats['trials']} trials)")
    click.echo(f"logged to run {summary['run']} of {experiment}")


@cli.command()
@click.option("--out", "out_dir", default="docs", show_default=True, help="Where it writes.")
@click.option("--feasibility", "feasibility_dir", default=None, help="feasibility_*.json dir.")
@click.option("--smoke", is_flag=True, help="Render the *-smoke experiments instead.")
@uri_option
@store_option
def report(out_dir, feasibility_dir, smoke, tracking_uri, store):
    """docs/REPRODUCTION.md and one PNG per figure, from the MLflow store only."""
    from sweep.report import render

    store_dir = store_for_reading(store, tracking_uri)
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
@click.option(
    "--max-steps",
    type=click.IntRange(min=2),
    default=None,
    help="Thin each sweep point's median/quartile curves (the MLflow UI's charts) to at most "
    "this many evenly spaced steps, first and last kept; the report reads the trials' "
    "curve.json. Default: keep every step.",
)
def slim(store, out_dir, max_steps):
    """Copy a store without per-trial metric histories, small enough to commit."""
    from sweep.store_tools import slim as do_slim

    try:
        sizes = do_slim(store_for_reading(store, None), out_dir, max_steps=max_steps)
    except FileExistsError as exc:
        click.echo(f"vip-sweep: {exc}", err=True)
        sys.exit(2)
    mb = 1024 * 1024
    click.echo(
        f"{out_dir}: {sizes['after'] / mb:.1f} MB (was {sizes['before'] / mb:.1f} MB, "
        f"{sizes['rows_deleted']} history rows dropped, {sizes['runs_purged']} deleted runs "
        f"purged, PNGs "
        f"{sizes['png_bytes_saved'] / mb:.1f} MB smaller, curve.json "
        f"{sizes['json_bytes_saved'] / mb:.1f} MB smaller)"
    )


@cli.command()
@store_option
def relocate(store):
    """Point a moved store's artifact URIs at STORE/mlruns (so `run` can extend it)."""
    from sweep.store_tools import relocate as do_relocate

    changed = do_relocate(store_for_reading(store, None))
    click.echo(f"{changed} artifact URIs now under {store_path(store) / 'mlruns'}")


cli.add_command(ui)
cli.add_command(force_bands)


def main():
    cli(prog_name="vip-sweep")


if __name__ == "__main__":
    main()
