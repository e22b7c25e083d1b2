"""``vip-sweep robustness``: every trial's final plans perturbed and simulated, end to end
on a tiny real 2-link Figure 4a sweep (Drake, a local Ray, a real MLflow store), and
:func:`sweep.robustness.perturbed` on a toy plant whose answer is known."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from plants import EvaluationResult
from sweep import tracking
from sweep.cli import cli
from sweep.report import render
from sweep.report_data import StoreReader
from sweep.robustness import per_line, perturbed
from tests.conftest import write_store

PLANS = {
    "name": "fig4a-two-link-plans-smoke",
    "seed": 0,
    "trials": 2,
    "plant": {"name": "two_link", "options": {"force": 25.0}, "actors": 0},
    "budget": {"episodes": 60, "batch_size": 30},
    "evaluation": {"every": 30, "n_eval": 1},
    "metric": "success",
    "variants": {
        "VIP-diag": {
            "learner": "vip-i",
            "hyper": {"n_act": 5, "P_z": 300, "learn_sigma": False, "init_action_var": 0.05},
        },
        "CMA-ES": {"learner": "cmaes", "hyper": {"popsize": 30, "report": "mean"}},
    },
}
FIG4A = {**PLANS, "name": "fig4a-two-link-single-force-smoke", "trials": 1}


class Box:
    """Success while every parameter is within 0.1 of 0.5; cost = squared distance."""

    def __init__(self):
        self.plans = []

    def evaluate(self, contexts, params):
        self.plans.append(params.copy())
        up = np.all(np.abs(params - 0.5) < 0.1, axis=1).astype(float)
        return EvaluationResult(cost=np.sum((params - 0.5) ** 2, axis=1), metrics={"success": up})


def test_lines_are_perturbed_alike_and_a_wider_spread_falls_more():
    plant = Box()
    context = np.zeros((1, 1))
    a = perturbed(plant, context, [[0.5, 0.5, 0.5]], 0.02, 200, seed=7)
    b = perturbed(plant, context, [[0.45, 0.55, 0.5]], 0.02, 200, seed=7)
    # common random numbers: the same eps around either mean
    np.testing.assert_allclose(plant.plans[0] - 0.5, plant.plans[1] - [0.45, 0.55, 0.5])
    assert a["success"] > b["success"]  # the off-centre plan is nearer the edge
    wide = perturbed(plant, context, [[0.5, 0.5, 0.5]], 0.2, 200, seed=7)
    assert wide["success"] < a["success"] and wide["cost"] > a["cost"]
    assert perturbed(plant, context, [[0.5, 0.5, 0.5]], 0.0, 1, seed=7) == {
        "cost": 0.0,
        "success": 1.0,
    }
    assert perturbed(plant, context, [None], 0.02, 5, seed=7) == {"cost": None, "success": None}
    clipped = perturbed(Box(), context, [[1.0, 1.0, 1.0]], 0.5, 100, seed=7)
    assert clipped["cost"] <= 3 * 0.25  # plans stay in the unit box


def test_each_trial_and_situation_draws_its_own_perturbations():
    from sweep.robustness import perturbations

    base = perturbations(0, 3, 1, 50, 4)
    np.testing.assert_array_equal(base, perturbations(0, 3, 1, 50, 4))
    for other in (
        perturbations(0, 4, 1, 50, 4),
        perturbations(0, 3, 2, 50, 4),
        perturbations(1, 3, 1, 50, 4),
    ):
        assert np.abs(base - other).max() > 0.1


@pytest.fixture(scope="module")
def store(ray_cluster, tmp_path_factory):
    return write_store(ray_cluster, tmp_path_factory.mktemp("store4a"), (FIG4A, PLANS))


def test_trials_keep_their_final_plans_at_the_evaluation_situations(store):
    reader = StoreReader(store)
    runs = reader.runs_with_role(PLANS["name"], "trial")
    assert len(runs) == 4
    for run in runs:
        result = json.loads((reader.artifact_dir(run) / "curve.json").read_text())
        policy = result["policy_means"]
        assert policy["kind"] == "evaluation" and policy["contexts"] == [[25.0]]
        (mean,) = policy["means"]
        assert len(mean) == 19 and all(0.0 <= w <= 1.0 for w in mean)


def test_robustness_is_logged_and_the_report_shows_it(store, tmp_path):
    empty = render(store, tmp_path / "before", smoke=True).read_text()
    assert "Not measured yet: `vip-sweep run configs/two_link_fig4a_plans_smoke.yaml`" in empty
    args = ["robustness", "--store", str(store), "--experiment", PLANS["name"]]
    out = CliRunner().invoke(cli, [*args, "--samples", "4"])
    assert out.exit_code == 0, out.output
    reader = StoreReader(store)
    (run,) = reader.runs_with_role(PLANS["name"], "robustness")
    summary = json.loads((reader.artifact_dir(run) / "robustness.json").read_text())
    assert set(summary["lines"]) == {"VIP-diag", "CMA-ES"}
    for rows in summary["lines"].values():
        assert [r["trial"] for r in rows] == [0, 1]
        for r in rows:  # unperturbed, the plan is the one the curve's last point evaluated
            assert r["spreads"]["0.0"]["cost"] == pytest.approx(r["final_cost"], rel=1e-9)
    stats = per_line(summary)
    assert stats["CMA-ES"]["0.02"]["trials"] == 2
    # the perturbations are common random numbers: trial k of both lines, the same eps
    from sweep.figure6 import finished_with_policy_means, plant_of_point

    class Recording:
        def __init__(self, plant):
            self.plant, self.plans = plant, []

        def evaluate(self, contexts, params):
            self.plans.append(params.copy())
            return self.plant.evaluate(contexts, params)

    by_line = {}
    for trial_run, result in finished_with_policy_means(reader, PLANS["name"]):
        point = reader.client.get_run(trial_run.data.tags[tracking.PARENT])
        plant = Recording(plant_of_point(point.data.params))
        k = int(trial_run.data.tags["vip.trial"])
        perturbed(
            plant,
            result["policy_means"]["contexts"],
            result["policy_means"]["means"],
            0.02,
            4,
            0,
            k,
        )
        mean = np.asarray(result["policy_means"]["means"][0])
        by_line.setdefault(k, []).append((plant.plans[0], mean))
        logged = next(r for r in summary["lines"][point.info.run_name] if r["trial"] == k)
        assert (
            perturbed(
                plant,
                result["policy_means"]["contexts"],
                result["policy_means"]["means"],
                0.02,
                4,
                0,
                k,
            )
            == logged["spreads"]["0.02"]
        )
    assert sorted(by_line) == [0, 1]
    for (plans_a, mean_a), (plans_b, mean_b) in by_line.values():
        inside = (plans_a > 0) & (plans_a < 1) & (plans_b > 0) & (plans_b < 1)  # unclipped
        assert inside.mean() > 0.5
        np.testing.assert_allclose((plans_a - mean_a)[inside], (plans_b - mean_b)[inside])
    md = render(store, tmp_path / "docs", smoke=True).read_text()
    assert "## Figure 4a's plans, perturbed (ours, `configs/two_link_fig4a_plans_smoke" in md
    assert "| VIP-diag | 2 | " in md and "| CMA-ES | 2 | " in md
    assert "costs what the trial's last evaluation recorded in 4 of the 4 trials" in md
    table = json.loads((tmp_path / "docs" / "reproduction" / "summary.json").read_text())
    (row,) = [r for r in table if r["figure"] == "4a"]  # the note goes on Figure 4a's row
    up = {name: s["0.02"]["success"][0] for name, s in stats.items()}
    assert row["check"].endswith(
        "; plans still up at sd 0.02: "
        + ", ".join(f"{n} {v:.2f}" for n, v in sorted(up.items(), key=lambda kv: -kv[1]))
    )
    # a second measurement supersedes the first
    assert CliRunner().invoke(cli, [*args, "--samples", "2"]).exit_code == 0
    (newer,) = reader.runs_with_role(PLANS["name"], "robustness")
    assert newer.info.run_id != run.info.run_id


def test_bad_input_names_what_is_wrong(store):
    out = CliRunner().invoke(
        cli, ["robustness", "--store", str(store), "--experiment", "no-such-thing"]
    )
    assert out.exit_code == 2 and "no experiment 'no-such-thing'" in out.output
    out = CliRunner().invoke(
        cli,
        ["robustness", "--store", str(store), "--experiment", PLANS["name"], "--spread", "-1"],
    )
    assert out.exit_code == 2 and "--spread must be >= 0" in out.output
