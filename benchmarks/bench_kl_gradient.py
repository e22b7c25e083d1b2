"""Exact gradient of Eq. 4 against the paper's finite differences, and one VIP policy.

Run on one core for the figures the issue asks for:

    taskset -c 0 .venv/bin/python benchmarks/bench_kl_gradient.py

Prints, for N in {1000, 10000} and D in {4, 21}: the time of one exact gradient, of one
central finite-difference gradient of the same KL (2 evaluations per coordinate; at
N = 10000 the FD time is measured on a random subset of coordinates and scaled to all of
them, since every coordinate costs the same two evaluations), their ratio, and the
agreement. Then the time of one VIP policy computation (Algorithm 1, L = 10) at
N = 1000, D = 21 with both optimisers. Targets: ratio >= 500 at N = 1000, D = 21; one
policy < 0.2 s there.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from vip import i_projection as ip
from vip.vip_learner import vip_policy


def problem(N, D, n_state, rng, n_prev=3):
    X = np.hstack([rng.normal(size=(N, n_state)), rng.uniform(size=(N, D - n_state))])
    log_p = np.maximum(-rng.exponential(3.0, N), -10.0)
    A = rng.normal(size=(n_prev, D, D))
    Sigma_prev = np.einsum("jab,jcb->jac", A, A) / D + 0.01 * np.eye(D)
    pb = ip.ProjectionProblem(
        X, log_p, np.r_[np.zeros(n_state), np.full(D - n_state, 0.5)],
        np.r_[np.full(n_state, 1e-6), np.full(D - n_state, 1e6)], Sigma_prev,
    )  # fmt: skip
    theta = np.r_[rng.normal(size=N) * 0.5, np.log(2.0), np.log(0.05), np.full(D, -2.0),
                  np.full(n_prev, -2.0)]  # fmt: skip
    return pb, theta


def best_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fd-coordinates", type=int, default=300,
                        help="coordinates timed for the FD gradient at N = 10000")  # fmt: skip
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print(f"{'N':>6} {'D':>3} {'exact [ms]':>11} {'FD [ms]':>11} {'ratio':>8} {'rel. err':>9}")
    for N in (1000, 10000):
        for D in (4, 21):
            pb, theta = problem(N, D, 2, rng)
            t_exact = best_time(lambda pb=pb, th=theta: ip.kl_and_gradient(th, pb), 5)
            _, grad = ip.kl_and_gradient(theta, pb)
            if N <= 1000:
                t0 = time.perf_counter()
                fd = ip.numerical_gradient(theta, pb, h=1e-5)
                t_fd = time.perf_counter() - t0
                err = np.linalg.norm(fd - grad) / np.linalg.norm(fd)
                note = ""
            else:
                idx = rng.choice(theta.size, size=args.fd_coordinates, replace=False)
                step, fd = np.zeros_like(theta), np.empty(idx.size)
                t0 = time.perf_counter()
                for j, i in enumerate(idx):
                    step[i] = 1e-5
                    fd[j] = (ip.kl(theta + step, pb) - ip.kl(theta - step, pb)) / 2e-5
                    step[i] = 0.0
                t_fd = (time.perf_counter() - t0) * theta.size / idx.size
                err = np.linalg.norm(fd - grad[idx]) / np.linalg.norm(fd)
                note = f"  (FD scaled from {idx.size} of {theta.size} coordinates)"
            print(f"{N:>6} {D:>3} {t_exact * 1e3:>11.2f} {t_fd * 1e3:>11.0f} "
                  f"{t_fd / t_exact:>8.0f} {err:>9.1e}{note}")  # fmt: skip

    # one VIP policy computation, 2 context + 19 parameter dimensions (the 2-link robot)
    N, d_s, d_w = 1000, 2, 19
    s = rng.normal(size=(N, d_s))
    w = rng.uniform(size=(N, d_w))
    C = np.sum((w - 0.3 - 0.1 * s[:, :1]) ** 2, axis=1) * 100 + rng.normal(size=N)
    for optimizer in ("gd", "lbfgs"):
        t = best_time(lambda o=optimizer: vip_policy(s, w, C, np.zeros(d_s), optimizer=o), 3)
        print(f"one VIP policy (L = 10, N = {N}, D = {d_s + d_w}, optimizer = {optimizer}): "
              f"{t:.3f} s")  # fmt: skip


if __name__ == "__main__":
    main()
