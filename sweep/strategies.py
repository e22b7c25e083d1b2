"""Did the policy learn different strategies for different pushes? (the paper's Figure 6)

Every push's learned plan (the final policy's mean at that push) is also played at every
other push; :func:`swap_summary` says how the own plans compare with the best single plan
and with the plan averaged over the pushes, in the pushes balanced and in the cost.
``vip-sweep figure6`` stores it in ``figure6.json``: the drawn trial's matrices, and a row
per trial of its learner (:func:`sweep.figure6.swap_by_trial`); it draws :func:`draw_swap`,
and the report states it (:mod:`sweep.report_figure6`). Pure functions on a plant and
arrays: no store, no MLflow.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from plants.push_recovery import episode_cost

# a plan that could not be computed: charged as a fall at once with no effort, so that the
# means stay finite and the plan loses to any that was played
NO_PLAN_COST = float(episode_cost(0.0, 0.0))


def swap_plans(plant, contexts: np.ndarray, means: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(balanced, cost)``, each ``[i, j]``: the plan learned for push ``j`` played at push
    ``i`` (nominal, no noise, clipped to [0, 1] as the evaluation does). A plan that could
    not be computed (NaN) balances nothing and costs :data:`NO_PLAN_COST`.

    The paper's Figure 6 claims "different strategies for different forces". A contextual
    policy whose pushes could all be balanced as cheaply by one plan has learned one
    strategy, however different its plans look. Decision: the test is behavioural, not a
    distance between parameter vectors: the diagonal (each push its own plan) against one
    plan for every push (:func:`held_out_single`) and against the plan averaged over the
    pushes, in the pushes balanced and in the cost.
    """
    n = len(contexts)
    balanced, cost = np.zeros((n, n), dtype=bool), np.full((n, n), NO_PLAN_COST)
    ok = ~np.isnan(means).any(axis=1)
    if ok.any():
        plans = np.clip(means[ok], 0.0, 1.0)
        k = len(plans)
        # row i * k + j: push i, plan j
        result = plant.evaluate(np.repeat(contexts, k, axis=0), np.tile(plans, (n, 1)))
        balanced[:, ok] = np.asarray(result.success, dtype=bool).reshape(n, k)
        cost[:, ok] = np.asarray(result.cost, dtype=float).reshape(n, k)
    return balanced, cost


def held_out_single(balanced: np.ndarray, cost: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One plan for every push, chosen without the push it is scored on: for push ``i``, the
    plan ``j != i`` of the lowest mean cost over the other pushes (rows ``!= i``). Returns
    ``(balanced_i, cost_i)`` of that plan at push ``i``. The best single plan chosen on all
    the pushes is scored on the pushes it was chosen on, which favours it; this does not.
    With one push there is no other plan: push 0 counts as not balanced, at its own cost."""
    n = len(cost)
    if n < 2:
        return np.zeros(n, dtype=bool), np.diag(cost).copy()
    off = ~np.eye(n, dtype=bool)
    # mean cost of plan j over the pushes other than i (and j is not i)
    totals = cost.sum(axis=0)[None, :] - cost  # [i, j]: the sum over rows != i
    mean_without = np.where(off, totals / (n - 1), np.inf)
    pick = np.argmin(mean_without, axis=1)
    rows = np.arange(n)
    return balanced[rows, pick], cost[rows, pick]


def swap_summary(plant, contexts: np.ndarray, means: np.ndarray, params: dict) -> dict:
    """What :func:`swap_plans` shows, for ``figure6.json``: the matrices and ``no_plan`` (the
    columns whose plan could not be computed); ``own``, the pushes balanced by their own
    plan, and ``own_cost``, their own plans' mean cost; ``held_out`` and
    ``held_out_cost``, the same for :func:`held_out_single`; ``best_single`` (``best_plan``
    is which), the plan of the lowest mean cost over all the pushes (chosen on the pushes
    it is scored on: a bound), with the pushes it balances and that cost;
    ``most_balanced``, the most pushes any one plan balances; ``mean_plan``, the pushes
    the plan averaged over the pushes balances, and its cost; ``own_cheapest``, at how
    many pushes the own plan is the cheapest of all; ``spread``, the median and the largest
    over the plan's parameters of their standard deviation across the pushes (in the
    [0, 1] box's units), beside ``exploration_sd``, the line's fixed exploration standard
    deviation (``sqrt(init_action_var)`` when ``learn_sigma`` is off, else None)."""
    balanced, cost = swap_plans(plant, contexts, means)
    n = len(contexts)
    ok = ~np.isnan(means).any(axis=1)
    plans = np.clip(means[ok], 0.0, 1.0)
    if ok.any():
        at_mean = plant.evaluate(contexts, np.tile(plans.mean(axis=0), (n, 1)))
        mean_ok, mean_cost = np.asarray(at_mean.success) > 0, float(np.mean(at_mean.cost))
    else:
        mean_ok, mean_cost = np.zeros(n, dtype=bool), NO_PLAN_COST
    sd = np.std(plans, axis=0) if ok.sum() > 1 else np.zeros(1)
    var0, learn = params.get("init_action_var"), params.get("learn_sigma")
    exploration = float(np.sqrt(float(var0))) if var0 not in (None, "None") else None
    column_cost = cost.mean(axis=0)
    best = int(np.argmin(column_cost))
    own_cost = np.diag(cost)
    held_ok, held_cost = held_out_single(balanced, cost)
    return {
        "balanced": balanced.astype(int).tolist(),
        "cost": cost.round(1).tolist(),
        "no_plan": [int(j) for j in np.flatnonzero(~ok)],
        "of": n,
        "own": int(np.trace(balanced)),
        "own_cost": float(np.mean(own_cost)),
        "own_cheapest": int(np.sum(ok & (own_cost <= cost.min(axis=1)))),
        "held_out": int(held_ok.sum()),
        "held_out_cost": float(np.mean(held_cost)),
        "best_plan": best,
        "best_single": int(balanced[:, best].sum()),
        "best_single_cost": float(column_cost[best]),
        "most_balanced": int(balanced.sum(axis=0).max()),
        "mean_plan": int(mean_ok.sum()),
        "mean_plan_cost": mean_cost,
        "spread": {"median": float(np.median(sd)), "max": float(np.max(sd))},
        "exploration_sd": exploration if str(learn) == "False" else None,
    }


def draw_swap(path: Path, swap: dict, title: str) -> None:
    """The swap matrices as a picture: left, a filled cell where the plan (column) balances
    the push (row); right, the cost of each plan at each push over the own plan's cost
    (log scale; below 1, another push's plan is cheaper). Squares mark the own plans."""
    import matplotlib.pyplot as plt

    balanced = np.asarray(swap["balanced"])
    cost = np.asarray(swap["cost"], dtype=float)
    cost[:, swap.get("no_plan", [])] = np.nan
    own = np.diag(cost)
    ratio = cost / np.where(own > 0, own, np.nan)[:, None]
    n = len(balanced)
    fig, axes = plt.subplots(1, 2, figsize=(8.8, 4.4))
    axes[0].imshow(balanced, cmap="Greens", vmin=0, vmax=1.4, interpolation="nearest")
    axes[0].set_title(
        f"balanced: own plans {swap['own']}/{n}, one plan chosen without the push "
        f"{swap['held_out']}/{n}, mean plan {swap['mean_plan']}/{n}",
        fontsize=7,
    )
    shown = axes[1].imshow(np.log10(ratio), cmap="RdBu_r", vmin=-1, vmax=1, interpolation="nearest")
    fig.colorbar(shown, ax=axes[1], fraction=0.046, label="log10(cost / own plan's cost)")
    axes[1].set_title(
        f"mean cost: own plans {swap['own_cost']:.0f}, one plan chosen without the push "
        f"{swap['held_out_cost']:.0f}, mean plan {swap['mean_plan_cost']:.0f}",
        fontsize=7,
    )
    for ax in axes:
        ax.plot(range(n), range(n), "s", mfc="none", mec="k", ms=7 if n <= 16 else 3)
        ax.set_xticks(range(n))
        ax.set_yticks(range(n))
        ax.tick_params(labelsize=6)
        ax.set_xlabel("plan learned for push j")
        ax.set_ylabel("push i")
    fig.suptitle(title, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
