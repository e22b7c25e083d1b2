"""Learnability of the 2-link robot at the single push F = 25 N s (the paper's Figure 4a).

    .venv/bin/python benchmarks/learn_two_link.py            # 5 seeds x 3000 episodes
    .venv/bin/python benchmarks/learn_two_link.py --seeds 10 --episodes 6000

VIP-I with the fixed diagonal (``learn_sigma=False``, ``n_act = 5``, ``P_z = 300``, as in
Section 5.1) against CMA-ES (the ``vip`` wrapper's defaults), on the same budget: batches
of 30 episodes (the paper's "30 samples"), the policy's mean evaluated every
``--eval-every`` episodes at F = 25 N s. Default budget: 5 seeds x 3000 episodes per
learner, run on 2 worker processes (about 6-10 minutes on the 2-core machine when it is
not shared).

VIP-I's fixed action variance ``init_action_var`` (the sigma^2 that the fixed-diagonal
variant keeps; the paper does not give it) is 0.05 here. With the default 1.0 in the
[0, 1] box most samples are clipped to the box's faces. VIP's other settings are its
defaults; ``--target-weights`` switches that one decision (see ``vip/vip_learner.py``).

The table gives, per learner, the median over seeds of the final cost of the policy's
mean, how many seeds' means balance at the end, and the median number of episodes after
which a seed's mean first balanced (inf: in fewer than half of the seeds).

Prints a table (medians over seeds) and writes ``--out`` (a PNG of the median learning
curves with quartile bands), a JSON of every curve next to it, and for each learner the
final policy mean of its best seed (``..._vip-i_best.npy``), which ``python -m
sweep.render two_link --params FILE`` draws.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

FORCE = 25.0


def run_one(job: tuple[str, int, int, int, float]) -> dict:
    learner_name, seed, episodes, eval_every, action_var, target_weights = job
    import plants
    import vip

    plant = plants.make("two_link", force=FORCE)
    options = {}
    if learner_name == "vip-i":
        options = {"learn_sigma": False, "n_act": 5, "P_z": 300, "init_action_var": action_var}
        if target_weights is not None:
            options["target_weights"] = target_weights
    learner = vip.make_learner(
        learner_name, context_dim=plant.context_dim, param_dim=plant.param_dim, seed=seed, **options
    )
    curve = vip.run_experiment(
        learner, plant, episodes, batch_size=30, eval_every=eval_every, n_eval=1, seed=seed
    )
    out = curve.to_dict()
    mean = np.clip(learner.policy(np.array([FORCE]))[0], 0.0, 1.0)
    out.update(learner=learner_name, seed=seed, final_mean=mean.tolist())
    return out


def first_success(curve: dict) -> float:
    """Episodes after which the evaluated mean first balanced (T = 5 s); inf if never."""
    hits = [
        e for e, s in zip(curve["episodes"], curve["metrics"]["success"], strict=True) if s >= 1
    ]
    return float(hits[0]) if hits else float("inf")


def summarise(curves: list[dict], name: str) -> dict:
    mine = [c for c in curves if c["learner"] == name]
    final_cost = np.array([c["cost"][-1] for c in mine])
    final_success = np.array([c["metrics"]["success"][-1] for c in mine])
    firsts = np.array([first_success(c) for c in mine])
    return {
        "name": name,
        "seeds": len(mine),
        "median_final_cost": float(np.median(final_cost)),
        "final_cost_iqr": np.percentile(final_cost, [25, 75]).tolist(),
        "final_success": float(final_success.mean()),
        "median_first_success": float(np.median(firsts)),
        "median_seconds": float(np.median([c["seconds"] for c in mine])),
    }


def plot(curves: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4))
    for name, colour in (("vip-i", "C0"), ("cmaes", "C1")):
        mine = [c for c in curves if c["learner"] == name]
        if not mine:
            continue
        episodes = np.array(mine[0]["episodes"])
        costs = np.array([c["cost"] for c in mine])
        q25, q50, q75 = np.percentile(costs, [25, 50, 75], axis=0)
        label = "VIP-I (fixed diagonal)" if name == "vip-i" else "CMA-ES"
        ax.plot(episodes, q50, color=colour, label=f"{label}, median of {len(mine)}")
        ax.fill_between(episodes, q25, q75, color=colour, alpha=0.25)
    ax.set_yscale("log")
    ax.set_xlabel("episodes")
    ax.set_ylabel("cost C of the policy's mean at F = 25 N s")
    ax.axhline(2000 * 0.5**2, color="0.5", ls=":", lw=0.8)
    ax.text(0, 2000 * 0.5**2 * 1.1, "falling 0.5 s early", color="0.4", fontsize=8)
    ax.set_title("2-link push recovery, F = 25 N s (cf. Figure 4a)", fontsize=10)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--episodes", type=int, default=3000)
    parser.add_argument("--eval-every", type=int, default=150)
    parser.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    parser.add_argument("--init-action-var", type=float, default=0.05)
    parser.add_argument("--target-weights", choices=["v", "model"], default=None,
                        help="VIP's target_weights (default: the learner's)")  # fmt: skip
    parser.add_argument("--learners", nargs="+", default=["vip-i", "cmaes"])
    parser.add_argument("--out", type=Path, default=Path("outputs/learn_two_link.png"))
    args = parser.parse_args()

    jobs = [
        (name, seed, args.episodes, args.eval_every, args.init_action_var, args.target_weights)
        for seed in range(args.seeds)
        for name in args.learners
    ]
    started = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        curves = list(pool.map(run_one, jobs))
    wall = time.perf_counter() - started

    args.out.parent.mkdir(parents=True, exist_ok=True)
    plot(curves, args.out)
    args.out.with_suffix(".json").write_text(json.dumps(curves))
    # The final policy mean of each learner's best seed, for `python -m sweep.render`.
    for name in args.learners:
        mine = [c for c in curves if c["learner"] == name]
        best = min(mine, key=lambda c: c["cost"][-1])
        np.save(args.out.with_name(f"{args.out.stem}_{name}_best.npy"), best["final_mean"])
    print(
        f"2-link, F = {FORCE} N s, {args.seeds} seeds x {args.episodes} episodes, batches of 30, "
        f"VIP-I init_action_var = {args.init_action_var}; wall {wall / 60:.1f} min on "
        f"{args.workers} workers"
    )
    print(
        f"{'learner':8s} {'final C (median)':>17s} {'IQR':>17s} {'seeds balanced':>15s} "
        f"{'episodes to 1st balance':>24s} {'s/trial':>8s}"
    )
    for name in args.learners:
        s = summarise(curves, name)
        iqr = f"{s['final_cost_iqr'][0]:.0f}-{s['final_cost_iqr'][1]:.0f}"
        print(
            f"{name:8s} {s['median_final_cost']:17.0f} {iqr:>17s} "
            f"{s['final_success'] * s['seeds']:9.0f} of {s['seeds']:<3d} "
            f"{s['median_first_success']:24.0f} {s['median_seconds']:8.0f}"
        )
    print(f"wrote {args.out}, {args.out.with_suffix('.json')} and the best final means (.npy)")


if __name__ == "__main__":
    main()
