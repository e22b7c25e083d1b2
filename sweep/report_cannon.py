"""The report's Cannon sections: Figures 1 and 2, Figure 3 (+ FD-PG), the 2x2, the line
search (the Cannon sweep is in :mod:`sweep.report_sweeps`)."""

from __future__ import annotations

import json
import shutil

import numpy as np

from sweep import report_plots as plots
from sweep import report_stats
from sweep.density_figures import EXPERIMENT as FIGURES_EXPERIMENT
from sweep.report_lines import (
    PAPER_FIG3,
    Context,
    effective_target_weights,
    line,
    lines_table,
    n_trials,
    num,
    row,
    table,
    yes,
)


def figures_1_2(ctx: Context) -> str:
    runs = [
        r
        for r in ctx.reader.runs_with_role(FIGURES_EXPERIMENT, "figures")
        if r.info.status == "FINISHED"
    ]
    if not runs:
        for f in ("1", "2"):
            ctx.rows.append(
                {
                    "figure": f,
                    "paper": "-",
                    "check": "-",
                    "ours": "not run yet (`vip-sweep figures --store results`)",
                }
            )
        return "## Figures 1 and 2\n\nnot run yet (`vip-sweep figures --out docs --store results`)."
    run = max(runs, key=lambda r: r.info.start_time)
    directory = ctx.reader.artifact_dir(run)
    if directory is None or not (directory / "figures_1_2.json").is_file():
        return "## Figures 1 and 2\n\nthe figures run has no artifacts in this store."
    numbers = json.loads((directory / "figures_1_2.json").read_text())
    images = []
    for name in ("figure1_bimodal.png", "figure2_nonconcave.png"):
        shutil.copyfile(directory / name, ctx.out / ctx.png_dir / name)
        images.append(f"![{name}]({ctx.png_dir}/{name})")
    modes = np.asarray(numbers["figure1"]["modes"])
    dist = {
        k: float(np.linalg.norm(modes - np.asarray(numbers["figure1"][k]["mu"]), axis=1).min())
        for k in ("I", "M")
    }
    commit = run.data.tags.get("vip.git_commit", "?")[:8]
    ok1 = dist["I"] < 0.05 < dist["M"]
    ctx.rows.append(
        {
            "figure": "1",
            "paper": "I on one mode, M between the modes",
            "ours": f"mean to nearest mode: I {num(dist['I'])}, M {num(dist['M'])}",
            "check": yes(ok1),
            "commit": commit,
        }
    )
    f2 = numbers["figure2"]
    s0s = sorted({p["s0"] for p in f2.values()})
    cost = {(p["projection"], p["s0"]): p["cost_at_mean"] for p in f2.values()}
    rows2 = [
        [
            s0,
            num(cost[("I", s0)]),
            num(cost[("M", s0)]),
            "on the ring" if cost[("I", s0)] < 2 else "**inside the ring**",
        ]
        for s0 in s0s
    ]
    off = [s0 for s0 in s0s if cost[("I", s0)] >= 2]
    better = all(cost[("I", s0)] < cost[("M", s0)] for s0 in s0s)
    ctx.rows.append(
        {
            "figure": "2",
            "paper": "I follows the ring at every s0, M averages",
            "ours": "I below M at every s0" if better else "I not below M everywhere",
            "check": yes(better) + (f"; differs at s0 = {off}" if off else ""),
            "commit": commit,
        }
    )
    note = ""
    if off:
        note = (
            f"\n\n**Where ours differs from the paper:** at s0 = {', '.join(map(str, off))} "
            "the I-projection's mean lies inside the ring (cost >= 2, i.e. more than one "
            "ring width off), although still below the M-projection's; the paper's Figure 2 "
            "shows the I-projection on the ring everywhere. At the symmetric slice the two "
            "good actions (0.2 and 0.8) are equally good and the Gaussian sits between them."
        )
    return (
        "## Figures 1 and 2: I- against M-projection (`vip-sweep figures`)\n\n"
        f"{images[0]}\n\n{images[1]}\n\nFigure 1: distance of each projection's mean to the "
        f"nearest mode: I {num(dist['I'])}, M {num(dist['M'])} (commit {commit}).\n\n"
        "Figure 2: the ring cost at the policy's mean for each clamped state s0 "
        "(0 = on the ring):\n\n"
        + table(["s0", "cost at I's mean", "cost at M's mean", "I-projection"], rows2)
        + note
    )


def figure_3(ctx: Context) -> str:
    exp, fd = ctx.exp("3"), ctx.exp("fdpg")
    if exp is None and fd is None:
        return ctx.not_run("3", "VIP-I 0.08 m < VIP-M 0.26 m < CRKR", "3")
    lines = []
    if exp is not None:
        lines = [line(v, pts, "distance") for v, pts in exp.by_variant().items()]
    fd_line = None if fd is None else line("FD-PG", fd.points, "distance")
    lines = [x for x in lines if x is not None]
    panels = [
        {
            "ylabel": "distance to the target [m] (median, 25-75 %)",
            "hlines": [(0.08, "paper: VIP-I 0.08 m"), (0.26, "paper: VIP-M 0.26 m")],
            "log": True,
            "lines": [
                (x.episodes, x.agg, x.legend(PAPER_FIG3.get(x.name), " m"), "-") for x in lines
            ],
        }
    ]
    if fd_line is not None:
        panels.append(
            {
                "ylabel": "distance [m]",
                "log": True,
                "xlog": True,
                "lines": panels[0]["lines"]
                + [
                    (
                        fd_line.episodes,
                        fd_line.agg,
                        fd_line.legend("converges after ~1e5 ep", " m"),
                        "--",
                    )
                ],
            }
        )
    path, rel = ctx.png("figure3_cannon")
    plots.save(plots.curves_figure(panels, "Figure 3: Cannon"), path)
    final = {x.name: x.final[0] for x in lines}
    text = [f"## Figure 3: Cannon (`{ctx.config('3')}`, `{ctx.config('fdpg')}`)\n", f"![]({rel})\n"]
    if exp is None:
        text.append(f"VIP-I / VIP-M / CRKR: not run yet (`vip-sweep run {ctx.config('3')}`).")
    paper = "VIP-I 0.08 m, VIP-M 0.26 m, CRKR worse"
    ours = ", ".join(f"{k} {num(v)} m" for k, v in final.items())
    if {"VIP-I", "VIP-M", "CRKR"} <= final.keys():
        i, m, c = final["VIP-I"], final["VIP-M"], final["CRKR"]
        check = f"VIP-I <= 0.08 m: {yes(i <= 0.08)}; VIP-I < VIP-M < CRKR: {yes(i < m < c)}"
        row(ctx, "3", paper, ours, check, lines)
    elif exp is not None:
        missing = sorted({"VIP-I", "VIP-M", "CRKR"} - final.keys())
        row(ctx, "3", paper, ours, f"incomplete: {', '.join(missing)} not in the store", lines)
    if exp is not None:
        tw = {p.variant: effective_target_weights(p) for p in exp.points}
        text.append(
            f"Headline variants: VIP-I uses `target_weights={tw.get('VIP-I')}`, VIP-M "
            f"`target_weights={tw.get('VIP-M')}` (see the 2x2 below).\n"
        )
    if fd_line is not None:
        row(
            ctx,
            "3 (FD-PG)",
            "converges after ~1e5 episodes, worse than VIP",
            f"FD-PG {fd_line.final_text} m after {fd_line.episodes[-1]} ep",
            "-",
            [fd_line],
        )
    else:
        ctx.not_run("3 (FD-PG)", "converges after ~1e5 episodes", "fdpg")
    shown = lines + ([fd_line] if fd_line else [])
    return "\n".join(text) + "\n" + lines_table(shown, PAPER_FIG3, "distance [m]")


def target_weights(ctx: Context) -> str:
    exp = ctx.exp("tw")
    if exp is None:
        return ctx.not_run("3 (2x2)", "I and M differ only in the projection", "tw")
    cells, lines = {}, []
    for p in exp.points:
        x = line(p.label, [p], "distance")
        if x is not None:
            cells[(p.learner, effective_target_weights(p))] = x
            lines.append(x)
    rows = []
    for learner, default in (("vip-i", "model"), ("vip-m", "v")):
        r = [learner.upper()]
        for tw in ("v", "model"):
            x = cells.get((learner, tw))
            mark = " (default)" if tw == default else ""
            r.append("not run" if x is None else f"{x.final_text}{mark}, {n_trials(x.n_trials)}")
        rows.append(r)
    same = {k: cells[k].final[0] for k in cells}
    verdict = "-"
    if len(same) == 4:
        verdict = (
            f"with v: I {num(same[('vip-i', 'v')])} vs M {num(same[('vip-m', 'v')])}; "
            f"with model: I {num(same[('vip-i', 'model')])} vs M "
            f"{num(same[('vip-m', 'model')])}"
        )
    row(ctx, "3 (2x2)", "the projection is the only difference", verdict, "-", lines)
    return (
        f"## Figure 3's fairness check: projection x target_weights (`{ctx.config('tw')}`)\n\n"
        "Final distance [m], median [25 %, 75 %] over trials. The headline Figure 3 lines use "
        "each projection's default: VIP-I `model`, VIP-M `v`; the paper's literal reading "
        "(Section 4.2) is `v` for both.\n\n"
        + table(["", "target_weights=v", "target_weights=model"], rows)
        + "\n\n"
        + report_stats.how_sure_text(_pairs(cells), what="final distances")
    )


def _pairs(cells: dict) -> list:
    """The 2x2's I-against-M comparisons: each projection's default, then each column."""
    wanted = [("defaults (I model, M v)", "model", "v"), ("both v", "v", "v")]
    wanted.append(("both model", "model", "model"))
    return [
        (what, cells[("vip-i", tw_i)], cells[("vip-m", tw_m)])
        for what, tw_i, tw_m in wanted
        if ("vip-i", tw_i) in cells and ("vip-m", tw_m) in cells
    ]


def line_search(ctx: Context) -> str:
    """VIP-I with the default line search against "bb" (ours, see vip.optimize)."""
    exp = ctx.exp("ls")
    if exp is None:
        return ctx.not_run("3 (line search)", "(not in the paper)", "ls")
    found = {}
    for p in exp.points:
        x = line(f"line_search={p.param('line_search')}", [p], "distance")
        if x is not None:
            cpu = float(np.median(p.cpu_seconds)) if p.cpu_seconds else float("nan")
            found[str(p.param("line_search"))] = (x, cpu)
    if not found:
        return ctx.not_run("3 (line search)", "(not in the paper)", "ls")
    rows = [
        [rule, x.final_text, x.trials_text, f"{num(cpu)} s", x.commit_text()]
        for rule, (x, cpu) in sorted(found.items())
    ]
    verdict = "-"
    if {"double", "bb"} <= found.keys():
        (d, d_cpu), (b, b_cpu) = found["double"], found["bb"]
        verdict = (
            f"bb {num(b.final[0])} m vs double {num(d.final[0])} m; "
            f"CPU per trial {num(d_cpu / b_cpu)}x less"
        )
    ctx.rows.append(
        {"figure": "3 (line search)", "paper": "(not in the paper)", "ours": verdict, "check": "-"}
    )
    return (
        f"## VIP-I's line search, ours (`{ctx.config('ls')}`)\n\n"
        "The paper's optimiser is gradient descent with a line search, 10 iterations; the "
        "rule for the first trial step is ours. `double` (the default, what every other "
        "number here ran with) against `bb` (Barzilai-Borwein), on Figure 3's setting; "
        "the two differ only in `line_search`. Final distance [m], median [25 %, 75 %]; "
        "CPU seconds of the trial process, median over trials (shared machine):\n\n"
        + table(["line_search", "final distance [m]", "trials", "CPU s / trial", "commit"], rows)
    )
