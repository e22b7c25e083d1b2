"""Does a push size need the context? Figure 5b-start's one-plan baseline against the
contextual learners, one push size at a time (ours, not in the paper).

The paper's premise is that the push ``s0`` decides the plan: VIP learns ``pi(w | s0)``. A
plain CMA-ES (``learner: cmaes``) ignores the push and learns one plan for all 16
directions; at 15 N s it balanced all 16 (2026-12-18), and the report's Figure 6 swap test
found VIP's 15 N s policy to be one strategy. Where a push size is small enough for one
plan, the context buys nothing; this section says, per push size (``plant.force_norm``),
what one plan reaches against the best contextual line.

Decisions:

- Only lines over the 16 directions with Figure 5b's +-2.5 N s noise on our robot are set
  side by side: the "no noise", "4 directions", "1 direction" and "torque x" lines pose
  another task, and a line with the push hidden from VIP (``budget.hide_context``) is not
  contextual (:func:`sweep.report_torque_scale.set_apart`).
- "Best contextual" is the line with the most pushes counted (median over its trials), then
  the lowest median final cost, among all contextual lines at that push size (VIP's
  settings and the peers). Choosing after the fact among several lines favours the
  contextual side; the reading states it.
- A line trained with the push-size ramp (``budget.ramp_from``, ours) is set beside the
  one-plan line with the same ramp only, in a row of its own ("25 N s, ramped from 0.6");
  the figure, over the push size, leaves these rows out.
- The costs are compared with :func:`sweep.report_stats.compare` (one plan as the first
  side: a positive margin means one plan is cheaper); each line's costs are at its own
  evaluation pushes (the same plant options, so the same draws).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import plants
from sweep import report_plots as plots
from sweep import report_stats
from sweep.effect import ONE_PLAN_LEARNERS
from sweep.report_directions import N_DIRECTIONS
from sweep.report_lines import Context, Line, line, n_trials, num, row, table
from sweep.report_robots import exact_counts
from sweep.report_torque_scale import set_apart

WANTED = ("n_forces", "force_noise", "force_norm")  # the push options the section reads


@dataclass(frozen=True)
class Entry:
    """One line of Figure 5b-start: what it learned, at which push."""

    name: str
    learner: str
    force_norm: float
    counted: tuple[int, ...]  # per trial: nominal pushes its final policy mean balances
    costs: np.ndarray  # per trial: the final evaluation cost
    cost_line: Line | None = None  # its cost curve: trials, budget, time and commits
    ramp_from: float | None = None  # the training pushes' scale at the start (None: no ramp)

    @property
    def counted_median(self) -> float:
        return float(np.median(self.counted))

    @property
    def cost_median(self) -> float:
        return float(np.median(self.costs)) if self.costs.size else float("nan")


def _task(e: Entry) -> tuple[float, float]:
    return (e.force_norm, -1.0 if e.ramp_from is None else e.ramp_from)


def by_push_size(entries: list[Entry]) -> list[tuple[float, Entry, Entry]]:
    """``(force_norm, one plan, best contextual)`` for every push size (and ramp) that has
    both; the unramped row of a push size before its ramped ones."""
    out = []
    for task in sorted({_task(e) for e in entries}):
        force = task[0]
        here = [e for e in entries if _task(e) == task and e.counted]
        one = [e for e in here if e.learner in ONE_PLAN_LEARNERS]
        contextual = [e for e in here if e.learner not in ONE_PLAN_LEARNERS]
        if not one or not contextual:
            continue
        best = min(contextual, key=lambda e: (-e.counted_median, e.cost_median))
        out.append((force, max(one, key=lambda e: len(e.counted)), best))
    return out


def reading(one: Entry, best: Entry) -> str:
    gap = best.counted_median - one.counted_median
    if gap <= 0:
        return "one plan is enough" + (f" (one plan balances {-gap:g} more)" if gap < 0 else "")
    return f"the context balances {gap:g} more"


def entries(ctx: Context) -> list[Entry]:
    """Figure 5b-start's 16-direction lines with the +-2.5 N s noise, with their counts."""
    exp = ctx.exp("5b-start")
    counts = exact_counts(ctx, "5b-start")
    if exp is None or not counts:
        return []
    out = []
    for variant, points in exp.by_variant().items():
        p0 = points[0]
        options = plant_options(p0)
        noise = float(plants.defaults(p0.param("plant"))["force_noise"])  # Figure 5b's +-2.5 N s
        cost = line(variant, points, "cost")
        rows = counts.get(p0.label)
        figure_5b_task = (
            options["n_forces"] == N_DIRECTIONS
            and options["force_noise"] == noise
            and not set_apart(p0.params)
        )
        if not figure_5b_task or cost is None or not rows:
            continue
        ramp = p0.param("ramp_from")
        out.append(
            Entry(
                variant,
                p0.learner,
                options["force_norm"],
                tuple(int(r["balanced"]) for r in rows),
                np.asarray(cost.per_trial, dtype=float),
                cost,
                None if ramp is None else float(ramp),
            )
        )
    return out


def plant_options(point) -> dict[str, float]:
    """A sweep point's push options (``WANTED``) as numbers: as logged where its config sets
    them, else the plant's defaults (a store logs only the options a config sets; the
    defaults are Figure 5b's)."""
    defaults = plants.defaults(point.param("plant"))
    logged = {k[len("plant.") :]: v for k, v in point.params.items() if k.startswith("plant.")}
    return {k: _number({**defaults, **logged}.get(k)) for k in WANTED}


def _number(value) -> float:
    """A logged option as a number; NaN for ``None`` (``n_forces: null``: fresh pushes)."""
    return float("nan") if value in (None, "None") else float(value)


def _counted(e: Entry) -> str:
    n = len(e.counted)
    return f"{e.counted_median:g} ({n_trials(n)})"


def _push(force: float, one: Entry) -> str:
    ramp = "" if one.ramp_from is None else f", ramped from {one.ramp_from:g}"
    return f"{force:g} N s{ramp}"


def _figure(ctx: Context, pairs, entries_: list[Entry]) -> str:
    """Counted pushes against the push size: one plan, the best contextual line, and the
    other contextual lines' medians (the unramped ones); the PNG's markdown."""
    pairs = [(f, one, best) for f, one, best in pairs if one.ramp_from is None]
    entries_ = [e for e in entries_ if e.ramp_from is None]
    shown = {e.name for _, one, best in pairs for e in (one, best)}
    sides = {
        "one plan (CMA-ES)": [(f, one.counted) for f, one, _ in pairs],
        "best contextual line": [(f, best.counted) for f, _, best in pairs],
    }
    sizes = {f for f, _, _ in pairs}
    others = [
        (e.force_norm, e.counted_median)
        for e in entries_
        if e.learner not in ONE_PLAN_LEARNERS
        and e.name not in shown
        and e.force_norm in sizes
        and e.counted
    ]
    path, rel = ctx.png("figure5b_start_context")
    title = "Figure 5b-start: one plan against the context, per push size"
    plots.save(plots.counts_by_push(sides, others, title, N_DIRECTIONS), path)
    return f"![]({rel})\n\n"


def context_section(ctx: Context) -> str:
    """The per-push-size table and the summary's row; empty before a one-plan line is
    counted beside a contextual one."""
    found = entries(ctx)
    pairs = by_push_size(found)
    if not pairs:
        return ""
    rows, ours = [], []
    for force, one, best in pairs:
        sure = report_stats.compare(one.costs, best.costs)
        cost_cmp = "-" if sure is None else f"{100 * sure.margin:.1f} % (p = {sure.p:.2g})"
        rows.append(
            [_push(force, one), _counted(one), num(one.cost_median), f"`{best.name}`"]
            + [_counted(best), num(best.cost_median), cost_cmp, reading(one, best)]
        )
        ours.append(
            f"{_push(force, one)}: {one.counted_median:g} ({len(one.counted)}) vs "
            f"{best.counted_median:g} ({len(best.counted)})"
        )
    row(ctx, "5b (context)", "(not in the paper; its premise: the push decides the plan)",
        "counted of 16 (trials), one plan (CMA-ES) vs the best contextual line: " + "; ".join(ours),
        "-", [e.cost_line for _, one, best in pairs for e in (one, best)])  # fmt: skip
    header = ["push", "one plan: counted of 16", "one plan: final cost", "best contextual line"]
    header += ["its counted of 16", "its final cost", "one plan cheaper by (p)", "reading"]
    return (
        "## Does a push size need the context? (ours, Figure 5b-start)\n\n"
        + _figure(ctx, pairs, found)
        + "Per push size: plain CMA-ES (`learner: cmaes`, population 30, its spread VIP's "
        "sqrt(0.002), from the same stiff start), which ignores the push and learns one plan "
        "for all 16 directions, against the contextual line that counts the most pushes "
        "there (VIP's settings and the peers; chosen after the fact, which favours the "
        "contextual side). Counted: median over trials of the 16 nominal pushes the final "
        "plan balances (`vip-sweep figure6 --figure 5b-start`). One plan cheaper by: "
        "(C_contextual - C_one plan) / |C_contextual| of the median final costs, with a "
        "one-sided Mann-Whitney U test of one plan's costs being lower (`sweep.report_stats`; "
        '"-" with fewer than 2 trials a side). Only lines over the 16 directions with the '
        '+-2.5 N s noise. A row "ramped from" sets the lines trained with the push-size ramp '
        "(`budget.ramp_from`, ours: smaller pushes first) side by side, one plan and "
        "contextual with the same ramp; the figure leaves those rows out.\n\n" + table(header, rows)
    )
