"""Which push directions VIP learns: Figure 5b-start's per-push counts beside the oracle.

Figure 5b's 16 nominal pushes are 16 directions of one size. The exact counts
(``vip-sweep figure6 --figure 5b-start``, :func:`sweep.figure6.balanced_at_the_end`) record
which of them each trial's final policy balances; this section sets them beside what the
trajectory oracle found for the same directions at 25 N s (``feasibility_four_link.json``,
its ``default`` pushes, made outside the store by ``python -m plants.feasibility``): the
minimum effort ``int u^T u dt`` of a recovery within the limits, and whether the simple
tracking replay of that recovery balanced. Spearman's rank correlation between the effort
and the share of the listed trials that balance a push says whether the directions VIP
fails are the ones that need the most torque.

Decisions: only VIP lines (a name starting with ``VIP``, as the configs name them; the
peers are another question) over all 16 directions whose trials recorded which pushes they
balance, and that balance at least one, get a column (a line at 0 adds nothing to the
ranking; their number is stated). The oracle's effort is at 25 N s for the 20 and 15 N s
lines too: ``plants.four_link`` scales each direction to ``force_norm``, so the directions
are the same and the effort ranks them; it is not those lines' own effort.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from scipy import stats

from sweep.report_lines import Context, num, table
from sweep.report_robots import exact_counts
from sweep.report_torque_scale import set_apart_labels

FEASIBILITY = "feasibility_four_link.json"
N_DIRECTIONS = 16
VIP = "VIP"  # the prefix of the VIP lines' names in the configs


def oracle_pushes(feasibility_dir) -> list[dict] | None:
    """The oracle's records of the 16 nominal directions at 25 N s, by index; None if absent."""
    path = None if feasibility_dir is None else Path(feasibility_dir) / FEASIBILITY
    if path is None or not path.is_file():
        return None
    data = json.loads(path.read_text())
    records = data.get("default") if isinstance(data, dict) else None
    if not isinstance(records, list) or not all(
        isinstance(r, dict) and {"index", "effort"} <= r.keys() for r in records
    ):
        return None  # another layout (an older or a hand-made file): no section
    by_index = {int(r["index"]): r for r in records}
    if sorted(by_index) != list(range(N_DIRECTIONS)):
        return None
    return [by_index[i] for i in range(N_DIRECTIONS)]


def listed_lines(counts: dict[str, list[dict]]) -> tuple[dict[str, list[dict]], int]:
    """The VIP lines that get a column, and how many 16-direction VIP lines balance nothing."""
    full = {
        label: rows
        for label, rows in counts.items()
        if label.startswith(VIP)
        and rows
        and all(r["of"] == N_DIRECTIONS and "which" in r for r in rows)
    }
    listed = {label: rows for label, rows in full.items() if any(r["which"] for r in rows)}
    return listed, len(full) - len(listed)


def balanced_share(listed: dict[str, list[dict]]) -> np.ndarray:
    """Per direction: the share of all listed trials whose final policy balances it."""
    trials = [r for rows in listed.values() for r in rows]
    hits = np.zeros(N_DIRECTIONS)
    for r in trials:
        hits[r["which"]] += 1
    return hits / max(len(trials), 1)


def directions_section(ctx: Context, feasibility_dir) -> str:
    """The per-direction table; empty if Figure 5b-start or the oracle's file is missing."""
    oracle = oracle_pushes(feasibility_dir)
    other = set_apart_labels(ctx.exp("5b-start"))  # the oracle's robot and task are ours
    counts = {k: v for k, v in exact_counts(ctx, "5b-start").items() if k not in other}
    listed, at_zero = listed_lines(counts)
    if oracle is None or not listed:
        return ""
    names = list(listed)
    effort = np.array([r["effort"] for r in oracle], dtype=float)
    share = balanced_share(listed)
    rho, p = stats.spearmanr(effort, share)
    rows = []
    for i, rec in enumerate(oracle):
        per_line = [f"{sum(i in r['which'] for r in listed[n])}/{len(listed[n])}" for n in names]
        replay = "yes" if rec.get("sim_balanced") else "no"
        rows.append([str(i), num(rec["effort"]), replay, *per_line, f"{share[i]:.2f}"])
    legend = "\n".join(f"- L{k + 1}: {n}" for k, n in enumerate(names))
    n_trials = sum(len(v) for v in listed.values())
    header = ["push", "oracle min effort (25 N s)", "oracle replay balanced"]
    header += [f"L{k + 1}" for k in range(len(names))] + ["share of the trials"]
    return (
        "## Which push directions VIP learns (ours, Figure 5b-start's counts beside the "
        f"oracle's `{FEASIBILITY}`)\n\n"
        "Per nominal direction: the trajectory oracle's minimum effort of a recovery at 25 N s "
        "and whether its tracking replay balanced (Feasibility below), and per line the "
        "trials whose final policy balances the push (`vip-sweep figure6 --figure 5b-start`); "
        "the lines at 20 and 15 N s push in the same directions, scaled. "
        f"{at_zero} other VIP lines over the 16 directions balance none and are left out "
        "(the peers are not listed).\n\n"
        f"{legend}\n\n"
        + table(header, rows)
        + f"\n\nSpearman's rank correlation of the oracle's effort with the share of the "
        f"{n_trials} trials balancing each push: rho = {rho:.2f} (p = {p:.2g}, 16 directions); "
        "negative: the more torque a direction's recovery needs, the fewer trials learn it."
    )
