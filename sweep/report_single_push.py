"""The report's diagnostics (ours): the 4-link single push, ladders and spread; 4a's spread
and 4a's VIP-full settings (n_act x N, with a heat map).

Figure 5b asks VIP to learn 16 push directions at once. This section shows, per single
fixed push learned from scratch, what VIP-diag and CMA-ES reach, so that a Figure 5b that
balances nothing can be read: a single push that is learnable while the 16 are not points
at the multi-situation learning; a single push that is not points at the exploration from
the movement plan's start. The ladder (``configs/four_link_ladder.yaml``) then scales one
direction from 2.5 to 20 N s: up to which push does learning from the start succeed?
The start ladder (``configs/four_link_start.yaml``) and Figure 5b from the start
(``configs/four_link_fig5b_start.yaml``) repeat the ladder and Figure 5b with every learner
starting from the stiffer upright hold (the plant's ``start_kp``/``start_kd``), the start
being the only difference; the 5b section draws each learner from both starts.
"""

from __future__ import annotations

import numpy as np

from sweep import report_plots as plots
from sweep import report_stats
from sweep.report_context import plant_options
from sweep.report_directions import N_DIRECTIONS
from sweep.report_lines import Context, line, n_trials, num, row, table, unfinished_text, yes
from sweep.report_robots import TARGET, counted_fraction, counts_table, cpu_text, exact_counts
from sweep.report_torque_scale import set_apart, set_apart_labels


def _rows(exp) -> list[list[str]]:
    """A row per point: balanced and cost at the end, CMA-ES's best training cost, CPU."""
    rows = []
    for p in exp.points:
        s, c = line(p.label, [p], "success"), line(p.label, [p], "cost")
        if s is None or c is None:
            continue
        best = line(p.label, [p], "best_train_cost") if p.learner == "cmaes" else None
        rows.append(
            [
                p.label,
                s.final_text,
                c.final_text,
                "-" if best is None else best.final_text,
                s.trials_text,
                s.budget,
                cpu_text([p]),
            ]
        )
    return rows


HEADER = [
    "point",
    "balanced at the end",
    "final cost",
    "CMA-ES best training cost",
    "trials",
    "budget",
    "CPU/trial",
]
INTRO = {
    "single": (
        "4-link, one push at a time",
        "A diagnostic beside Figure 5b: one fixed 25 N s push per point (`force_seed` picks "
        "the direction; 0 is Figure 5b's first), no noise, learned from scratch with Figure "
        "5b's VIP settings and by CMA-ES (population 30).",
    ),
    "ladder": (
        "4-link, one push direction at growing magnitudes",
        "A second diagnostic: Figure 5b's first push direction scaled to |F| = 2.5 ... 20 "
        "N s, otherwise as the section above. The plan's start (all parameters 0.5) falls "
        "at every one of these pushes, so each row asks whether local search from the start "
        "finds a balancing plan at all, and up to which push.",
    ),
    "start": (
        "4-link push ladder from the stiff upright start",
        "The ladder above at |F| = 5 ... 25 N s with one change: every learner starts from "
        "the plant's start plan (`start_kp: 0.7`, `start_kd: 1.0`: upright, with Kp at 0.7 "
        "and Kd at 1.0 of their log ranges; VIP samples its first batch from N(start, "
        "init_action_var), CMA-ES starts its mean there). That plan alone balances the 16 "
        "Figure 5b directions at 5 N s; does learning from it get further?",
    ),
    "sigma": (
        "4-link, the exploration spread from the stiff start",
        "The start ladder at 10 and 25 N s with a smaller exploration: VIP-diag's fixed "
        "sigma^2 (`init_action_var`) at 0.002, 0.005 and 0.02 instead of 0.05 (std 0.22 per "
        "parameter), CMA-ES's `sigma0` at the same spreads (0.0447, 0.0707, 0.141 instead of "
        "0.3). Does a smaller exploration keep and improve a good plan? The paper fixes "
        "VIP-diag's factors at a value it does not give.",
    ),
    "sigma4a": (
        "Figure 4a, VIP-diag's exploration spread",
        "A diagnostic beside Figure 4a: its VIP-diag with the fixed sigma^2 "
        "(`init_action_var`) at 0.005, 0.01 and 0.02 instead of Figure 4a's 0.05, all else "
        "equal. The paper fixes these factors at a value it does not give; if a smaller one "
        "brings VIP-diag to CMA-ES's cost, Figure 4a's ordering against CMA-ES comes from "
        "our choice of sigma^2, not from the algorithms.",
    ),
    "settings4a": (
        "Figure 4a, VIP-full's n_act and history window N",
        "A second diagnostic beside Figure 4a: its VIP-full on the grid n_act (the "
        "effective number of samples of the weighting, Section 4.3) x N (the history "
        "window), all else equal (n_act 5, N 1000 is Figure 4a's VIP-full, the same seeds). "
        "On the Cannon (the sweep below) N is the setting VIP-I is most sensitive to, "
        "n_act and P_z hardly matter; if one of them brings VIP-full below CMA-ES's mean, "
        "Figure 4a's "
        "ordering comes from a setting the paper does not give for this task.",
    ),
}

FOUR_LINK = ("single", "ladder", "start", "sigma")


def diagnostic(ctx: Context, key: str) -> str:
    """One diagnostic's section (a row per sweep point); empty until it is run."""
    title, intro = INTRO[key]
    exp = ctx.exp(key)
    rows = [] if exp is None else _rows(exp)
    if not rows:
        return ""  # a diagnostic: says nothing until it is run
    return (
        f"## {title} (ours, `{ctx.config(key)}`)\n\n{intro} Balanced: the evaluated "
        "policy's mean (1 = still up after 5 s); cost: a fall costs at least 2000 "
        "(T-5)^2.\n\n" + table(HEADER, rows)
    )


def settings_4a(ctx: Context) -> str:
    """The n_act x N diagnostic of Figure 4a's VIP-full: its table and a heat map of the
    final median cost, one panel per P_z; empty until it is run.

    Like with like: the reference numbers from Figure 4a are over the trials (seeds) the
    diagnostic has run, and its point at Figure 4a's n_act and N is Figure 4a's VIP-full
    point, so the two are set side by side per trial (the same seeds under the same code
    give the same numbers; a trial of Figure 4a reused from older code need not).
    """
    text = diagnostic(ctx, "settings4a")
    if not text:
        return ""
    cells, counts, seeds, by_setting = {}, set(), None, {}
    for p in ctx.exp("settings4a").points:
        c = line(p.label, [p], "cost")
        values = [p.param(k) for k in ("n_act", "N", "P_z")]
        if c is None or None in values:
            continue  # no finished trial, or a point of an older config without the keys
        n_act, N, P_z = (float(v) for v in values)
        cells[(n_act, N, f"{P_z:g}")] = c.final[0]
        counts.add(c.n_trials)
        seeds = set(p.trial_index) if seeds is None else seeds & set(p.trial_index)
        by_setting[(n_act, N)] = p
    n_acts, windows = sorted({k[0] for k in cells}), sorted({k[1] for k in cells})
    panels = {}
    for (n_act, N, P_z), value in cells.items():
        grid = panels.setdefault(("VIP-full", P_z), np.full((len(n_acts), len(windows)), np.nan))
        grid[n_acts.index(n_act), windows.index(N)] = value
    path, rel = ctx.png("two_link_settings_heatmap")
    k = "-".join(str(n) for n in sorted({min(counts), max(counts)}))
    title = f"Figure 4a's VIP-full: final median cost per (n_act, N), {k} trial(s) a cell"
    plots.save(plots.heatmaps(panels, n_acts, windows, "n_act", "N", title, "cost", "P_z"), path)
    return text + f"\n\n![]({rel})" + _reference_4a(ctx, cells, sorted(seeds or ()), by_setting)


def _by_trial(points) -> dict[int, float]:
    """The final cost of each finished trial of ``points``, by trial index (seed)."""
    return {i: f for p in points for i, f in p.final_by_trial().items()}


def _finals(points, seeds) -> list[float]:
    """The final costs of the trials ``seeds`` (trial indices) of ``points``."""
    return [f for i, f in _by_trial(points).items() if i in seeds]


def _reference_4a(ctx: Context, cells: dict, seeds: list[int], by_setting: dict) -> str:
    a = ctx.exp("4a")
    variants = {} if a is None else a.by_variant()
    if "CMA-ES" not in variants or not cells or not seeds:
        return ""
    ref = {v: _finals(variants[v], seeds) for v in ("VIP-full", "CMA-ES") if v in variants}
    cma = float(np.median(ref["CMA-ES"])) if ref["CMA-ES"] else np.nan
    vip = float(np.median(ref["VIP-full"])) if ref.get("VIP-full") else np.nan
    best = min(cells.values())
    trials = ", ".join(str(i) for i in seeds)
    text = (
        f"\n\nFigure 4a over the same trials ({trials}): VIP-full {num(vip)}, CMA-ES's mean "
        f"{num(cma)}; the lowest of the {len(cells)} points here {num(best)}, below CMA-ES's "
        f"mean: {yes(best < cma)}."
    )
    full = variants.get("VIP-full", [])
    setting = tuple(float(full[0].param(k, "nan")) for k in ("n_act", "N")) if full else None
    if setting in by_setting:
        here, there = _by_trial([by_setting[setting]]), _by_trial(full)
        pairs = [f"trial {i} {num(f)} / {num(there[i])}" for i, f in here.items() if i in there]
        if pairs:
            text += (
                f" Its point n_act {setting[0]:g}, N {setting[1]:g} is Figure 4a's VIP-full "
                "(final cost here / there): " + "; ".join(pairs) + "."
            )
    return text


def single_push(ctx: Context) -> str:
    """The 4-link diagnostics (single push, ladders, spread); empty for what is not run."""
    sections = (diagnostic(ctx, key) for key in FOUR_LINK)
    return "\n\n".join(s for s in sections if s)


START_NOTE = (
    "Ours, not the paper's: `configs/four_link_fig5b_start.yaml` is Figure 5b with every "
    "learner starting from the stiff upright hold (`start_kp: 0.7`, `start_kd: 1.0`) instead "
    "of its default start (VIP: uniform on the box; C-REPS, C-CMA-ES: all 0.5); all else "
    "equal. Solid: from the stiff start; dashed: the same learner in Figure 5b's run. "
    'Lines named "one policy a batch" (ours) make every batch of 30 one situation '
    "(`budget.situations_per_batch: 1`: one VIP policy a batch, sampled 30 times, our "
    "reading of Section 5.1's \"we always create 30 samples from the currently estimated "
    'policy"); the others draw 30 situations a batch. "flat Sigma_0" (ours): '
    "Algorithm 1's `Sigma_0` at the identity (the paper: \"almost flat in the action "
    "space\") with VIP-diag's fixed spread apart from it (`sigma2_action: 0.002`); the "
    'other VIP lines tie the two (`init_action_var` is both). "local" (ours): `Sigma_0` '
    "on the standardised push at 0.05 instead of 1 (`init_state_var`), so the weights keep "
    'to the push\'s own direction. "N 3000", "N 10000" (ours): the history window raised '
    'from 1000 (about 60 samples of each of the 16 directions) to 3000 and 10000. "4 '
    'directions" (ours): the first 4 of the 16 push directions only (`n_forces: 4`), so '
    "each gets 15,000 of the 60,000 episodes, a single push's budget (the spread "
    'diagnostic above), and the count below is of 4. Each of these differs from "VIP-I '
    'sigma2 0.002 one policy a batch" in that alone. "1 direction" (ours): the first '
    "direction alone with Figure 5b's noise, for 15,000 episodes (one direction's share of "
    '"4 directions"; its count is of 1); "1 direction renormalised" (ours): the same with '
    "the plant's `renormalise: true` (the noise turns the push, |F| stays 25 N s); \"1 "
    'direction no noise" (ours): "1 direction" with `force_noise: 0`, the one nominal push; '
    '"... 60000 episodes" (ours): the same two lines with Figure 5b\'s whole 60,000 episodes '
    "on the one direction. "
    '"20 N s", "15 N s" (ours): "N 3000" at `force_norm` 20 or 15 (the +-2.5 N s noise '
    "kept), where the stiff start plan alone holds none of the 16 nominal pushes; their "
    'counts are at their own push size; "20 N s no noise" (ours): "20 N s" with '
    "`force_noise: 0`. "
    '"ramp 15-25 N s" (ours, a curriculum): "N 3000" with its training pushes scaled from '
    "0.6 (15 N s) up to 25 N s over the first 45,000 episodes, then 15,000 at 25 N s "
    "(`budget.ramp_from`, `budget.ramp_episodes`; the noise is scaled with the push); its "
    'evaluations and counts are at 25 N s throughout. "CMA-ES sigma0 0.0447 ramp 15-25 N s" '
    'is the one-plan baseline with the same ramp. "torque x1.25" (ours, a diagnostic of '
    "the robot): the line on a robot with 1.25 times our torque limits (`torque_scale`), "
    '"push hidden" VIP shown zeros for the push (`budget.hide_context`): their section below '
    "sets them beside their twins; this section's summary rows and checks leave them out."
)


SUMMARY_LINES = 3  # Figure 5b-start lines the summary row names (the highest final balanced)


def figure_5b_start(ctx: Context) -> str:
    """Figure 5b from the stiff start against each learner's default start; empty if not run."""
    exp = ctx.exp("5b-start")
    if exp is None:
        return ""
    base = ctx.exp("5b")
    base_variants = {} if base is None else base.by_variant()
    curves, costs, rows, finals, start_lines, cost_lines = [], [], [], [], [], {}
    sixteen = []  # per start line: Figure 5b's 16 directions, on our robot?
    for variant, points in exp.by_variant().items():
        s = line(f"{variant}, stiff start", points, "success")
        c = line(f"{variant}, stiff start", points, "cost")
        if s is None or c is None:
            continue
        curves.append((s.episodes, s.agg, s.legend(), "-"))
        costs.append((c.episodes, c.agg, c.legend(), "-"))
        rows.append([s.name, s.final_text, c.final_text, s.trials_text, s.budget, cpu_text(points)])
        finals.append(f"{variant} {s.final_text}")
        start_lines.append(s)
        n_forces = plant_options(points[0])["n_forces"]
        sixteen.append(n_forces == N_DIRECTIONS and not set_apart(points[0].params))
        cost_lines[variant] = c
        old = base_variants.get(variant)
        s0 = None if old is None else line(f"{variant}, default start", old, "success")
        c0 = None if old is None else line(f"{variant}, default start", old, "cost")
        if s0 is not None and c0 is not None:
            curves.append((s0.episodes, s0.agg, s0.legend(), "--"))
            costs.append((c0.episodes, c0.agg, c0.legend(), "--"))
            rows.append(
                [s0.name, s0.final_text, c0.final_text, s0.trials_text, s0.budget, cpu_text(old)]
            )
    if not rows:
        return ""
    panels = [{"ylabel": "balanced (fraction of the 16 evaluation pushes)", "lines": curves,
               "hlines": [(0.9, "90 %")], "fraction": True},
              {"ylabel": "cost", "log": True, "lines": costs}]  # fmt: skip
    path, rel = ctx.png("figure5b_start")
    plots.save(plots.curves_figure(panels, "Figure 5b from the stiff upright start"), path)
    best, ours = summary_lines([s.final[0] for s in start_lines], sixteen)
    ours += ": " + "; ".join(finals[i] for i in best)
    counts = exact_counts(ctx, "5b-start")
    top = [start_lines[i] for i in best]
    ours_counts = {k: v for k, v in counts.items() if k not in set_apart_labels(exp)}
    row(ctx, "5b (start)", "(not in the paper)", ours, best_count_check(ours_counts), top)
    header = ["line", "balanced at the end", "final cost", "trials", "budget", "CPU/trial"]
    text = (
        f"## Figure 5b from the stiff upright start (ours, `{ctx.config('5b-start')}`)\n\n"
        f"![]({rel})\n\n{START_NOTE}\n\n" + table(header, rows)
    )
    text += unfinished_text(exp, ctx.config("5b-start"))
    text += noise_text(cost_lines)
    text += ramp_text(cost_lines)
    text += budget_text(cost_lines)
    if not counts:
        smoke = " --smoke" if ctx.smoke else ""
        return text + (
            "\n\nThe exact count at the 16 pushes: "
            f"`vip-sweep figure6 --figure 5b-start --store results{smoke}`."
        )
    return text + "\n\n" + counts_table(counts, "`vip-sweep figure6 --figure 5b-start`")


NO_NOISE = " no noise"
BUDGET = " 60000 episodes"  # Figure 5b's whole budget on one direction (the same config)
RAMP = " ramp 15-25 N s"  # the push-size ramp's lines (configs/four_link_fig5b_start.yaml)


def summary_lines(balanced: list[float], sixteen: list[bool]) -> tuple[list[int], str]:
    """The summary row's lines: the indices of the ``SUMMARY_LINES`` lines with the highest
    final balanced fraction among those over Figure 5b's 16 directions on our robot
    (``sixteen``; all lines where none is), and the start of the row's text. A line of 1 or
    4 directions, or on a robot with larger torque limits (its own section), poses another
    task; the section's table has every line."""
    full = [i for i, s in enumerate(sixteen) if s] or list(range(len(balanced)))
    best = sorted(full, key=lambda i: -balanced[i])[:SUMMARY_LINES]
    text = "balanced at the end"
    if len(best) < len(balanced):
        pool = f"{len(balanced)} lines"
        if len(full) < len(balanced):
            pool = f"{len(full)} lines over the 16 directions on our robot"
        text += f" (the best {len(best)} of {pool})"
    return best, text


def twin_text(cost_lines: dict, marker: str, twin_markers=("",), **how_sure) -> str:
    """Each line whose name holds ``marker`` against its twin, the same name with the
    marker's first occurrence replaced by the first of ``twin_markers`` that names a line
    (so "A no noise 60000 episodes" pairs with "A 60000 episodes"), on their trials' final
    costs (``sweep.report_stats.how_sure_text``, given ``how_sure``); empty where no line
    has a twin."""
    pairs = []
    for variant, c in cost_lines.items():
        if marker not in variant:
            continue
        twins = (variant.replace(marker, t, 1) for t in twin_markers)
        twin = next((t for t in twins if t in cost_lines), None)
        if twin is not None:
            pairs.append((twin, c, cost_lines[twin]))
    return "\n\n" + report_stats.how_sure_text(pairs, **how_sure) if pairs else ""


def noise_text(cost_lines: dict) -> str:
    """Each "... no noise" line against the same line with the +-2.5 N s push noise."""
    return twin_text(
        cost_lines,
        NO_NOISE,
        note="; each line's costs are at its own evaluation pushes, drawn by its plant, "
        "so with the noise for the one and without it for the other",
        first="no noise",
        second="noise",
    )


def budget_text(cost_lines: dict) -> str:
    """Each "... 60000 episodes" line against the same line at its own, smaller budget (the
    "1 direction" lines: 15,000 episodes), on the final costs."""
    return twin_text(
        cost_lines,
        BUDGET,
        note="; in their configs the two lines differ in the budget alone, but their trials "
        "may have run on different machines (`results/README.md`)",
        first="60,000 episodes",
        second="15,000",
    )


def ramp_text(cost_lines: dict) -> str:
    """Each "... ramp 15-25 N s" line against the same line without the ramp (named without
    the suffix, or with " 25 N s" for the lines named by their push size)."""
    return twin_text(
        cost_lines,
        RAMP,
        ("", " 25 N s"),
        note="; both lines' costs are at the same 25 N s evaluation pushes",
        first="ramp",
        second="no ramp",
    )


def best_count_check(counts: dict[str, list[dict]]) -> str:
    """The summary's check: which 16-push lines balance >= 90 % of their pushes counted
    (median over their trials); "-" before anything is counted."""
    full = {k: v for k, v in counts.items() if v and v[0]["of"] == 16}
    if not full:
        return "-"
    hits = [
        f"{k} ({np.median([r['balanced'] for r in v]):g} of 16, {n_trials(len(v))})"
        for k, v in full.items()
        if counted_fraction(v) >= TARGET
    ]
    return ">= 90 % of the 16 (counted): " + ("yes: " + "; ".join(hits) if hits else "**no**")
