"""The report's 4-link single-push diagnostic (``configs/four_link_single.yaml``, ours).

Figure 5b asks VIP to learn 16 push directions at once. This section shows, per single
fixed push learned from scratch, what VIP-diag and CMA-ES reach, so that a Figure 5b that
balances nothing can be read: a single push that is learnable while the 16 are not points
at the multi-situation learning; a single push that is not points at the exploration from
the movement plan's start.
"""

from __future__ import annotations

from sweep.report_lines import Context, line, table
from sweep.report_robots import cpu_text


def single_push(ctx: Context) -> str:
    exp = ctx.exp("single")
    if exp is None:
        return ""  # a diagnostic: says nothing until it is run
    rows = []
    for p in exp.points:
        s, c = line(p.label, [p], "success"), line(p.label, [p], "cost")
        if s is None or c is None:
            continue
        best = line(p.label, [p], "best_train_cost") if p.learner == "cmaes" else None
        rows.append(
            [
                p.label,
                f"{s.final_text}",
                c.final_text,
                "-" if best is None else best.final_text,
                f"{s.n_trials}/{s.of}",
                s.budget,
                cpu_text([p]),
            ]
        )
    if not rows:
        return ""
    return (
        f"## 4-link, one push at a time (ours, `{ctx.config('single')}`)\n\n"
        "A diagnostic beside Figure 5b: one fixed 25 N s push per point (`force_seed` picks "
        "the direction; 0 is Figure 5b's first), no noise, learned from scratch with Figure "
        "5b's VIP settings and by CMA-ES (population 30). Balanced: the evaluated policy's "
        "mean (1 = still up after 5 s); cost: a fall costs at least 2000 (T-5)^2.\n\n"
        + table(
            [
                "point",
                "balanced at the end",
                "final cost",
                "CMA-ES best training cost",
                "trials",
                "budget",
                "CPU/trial",
            ],
            rows,
        )
    )
