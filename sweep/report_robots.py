"""The report's robot sections: Figures 4a, 4b, 5b and the time per trial (5a and 6: their own)."""

from __future__ import annotations

import json

import numpy as np

from sweep import report_plots as plots
from sweep.report_budget import per_direction_text
from sweep.report_lines import (
    PAPER_TIME,
    Context,
    duration,
    line,
    lines_table,
    n_trials,
    num,
    row,
    table,
    unfinished_text,
    yes,
)

# what the paper says of each line (it gives no numbers for Figure 4)
PAPER_4 = {
    "4a": {"VIP-full": "best", "VIP-diag": "~ CMA-ES", "best": "~ VIP-diag"},
    "4b": {"VIP-diag": "~ as in 4a", "best": "fails"},
}
FORCE = {"4a": "F = 25 N s", "4b": "F = 25 + U[-2.5, 0] N s (known to VIP)"}


def figure_4(ctx: Context, which: str) -> str:
    paper = {
        "4a": "VIP-full best; VIP-diag ~ CMA-ES (best so far)",
        "4b": "CMA-ES fails; VIP-diag barely affected by the noise",
    }[which]
    exp = ctx.exp(which)
    if exp is None:
        return ctx.not_run(which, paper, which)
    cost_lines, success_lines, lines = [], [], {}
    for variant, pts in exp.by_variant().items():
        x = line(variant, pts, "cost")
        if x is None:
            continue
        lines[variant] = x
        cost_lines.append((x.episodes, x.agg, x.legend(PAPER_4[which].get(variant)), "-"))
        s = line(variant, pts, "success")
        if s is not None:
            success_lines.append((s.episodes, s.agg, f"{variant}: {num(s.final[0])}", "-"))
        if pts[0].learner == "cmaes":
            b = line(f"{variant} best so far", pts, "best_train_cost")
            if b is not None and len(b.episodes) > 1:
                b.episodes, b.agg = b.episodes[1:], {k: v[1:] for k, v in b.agg.items()}
                lines[b.name] = b
                cost_lines.append(
                    (
                        b.episodes,
                        b.agg,
                        b.legend(note=f"the paper's curve; paper {PAPER_4[which]['best']}"),
                        "--",
                    )
                )
    panels = [{"ylabel": "cost (median, 25-75 %)", "log": True, "lines": cost_lines}]
    if success_lines:
        panels.append(
            {
                "ylabel": "balanced (fraction of evaluations)",
                "lines": success_lines,
                "fraction": True,
            }
        )
    path, rel = ctx.png(f"figure{which}_two_link")
    plots.save(plots.curves_figure(panels, f"Figure {which}: 2-link, {FORCE[which]}"), path)
    final = {k: v.final[0] for k, v in lines.items()}
    order = " < ".join(sorted(final, key=final.get))
    # like with like: evaluated policy means against each other; CMA-ES's best training
    # episode so far (the paper's curve) is one explored episode, so it gets its own check
    best = {k: v for k, v in final.items() if k.endswith("best so far")}
    evaluated = {k: v for k, v in final.items() if k not in best}
    best_so_far = min(best.values()) if best else np.nan
    if which == "4a":
        ok = "VIP-full" in evaluated and evaluated["VIP-full"] == min(evaluated.values())
        check = f"VIP-full lowest of the evaluated policies: {yes(ok)}"
        if best:
            vip = evaluated.get("VIP-full", np.nan)
            check += f"; below CMA-ES's best so far: {yes(vip < best_so_far)}"
        check += _spread_note(ctx, evaluated)
    else:
        vip = evaluated.get("VIP-diag", np.nan)
        cm = [v for k, v in evaluated.items() if k.startswith("CMA-ES")]
        check = f"VIP-diag below CMA-ES's mean: {yes(bool(cm) and vip < min(cm))}"
        if best:
            check += f"; below its best so far: {yes(vip < best_so_far)}"
        a = ctx.exp("4a")
        a_line = None if a is None else line("VIP-diag", a.by_variant().get("VIP-diag", []), "cost")
        if a_line is not None:
            check += f"; VIP-diag 4b/4a final cost {num(vip / a_line.final[0])}"
    row(ctx, which, paper, f"final cost: {order}", check, list(lines.values()))
    return (
        f"## Figure {which} (`{ctx.config(which)}`)\n\n![]({rel})\n\nCMA-ES: population 30 = "
        "the batch; its mean is evaluated (solid) and its best training cost so far (dashed, "
        "the paper's curve) comes from the costs of the episodes it learned from"
        + (" (in 4b at the noisy forces it saw)" if which == "4b" else "")
        + ".\n\n"
        + lines_table(list(lines.values()), {}, "cost")
    )


def _spread_note(ctx: Context, evaluated: dict) -> str:
    """4a's ordering against CMA-ES beside the best point of each 4a diagnostic:
    VIP-diag's fixed sigma^2 (two_link_sigma) and VIP-full's n_act x N (two_link_settings).

    The paper gives neither VIP-diag's sigma^2 nor these settings for this task; Figure 4a
    uses sigma^2 0.05, n_act 5, N 1000. For each diagnostic that ran, the check names its
    lowest final cost, so a reader sees whether the ordering moves with a value the paper
    leaves open.
    """
    cma = evaluated.get("CMA-ES")
    if cma is None:
        return ""
    note = ""
    for key, what in (("sigma4a", "spread"), ("settings4a", "settings")):
        exp = ctx.exp(key)
        finals = {}
        for p in [] if exp is None else exp.points:
            c = line(p.label, [p], "cost")
            if c is not None:
                finals[p.label] = (c.final[0], c.trials_text)
        if not finals:
            continue
        best, (cost, trials) = min(finals.items(), key=lambda kv: kv[1][0])
        named = best
        if key == "sigma4a":
            named = f"VIP-diag at sigma^2 {best.split('init_action_var=')[-1]}"
        # the lowest of several points is biased low: the count says how many were tried
        note += (
            f"; {named} ({what} diagnostic, {trials}, lowest of {len(finals)}): {num(cost)}, "
            f"below CMA-ES's mean: {yes(cost < cma)}"
        )
    return note


def figure_5b(ctx: Context) -> str:
    paper = "almost all 16 forces balanced after 60,000 episodes"
    exp = ctx.exp("5b")
    if exp is None:
        return ctx.not_run("5b", paper, "5b")
    # the headline is VIP's line; the peers (C-REPS, C-CMA-ES variants) are lines of their
    # own, never averaged into it (line() averages the points it is given)
    variants = exp.by_variant()
    vip_name = next((v for v, pts in variants.items() if pts[0].learner == "vip-i"), None)
    if vip_name is None:
        return ctx.not_run("5b", paper, "5b")
    s, c = line(vip_name, variants[vip_name], "success"), line(vip_name, variants[vip_name], "cost")
    if s is None:
        return ctx.not_run("5b", paper, "5b")
    peers = {v: line(v, pts, "success") for v, pts in variants.items() if v != vip_name}
    peers = {v: x for v, x in peers.items() if x is not None}
    # where every line balances nothing, the cost (how long and how cheaply it stays up) is
    # what still tells them apart
    peer_costs = [line(v, variants[v], "cost") for v in peers]
    peer_costs = [x for x in peer_costs if x is not None]
    panels = [
        {
            "ylabel": "balanced (fraction of the 16 evaluation pushes)",
            "lines": [(s.episodes, s.agg, s.legend("almost all"), "-")]
            + [(x.episodes, x.agg, x.legend(), "--") for x in peers.values()],
            "hlines": [(0.9, "90 %")],
            "fraction": True,
        }
    ]
    if c is not None:
        panels.append(
            {
                "ylabel": "cost",
                "log": True,
                "lines": [(c.episodes, c.agg, c.legend(), "-")]
                + [(x.episodes, x.agg, x.legend(), "--") for x in peer_costs],
            }
        )
    path, rel = ctx.png("figure5b_four_link")
    plots.save(plots.curves_figure(panels, "Figure 5b: 4-link, 16 random pushes"), path)
    counts = exact_counts(ctx)
    exact = counts.get(vip_name)
    ours, check = f"balanced at the end: {s.final_text}", f">= 90 %: {yes(s.final[0] >= 0.9)}"
    if exact:
        ours += f"; counted at the 16 pushes: {count_text(exact)}"
        check = f">= 90 % of the 16 (counted): {yes(counted_fraction(exact) >= TARGET)}"
    row(ctx, "5b", paper, ours, check, [s])
    text = (
        f"## Figure 5b (`{ctx.config('5b')}`)\n\n![]({rel})\n\nBalanced fraction: the mean "
        "success over the evaluation situations (16 draws of the 16 push directions, with "
        "replacement, each with its +-2.5 N s noise; fixed for every evaluation), median over "
        "trials. So the curve estimates, not counts, the fraction of the 16 forces balanced.\n\n"
        + lines_table([s, *peers.values()], {}, "balanced")
        + ("" if c is None else "\n\n" + lines_table([c, *peer_costs], {}, "cost"))
        + unfinished_text(exp, ctx.config("5b"))
    )
    budget = per_direction_text(ctx)
    if budget:
        text += "\n\n" + budget
    if not counts:
        return text + (
            "\n\nThe exact count at the 16 pushes comes with Figure 6 "
            f"(`vip-sweep figure6 --store results{' --smoke' if ctx.smoke else ''}`)."
        )
    return text + "\n\n" + counts_table(counts, "`vip-sweep figure6`")


def counts_table(counts: dict[str, list[dict]], command: str) -> str:
    """The exact counts at the nominal pushes, a row per line, with what made them."""
    rows = [[label, count_text(c), ", ".join(str(r["balanced"]) for r in c), which_text(c)]
            for label, c in counts.items()]  # fmt: skip
    return (
        "Counted: each finished trial's final policy mean simulated once at each of its "
        "plant's nominal pushes (no noise; the 16 directions, or fewer where a line's "
        f"`n_forces` says so; {command}). Which: the balanced pushes' indices (the plant's "
        'order of its nominal directions), a trial per group; "-" where the count was '
        "made before `figure6` recorded them:\n\n"
        + table(["line", "balanced, median [min, max] over trials", "per trial", "which"], rows)
    )


def which_text(rows: list[dict]) -> str:
    """``[0 3 5], [0 5]``: each trial's balanced push indices; ``-`` for older counts."""
    if any("which" not in r for r in rows):
        return "-"
    return ", ".join("[" + " ".join(str(i) for i in r["which"]) + "]" for r in rows)


def exact_counts(ctx: Context, key: str = "5b") -> dict[str, list[dict]]:
    """The per-trial counts of the newest finished ``figure6`` run, ``{}`` if none."""
    summary = _figure6_summary(ctx, key)
    return summary.get("balanced_at_end", {}) if summary else {}


TARGET = 0.9  # the Figure 5b check: ">= 90 % of the 16 forces balanced"


def counted_fraction(rows: list[dict]) -> float:
    """The median over a line's trials of the fraction of its nominal pushes balanced."""
    return float(np.median([r["balanced"] / r["of"] for r in rows]))


def count_text(rows: list[dict]) -> str:
    k = [r["balanced"] for r in rows]
    return f"{np.median(k):g} [{min(k)}, {max(k)}] of {rows[0]['of']} ({n_trials(len(k))})"


def figure6_run(ctx: Context, key: str = "5b"):
    runs = [
        r
        for r in ctx.reader.runs_with_role(ctx.name(key), "figure6")
        if r.info.status == "FINISHED"
    ]
    return max(runs, key=lambda r: r.info.start_time) if runs else None


def figure6_artifacts(ctx: Context, key: str = "5b"):
    """``(run, artifact directory, figure6.json)`` of the newest finished ``figure6`` run,
    None if there is none."""
    run = figure6_run(ctx, key)
    directory = ctx.reader.artifact_dir(run) if run is not None else None
    if directory is None or not (directory / "figure6.json").is_file():
        return None
    return run, directory, json.loads((directory / "figure6.json").read_text())


def _figure6_summary(ctx: Context, key: str = "5b") -> dict | None:
    loaded = figure6_artifacts(ctx, key)
    return loaded[2] if loaded else None


def timing(ctx: Context) -> str:
    """Time per trial: the paper's two figures (Figure 4a), then every robot line we ran.

    Wall time depends on what else ran on the machine; the CPU time of the trial's process
    (``cpu_seconds``, logged by trials since the speed issue) is the comparable figure.
    """
    exp = ctx.exp("4a")
    rows = []
    for variant, paper_s in PAPER_TIME.items():
        pts = [] if exp is None else exp.by_variant().get(variant, [])
        x = line(variant, pts, "cost")
        ours = "not run yet" if x is None else f"{duration(x.seconds)} ({x.budget})"
        ratio = "-" if x is None else num(x.seconds / paper_s)
        rows.append([f"{variant} (4a)", duration(paper_s), ours, cpu_text(pts), ratio])
    ctx.rows.append(
        {
            "figure": "time",
            "paper": "VIP-full 10 h, VIP-diag 90 min per trial",
            "ours": "; ".join(f"{r[0]} {r[2]}" for r in rows),
            "check": "-",
        }
    )
    for key in ("4b", "5a", "5b"):
        other = ctx.exp(key)
        if other is None:
            continue
        for variant, pts in other.by_variant().items():
            if pts[0].learner != "vip-i":
                continue
            x = line(variant, pts, "cost")
            if x is not None:
                wall = f"{duration(x.seconds)} ({x.budget})"
                rows.append([f"{variant} ({key})", "-", wall, cpu_text(pts), "-"])
    return "## Time per trial\n\n" + table(
        ["line", "paper", "ours: wall (median over trials)", "ours: CPU", "ours / paper"], rows
    )


def cpu_text(points) -> str:
    """Median CPU per trial; a resumed trial's process counted only from its resume on."""
    cpu = [c for p in points for c in p.cpu_seconds]
    if not cpu:
        return "-"
    resumed = sum(p.resumed for p in points)
    note = f"; {resumed} resumed: CPU since the last resume only" if resumed else ""
    return f"{duration(float(np.median(cpu)))} ({n_trials(len(cpu))}{note})"
