"""The report's robustness table (``vip-sweep robustness``), beside Figure 4a.

Figure 4a evaluates the final policy mean on the one push it learned for; this table shows
what happens to the same plans when each parameter is moved by a little (``spread`` sd in
its unit range). A line whose plans are cheapest unperturbed but fall when perturbed has
found a narrow optimum; the paper's claim for the I-projection is that it is cost-averse
and prefers wide ones (Section 3). Decision: the summary row of the figure quotes the
success fraction at spread 0.02 (2 % of each range), fixed before the runs behind the table
from a one-off look at trial 0 of VIP-diag and CMA-ES, where 0.02 already separated them;
the table shows every spread measured.
"""

from __future__ import annotations

from sweep.report_lines import Context, num, table
from sweep.robustness import ROLE, per_line

HEADLINE = 0.02


def _summary(ctx: Context, key: str) -> dict | None:
    return ctx.reader.newest_json(ctx.name(key), ROLE, "robustness.json")


def _cell(stats: dict) -> str:
    if "cost" not in stats:
        return "-"
    med, q25, q75 = stats["cost"]
    text = f"{num(med)} [{num(q25)}, {num(q75)}]"
    if "success" in stats:
        text += f"; up {stats['success'][0]:.2f}"
    return text


def robustness_section(ctx: Context, key: str, figure: str) -> str:
    """The table of experiment ``key`` (``plans4a``), and a note on ``figure``'s summary row."""
    title = f"## Figure {figure}'s plans, perturbed (ours, `{ctx.config(key)}`)\n\n"
    summary = _summary(ctx, key)
    if summary is None:
        return (
            title + f"Not measured yet: `vip-sweep run {ctx.config(key)}`, then `vip-sweep "
            f"robustness --store results --experiment {ctx.name(key)}`."
        )
    stats = per_line(summary)
    spreads = [str(s) for s in summary["spreads"]]
    rows_all = [r for rows in summary["lines"].values() for r in rows]
    same = [
        r
        for r in rows_all
        if r["final_cost"] is not None
        and r["spreads"].get("0.0", {}).get("cost") is not None
        and abs(r["spreads"]["0.0"]["cost"] - r["final_cost"]) <= 1e-9 * abs(r["final_cost"])
    ]
    rows = []
    for name, by_spread in stats.items():
        n = max(s["trials"] for s in by_spread.values())
        rows.append([name, n] + [_cell(by_spread[s]) for s in spreads])
    head = str(HEADLINE)
    quoted = {
        name: by_spread[head]["success"][0]
        for name, by_spread in stats.items()
        if head in by_spread and "success" in by_spread[head]
    }
    if quoted:
        note = f"; plans still up at sd {head}: " + ", ".join(
            f"{name} {value:.2f}" for name, value in sorted(quoted.items(), key=lambda kv: -kv[1])
        )
        for r in ctx.rows:
            if r["figure"] == figure:
                r["check"] += note
    return (
        title
        + f"Figure {figure}'s lines, with its settings and seeds, run under code whose trials "
        f"keep their final plans. `vip-sweep robustness` (commit {summary['commit']}) "
        "perturbed each trial's final policy mean w to clip(w + sd * eps), eps ~ N(0, I), in "
        f"the unit box of the parameters: {summary['samples']} perturbed plans per "
        "situation, the same eps for trial k of every line (sd 0: the plan itself, the "
        "curve's final point). Cell: the mean cost over the perturbed plans, median [25-75 %] "
        "over trials; up: the fraction of perturbed plans still balanced at the end. The "
        f"plan itself (sd 0) costs what the trial's last evaluation recorded in {len(same)} "
        f"of the {len(rows_all)} trials.\n\n"
        + table(["line", "trials"] + [f"sd {s}" for s in spreads], rows)
    )
