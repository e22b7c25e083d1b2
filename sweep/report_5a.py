"""The report's Figure 5a section: VIP-I against VIP-M on the 2-link multi-force task,
VIP-single, the peers, and the projection x ``target_weights`` 2x2 behind the headline.

The headline lines ``VIP-I`` and ``VIP-M`` use each projection's default ``target_weights``
(I ``model``, M ``v``), so they differ in more than the projection. The config's
``VIP-I (v)`` and ``VIP-M (model)`` complete the 2x2; the section compares the projections
within each column (everything else equal) as well as with the defaults, and the summary
row says which comparison each number is.
"""

from __future__ import annotations

from sweep import report_plots as plots
from sweep import report_stats
from sweep.report_lines import (
    PAPER_5A,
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

PAPER_5A_LINES = {"VIP-I": "reward -51.2", "VIP-M": "reward -62.1", "VIP-single": "~ VIP-I"}
DEFAULT_TW = {"vip-i": "model", "vip-m": "v"}


def margin(c_i: float, c_m: float) -> float:
    """``(C_M - C_I) / |C_M|``: how much lower the I-projection's cost is, relative to M's."""
    return (c_m - c_i) / abs(c_m)


def two_by_two(variants: dict, cost: dict, succ: dict) -> dict:
    """``{(learner, target_weights): (variant, cost line, success line)}`` of the VIP lines
    that are one sweep point each (VIP-single is several and stays out)."""
    cells = {}
    for name, point in _single_vip_lines(variants, cost):
        if point.param("situations_per_batch") is not None:
            continue  # another batch reading: compared on its own (one_policy_a_batch)
        cells[(point.learner, effective_target_weights(point))] = (
            name,
            cost[name],
            succ.get(name),
        )
    return cells


def _plant_params(point) -> dict:
    return {k: v for k, v in point.params.items() if k.startswith("plant.")}


def _single_vip_lines(variants: dict, cost: dict):
    """``(variant, point)`` of the VIP lines that are one sweep point each and have a cost
    line, on the headline VIP-I's plant (VIP-single is several points and stays out, as
    does a line on another range of pushes)."""
    head = variants.get("VIP-I")
    plant = None if not head else _plant_params(head[0])
    for name, pts in variants.items():
        if len(pts) == 1 and pts[0].learner in DEFAULT_TW and name in cost:
            if plant is None or _plant_params(pts[0]) == plant:
                yield name, pts[0]


def one_policy_a_batch(variants: dict, cost: dict) -> dict:
    """``{learner: (variant, cost line)}`` of the single-point VIP lines run with one
    situation a batch (``budget.situations_per_batch: 1``, our reading of Section 5.1's
    "30 samples from the currently estimated policy"), at their default target_weights."""
    found = {}
    for name, point in _single_vip_lines(variants, cost):
        if str(point.param("situations_per_batch")) != "1":
            continue
        if effective_target_weights(point) == DEFAULT_TW[point.learner]:
            found[point.learner] = (name, cost[name])
    return found


def figure_5a(ctx: Context) -> str:
    paper = "I -51.2 vs M -62.1 (I better by ~20 %); VIP-single slightly worse than I"
    exp = ctx.exp("5a")
    if exp is None:
        return ctx.not_run("5a", paper, "5a")
    variants = exp.by_variant()
    cost = {v: line(v, pts, "cost") for v, pts in variants.items()}
    succ = {v: line(v, pts, "success") for v, pts in variants.items()}
    cost = {k: v for k, v in cost.items() if v is not None}
    if not cost:  # the experiment exists, no trial has finished yet
        return ctx.not_run("5a", paper, "5a")
    panels = [
        {
            "ylabel": "cost (median, 25-75 %)",
            "log": True,
            "lines": [
                (x.episodes, x.agg, x.legend(PAPER_5A_LINES.get(x.name)), "-")
                for x in cost.values()
            ],
        },
        {
            "ylabel": "balanced (fraction of the evaluation pushes)",
            "fraction": True,
            "lines": [
                (x.episodes, x.agg, f"{x.name}: {num(x.final[0])}", "-")
                for x in succ.values()
                if x is not None
            ],
        },
    ]
    path, rel = ctx.png("figure5a_two_link_multi_force")
    plots.save(plots.curves_figure(panels, "Figure 5a: 2-link, F ~ U[0, 25] N s"), path)
    ours, check = "-", "-"
    r_i, r_m = PAPER_5A
    paper_rel = (r_i - r_m) / abs(r_m)
    if "VIP-I" in cost and "VIP-M" in cost:
        c_i, c_m = cost["VIP-I"].final[0], cost["VIP-M"].final[0]
        ours = (
            f"defaults (I model, M v): cost I {num(c_i)} vs M {num(c_m)}: I lower by "
            f"{100 * margin(c_i, c_m):.1f} % (paper: {100 * paper_rel:.1f} % of M's, "
            f"{100 * (r_i - r_m) / abs(r_i):.1f} % of I's)"
        )
        s = {k: v.final[0] for k, v in succ.items() if v is not None}
        if s:
            ours += "; balanced " + ", ".join(f"{k} {num(v)}" for k, v in s.items())
        check = f"I better than M: {yes(c_i < c_m)}"
        if "VIP-single" in cost:  # the paper: VIP-single slightly worse than VIP-I
            c_s = cost["VIP-single"].final[0]
            ours += f"; VIP-single {num(c_s)} (mean over its points)"
            check += f"; VIP-single worse than VIP-I: {yes(c_s > c_i)}"
    cells = two_by_two(variants, cost, succ)
    same = [
        (tw, cells[("vip-i", tw)][1].final[0], cells[("vip-m", tw)][1].final[0])
        for tw in ("v", "model")
        if ("vip-i", tw) in cells and ("vip-m", tw) in cells
    ]
    for tw, c_i, c_m in same:
        ours += f"; both {tw}: I {num(c_i)} vs M {num(c_m)} ({100 * margin(c_i, c_m):.1f} %)"
        check += f"; with {tw}: {yes(c_i < c_m)}"
    one = one_policy_a_batch(variants, cost)
    if "vip-i" in one and "vip-m" in one:
        x_i, x_m = one["vip-i"][1], one["vip-m"][1]
        c_i, c_m = x_i.final[0], x_m.final[0]
        sure = report_stats.compare(x_i.per_trial, x_m.per_trial)
        p = "" if sure is None else f", p = {sure.p:.2g}"
        ours += (
            f"; one policy a batch: I {num(c_i)} vs M {num(c_m)} "
            f"({100 * margin(c_i, c_m):.1f} %{p})"
        )
        check += f"; one policy a batch: {yes(c_i < c_m)}"
    row(ctx, "5a", paper, ours, check, list(cost.values()))
    n_single = len(variants.get("VIP-single", []))
    text = (
        f"## Figure 5a (`{ctx.config('5a')}`)\n\n![]({rel})\n\nVIP-single: the per-trial "
        f"mean over its {n_single} single-force sweep points (trial i of each point shares "
        "its seeds), then median and quartiles over trials. Relative margin = (C_M - C_I) / "
        "|C_M| on our costs, against (R_I - R_M) / |R_M| on the paper's rewards. Lines "
        'named "one policy a batch" (ours): every batch of 30 is one situation '
        "(`budget.situations_per_batch: 1`), so VIP computes one policy a batch and samples "
        "it 30 times, our reading of Section 5.1's \"we always create 30 samples from the "
        'currently estimated policy"; the other lines draw 30 situations a batch.'
        + _other_ranges_text(variants, cost)
        + "\n\n"
        + lines_table(list(cost.values()), {}, "cost")
        + "\n\nSuccess (balanced fraction):\n\n"
        + lines_table([x for x in succ.values() if x is not None], {}, "balanced")
    )
    pairs = comparisons(cost, cells, one)
    text += (
        "\n\n"
        + _two_by_two_text(cells)
        + "\n\n"
        + report_stats.how_sure_text(
            pairs, note="; the paper's ~20 % margin is one that a few trials may not show"
        )
    )
    peers = peer_comparisons(variants, cost)
    if peers:
        text += "\n\n" + report_stats.how_sure_text(
            peers,
            note="; both with 30 situations a batch, the same budget and seeds",
            first="VIP-I",
            second="peer",
        )
    if "VIP-I" in cost and "VIP-single" in cost:  # the paper: I "slightly" below VIP-single
        text += "\n\n" + report_stats.how_sure_text(
            [("VIP-I against VIP-single", cost["VIP-I"], cost["VIP-single"])],
            note=(
                f"; the paper's ordering; VIP-single's trial i is the mean over its "
                f"{len(variants['VIP-single'])} points, whose noise takes the top force past "
                "VIP-I's range, which if anything favours VIP-I"
            ),
            first="VIP-I",
            second="VIP-single",
        )
    return text


def _other_ranges_text(variants: dict, cost: dict) -> str:
    """A sentence on the single-point lines trained on another plant than VIP-I's (another
    range of pushes): their costs average other pushes, so only the band table compares."""
    head = variants.get("VIP-I")
    if not head:
        return ""
    plant = _plant_params(head[0])
    other = [
        name
        for name, pts in variants.items()
        if len(pts) == 1 and name in cost and _plant_params(pts[0]) != plant
    ]
    if not other:
        return ""
    names = ", ".join(f"`{n}`" for n in other)
    return (
        f" {names} (ours) learned and were evaluated on another range of pushes than VIP-I "
        "(their plant options: "
        + "; ".join(
            ", ".join(f"{k} {v}" for k, v in sorted(_plant_params(variants[n][0]).items()))
            for n in other
        )
        + "), so their costs average other pushes and are not comparable with the other "
        "lines'; the band-by-band section below compares them push by push."
    )


PEERS = ("creps", "ccmaes")  # today's contextual policy search (vip.creps, vip.ccmaes)


def peer_comparisons(variants: dict, cost: dict) -> list[tuple[str, object, object]]:
    """``(what, VIP-I line, peer line)``: the headline VIP-I against each peer at its
    defaults (not in the paper; its Figure 5a has the projections only)."""
    if "VIP-I" not in cost:
        return []
    return [
        (f"VIP-I against {v}", cost["VIP-I"], cost[v])
        for v, pts in variants.items()
        if v in cost and pts[0].learner in PEERS
    ]


def comparisons(cost: dict, cells: dict, one: dict) -> list[tuple[str, object, object]]:
    """``(what, I line, M line)`` of every I-against-M comparison the section makes: the
    headline defaults, each ``target_weights`` column of the 2x2, one policy a batch."""
    out = []
    if "VIP-I" in cost and "VIP-M" in cost:
        out.append(("defaults (I model, M v)", cost["VIP-I"], cost["VIP-M"]))
    for tw in ("v", "model"):
        if ("vip-i", tw) in cells and ("vip-m", tw) in cells:
            out.append((f"both {tw}", cells[("vip-i", tw)][1], cells[("vip-m", tw)][1]))
    if "vip-i" in one and "vip-m" in one:
        out.append(("one policy a batch (defaults)", one["vip-i"][1], one["vip-m"][1]))
    return out


def _two_by_two_text(cells: dict) -> str:
    rows = []
    for learner in ("vip-i", "vip-m"):
        r = [learner.upper()]
        for tw in ("v", "model"):
            cell = cells.get((learner, tw))
            if cell is None:
                r.append("not run")
                continue
            name, c, s = cell
            mark = " (default)" if tw == DEFAULT_TW[learner] else ""
            balanced = "" if s is None else f", balanced {num(s.final[0])}"
            r.append(f"{c.final_text}{balanced}{mark}: `{name}`, {n_trials(c.n_trials)}")
        rows.append(r)
    margins = []
    for tw in ("v", "model"):
        if ("vip-i", tw) in cells and ("vip-m", tw) in cells:
            c_i, c_m = cells[("vip-i", tw)][1].final[0], cells[("vip-m", tw)][1].final[0]
            margins.append(f"with `{tw}` for both, I is lower by {100 * margin(c_i, c_m):.1f} %")
    said = ("; ".join(margins) + ".") if margins else "the like-with-like cells are not run yet."
    said = said[0].upper() + said[1:]
    return (
        "Projection x `target_weights` (final cost, median [25 %, 75 %]): the headline lines "
        "use each projection's default, so only a column compares the projections with "
        f"everything else equal. {said}\n\n"
        + table(["", "target_weights=v", "target_weights=model"], rows)
    )
