"""Eq. 4 and its exact gradient against central finite differences (the paper's method)."""

import numpy as np
import pytest

from vip import i_projection as ip


def random_problem(N, D, n_state, n_prev, learn_sigma, rng, P_z=10.0):
    X = np.hstack([rng.normal(size=(N, n_state)), rng.uniform(size=(N, D - n_state))])
    log_p = np.maximum(-rng.exponential(3.0, N), -P_z)
    mu_0 = np.r_[X[0, :n_state], np.full(D - n_state, 0.5)]
    S_0 = np.r_[np.full(n_state, 1e-6), np.full(D - n_state, 1e6)]
    A = rng.normal(size=(n_prev, D, D))
    Sigma_prev = np.einsum("jab,jcb->jac", A, A) / D + 0.01 * np.eye(D)
    problem = ip.ProjectionProblem(
        X, log_p, mu_0, S_0, Sigma_prev, None if learn_sigma else rng.uniform(0.5, 2.0, D)
    )
    theta = np.concatenate(
        [
            rng.normal(size=N) * 0.5,
            [np.log(2.0), np.log(0.05)],
            rng.normal(size=D) * 0.3 - 2.0 if learn_sigma else [],
            rng.normal(size=n_prev) - 2.0,
        ]
    )
    assert theta.size == problem.n_params
    return problem, theta


@pytest.mark.parametrize(
    "N, D, n_state, n_prev, learn_sigma",
    [(5, 3, 1, 0, True), (40, 4, 2, 2, True), (60, 4, 2, 3, False), (30, 12, 0, 1, True)],
)
def test_gradient_matches_finite_differences_small(N, D, n_state, n_prev, learn_sigma):
    rng = np.random.default_rng(N + D)
    problem, theta = random_problem(N, D, n_state, n_prev, learn_sigma, rng)
    value, grad = ip.kl_and_gradient(theta, problem)
    assert value == pytest.approx(ip.kl(theta, problem))
    numeric = ip.numerical_gradient(theta, problem, h=1e-5)
    assert np.linalg.norm(grad - numeric) / np.linalg.norm(numeric) < 1e-6


@pytest.mark.parametrize("learn_sigma", [True, False])
def test_gradient_matches_finite_differences_paper_sized(learn_sigma):
    """D = 21 (2-link: 2 state... here 2 + 19), N = 1000, with earlier covariances."""
    rng = np.random.default_rng(21)
    problem, theta = random_problem(1000, 21, 2, 4, learn_sigma, rng)
    _, grad = ip.kl_and_gradient(theta, problem)
    numeric = ip.numerical_gradient(theta, problem, h=1e-5)
    assert np.linalg.norm(grad - numeric) / np.linalg.norm(numeric) < 1e-6


def test_kl_is_a_divergence():
    """KL >= 0, and 0 when q~ equals p~ on the samples."""
    rng = np.random.default_rng(0)
    problem, theta = random_problem(50, 3, 1, 0, True, rng)
    assert ip.kl(theta, problem) >= 0
    p = ip.unpack(theta, problem)
    # make the target equal to q~ itself
    mu, Sigma = ip.model(theta, problem)
    R = problem.X - mu
    z = -0.5 * np.einsum("nd,nd->n", R @ np.linalg.inv(Sigma), R)
    same = ip.ProjectionProblem(problem.X, z, problem.mu_0, problem.S_0, problem.Sigma_prev)
    assert ip.kl(ip.pack(p, same), same) == pytest.approx(0.0, abs=1e-12)


def test_scale_invariance_of_v_and_alpha():
    """Scaling all v_i and alpha together changes nothing (the normalisation max v = 1)."""
    rng = np.random.default_rng(1)
    problem, theta = random_problem(30, 4, 2, 1, True, rng)
    shifted = theta.copy()
    shifted[: problem.N + 1] += 3.7
    assert ip.kl(shifted, problem) == pytest.approx(ip.kl(theta, problem), rel=1e-12)


def test_mean_prior_clamps_the_state():
    """mu's state part sits at s0 (the mean prior of Section 4.2), whatever the weights."""
    rng = np.random.default_rng(2)
    problem, theta = random_problem(100, 5, 2, 0, True, rng)
    mu, _ = ip.model(theta, problem)
    np.testing.assert_allclose(mu[:2], problem.mu_0[:2], atol=1e-4)


def test_unusable_point_reports_inf_not_nan():
    rng = np.random.default_rng(3)
    problem, theta = random_problem(20, 3, 1, 0, True, rng)
    theta = theta.copy()
    theta[problem.N + 1 :] = 800.0  # k, sigma^2 overflow
    assert ip.kl(theta, problem) == np.inf
    value, grad = ip.safe_kl_and_gradient(theta, problem)
    assert value == np.inf and np.all(grad == 0)
