"""The report's Figure 6 section: the learned 4-link strategies, and whether they differ.

Two ``vip-sweep figure6`` runs are drawn when the store has them: Figure 5b's (the paper's
settings, ``vip-sweep figure6``) and Figure 5b from the stiff start's (ours,
``vip-sweep figure6 --figure 5b-start``), where VIP balances pushes at all. The paper's
claim, "different strategies for different forces", is then tested by playing every push's
learned plan at every other push (:mod:`sweep.strategies`): if one plan does as well at
every push, the policy learned one strategy, whatever its plans look like. Decision: the
summary's check compares the own plans with one plan for every push chosen without the
push it is scored on (:func:`sweep.strategies.held_out_single`); the best single plan
chosen on all the pushes is shown as a bound, and the plan averaged over the pushes beside
it (averaging plans of a nonlinear task can make a plan worse than any of them, so beating
it is weak evidence).
"""

from __future__ import annotations

import os
import shutil

import numpy as np

from sweep.report_lines import Context, num, table
from sweep.report_robots import figure6_artifacts
from sweep.report_torque_scale import set_apart_labels

PAPER = "different strategies for different forces"
SOURCES = {
    "5b": "Figure 5b's settings (the default start, 25 N s)",
    "5b-start": "Figure 5b from the stiff start (ours)",
}


def _pushes_table(ctx: Context, directory, pushes: list[dict]) -> str:
    rows = []
    for p in pushes:
        html = directory / p["html"]
        link = os.path.relpath(html, ctx.out) if html.is_file() else p["html"]
        # one page plays every push in turn (figure6 runs before it had a page each)
        when = " {:.1f}-{:.1f} s".format(*p["play"]) if "play" in p else ""
        rows.append(
            [
                p["index"],
                np.round(p["force"], 1).tolist(),
                p["status"],
                f"{p['fall_time']:.2f}",
                num(p["cost"]),
                f"[animation]({link}){when}",
            ]
        )
    return table(["push", "F [N s]", "outcome", "T [s]", "cost", "Meshcat"], rows)


def own_beats(row: dict, other: str) -> bool:
    """The own plans balance more pushes than ``other`` (``held_out`` or ``mean_plan``), or
    as many at a lower mean cost."""
    return row["own"] > row[other] or (
        row["own"] == row[other] and row["own_cost"] < row[f"{other}_cost"]
    )


def swap_table(by_trial: dict[tuple[str, str], list[dict]]) -> str:
    rows = []
    for (where, label), trials in by_trial.items():
        for r in trials:
            sd = r["spread"]
            explore = num(r["exploration_sd"]) if r.get("exploration_sd") else "-"
            rows.append(
                [
                    f"{label} ({where})",
                    r["trial"],
                    f"{r['own']} / {r['held_out']} / {r['mean_plan']} / {r['most_balanced']} "
                    f"of {r['of']}",
                    f"{num(r['own_cost'])} / {num(r['held_out_cost'])} / "
                    f"{num(r['mean_plan_cost'])} / {num(r['best_single_cost'])} "
                    f"(push {r['best_plan']})",
                    f"{r['own_cheapest']} of {r['of']}",
                    f"{num(sd['median'])}, {num(sd['max'])} (exploration {explore})",
                    "yes" if own_beats(r, "held_out") else "no",
                    "yes" if own_beats(r, "mean_plan") else "no",
                ]
            )
    header = [
        "line",
        "trial",
        "balanced: own / one plan held out / mean plan / most by one plan",
        "mean cost: own / one plan held out / mean plan / best single",
        "own plan cheapest at",
        "plan sd across pushes: median, max",
        "own beats held out",
        "own beats mean plan",
    ]
    return table(header, rows)


def _reading(by_trial: dict[tuple[str, str], list[dict]]) -> str:
    """What the best trial's row says, in words: is one plan enough for its pushes?"""
    (where, label), best = max(
        ((key, r) for key, rows in by_trial.items() for r in rows),
        key=lambda kr: (kr[1]["own"], -kr[1]["own_cost"]),
    )
    which = f"{label} ({where}) trial {best['trial']}"
    if best["most_balanced"] < best["own"]:
        return (
            f" The trial that balances the most pushes with its own plans, {which} "
            f"({best['own']} of {best['of']}): no single plan balances as many (at most "
            f"{best['most_balanced']}), so its pushes need more than one strategy, and it "
            "learned them."
        )
    return (
        f" The trial that balances the most pushes with its own plans, {which} "
        f"({best['own']} of {best['of']}): one plan balances as many "
        f"({best['most_balanced']}), so those pushes do not need several strategies; this "
        "says what the policy learned there (one strategy, varied), not that VIP cannot "
        "learn several."
    )


def _source(ctx: Context, key: str) -> tuple[str, dict | None, str | None]:
    """The subsection of one figure6 run, its summary, and its commit."""
    loaded = figure6_artifacts(ctx, key)
    if loaded is None:
        return "", None, None
    run, directory, summary = loaded
    stem = "figure6_four_link" if key == "5b" else "figure6_four_link_start"
    path, rel = ctx.png(stem)
    shutil.copyfile(directory / "figure6_four_link.png", path)
    text = (
        f"### {SOURCES[key]}: {summary.get('line', 'VIP')} trial {summary['trial']}\n\n"
        f"![]({rel})\n\n"
        f"`vip-sweep figure6{' --figure 5b-start' if key != '5b' else ''} --store results`: "
        "the best trial of the learner's lines on our robot (the most pushes learned, then the "
        "highest final "
        "success, then the lowest final cost; the paper's Figure 6 shows VIP's), its plans for the "
        "pushes with the largest share on the shank, thigh, trunk and arms; the Meshcat "
        "animation (an artifact of the MLflow run) plays them in turn, at the times given.\n\n"
        + _pushes_table(ctx, directory, summary["pushes"])
    )
    swap = summary.get("swap")
    if (directory / "figure6_swap.png").is_file() and swap and swap["of"] > 1 and swap["own"]:
        path, rel = ctx.png(stem + "_swap")
        shutil.copyfile(directory / "figure6_swap.png", path)
        text += f"\n\nEvery push's plan played at every push (this trial):\n\n![]({rel})"
    commit = run.data.tags.get("vip.git_commit", "?")[:8]
    return text, summary, commit


def figure_6(ctx: Context) -> str:
    parts, ours, checks, commits, by_trial = [], [], [], [], {}
    for key in SOURCES:
        text, summary, commit = _source(ctx, key)
        if summary is None:
            continue
        parts.append(text)
        commits.append(commit)
        pushes = summary["pushes"]
        balanced = sum(p["status"] == "balanced" for p in pushes)
        where = "5b" if key == "5b" else "5b from the stiff start"
        ours.append(
            f"{where}: {balanced} of the {len(pushes)} drawn pushes balanced "
            f"({summary.get('line', 'VIP')} trial {summary['trial']})"
        )
        swap = summary.get("swap")
        if swap and swap["of"] > 1 and swap["own"] > 0 and "held_out" in swap:
            ours.append(
                f"its plans swapped: own {swap['own']}, one plan held out {swap['held_out']}, "
                f"mean plan {swap['mean_plan']} of {swap['of']} balanced; mean cost own "
                f"{num(swap['own_cost'])}, held out {num(swap['held_out_cost'])}, mean plan "
                f"{num(swap['mean_plan_cost'])}"
            )
            verdict = "yes" if own_beats(swap, "held_out") else "**no**"
            checks.append(f"own plans beat one plan for all, held out ({where}): {verdict}")
        other = set_apart_labels(ctx.exp(key))  # Figure 6 is of our robot, push shown
        for label, rows in summary.get("swap_by_trial", {}).items():
            if label in other:
                continue
            rows = [r for r in rows if "held_out" in r]  # figure6 runs before held_out: none
            if any(r["own"] > 0 for r in rows):
                by_trial[(where, label)] = rows
    if not parts:
        hint = f"not run yet (`vip-sweep figure6 --store results{' --smoke' if ctx.smoke else ''}`)"
        ctx.rows.append({"figure": "6", "paper": PAPER, "ours": hint, "check": "-"})
        return f"## Figure 6\n\n{hint}; it needs a finished Figure 5b run."
    ctx.rows.append(
        {
            "figure": "6",
            "paper": PAPER,
            "ours": "; ".join(ours),
            "check": "; ".join(checks) or "-",
            "commit": ", ".join(sorted(set(commits))),
        }
    )
    text = "## Figure 6: learned 4-link strategies (`vip-sweep figure6`)\n\n" + "\n\n".join(parts)
    if by_trial:
        counted = [r for rows in by_trial.values() for r in rows if r["own"] > 0]
        held = sum(own_beats(r, "held_out") for r in counted)
        mean = sum(own_beats(r, "mean_plan") for r in counted)
        text += (
            "\n\n### One strategy or several? (ours, `sweep.strategies`)\n\n"
            "The paper's Figure 6 shows different strategies for different forces. We test "
            "this by playing the plan each push's final policy mean gives (nominal push, no "
            "noise) at every other push of its trial. The own plans are set against one plan "
            "for every push chosen without the push it is scored on (for each push, the other "
            "pushes' plan of the lowest mean cost over the other pushes: *held out*), the plan "
            "averaged over the pushes, and, as a bound, the best single plan chosen on all the "
            "pushes. If one plan balances the pushes as cheaply, the policy has learned one "
            'strategy, however much its plans differ. "Own beats": more pushes balanced, or '
            "as many at a lower mean cost. Of the trials that balance at least one push with "
            f"their own plans, the own plans beat the held-out plan in {held} of "
            f"{len(counted)} and the mean plan in {mean}.{_reading(by_trial)}\n\n"
            + swap_table(by_trial)
        )
    return text
