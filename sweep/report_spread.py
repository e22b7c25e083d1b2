"""How widely each learner explores over a Figure 5b-start run (ours, a diagnostic of the
search): the metric ``policy_sd`` against episodes.

Every evaluation since 2026-12-24 logs ``policy_sd`` (:data:`vip.experiment.POLICY_SD`): the
root mean variance of the evaluated policy's ``Sigma``, averaged over the evaluation pushes
(:func:`vip.experiment.policy_spread`). For CMA-ES that is its search distribution's
``sigma^2 C``. For VIP it is Section 4.2's ``Sigma = (sum_i v_i S + alpha C_0) / (sum_i v_i +
alpha)`` with ``C_0 = k diag(sigma_i^2) + sum_j c_j Sigma_j``: VIP-diag fixes the factors
``sigma_i^2`` only, while ``v_i``, ``alpha``, ``k`` and ``c_j`` are optimised, so its
exploration adapts too, and through the ``Sigma_j`` of earlier policies it can compound.

Decisions:

- A line is drawn if at least one of its finished trials logged the metric. Trials recorded
  before it existed are left out, and the table says how many of the line's trials it has.
- Each trial is its own thin line, not a median band: few trials have the metric, and a band
  over one or two would hide how much a single run swings.
- The y-axis is logarithmic (the spreads span several decades). A dotted line marks each
  VIP line's sqrt of its ``C_0``'s sigma_i^2 (:func:`c0_sigma2`), a dashed one the floor of
  a line that sets ``policy_var_min`` (:func:`spread_floor`), a dash-dotted one the cap of a
  line that sets ``policy_var_max`` (:func:`spread_cap`).
"""

from __future__ import annotations

import numpy as np

from sweep import report_plots
from sweep.report_lines import Context, num, table
from vip.experiment import POLICY_SD

STEM = "fig5b_start_policy_sd"


def spread_trials(points) -> tuple[list[tuple[int, np.ndarray, np.ndarray]], int]:
    """The finished trials of a line's points that logged ``policy_sd``, as ``(trial index,
    episodes, spread)``, and the number of finished trials in all."""
    found, total = [], 0
    for p in points:
        for index, curve in zip(p.trial_index, p.curves, strict=True):
            total += 1
            values = curve.get("metrics", {}).get(POLICY_SD)
            if values is None:
                continue
            episodes = np.asarray(curve["episodes"], dtype=float)
            found.append((index, episodes[: len(values)], np.asarray(values, dtype=float)))
    return found, total


def spread_section(ctx: Context) -> str:
    """The figure and a table of each line's spread at the start, its least and largest,
    and at the end; empty before any trial logged the metric."""
    exp = ctx.exp("5b-start")
    if exp is None:
        return ""
    lines = {}
    for variant, points in exp.by_variant().items():
        found, total = spread_trials(points)
        if found:
            lines[variant] = (found, total, points[0].params)
    if not lines:
        return ""
    rows = []
    for variant, (found, total, _) in lines.items():
        per_trial = [
            f"{i}: {num(s[0])} -> [{num(s.min())}, {num(s.max())}] -> {num(s[-1])}"
            for i, _, s in found
        ]
        rows.append([f"`{variant}`", f"{len(found)} of {total}", "; ".join(per_trial)])
    path, rel = ctx.png(STEM)
    report_plots.save(_figure(lines), path)
    return (
        "## How widely each learner explores (ours, "
        f"`{ctx.config('5b-start')}`)\n\n"
        "The spread of the evaluated policy (`policy_sd`: the root mean variance of its "
        "`Sigma`, averaged over the evaluation pushes) against episodes, each trial on its "
        "own. VIP-diag fixes only the factors sigma_i^2 of `C_0` (the dotted lines); its "
        "`Sigma` follows the optimised v_i, alpha, k and c_j of Section 4.2, and through the "
        "earlier policies' Sigma_j it can grow."
        + _bound_sentence(lines)
        + " CMA-ES's is its step size times its covariance. Per trial (trial index: at the "
        "start -> [least, largest] -> at the "
        "end); trials recorded before 2026-12-24 have no such metric.\n\n"
        + table(["line", "trials with the metric", "policy_sd per trial"], rows)
        + f"\n\n![]({rel})"
    )


def _bound_sentence(lines: dict) -> str:
    floored = [f"`{v}`" for v, (_, _, params) in lines.items() if spread_floor(params)]
    capped = [f"`{v}`" for v, (_, _, params) in lines.items() if spread_cap(params)]
    text = ""
    if floored:
        text += (f" Once fitted, the policy of {', '.join(floored)} may not shrink below the "
                 "root of its `policy_var_min` (ours; the dashed line).")  # fmt: skip
    if capped:
        text += (f" Once fitted, the policy of {', '.join(capped)} may not grow above the "
                 "root of its `policy_var_max` in any direction (ours; the dash-dotted "
                 "line).")  # fmt: skip
    return text


def c0_sigma2(params: dict) -> float | None:
    """The action factors sigma_i^2 of a VIP line's ``C_0``, as logged: ``sigma2_action``
    where set, else ``init_action_var`` (:func:`vip.i_projection.c0_sigma2`); None for
    another learner, or a vector or infinite value (no one line to draw)."""
    for key in ("sigma2_action", "init_action_var"):
        if str(params.get(key, "None")) != "None":
            return _one_number(params[key])
    return None


def spread_floor(params: dict) -> float | None:
    """The spread below which a VIP line's policy may not shrink: the root of its logged
    ``policy_var_min`` (:func:`vip.gaussian.clip_eigenvalues`); None where unset."""
    return _root(params, "policy_var_min")


def spread_cap(params: dict) -> float | None:
    """The root of a VIP line's logged ``policy_var_max``, its largest eigenvalue: no
    ``policy_sd`` (a root mean of the eigenvalues) can rise above it; None where unset."""
    return _root(params, "policy_var_max")


def _root(params: dict, key: str) -> float | None:
    """The square root of a logged variance, None where unset."""
    var = _one_number(params.get(key, "None"))
    return None if var is None else var**0.5


def _one_number(value) -> float | None:
    """A logged param as one finite number, else None (unset, a vector, infinite)."""
    try:
        number = float(str(value))
    except ValueError:
        return None
    return number if np.isfinite(number) else None


def _figure(lines: dict):
    fig, ax = report_plots.plt.subplots(figsize=(9.0, 5.0))
    for k, (variant, (found, total, params)) in enumerate(lines.items()):
        colour = report_plots.COLORS[k % len(report_plots.COLORS)]
        label = f"{variant} ({len(found)} of {total} trials)"
        for j, (_, episodes, spread) in enumerate(found):
            ax.plot(episodes, spread, color=colour, lw=1.0, alpha=0.85,
                    label=label if j == 0 else None)  # fmt: skip
        sigma2 = c0_sigma2(params)
        if sigma2 is not None:
            ax.axhline(sigma2**0.5, color=colour, ls=":", lw=0.9)
        floor = spread_floor(params)
        if floor is not None:
            ax.axhline(floor, color=colour, ls="--", lw=0.9)
        cap = spread_cap(params)
        if cap is not None:
            ax.axhline(cap, color=colour, ls="-.", lw=0.9)
    ax.set_yscale("log")
    ax.set(xlabel="episodes", ylabel="policy_sd (root mean variance of Sigma)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.13), frameon=False)
    ax.set_title("Figure 5b-start: the policy's spread (dotted: VIP's sqrt(sigma_i^2) of C_0; "
                 "dashed: its floor, sqrt(policy_var_min); dash-dotted: its cap, "
                 "sqrt(policy_var_max))", fontsize=9)  # fmt: skip
    fig.tight_layout()
    return fig
