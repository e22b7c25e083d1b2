"""``vip-sweep report``: docs/REPRODUCTION.md and one PNG per figure, from the store only.

Every number comes from the MLflow store (``results/`` in the repository: ``mlflow.db`` and
``mlruns/``), so re-rendering needs no rerun, and the store can be moved or cloned (see
:mod:`sweep.report_data`). A figure whose experiment is not in the store is a "not run
yet" row, not an error. ``smoke=True`` renders from the ``*-smoke`` experiments instead
(to check the machinery; their numbers mean nothing).

The paper's numbers are Neumann (ICML 2011), Section 5. Our costs are the plants' costs
(lower is better); the paper plots rewards (its -51.2 / -62.1 in Figure 5a), so the report
compares *relative* differences, never raw values. Each figure's section is one function
in a ``sweep.report_*`` module; this module writes the file.
"""

from __future__ import annotations

import json
from pathlib import Path

from sweep import report_5a as fig5a
from sweep import report_cannon as cannon
from sweep import report_context as context
from sweep import report_directions as directions
from sweep import report_figure6 as fig6
from sweep import report_force_bands as bands
from sweep import report_robots as robots
from sweep import report_robustness as robust
from sweep import report_single_push as single
from sweep import report_spread as spread
from sweep import report_sweeps as sweeps
from sweep import report_tables as tables
from sweep import report_torque_scale as torque
from sweep.report_data import StoreReader
from sweep.report_lines import Context

PNG_DIR = "reproduction"


def render(
    store_dir,
    out_dir="docs",
    tracking_uri: str | None = None,
    feasibility_dir=None,
    smoke: bool = False,
) -> Path:
    """Write ``out_dir/REPRODUCTION.md`` and ``out_dir/reproduction/*.png``; returns the MD."""
    out = Path(out_dir)
    (out / PNG_DIR).mkdir(parents=True, exist_ok=True)
    reader = StoreReader(None if store_dir is None else Path(store_dir), tracking_uri)
    ctx = Context(reader=reader, out=out, png_dir=PNG_DIR, smoke=smoke)
    parts = [
        cannon.figures_1_2(ctx),
        cannon.figure_3(ctx),
        cannon.target_weights(ctx),
        robots.figure_4(ctx, "4a"),
        robust.robustness_section(ctx, "plans4a", "4a"),
        single.diagnostic(ctx, "sigma4a"),
        single.settings_4a(ctx),
        robots.figure_4(ctx, "4b"),
        fig5a.figure_5a(ctx),
        bands.force_bands_section(ctx),
        robots.figure_5b(ctx),
        single.single_push(ctx),
        single.figure_5b_start(ctx),
        directions.directions_section(ctx, feasibility_dir),
        context.context_section(ctx),
        torque.robot_section(ctx),
        spread.spread_section(ctx),
        sweeps.sweep_heatmaps(ctx),
        sweeps.two_link_sweep(ctx),
        cannon.line_search(ctx),
        fig6.figure_6(ctx),
        robots.timing(ctx),
    ]
    body = "\n\n".join(p for p in parts if p)
    md = [
        "# Reproduction of Neumann (ICML 2011), from the MLflow store",
        "",
        "Rendered by `vip-sweep report` from the MLflow store alone (re-render: "
        "`vip-sweep report --store results --out docs`). Curves are the median and the "
        "25-75 % band over trials against episodes; every number names its trials, budget, "
        "wall time per trial and commit. Our costs are the plants' costs (lower is better); "
        "the paper plots rewards, so only orderings and relative differences are compared. "
        '"(k reused)" beside a trial count: k of the trials were recorded under older code '
        "or settings and kept with `vip-sweep run --reuse-stale` (the same algorithm and "
        "seeds, but not the same floating-point path, so not the same numbers); their "
        "commits are among the line's. \"(m clipped mean)\": m of a CMA-ES line's trials "
        "were evaluated, before 2026-12-16's fix, at cma's internal mean clipped to the box "
        "instead of its mean in the box (`results/README.md`); their search and their best "
        "training costs are right, their evaluated costs are not.",
    ]
    if smoke:
        md += ["", "**SMOKE RENDER**: from the `*-smoke` experiments; the numbers mean nothing."]
    md += ["", "## Summary: the paper against ours", "", tables.summary_table(ctx), "", body]
    md += ["", tables.feasibility(feasibility_dir), "", tables.learner_table(ctx), ""]
    path = out / "REPRODUCTION.md"
    path.write_text("\n".join(md))
    (out / PNG_DIR / "summary.json").write_text(json.dumps(ctx.rows, indent=1, default=str))
    return path
