"""``vip-sweep force-bands``: a contextual line against a line learned per situation, push
by push in the same bands (:mod:`sweep.force_bands`), logged to MLflow for the report."""

from __future__ import annotations

import sys

import click

from sweep.cli_store import store_for_reading, store_option, uri_option


@click.command("force-bands")
@click.option("--experiment", required=True, help="Experiment (config) name.")
@click.option(
    "--line",
    "lines",
    multiple=True,
    help="A contextual variant (repeatable; default VIP-I).",
)
@click.option(
    "--single", default="VIP-single", show_default=True, help="The per-situation variant."
)
@click.option("--seed", default=0, show_default=True, help="Seed of the bootstrap.")
@uri_option
@store_option
def force_bands(experiment, lines, single, seed, tracking_uri, store):
    """Simulate every kept final plan at its own push; compare the lines band by band."""
    from sweep.force_bands import force_bands as measure
    from sweep.report_data import StoreReader

    reader = StoreReader(store_for_reading(store, tracking_uri), tracking_uri)
    if reader.client.get_experiment_by_name(experiment) is None:
        click.echo(f"vip-sweep: no experiment {experiment!r} in this store", err=True)
        sys.exit(2)
    try:
        summary = measure(
            reader, experiment, list(lines) or ["VIP-I"], single, echo=click.echo, seed=seed
        )
    except (LookupError, ValueError) as exc:
        click.echo(f"vip-sweep: {exc}", err=True)
        sys.exit(2)
    n_single = len(summary["single"]["trials"])
    for name, stats in summary["lines"].items():
        m = stats["mean"]
        click.echo(
            f"{name} ({stats['trials']} trials) against {single} ({n_single}): band-matched "
            f"mean cost {m['matched']:.4g} against {m['matched_single']:.4g}, margin "
            f"{100 * m['margin']:.1f} % [{100 * m['low']:.1f}, {100 * m['high']:.1f}]"
        )
    click.echo(f"logged to run {summary['run']} of {experiment}")
