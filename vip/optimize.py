"""Minimisers for the I-projection (Section 4.2).

``gradient_descent`` is the paper's: "standard gradient descent augmented by a line search
algorithm to estimate the optimal learning rate. The algorithm always runs for 10
iterations." The line search is ours (the paper does not give it): backtracking (Armijo)
from a trial step that doubles the last accepted one, so a good step size carries over
between iterations. ``lbfgs`` is scipy's L-BFGS-B on the same objective and exact gradient,
offered as the stronger option.

Both take ``fun(theta) -> (value, gradient)`` and ``value(theta) -> value`` and treat a
non-finite value (a covariance that is not positive definite) as "step too long".
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import Bounds, minimize


@dataclass
class OptimizeResult:
    theta: np.ndarray
    value: float
    n_iter: int
    n_evals: int


def gradient_descent(
    fun: Callable[[np.ndarray], tuple[float, np.ndarray]],
    value: Callable[[np.ndarray], float],
    theta: np.ndarray,
    n_iter: int = 10,
    first_step: float = 1.0,
    shrink: float = 0.5,
    armijo: float = 1e-4,
    max_backtracks: int = 30,
    bounds=None,
    line_search: str = "double",
) -> OptimizeResult:
    """``n_iter`` steps of gradient descent with a backtracking line search.

    The first trial step moves the largest coordinate of ``theta`` by ``first_step`` (a
    factor ``e`` on the meta-parameter, since they are in log space). ``bounds`` is a pair
    of arrays ``(low, high)``: trial points are projected into that box. Later line
    searches start from the last accepted step: ``line_search="double"`` tries twice it
    every time; ``"adaptive"`` tries twice it only if the last search accepted its first
    trial, else the step itself; ``"bb"`` tries the Barzilai-Borwein step of the last move
    (see :data:`LINE_SEARCHES`).
    """
    check_line_search(line_search)
    f, g = fun(theta)
    n_evals = 1
    step = None
    grow = 2.0
    done = 0
    moved = None  # (theta step, gradient change) of the last accepted move, for "bb"
    for _ in range(n_iter):
        g_inf = np.max(np.abs(g))
        if not np.isfinite(g_inf) or g_inf == 0.0:
            break
        with np.errstate(over="ignore"):
            t = first_step / g_inf if step is None else grow * step
        if moved is not None:
            t = barzilai_borwein(*moved, fallback=t)
        if not np.isfinite(t):
            break  # a gradient so small that its first step overflows: stationary
        t_first = t
        g2 = float(g @ g)
        for _ in range(max_backtracks):
            trial = theta - t * g
            if bounds is not None:
                trial = np.clip(trial, bounds[0], bounds[1])
            f_trial = value(trial)
            n_evals += 1
            if np.isfinite(f_trial) and f_trial <= f - armijo * t * g2:
                break
            t *= shrink
        else:
            break  # no decrease along -g: theta is (numerically) stationary
        theta_before, g_before = theta, g
        theta, step = trial, t
        if line_search == "adaptive":
            grow = 2.0 if t == t_first else 1.0
        f, g = fun(theta)
        n_evals += 1
        done += 1
        if line_search == "bb":
            moved = (theta - theta_before, g - g_before)
    return OptimizeResult(theta=theta, value=f, n_iter=done, n_evals=n_evals)


LINE_SEARCHES = ("double", "adaptive", "bb")
"""Where a line search starts (a decision; the paper says only "a line search").

``"double"``: at twice the last accepted step, the rule we started with. Measured on the
I-projections of the Cannon and the robots, that trial is rejected in almost every
iteration (about 2 objective evaluations per step, one of them wasted), so in practice the
step stays where the first search put it. ``"adaptive"``: twice the last step only after a
search that accepted its first trial, else the last step itself; the same steps where the
doubled one would be rejected, at about 1.5 evaluations per iteration. ``"bb"``: the
Barzilai-Borwein step ``s^T y / y^T y`` of the last accepted move ``s`` (the change of
``theta``) and ``y`` (the change of the gradient), a secant estimate of the inverse
curvature along the path (Barzilai and Borwein 1988); where ``s^T y <= 0`` (no positive
curvature seen) it falls back to the ``"double"`` trial. Still gradient descent with an
Armijo backtracking line search, as Section 4.2 asks: only the first trial step differs.
It is ours, not the paper's, and not the default (the stored reproduction ran "double");
see ``benchmarks/bench_batch_policy.py --line-search bb`` and ``configs/cannon_fig3_bb.yaml``
for its measured speed and learning."""


def barzilai_borwein(s: np.ndarray, y: np.ndarray, fallback):
    """The (short, "BB2") Barzilai-Borwein step ``s.y / y.y`` over the last axis (rows of a
    batch), ``fallback`` where the curvature ``s.y`` is not positive and finite.

    Measured on the Cannon and 2-link windows of ``benchmarks/bench_batch_policy.py``: the
    long step ``s.s / s.y`` (BB1) is rejected by the Armijo test about as often as the
    doubled step (no fewer evaluations); the short one needs about 12 and 16 evaluations
    per I-projection of 10 iterations where "double" needs 20 and 23, and ends at a lower
    KL (0.077 against 0.080 on the Cannon, 0.128 against 0.142 on the 2-link).

    Learning with it (``configs/cannon_line_search.yaml``, which :data:`LINE_SEARCHES`
    calls ``cannon_fig3_bb.yaml``, 20 trials): final distance 0.085 m against "double"'s
    0.076 m at 1.45x less CPU a trial. That misses the speed issue's condition for a new
    default optimiser (Figure 3's VIP-I median <= 0.08 m), so "double" stays the default."""
    sy = np.einsum("...n,...n->...", s, y)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = sy / np.einsum("...n,...n->...", y, y)
    good = np.isfinite(t) & (sy > 0.0)  # s.y > 0 implies s != 0 and y != 0
    return np.where(good, t, fallback) if np.ndim(good) else (float(t) if good else fallback)


def check_line_search(line_search: str) -> None:
    if line_search not in LINE_SEARCHES:
        raise ValueError(f"line_search must be one of {list(LINE_SEARCHES)}, got {line_search!r}")


def lbfgs(
    fun: Callable[[np.ndarray], tuple[float, np.ndarray]],
    value: Callable[[np.ndarray], float],
    theta: np.ndarray,
    n_iter: int = 50,
    bounds=None,
) -> OptimizeResult:
    """scipy's L-BFGS-B with the exact gradient, ``n_iter`` iterations at most.

    ``bounds = (low, high)`` keeps ``theta`` where the objective is finite; ``fun`` must
    report ``inf`` where it is not (``Sigma`` not positive definite), which the line search
    backs off from.
    """

    box = None if bounds is None else Bounds(bounds[0], bounds[1])
    res = minimize(fun, theta, jac=True, method="L-BFGS-B", bounds=box, options={"maxiter": n_iter})
    return OptimizeResult(
        theta=res.x, value=float(res.fun), n_iter=int(res.nit), n_evals=int(res.nfev)
    )


def gradient_descent_batch(
    evaluate: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, object]],
    gradient: Callable[[object, np.ndarray], np.ndarray],
    theta: np.ndarray,
    n_iter: int = 10,
    first_step: float = 1.0,
    shrink: float = 0.5,
    armijo: float = 1e-4,
    max_backtracks: int = 30,
    bounds=None,
    line_search: str = "double",
    concat: Callable[[list], object] | None = None,
    start: tuple[np.ndarray, object] | None = None,
) -> tuple[list[OptimizeResult], object]:
    """:func:`gradient_descent` on a batch of independent problems, one row of ``theta`` each.

    Every problem keeps its own step size, line-search acceptance and stopping, so each row
    follows the path the sequential function takes on it. ``evaluate(theta_sub, idx)``
    returns the objective of the problems ``idx`` at the rows ``theta_sub`` and a state
    with ``take(mask)``; ``gradient(state, idx)`` turns a state into gradients without
    evaluating the objective again, so an accepted trial point costs no second forward
    pass. ``concat(states)`` joins the states of the points accepted in different rounds
    of backtracking, so that each iteration takes one gradient call. A non-finite gradient
    reads as ``value = inf`` (the reference's ``safe_*``). Returns the results and the
    state at every problem's final point (kept with ``put(idx, state)``), so the caller
    reads the model there from the very computation that accepted it.

    Measured and not kept: evaluating several step sizes of a backtracking sequence in one
    call (fewer, larger calls) was slower at every size (about 10 % at the 4-link's).
    """
    check_line_search(line_search)
    theta = theta.copy()
    B = theta.shape[0]
    every = np.arange(B)
    # ``start``: the objective and state at ``theta`` if the caller has them already
    f, current = evaluate(theta, every) if start is None else start
    f = np.array(f, dtype=float)
    g = gradient(current, every)
    bad = ~np.isfinite(g).all(axis=1)
    g[bad], f[bad] = 0.0, np.inf
    n_evals = np.ones(B, dtype=int)
    done = np.zeros(B, dtype=int)
    step = np.full(B, np.nan)  # nan: no step accepted yet
    grow = np.full(B, 2.0)
    active = np.ones(B, dtype=bool)
    bb = line_search == "bb"
    moved = np.zeros(B, dtype=bool)  # "bb": a move (s, y) has been accepted
    s_last, y_last = np.zeros_like(theta), np.zeros_like(theta)
    for _ in range(n_iter):
        g_inf = np.max(np.abs(g), axis=1)
        active &= np.isfinite(g_inf) & (g_inf > 0.0)
        if not active.any():
            break
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            t = np.where(np.isnan(step), first_step / g_inf, grow * step)
        if bb:
            t = np.where(moved, barzilai_borwein(s_last, y_last, fallback=t), t)
            theta_start, g_start = theta.copy(), g.copy()
        # a gradient so small (subnormal) that its first step overflows: stationary, as
        # the sequential function stops; before, 30 backtracks of inf * g were evaluated
        active &= np.isfinite(t)
        first = np.ones(B, dtype=bool)
        g2 = np.einsum("bn,bn->b", g, g)
        pending = active.copy()
        accepted_idx, accepted_states = [], []
        for _ in range(max_backtracks):
            idx = np.flatnonzero(pending)
            if idx.size == 0:
                break
            trial = theta[idx] - t[idx, None] * g[idx]
            if bounds is not None:
                trial = np.clip(trial, bounds[0], bounds[1])
            f_trial, trial_state = evaluate(trial, idx)
            n_evals[idx] += 1
            accept = np.isfinite(f_trial) & (f_trial <= f[idx] - armijo * t[idx] * g2[idx])
            if accept.any():
                acc = idx[accept]
                theta[acc], step[acc], f[acc] = trial[accept], t[acc], f_trial[accept]
                if line_search == "adaptive":
                    grow[acc] = np.where(first[acc], 2.0, 1.0)
                accepted_idx.append(acc)
                accepted_states.append(trial_state.take(accept))
                pending[acc] = False
            t[idx[~accept]] *= shrink
            first[idx] = False
        active &= ~pending  # no decrease along -g: (numerically) stationary
        if accepted_idx:
            acc = np.concatenate(accepted_idx)
            joined = accepted_states[0] if len(accepted_states) == 1 else concat(accepted_states)
            g_new = gradient(joined, acc)
            bad = ~np.isfinite(g_new).all(axis=1)
            g_new[bad] = 0.0
            f[acc[bad]] = np.inf
            g[acc] = g_new
            done[acc] += 1
            current.put(acc, joined)
            if bb:
                s_last[acc], y_last[acc] = theta[acc] - theta_start[acc], g_new - g_start[acc]
                moved[acc] = True
    results = [
        OptimizeResult(
            theta=theta[b], value=float(f[b]), n_iter=int(done[b]), n_evals=int(n_evals[b])
        )  # fmt: skip
        for b in range(B)
    ]
    return results, current


OPTIMIZERS = {"gd": gradient_descent, "lbfgs": lbfgs}
