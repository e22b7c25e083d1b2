"""Rollouts per second per core of the push-recovery plants (issue 3), 5 s episodes.

Run on one core:  ``taskset -c 0 .venv/bin/python benchmarks/bench_rollouts.py``

For each robot it times, in the same run and on the same core:

- ``full``: ``plant.evaluate`` on episodes that all last the full 5 s (the plan "stand
  upright with the stiffest gains" against pushes it survives), i.e. the worst case,
  with everything a learner pays for: decoding, the impulse, trajectory and gain updates,
  state reset, ``Initialize()``, fall checks and the cost;
- ``mixed``: ``plant.evaluate`` on the paper's contexts with parameters around 0.5
  (uniform in [0.3, 0.7], as an early learner would ask), where falls end episodes early;
- ``baseline``: a plain PD-tracking Drake diagram of the same robot (same plant and time
  step, ``TrajectorySource`` -> ``PidController`` -> ``Saturation`` -> plant, one
  ``Simulator`` reused, state reset and ``AdvanceTo(5)``, nothing else).

``full / baseline`` is the overhead of the plant interface (the figure to watch; 1.0 means
none). Rates are per CPU second of this process (``time.process_time``), which is what
one core delivers even when other processes share it; wall-clock rates are printed too.
Each figure is the median of ``--repeats`` runs; the machine is shared, so timings are
noisy. Targets: 2-link >= 100 /s, 4-link >= 40 /s (``full``).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import plants
from plants.push_recovery import EPISODE_LENGTH, add_robot

TARGETS = {"two_link": 100.0, "four_link": 40.0}


def baseline_simulator(plant_obj):
    """The plain PD-tracking diagram of the same robot, built once."""
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.controllers import PidController
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import Saturation, TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    spec = plant_obj.spec
    n = spec.n
    builder = DiagramBuilder()
    plant = builder.AddSystem(MultibodyPlant(plant_obj.dt))
    add_robot(plant, spec)
    kp = np.sqrt(spec.kp_range.prod(axis=1))
    kd = np.sqrt(spec.kd_range.prod(axis=1))
    pid = builder.AddSystem(PidController(kp, np.zeros(n), kd))
    source = builder.AddSystem(TrajectorySource(PiecewisePolynomial(np.zeros(n)), 1, True))
    saturation = builder.AddSystem(Saturation(spec.torque_lower, spec.torque_upper))
    builder.Connect(plant.get_state_output_port(), pid.get_input_port_estimated_state())
    builder.Connect(source.get_output_port(), pid.get_input_port_desired_state())
    builder.Connect(pid.get_output_port_control(), saturation.get_input_port())
    builder.Connect(saturation.get_output_port(), plant.get_actuation_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    return simulator, plant, plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())


class Clock:
    """Wall time and this process's CPU time; rates per CPU second are what one core does
    when the machine is shared (other processes' time slices are not counted)."""

    def __enter__(self):
        self.wall, self.cpu = time.perf_counter(), time.process_time()
        return self

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self.wall
        self.cpu = time.process_time() - self.cpu


def time_baseline(plant_obj, v0s: np.ndarray) -> tuple[float, float]:
    simulator, plant, plant_context = baseline_simulator(plant_obj)
    context = simulator.get_mutable_context()
    n = plant_obj.spec.n
    with Clock() as clock:
        _run_baseline(simulator, plant, plant_context, context, v0s, n)
    return len(v0s) / clock.cpu, len(v0s) / clock.wall


def _run_baseline(simulator, plant, plant_context, context, v0s, n) -> None:
    for v0 in v0s:
        context.SetTime(0.0)
        plant.SetPositions(plant_context, np.zeros(n))
        plant.SetVelocities(plant_context, v0)
        simulator.Initialize()
        simulator.AdvanceTo(EPISODE_LENGTH)


def time_evaluate(plant_obj, contexts, params) -> tuple[float, float, np.ndarray]:
    with Clock() as clock:
        result = plant_obj.evaluate(contexts, params)
    return len(contexts) / clock.cpu, len(contexts) / clock.wall, result


def bench(name: str, n: int, repeats: int, rng: np.random.Generator) -> dict:
    plant_obj = plants.make(name)
    # Full-length episodes: small pushes that the all-0.5 plan survives (checked below).
    if name == "two_link":
        full_contexts = rng.uniform(0.0, 5.0, size=(n, 1))
    else:
        full_contexts = plant_obj.forces[rng.integers(16, size=n)] * rng.uniform(0.0, 0.2, (n, 1))
    full_params = np.full((n, plant_obj.param_dim), 0.5)
    full_params[:, -2 * plant_obj.spec.n :] = 1.0  # upright with the stiffest gains
    mixed_contexts = plant_obj.sample_contexts(n, rng)
    mixed_params = rng.uniform(0.3, 0.7, size=(n, plant_obj.param_dim))
    v0s = np.array([plant_obj.start_state(c)[1] for c in full_contexts])

    plant_obj.evaluate(full_contexts[:3], full_params[:3])  # build and warm up
    rates = {"full": [], "mixed": [], "baseline": [], "full_wall": [], "baseline_wall": []}
    for _ in range(repeats):
        rate, wall, result = time_evaluate(plant_obj, full_contexts, full_params)
        if result.success.mean() < 1.0:
            raise RuntimeError(f"{name}: the 'full' batch was meant to last 5 s every episode")
        rates["full"].append(rate)
        rates["full_wall"].append(wall)
        rate, _, mixed = time_evaluate(plant_obj, mixed_contexts, mixed_params)
        rates["mixed"].append(rate)
        rate, wall = time_baseline(plant_obj, v0s)
        rates["baseline"].append(rate)
        rates["baseline_wall"].append(wall)
    med = {k: float(np.median(v)) for k, v in rates.items()}
    med["ratio"] = med["full"] / med["baseline"]
    med["ratios"] = [f / b for f, b in zip(rates["full"], rates["baseline"], strict=True)]
    med["mixed_fall_time"] = float(mixed.fall_time.mean())
    med["all"] = rates
    return med


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--episodes", type=int, default=200, help="episodes per timing")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--robots", nargs="+", default=["two_link", "four_link"])
    args = parser.parse_args()
    cores = sorted(os.sched_getaffinity(0))
    print(f"cores available to this process: {cores} (run under `taskset -c 0` for one core)")
    rng = np.random.default_rng(0)
    print("rollouts per CPU second of this process (= per core; wall-clock rates below)")
    print(
        f"{'robot':10s} {'full /s':>9s} {'mixed /s':>9s} {'(mean T)':>9s} "
        f"{'PD baseline /s':>15s} {'full/baseline':>14s} {'target':>7s}"
    )
    for name in args.robots:
        r = bench(name, args.episodes, args.repeats, rng)
        verdict = "met" if r["full"] >= TARGETS[name] else "MISSED"
        print(
            f"{name:10s} {r['full']:9.1f} {r['mixed']:9.1f} {r['mixed_fall_time']:8.2f}s "
            f"{r['baseline']:15.1f} {r['ratio']:14.2f} {TARGETS[name]:5.0f} {verdict}"
        )
        print(
            "           runs: full "
            + ", ".join(f"{x:.0f}" for x in r["all"]["full"])
            + "; baseline "
            + ", ".join(f"{x:.0f}" for x in r["all"]["baseline"])
            + "; ratios "
            + ", ".join(f"{x:.2f}" for x in r["ratios"])
            + f"; wall-clock: full {r['full_wall']:.0f} /s, baseline {r['baseline_wall']:.0f} /s"
        )


if __name__ == "__main__":
    main()
