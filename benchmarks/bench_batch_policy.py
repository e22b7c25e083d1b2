"""Batched VIP policies against the sequential reference, timed in the same run.

    taskset -c 0 .venv/bin/python benchmarks/bench_batch_policy.py

For the three sizes of the speed issue it builds a history window of N = 1000 samples from
the real plant (contexts from ``plant.sample_contexts``, parameters from ``N(0.5, 0.05 I)``
clipped to the box, as the first VIP policies with ``init_action_var = 0.05`` draw them;
the Cannon's uniformly) and computes the VIP-I policies of one ``ask`` batch two ways:

- ``old``: :func:`vip.vip_learner.vip_policy` once per situation (the reference, what
  ``ask`` did before);
- ``new``: :func:`vip.batch_policy.vip_policies` on the whole batch.

The two are timed alternately, ``--repeat`` times each, in CPU seconds of this process
(``time.process_time``: on a shared machine wall time measures the neighbours; run it
under ``taskset -c 0`` so BLAS uses one thread), and the minimum is kept; the ratio is
old / new. ``--line-search`` picks the new path's rule (:data:`vip.optimize.LINE_SEARCHES`;
the old path always uses ``"double"``, the rule before). It also prints the largest relative
difference between the two policies' means and covariances, and the peak memory of one
batched computation (``tracemalloc``, numpy's allocations).
Targets (issue 7): Cannon <= 13 ms a policy, 2-link <= 35 ms, 4-link <= 85 ms, ratios
>= 8x, 6x, 6x; peak memory at the 4-link size <= 1 GB.
"""

from __future__ import annotations

import argparse
import time
import tracemalloc
from pathlib import Path

import numpy as np

import plants
from vip.batch_policy import vip_policies
from vip.optimize import LINE_SEARCHES
from vip.vip_learner import standardise, vip_policy

SIZES = {
    # name: plant, plant options, batch, VIP options (the configs' settings)
    "cannon": ("cannon", {}, 10, dict(n_act=5, P_z=10.0)),
    "two_link": (
        "two_link",
        {"force_range": (0.0, 25.0)},
        30,
        dict(n_act=5, P_z=300.0, learn_sigma=False, init_action_var=0.05),
    ),
    "four_link": (
        "four_link",
        {},
        30,
        dict(n_act=10, P_z=1e5, learn_sigma=False, init_action_var=0.05),
    ),
}


def history(name: str, N: int, cache: Path):
    """``(s, w, C)`` of ``N`` real rollouts (cached: the 4-link takes ~30 s to simulate)."""
    plant_name, options, _, _ = SIZES[name]
    path = cache / f"vip-bench-{name}-{N}.npz"
    if path.exists():
        data = np.load(path)
        return data["s"], data["w"], data["C"]
    rng = np.random.default_rng(0)
    plant = plants.make(plant_name, **options)
    s = plant.sample_contexts(N, rng)
    if name == "cannon":
        w = rng.uniform(size=(N, plant.param_dim))
    else:
        w = np.clip(rng.normal(0.5, np.sqrt(0.05), size=(N, plant.param_dim)), 0.0, 1.0)
    C = np.asarray(plant.evaluate(s, w).cost, dtype=float)
    np.savez(path, s=s, w=w, C=C)
    return s, w, C


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="+", default=list(SIZES), choices=list(SIZES))
    parser.add_argument("--N", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--cache", type=Path, default=Path("/tmp"))
    parser.add_argument("--line-search", default="double", choices=list(LINE_SEARCHES))
    args = parser.parse_args()
    print(f"{'size':>10} {'D':>3} {'B':>3} {'old ms/policy':>14} {'new ms/policy':>14} "
          f"{'ratio':>6} {'max rel diff':>12} {'peak MB':>8}")  # fmt: skip
    for name in args.sizes:
        s, w, C = history(name, args.N, args.cache)
        _, _, B, options = SIZES[name]
        rng = np.random.default_rng(1)
        plant_name, plant_options, _, _ = SIZES[name]
        S0 = plants.make(plant_name, **plant_options).sample_contexts(B, rng)
        centre, scale = standardise(s)
        sz, S0z = (s - centre) / scale, (S0 - centre) / scale
        old_t, new_t = [], []
        for _ in range(args.repeat):
            t = time.process_time()
            old = [vip_policy(sz, w, C, s0, **options) for s0 in S0z]
            old_t.append(time.process_time() - t)
            t = time.process_time()
            new = vip_policies(sz, w, C, S0z, line_search=args.line_search, **options)
            new_t.append(time.process_time() - t)
        diff = max(
            max(
                np.max(np.abs(a.mean - b.mean)) / np.max(np.abs(a.mean)),
                np.max(np.abs(a.cov - b.cov)) / np.max(np.abs(a.cov)),
            )
            for a, b in zip(old, new, strict=True)
        )
        tracemalloc.start()
        vip_policies(sz, w, C, S0z, line_search=args.line_search, **options)
        peak = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
        o, n = min(old_t) / B * 1e3, min(new_t) / B * 1e3
        print(f"{name:>10} {sz.shape[1] + w.shape[1]:>3} {B:>3} {o:>14.1f} {n:>14.1f} "
              f"{o / n:>6.1f} {diff:>12.1e} {peak:>8.0f}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
