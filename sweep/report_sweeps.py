"""The sweeps the paper does not show (issue 8): which settings VIP is sensitive to.

- The Cannon (``configs/sweep_cannon.yaml``): projection x ``n_act`` x ``P_z`` x ``N`` at
  Figure 3's budget, heat maps of the final median distance per (``n_act``, ``P_z``), one
  per ``N`` and projection.
- The 2-link multi-force task of Figure 5a (``configs/sweep_two_link.yaml``): VIP-I over
  ``n_act`` x ``P_z``, VIP-M over ``n_act`` (``P_z`` is an I-projection option), at
  Figure 5a's budget; a heat map of VIP-I's final median cost, a table of every point with
  its success rate, and Figure 5a's own lines over the same trials beside the point that
  is their setting.

Each has a sensitivity table: per hyperparameter, the median over all other settings of
the points' final medians, per value, and the worst / best ratio.
"""

from __future__ import annotations

import numpy as np

from sweep import report_plots as plots
from sweep.report_lines import Context, duration, line, n_trials, num, row, table, yes
from sweep.report_robots import cpu_text

CANNON = ("projection", "N", "n_act", "P_z")  # the Cannon sweep's settings, in recs order
TWO_LINK = ("projection", "n_act", "P_z")  # the 2-link sweep's
TWO_LINK_TRIALS = 3  # the trials a point the 2-link sweep's check asks for


def _projection(point) -> str:
    return "VIP-I" if point.learner == "vip-i" else "VIP-M"


def sweep_heatmaps(ctx: Context) -> str:
    """The Cannon sweep's section and summary row."""
    exp = ctx.exp("sweep")
    if exp is None:
        return ctx.not_run("sweep", "(not in the paper)", "sweep")
    recs = []
    for p in exp.points:
        x = line(p.label, [p], "distance")
        if x is None:
            continue
        setting = (float(p.param("N")), float(p.param("n_act")), float(p.param("P_z")))
        recs.append((_projection(p), *setting, x.final[0], x.n_trials, x))
    if not recs:
        return ctx.not_run("sweep", "(not in the paper)", "sweep")
    n_acts, pzs = sorted({r[2] for r in recs}), sorted({r[3] for r in recs})
    panels = {}
    for proj, N, n_act, P_z, value, _, _ in recs:
        grid = panels.setdefault((proj, f"{N:g}"), np.full((len(n_acts), len(pzs)), np.nan))
        grid[n_acts.index(n_act), pzs.index(P_z)] = value
    path, rel = ctx.png("sweep_cannon_heatmaps")
    title = "Cannon sweep: final median distance [m] per (n_act, P_z)"
    plots.save(plots.heatmaps(panels, n_acts, pzs, "n_act", "P_z", title, "distance [m]"), path)
    sens = sensitivity(recs)
    min_trials = min(r[5] for r in recs)
    best = min(recs, key=lambda r: r[4])
    row(
        ctx,
        "sweep",
        "(not in the paper)",
        f"best {best[6].name}: {num(best[4])} m; {len(recs)} points",
        f">= 10 trials a point: {yes(min_trials >= 10)}",
        [r[6] for r in recs[:1]],
    )
    return (
        f"## The sweep the paper does not show (`{ctx.config('sweep')}`)\n\n![]({rel})\n\n"
        + _same_trials_text(exp.points, "P_z")
        + "Sensitivity: the median over all other settings of the final median distance [m], "
        "per value of each hyperparameter, and the ratio of the worst to the best value:\n\n"
        + table(["hyperparameter", "median final distance per value", "worst / best"], sens)
    )


def two_link_sweep(ctx: Context) -> str:
    """The 2-link multi-force sweep's section and summary row; "not run yet" before it.

    Decisions: VIP-M's points are in the table and the projection's sensitivity row, not in
    the heat map (it has no ``P_z`` axis); the success rate (the balanced fraction of the
    evaluated policy) is beside the cost in the table, since the cost of a fall dominates
    the median cost (Figure 5a reports both). CPU per trial beside the wall time: two
    drivers or a test run sharing the two cores stretch the wall time, not the CPU.
    """
    exp = ctx.exp("sweep2")
    if exp is None:
        return ctx.not_run("sweep (2-link)", "(not in the paper)", "sweep2")
    recs, rows = [], []
    for p in exp.points:
        cost, success = line(p.label, [p], "cost"), line(p.label, [p], "success")
        if cost is None:
            continue
        proj = _projection(p)
        n_act, P_z = float(p.param("n_act")), float(p.param("P_z"))
        recs.append((proj, n_act, P_z, cost.final[0], cost.n_trials, cost))
        cells = [proj, f"{n_act:g}", f"{P_z:g}" if proj == "VIP-I" else "-", cost.final_text]
        cells += ["-" if success is None else success.final_text, cost.trials_text]
        rows.append(cells + [duration(cost.seconds), cpu_text([p]), cost.commit_text()])
    if not recs:
        return ctx.not_run("sweep (2-link)", "(not in the paper)", "sweep2")
    config = ctx.config("sweep2")
    text = f"## The sweep the paper does not show, 2-link multi-force (`{config}`)\n\n"
    vip_i = [r for r in recs if r[0] == "VIP-I"]
    if vip_i:
        # the axes span every VIP-I point of the store, finished or not: a cell not run is "-"
        grid_of = [_setting(p)[1:] for p in exp.points if p.learner == "vip-i"]
        n_acts, pzs = sorted({g[0] for g in grid_of}), sorted({g[1] for g in grid_of})
        grid = np.full((len(n_acts), len(pzs)), np.nan)
        for _, n_act, P_z, value, _, _ in vip_i:
            grid[n_acts.index(n_act), pzs.index(P_z)] = value
        counts = sorted({r[4] for r in vip_i})
        k = "-".join(str(n) for n in sorted({counts[0], counts[-1]}))
        title = f"2-link multi-force: VIP-I's final median cost per (n_act, P_z), {k} trial"
        title += "" if k == "1" else "s"
        path, rel = ctx.png("sweep_two_link_heatmap")
        panels = {("VIP-I", f"{exp.points[0].param('episodes')}"): grid}
        plots.save(
            plots.heatmaps(panels, n_acts, pzs, "n_act", "P_z", title, "cost", "episodes"), path
        )
        text += f"![]({rel})\n\n"
    best = min(recs, key=lambda r: r[3])
    min_trials = min(r[4] for r in recs)
    row(
        ctx,
        "sweep (2-link)",
        "(not in the paper)",
        f"best {best[5].name}: cost {num(best[3])}; {len(recs)} points",
        f">= {TWO_LINK_TRIALS} trials a point: {yes(min_trials >= TWO_LINK_TRIALS)}",
        [r[5] for r in recs],
    )
    header = ["projection", "n_act", "P_z", "final cost", "final balanced", "trials"]
    header += ["time/trial", "CPU/trial", "commit"]
    sens = sensitivity(recs, TWO_LINK)
    return (
        text + "Every point is Figure 5a's setting (forces U[0, 25] N s, 30 situations a batch) "
        f"but for the swept value ({recs[0][5].budget}); the same seeds at every point. "
        "Final cost and balanced fraction, median [25 %, 75 %] over trials:\n\n"
        + table(header, [rows[i] for i in sorted(range(len(recs)), key=lambda i: recs[i][:3])])
        + "\n\n"
        + _same_trials_text(exp.points, "P_z")
        + _against_5a(ctx, exp)
        + "Sensitivity: the median over all other settings of the final median cost, per "
        "value of each hyperparameter, and the ratio of the worst to the best value:\n\n"
        + table(["hyperparameter", "median final cost per value", "worst / best"], sens)
    )


def _setting(point) -> tuple:
    """What a 2-link sweep point sets: the learner, ``n_act`` and, for VIP-I, ``P_z``."""
    keys = ("n_act", "P_z") if point.learner == "vip-i" else ("n_act",)
    return (point.learner, *(float(point.param(k, "nan")) for k in keys))


def _against_5a(ctx: Context, exp) -> str:
    """Figure 5a's VIP-I and VIP-M beside the sweep's points at their settings, trial by
    trial (the same seeds and settings; equal numbers where the code version is equal),
    and each one's final cost over all its trials.

    Decision: Figure 5a's trials at a sweep point's setting are the only measure here of
    how far one point's median moves from seed to seed, so their quartiles are printed
    as the yardstick for the sweep's medians of a few trials (no test across points: at 3
    trials a point a rank test cannot reach p < 0.05 between two points)."""
    fig5a = ctx.exp("5a")
    variants = {} if fig5a is None else fig5a.by_variant()
    here = {_setting(p): p for p in exp.points}
    found = []
    for name in ("VIP-I", "VIP-M"):
        theirs = variants.get(name, [None])[0]
        mine = None if theirs is None else here.get(_setting(theirs))
        if mine is None:
            continue
        a, b = mine.final_by_trial(), theirs.final_by_trial()
        cells = "; ".join(f"trial {i} {num(a[i])} / {num(b[i])}" for i in a if i in b)
        if not cells:
            continue
        text = f"`{mine.label}` is Figure 5a's {name} (final cost here / there): {cells}"
        over = line(name, [theirs], "cost")
        if over is not None and over.n_trials > len(a):
            text += (
                f" (Figure 5a's {name} over its {n_trials(over.n_trials)}: "
                f"{over.final_text}, the seed-to-seed spread of one point)"
            )
        found.append(text)
    return ("; ".join(found) + ".\n\n") if found else ""


def same_trials(points, swept: str) -> list[tuple[object, object, int]]:
    """Pairs of points that differ only in ``swept`` and whose every common trial has the
    same cost curve to the last digit, with the number of common trials: between their two
    values ``swept`` changed no digit of the result (for ``P_z``, the clamp of ``log p_R``
    at ``-P_z``, :func:`vip.reward.clamp_log_target`)."""

    def rest(p):
        skip = ("label", "trials", swept)
        return {k: v for k, v in p.params.items() if k not in skip and not k.startswith("vip.")}

    done = [p for p in points if p.n_trials]
    pairs = []
    for i, a in enumerate(done):
        for b in done[i + 1 :]:
            if rest(a) != rest(b):
                continue
            ca = dict(zip(a.trial_index, a.curves, strict=True))
            cb = dict(zip(b.trial_index, b.curves, strict=True))
            common = [t for t in ca if t in cb]
            if common and all(np.array_equal(ca[t]["cost"], cb[t]["cost"]) for t in common):
                pairs.append((a, b, len(common)))
    return pairs


def _same_trials_text(points, swept: str) -> str:
    pairs = same_trials(points, swept)
    if not pairs:
        return ""
    cells = "; ".join(f"`{a.label}` and `{b.label}` over {n_trials(n)}" for a, b, n in pairs)
    return (
        f"Identical to the last digit (every common trial's cost curve): {cells}. Each pair "
        f"differs only in {swept}: between its two values {swept} changed no digit of the "
        "result.\n\n"
    )


def sensitivity(recs: list, names: tuple[str, ...] = CANNON) -> list[list[str]]:
    """Per hyperparameter: the median over all other settings of the points' final median,
    per value, and the worst / best ratio. ``recs``: the settings in the order of ``names``
    (the projection first), then the final median, the trials and the line, per point."""
    value_at = len(names)
    sens = []
    for k, name in enumerate(names):
        values = {}
        for r in recs:
            values.setdefault(r[0], set()).add(r[k])
        # a setting one projection does not sweep (P_z: an I-projection option; VIP-M's
        # points carry its default) says nothing about it: those points stay out of its row
        used = [r for r in recs if k == 0 or len(values[r[0]]) > 1] or recs  # or unswept
        if len(used) < len(recs):
            name += f" ({', '.join(sorted({str(r[0]) for r in used}))} only)"
        by = {}
        for r in used:
            by.setdefault(r[k], []).append(r[value_at])
        meds = {v: float(np.median(x)) for v, x in by.items()}
        spread = max(meds.values()) / max(min(meds.values()), 1e-12)
        sens.append(
            [
                name,
                ", ".join(
                    f"{v if isinstance(v, str) else f'{v:g}'}: {num(m)}"
                    for v, m in sorted(meds.items())
                ),
                num(spread),
            ]
        )
    return sens
