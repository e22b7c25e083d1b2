"""The report's band-by-band comparison of Figure 5a's VIP-I and VIP-single
(``vip-sweep force-bands``, :mod:`sweep.force_bands`), after the Figure 5a section.

The figure's two final costs average different pushes (VIP-I 20 random pushes of
``U[0, 25]`` per trial, VIP-single ``f + U[-1.25, 1.25]`` at each of its 10 forces); this
table compares them within the same bands of the push, from every trial that kept its
final plans. Its margin goes into the 5a summary row's check beside the figure's own.
"""

from __future__ import annotations

import numpy as np

from sweep.force_bands import ROLE
from sweep.report_lines import Context, num, table, yes


def _summary(ctx: Context, key: str) -> dict | None:
    return ctx.reader.newest_json(ctx.name(key), ROLE, "force_bands.json")


def _pct(x: float) -> str:
    return "nan" if x is None or not np.isfinite(x) else f"{100 * x:.1f}"


def _band_cell(stats: dict, i: int) -> str:
    up = stats.get("success")
    text = num(stats["mean"]["bands"][i])
    return text + ("" if not up else f" ({num(up[i])})") + f", n {stats['pushes'][i]}"


def _disagreements(summary: dict) -> str:
    """The lines whose kept plans do not all cost what their curves recorded."""
    off = [
        (name, stats["agreement"])
        for name, stats in [(summary["single_line"], summary["single"]), *summary["lines"].items()]
        if "agreement" in stats and stats["agreement"]["agrees"] < stats["agreement"]["checked"]
    ]
    if not off:
        return ""
    return (
        "; they do not in "
        + ", ".join(
            f"{a['checked'] - a['agrees']} of the {a['checked']} trials of {name} (up to "
            f"{100 * a['max_rel_diff']:.1f} % off)"
            for name, a in off
        )
        + ": there the plans kept by one policy call per push (after the run) are not the "
        "ones the batched evaluation of the last curve point played, so those lines' bands "
        "are of the kept plans. The two calls are two rounding paths, and at some pushes "
        "VIP's policy jumps under rounding (traced 2026-12-21, see "
        "`sweep.trial.final_policy_means`); trials run since keep the evaluated batch itself"
    )


def force_bands_section(ctx: Context, key: str = "5a", figure: str = "5a") -> str:
    title = f"## Figure {figure}: the contextual lines against VIP-single, band by band (ours)\n\n"
    summary = _summary(ctx, key)
    if summary is None:
        return (
            title + f"Not measured yet: `vip-sweep force-bands --store results --experiment "
            f"{ctx.name(key)} --line VIP-I ...`."
        )
    single, lines = summary["single"], summary["lines"]
    name_single = summary["single_line"]
    names = list(lines)
    bands = []
    for i, (lo, hi) in enumerate(summary["bands"]):
        bands.append(
            [f"[{lo:g}, {hi:g}]", _band_cell(single, i)] + [_band_cell(lines[n], i) for n in names]
        )
    band_table = table(["band [N s]", name_single] + names, bands)
    rows = []
    for name in names:
        stats = lines[name]
        m, d = stats["mean"], stats["median"]
        rows.append(
            [name, stats["trials"], num(np.median(stats["final_costs"])), num(m["matched"]),
             f"{_pct(m['margin'])} [{_pct(m['low'])}, {_pct(m['high'])}]", num(d["matched"]),
             f"{_pct(d['margin'])} [{_pct(d['low'])}, {_pct(d['high'])}]"]
        )  # fmt: skip
    any_line = lines[names[0]]
    rows.append(
        [f"{name_single} (the reference)", len(single["trials"]),
         num(np.median(single["final_costs"])), num(any_line["mean"]["matched_single"]), "",
         num(any_line["median"]["matched_single"]), ""]
    )  # fmt: skip
    margin_table = table(
        ["line", "trials", "median of its trials' final costs", "band-matched mean cost",
         "margin [90 % interval] %", "band-matched median cost", "margin of the medians %"],
        rows,
    )  # fmt: skip
    if "VIP-I" in lines:
        m = lines["VIP-I"]["mean"]
        worse = m["matched_single"] > m["matched"]
        note = (
            f"; band-matched ({lines['VIP-I']['trials']} trials of VIP-I, "
            f"{len(single['trials'])} of {name_single}): {name_single} worse than VIP-I: "
            f"{yes(worse)} (margin {_pct(m['margin'])} % [{_pct(m['low'])}, {_pct(m['high'])}])"
        )
        for r in ctx.rows:
            if r["figure"] == figure:
                r["check"] += note
    return (
        title + "The figure's final costs average different pushes: a contextual line 20 pushes "
        f"drawn from its range in every trial, {name_single} the pushes f + U[-1.25, 1.25] "
        "N s of each of its forces. `vip-sweep force-bands` (commit "
        f"{summary['commit']}) took every finished trial that kept its final plans at its "
        "evaluation pushes (trials of older code did not keep them, so a line may count "
        "fewer trials here than in the figure), simulated each plan once at its push, and "
        f"pooled the costs by band: each of {name_single}'s points' boxes of pushes, cut to "
        f"the lines' range {summary['line_box']} (so the pushes below the first band are "
        f"out). {name_single} counts the trial indices {single['trials']}, those finished at "
        "every one of its points. The re-simulated plans cost what the trials' last "
        f"evaluations recorded (to 1e-6 relative) in {summary['final_cost_agrees']} of "
        f"{summary['final_cost_checked']} trials{_disagreements(summary)}. Not a comparison "
        "at equal cost: each of "
        f"{name_single}'s {len(summary['bands'])} points is a run of the figure's whole "
        f"budget, so {name_single} spends {len(summary['bands'])} times a contextual line's "
        f"episodes, and each of its policies covers 1/{len(summary['bands'])} of the range.\n\n"
        "Per band: the mean cost over the pooled pushes (the fraction balanced), n pushes.\n\n"
        + band_table
        + "\n\nBand-matched: the bands' means (medians) averaged with the bands' widths as "
        "weights, as U[0, 25] would weigh them; margin = (C_single - C_line) / |C_single| "
        f"(positive: the line lower than {name_single}), with its "
        f"{100 * summary['level']:.0f} % cluster-bootstrap interval (each line's trials "
        f"resampled, {summary['n_boot']} draws).\n\n" + margin_table
    )
