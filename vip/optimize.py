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
) -> OptimizeResult:
    """``n_iter`` steps of gradient descent with a backtracking line search.

    The first trial step moves the largest coordinate of ``theta`` by ``first_step`` (a
    factor ``e`` on the meta-parameter, since they are in log space). ``bounds`` is a pair
    of arrays ``(low, high)``: trial points are projected into that box.
    """
    f, g = fun(theta)
    n_evals = 1
    step = None
    done = 0
    for _ in range(n_iter):
        g_inf = np.max(np.abs(g))
        if not np.isfinite(g_inf) or g_inf == 0.0:
            break
        t = first_step / g_inf if step is None else 2.0 * step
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
        theta, step = trial, t
        f, g = fun(theta)
        n_evals += 1
        done += 1
    return OptimizeResult(theta=theta, value=f, n_iter=done, n_evals=n_evals)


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


OPTIMIZERS = {"gd": gradient_descent, "lbfgs": lbfgs}
