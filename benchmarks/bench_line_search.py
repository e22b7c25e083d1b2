"""The batched VIP policies with each line-search rule, timed in turn in the same run.

    taskset -c 0 .venv/bin/python benchmarks/bench_line_search.py

On the windows of ``bench_batch_policy.py`` (N = 1000 real rollouts, the configs' VIP
settings) it computes one ``ask`` batch with every rule of :data:`vip.optimize.LINE_SEARCHES`,
alternately, ``--repeat`` times, and prints per rule: CPU ms per policy (minimum over the
repeats), the speed-up against ``"double"`` (the default), the objective evaluations per
I-projection (mean over the batch and the L projections) and the mean final KL of the last
projection (lower is a better I-projection in the same 10 iterations).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import plants
import vip.batch_policy as batch_policy
from vip.optimize import LINE_SEARCHES, gradient_descent_batch
from vip.vip_learner import standardise

sys.path.insert(0, str(Path(__file__).parent))
from bench_batch_policy import SIZES, history  # noqa: E402


def counted(log: list):
    """``gradient_descent_batch`` that records every problem's evaluation count."""

    def run(*args, **kwargs):
        results, state = gradient_descent_batch(*args, **kwargs)
        log.extend(r.n_evals for r in results)
        return results, state

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="+", default=list(SIZES), choices=list(SIZES))
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--cache", type=Path, default=Path("/tmp"))
    args = parser.parse_args()
    print(f"{'size':>10} {'rule':>9} {'ms/policy':>10} {'vs double':>10} "
          f"{'evals/proj':>10} {'final KL':>9}")  # fmt: skip
    for name in args.sizes:
        s, w, C = history(name, 1000, args.cache)
        plant_name, plant_options, B, options = SIZES[name]
        rng = np.random.default_rng(1)
        S0 = plants.make(plant_name, **plant_options).sample_contexts(B, rng)
        centre, scale = standardise(s)
        sz, S0z = (s - centre) / scale, (S0 - centre) / scale
        times = {rule: [] for rule in LINE_SEARCHES}
        evals, kl = {}, {}
        for _ in range(args.repeat):
            for rule in LINE_SEARCHES:
                t = time.process_time()
                out = batch_policy.vip_policies(sz, w, C, S0z, line_search=rule, **options)
                times[rule].append(time.process_time() - t)
        for rule in LINE_SEARCHES:  # counts, once (the run is deterministic)
            log: list = []
            original, batch_policy.gradient_descent_batch = (
                batch_policy.gradient_descent_batch,
                counted(log),
            )
            try:
                out = batch_policy.vip_policies(sz, w, C, S0z, line_search=rule, **options)
            finally:
                batch_policy.gradient_descent_batch = original
            evals[rule] = float(np.mean(log))
            kl[rule] = float(np.mean([r.kl[-1] for r in out]))
        base = min(times["double"]) / B
        for rule in LINE_SEARCHES:
            per = min(times[rule]) / B
            print(f"{name:>10} {rule:>9} {per * 1e3:>10.1f} {base / per:>9.2f}x "
                  f"{evals[rule]:>10.1f} {kl[rule]:>9.3f}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
