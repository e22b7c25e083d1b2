"""Sweep scaling: a 20-trial Cannon smoke experiment on a local Ray with 1 worker, then 2.

    .venv/bin/python benchmarks/bench_sweep_scaling.py [--trials 20] [--episodes 80]

Prints both timings side by side, the speed-up (target: >= 1.7x on 2 cores) and whether
every trial's curve is bitwise the same in both stores. Ray start-up is not timed (it is
the same for both); the MLflow logging is. Exit status 1 if the results differ.
The machine may be shared: the load average is printed with the result.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import ray
import yaml
from mlflow.tracking import MlflowClient

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from sweep import config as cfg  # noqa: E402
from sweep import tracking  # noqa: E402
from sweep.runner import run_sweep  # noqa: E402


def make_config(directory: Path, trials: int, episodes: int) -> cfg.Config:
    data = {
        "name": "bench-scaling",
        "seed": 0,
        "trials": trials,
        "plant": {"name": "cannon"},
        "learner": {"name": "vip-i", "hyper": {"n_act": 5, "P_z": 10, "N": 500}},
        "budget": {"episodes": episodes},
        "evaluation": {"every": 20, "n_eval": 10},
        "metric": "distance",
    }
    path = directory / "bench.yaml"
    path.write_text(yaml.safe_dump(data))
    return cfg.load(path)


def run(workers: int, config: cfg.Config, store: Path) -> tuple[float, dict]:
    ray.init(address="local", num_cpus=workers, include_dashboard=False, logging_level="ERROR")
    try:
        # warm up: one task per worker so that the timed part does not include worker start-up
        ray.get([ray.remote(lambda: None).remote() for _ in range(workers)])
        uri = tracking.default_tracking_uri(store)
        started = time.perf_counter()
        report = run_sweep(
            config,
            tracking_uri=uri,
            artifact_root=store / "mlruns",
            output_dir=store / "outputs",
            store_dir=store,
            echo=lambda m: None,
            show_progress=False,
        )
        seconds = time.perf_counter() - started
    finally:
        ray.shutdown()
    assert report.failed == 0, report.errors
    client = MlflowClient(uri)
    curves, cpu, busy = {}, 0.0, 0.0
    for r in tracking.search(client, [report.experiment_id], "tags.`vip.role` = 'trial'"):
        result = tracking.load_result(client, r)
        curves[r.data.tags["vip.trial_key"]] = result["curve"]
        cpu += result["cpu_seconds"]
        busy += result["wall_seconds"]
    return seconds, curves, cpu, busy


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--episodes", type=int, default=80)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        config = make_config(tmp, args.trials, args.episodes)
        results = {}
        for workers in (1, 2):
            store = tmp / f"store{workers}"
            store.mkdir()
            load_before = os.getloadavg()[0]
            results[workers] = (*run(workers, config, store), load_before)
    (t1, c1, u1, b1, l1), (t2, c2, u2, b2, l2) = results[1], results[2]
    same = set(c1) == set(c2) and all(
        json.dumps(c1[k]["cost"]) == json.dumps(c2[k]["cost"])
        and json.dumps(c1[k]["metrics"]) == json.dumps(c2[k]["metrics"])
        for k in c1
    )
    speedup = t1 / t2
    print(f"{args.trials} trials x {args.episodes} episodes (VIP-I, Cannon), {os.cpu_count()} CPUs")
    # in flight = trial wall seconds / sweep seconds (how many trials ran at once);
    # cores used = trial CPU seconds / sweep seconds: below "in flight" when other
    # processes on a shared machine take the CPUs
    head = f"{'workers':>8} {'seconds':>9} {'trials/s':>9} {'in flight':>10} {'cores used':>11}"
    print(head + f" {'load avg before':>16}")
    for w, t, u, b, la in ((1, t1, u1, b1, l1), (2, t2, u2, b2, l2)):
        row = f"{w:>8} {t:>9.2f} {args.trials / t:>9.3f} {b / t:>10.2f} {u / t:>11.2f}"
        print(row + f" {la:>16.2f}")
    verdict = "met" if speedup >= 1.7 else "MISSED"
    print(f"speed-up 2 vs 1 workers: {speedup:.2f}x (target >= 1.7x: {verdict})")
    print(f"identical results (every trial's curve, bitwise): {'yes' if same else 'NO'}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
