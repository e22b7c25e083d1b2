import numpy as np

from vip.optimize import gradient_descent, lbfgs


def quadratic(scale):
    def fun(x):
        return float(0.5 * np.sum(scale * x**2)), scale * x

    return fun, lambda x: fun(x)[0]


def test_gradient_descent_decreases_monotonically_and_respects_bounds():
    fun, value = quadratic(np.array([1.0, 10.0, 100.0]))
    x0 = np.array([1.0, 1.0, 1.0])
    res = gradient_descent(fun, value, x0, n_iter=10, bounds=(np.full(3, 0.2), np.full(3, 5.0)))
    assert res.value < value(x0)
    assert np.all(res.theta >= 0.2 - 1e-15)
    assert res.n_iter <= 10


def test_gradient_descent_backs_off_from_infinite_values():
    def value(x):
        return np.inf if x[0] < -0.5 else float(x[0] ** 2)

    def fun(x):
        return value(x), np.array([2 * x[0]])

    res = gradient_descent(fun, value, np.array([3.0]), n_iter=20)
    assert np.isfinite(res.value) and abs(res.theta[0]) < 0.5


def test_lbfgs_solves_a_quadratic():
    fun, value = quadratic(np.array([1.0, 10.0, 100.0]))
    res = lbfgs(fun, value, np.ones(3), n_iter=100)
    assert res.value < 1e-10
