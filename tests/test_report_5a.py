"""Figure 5a's projection x ``target_weights`` 2x2 in the report, from a real tiny 2-link
sweep (Drake, a local Ray, a real MLflow store)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sweep import tracking
from sweep.report import render
from sweep.report_5a import margin
from tests.conftest import write_store

VIP = {"L": 2, "n_act": 5, "P_z": 300, "learn_sigma": False, "init_action_var": 0.05}
FIG5A = {
    "name": "fig5a-two-link-multi-force-smoke",
    "seed": 0,
    "trials": 2,
    "plant": {"name": "two_link", "options": {"force_range": [0.0, 25.0]}},
    "budget": {"episodes": 12, "batch_size": 6},
    "evaluation": {"every": 6, "n_eval": 3},
    "metric": "success",
    "learner": {"name": "vip-i", "hyper": VIP},
    "variants": {
        "VIP-I": {"projection": "I"},
        "VIP-M": {"projection": "M"},
        "VIP-I (v)": {"projection": "I", "hyper": {"target_weights": "v"}},
        "VIP-M (model)": {"projection": "M", "hyper": {"target_weights": "model"}},
    },
}


@pytest.fixture(scope="module")
def store(ray_cluster, tmp_path_factory):
    """A store with the tiny sweeps, written by the real runner on the session's Ray."""
    return write_store(ray_cluster, tmp_path_factory.mktemp("store5a"), [FIG5A])


def final_costs(store) -> dict[str, float]:
    """Each point's median final cost, read from the trials' metrics (not the report)."""
    from mlflow.tracking import MlflowClient

    client = MlflowClient(tracking.default_tracking_uri(store))
    exp = client.get_experiment_by_name(FIG5A["name"])
    trials = tracking.search(client, [exp.experiment_id], f"tags.`{tracking.ROLE}` = 'trial'")
    by_label: dict[str, list[float]] = {}
    for r in trials:
        label = client.get_run(r.data.tags[tracking.PARENT]).info.run_name
        by_label.setdefault(label, []).append(r.data.metrics["final_cost"])
    return {label: float(np.median(c)) for label, c in by_label.items()}


def test_the_2x2_puts_every_line_in_its_cell_and_compares_within_columns(store, tmp_path):
    md = render(store, tmp_path / "docs", smoke=True).read_text()
    section = md.split("## Figure 5a")[1].split("\n## ")[0]
    rows = {
        r.split(" | ")[0].strip("| "): r for r in section.splitlines() if r.startswith("| VIP-")
    }
    assert (
        "`VIP-I (v)`" in rows["VIP-I"].split(" | ")[1]
        and "`VIP-I`" in rows["VIP-I"].split(" | ")[2]
    )
    assert (
        "`VIP-M`" in rows["VIP-M"].split(" | ")[1] and "(default)" in rows["VIP-M"].split(" | ")[1]
    )
    assert "`VIP-M (model)`" in rows["VIP-M"].split(" | ")[2]
    cost = final_costs(store)
    summary = json.loads((tmp_path / "docs" / "reproduction" / "summary.json").read_text())
    ours = next(r for r in summary if r["figure"] == "5a")["ours"]
    for tw, i, m in (("v", "VIP-I (v)", "VIP-M"), ("model", "VIP-I", "VIP-M (model)")):
        assert f"({100 * margin(cost[i], cost[m]):.1f} %)" in ours.split(f"both {tw}: ")[1]
