"""How robust are the plans a learner ended with? ``vip-sweep robustness``.

    vip-sweep robustness --store results --experiment fig4a-two-link-single-force

Figure 4a evaluates each learner's final policy mean on the one push it learned for. A
lower cost there can belong to a plan that falls as soon as anything changes. This
command takes every finished trial that kept its final policy means
(:func:`sweep.trial.final_policy_means`: at the plant's fixed pushes, or else at the
run's evaluation situations), perturbs each mean ``w`` by ``spread * eps`` with
``eps ~ N(0, I)`` in the unit box of the parameters (clipped to [0, 1], as the policy's
samples are), and simulates ``samples`` perturbed plans per situation. Per trial it keeps
the mean cost and the fraction of perturbed plans that still succeed (``success``, where
the plant reports it). Spread 0 is the unperturbed mean, the curve's final point: a
check that the plan is the one that was evaluated.

Decisions. The perturbations are common random numbers: trial ``k`` of every line draws
the same ``eps`` (:func:`perturbations`: ``SeedSequence(seed, spawn_key=(k, j))`` for the
situation at index ``j``; every spread scales the same draw), so lines differ only in
their plans. A line with two finished trials of one index is refused: the pairing would be
ambiguous. The spreads (0.01, 0.02, 0.05 of each parameter's range) are small against the
exploration VIP-diag keeps (sigma^2 = 0.05, sd 0.22): they ask whether the plan sits in a
basin or on a ridge, not how it fares under the policy's own noise. The result is logged
as a ``robustness`` run of the experiment (``robustness.json``), which supersedes the
earlier one, and ``vip-sweep report`` shows it beside the figure.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np

from sweep import tracking
from sweep.figure6 import finished_with_policy_means, plant_of_point
from sweep.report_data import StoreReader

ROLE = "robustness"
SPREADS = (0.0, 0.01, 0.02, 0.05)


def perturbations(seed: int, trial: int, situation: int, samples: int, dim: int) -> np.ndarray:
    """The ``eps ~ N(0, I)`` of trial ``trial`` at situation ``situation``: the same for
    every line (it depends on nothing else)."""
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(trial, situation)))
    return rng.standard_normal((samples, dim))


def perturbed(plant, contexts, means, spread: float, samples: int, seed: int, trial: int = 0):
    """Mean cost and success fraction of ``samples`` plans ``clip(w + spread * eps)`` per
    situation (``contexts[j]``, mean ``means[j]``; None means are skipped), pooled."""
    costs, successes = [], []
    for j, (context, mean) in enumerate(zip(contexts, means, strict=True)):
        if mean is None:
            continue
        eps = perturbations(seed, trial, j, samples, len(mean))
        plans = np.clip(np.asarray(mean, dtype=float) + spread * eps, 0.0, 1.0)
        result = plant.evaluate(np.repeat(np.atleast_2d(context), samples, axis=0), plans)
        costs.append(np.asarray(result.cost, dtype=float))
        if "success" in result.metrics:
            successes.append(np.asarray(result.metrics["success"], dtype=float))
    if not costs:
        return {"cost": None, "success": None}
    return {
        "cost": float(np.mean(np.concatenate(costs))),
        "success": float(np.mean(np.concatenate(successes))) if successes else None,
    }


def robustness(
    reader: StoreReader,
    experiment: str,
    spreads=SPREADS,
    samples: int = 50,
    seed: int = 0,
) -> dict:
    """Every finished trial with policy means, perturbed; logged as a ``robustness`` run."""
    spreads = [float(s) for s in spreads]
    if not spreads or min(spreads) < 0 or samples < 1:
        raise ValueError(f"spreads must be >= 0 (got {spreads}) and samples >= 1 (got {samples})")
    lines: dict[str, list[dict]] = {}
    plants_by_point: dict[str, object] = {}
    names: dict[str, str] = {}
    for run, result in finished_with_policy_means(reader, experiment):
        if "vip.trial" not in run.data.tags:
            continue  # no index, no partner in the other lines
        parent = run.data.tags[tracking.PARENT]
        if parent not in plants_by_point:
            point = reader.client.get_run(parent)
            plants_by_point[parent] = plant_of_point(point.data.params)
            names[parent] = point.info.run_name
        plant, policy = plants_by_point[parent], result["policy_means"]
        trial = int(run.data.tags["vip.trial"])
        row = {"trial": trial, "run": run.info.run_id, "spreads": {}}
        for spread in spreads:
            row["spreads"][str(spread)] = perturbed(
                plant,
                np.asarray(policy["contexts"], dtype=float),
                policy["means"],
                spread,
                1 if spread == 0 else samples,
                seed,
                trial,
            )
        row["final_cost"] = run.data.metrics.get("final_cost")
        rows = lines.setdefault(names[parent], [])
        if any(r["trial"] == trial for r in rows):
            raise ValueError(
                f"{experiment}: line {names[parent]!r} has two finished trials {trial}"
            )
        rows.append(row)
    if not lines:
        raise LookupError(
            f"no finished trial of {experiment!r} kept its final policy means "
            "(trials run before they did so have none)"
        )
    for rows in lines.values():
        rows.sort(key=lambda r: r["trial"])
    summary = {
        "experiment": experiment,
        "spreads": spreads,
        "samples": samples,
        "seed": seed,
        "lines": lines,
    }
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "robustness.json"
        path.write_text(json.dumps(summary, indent=1))
        new = tracking.log_superseding(reader.client, experiment, ROLE, [path])
    summary["run"] = new
    return summary


def per_line(summary: dict) -> dict[str, dict[str, dict]]:
    """Median and quartiles over a line's trials, per spread: ``{line: {spread: {...}}}``."""
    out: dict[str, dict[str, dict]] = {}
    for line, rows in summary["lines"].items():
        out[line] = {}
        for spread in summary["spreads"]:
            cells = [r["spreads"][str(spread)] for r in rows]
            stats = {"trials": sum(c["cost"] is not None for c in cells)}
            for key in ("cost", "success"):
                values = [c[key] for c in cells if c[key] is not None]
                if values:
                    q25, med, q75 = np.percentile(values, [25, 50, 75])
                    stats[key] = (float(med), float(q25), float(q75))
            out[line][str(spread)] = stats
    return out
