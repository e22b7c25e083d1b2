"""The report's 4-link single-push diagnostics (``configs/four_link_single.yaml``, ours).

Figure 5b asks VIP to learn 16 push directions at once. This section shows, per single
fixed push learned from scratch, what VIP-diag and CMA-ES reach, so that a Figure 5b that
balances nothing can be read: a single push that is learnable while the 16 are not points
at the multi-situation learning; a single push that is not points at the exploration from
the movement plan's start. The ladder (``configs/four_link_ladder.yaml``) then scales one
direction from 2.5 to 20 N s: up to which push does learning from the start succeed?
"""

from __future__ import annotations

from sweep.report_lines import Context, line, table
from sweep.report_robots import cpu_text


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
}


def single_push(ctx: Context) -> str:
    """The single-push section and the push-magnitude ladder; empty for what is not run."""
    sections = []
    for key, (title, intro) in INTRO.items():
        exp = ctx.exp(key)
        rows = [] if exp is None else _rows(exp)
        if not rows:
            continue  # a diagnostic: says nothing until it is run
        sections.append(
            f"## {title} (ours, `{ctx.config(key)}`)\n\n{intro} Balanced: the evaluated "
            "policy's mean (1 = still up after 5 s); cost: a fall costs at least 2000 "
            "(T-5)^2.\n\n" + table(HEADER, rows)
        )
    return "\n\n".join(sections)
