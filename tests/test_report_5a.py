"""Figure 5a's projection x ``target_weights`` 2x2 in the report, from a real tiny 2-link
sweep (Drake, a local Ray, a real MLflow store)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sweep import tracking
from sweep.report import render
from sweep.report_5a import margin
from sweep.report_lines import Line, num, trials_column
from sweep.report_stats import compare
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
        "VIP-single": {
            "projection": "I",
            "plant": {"options": {"force_noise": [-1.25, 1.25]}},
            "sweep": {"plant.force": [5.0, 20.0]},
        },
        # the other batch reading: compared on its own, kept out of the 2x2's cells
        "VIP-I one policy a batch": {
            "projection": "I",
            "sweep": {"budget.situations_per_batch": [1]},
        },
        "VIP-M one policy a batch": {
            "projection": "M",
            "sweep": {"budget.situations_per_batch": [1]},
        },
        # another range of pushes: a line of its own, never in VIP-I's cell of the 2x2
        "VIP-I range 0-27.5 N s": {
            "projection": "I",
            "plant": {"options": {"force_range": [0.0, 27.5]}},
        },
    },
}


@pytest.fixture(scope="module")
def store(ray_cluster, tmp_path_factory):
    """A store with the tiny sweeps, written by the real runner on the session's Ray."""
    return write_store(ray_cluster, tmp_path_factory.mktemp("store5a"), [FIG5A])


def trial_costs(store) -> dict[str, dict[int, float]]:
    """Each point's final cost per trial index, read from the trials' metrics (not the
    report)."""
    from mlflow.tracking import MlflowClient

    client = MlflowClient(tracking.default_tracking_uri(store))
    exp = client.get_experiment_by_name(FIG5A["name"])
    trials = tracking.search(client, [exp.experiment_id], f"tags.`{tracking.ROLE}` = 'trial'")
    by_label: dict[str, dict[int, float]] = {}
    for r in trials:
        label = client.get_run(r.data.tags[tracking.PARENT]).info.run_name
        by_label.setdefault(label, {})[int(r.data.tags["vip.trial"])] = r.data.metrics["final_cost"]
    return by_label


def final_costs(store) -> dict[str, float]:
    """Each point's median final cost over its trials."""
    return {label: float(np.median(list(c.values()))) for label, c in trial_costs(store).items()}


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
    # the line on another range of pushes is named as such, its plant options given
    assert (
        "`VIP-I range 0-27.5 N s` (ours) learned and were evaluated on another range of "
        "pushes than VIP-I (their plant options: plant.force_range [0.0, 27.5])" in section
    )
    cost = final_costs(store)
    summary = json.loads((tmp_path / "docs" / "reproduction" / "summary.json").read_text())
    ours = next(r for r in summary if r["figure"] == "5a")["ours"]
    for tw, i, m in (("v", "VIP-I (v)", "VIP-M"), ("model", "VIP-I", "VIP-M (model)")):
        assert f"({100 * margin(cost[i], cost[m]):.1f} %)" in ours.split(f"both {tw}: ")[1]
    i, m = (f"VIP-{x} one policy a batch situations_per_batch=1" for x in "IM")
    assert cost[i] != cost["VIP-I"]  # another run, not a relabelled one
    said = ours.split("one policy a batch: ")[1]
    assert said.startswith(f"I {num(cost[i])} vs M {num(cost[m])}")
    costs = trial_costs(store)
    sure = compare(list(costs[i].values()), list(costs[m].values()))
    assert f"({100 * margin(cost[i], cost[m]):.1f} %, p = {sure.p:.2g})" in said


def test_how_sure_recomputes_each_comparison_from_the_trials(store, tmp_path):
    """The bootstrap interval and the rank test of every I-against-M comparison, from
    the trials' own final costs (the MLflow metrics, not the report's lines)."""
    md = render(store, tmp_path / "docs", smoke=True).read_text()
    section = md.split("## Figure 5a")[1].split("\n## ")[0].split("I against M, how sure")[1]
    rows = {r.split(" | ")[0].strip("| "): r for r in section.splitlines() if r.startswith("| ")}
    costs = trial_costs(store)
    one = "one policy a batch situations_per_batch=1"
    for what, i, m in (
        ("defaults (I model, M v)", "VIP-I", "VIP-M"),
        ("both v", "VIP-I (v)", "VIP-M"),
        ("both model", "VIP-I", "VIP-M (model)"),
        ("one policy a batch (defaults)", f"VIP-I {one}", f"VIP-M {one}"),
    ):
        sure = compare(list(costs[i].values()), list(costs[m].values()))
        cells = [c.strip() for c in rows[what].strip("| ").split(" | ")]
        assert cells[3] == f"{100 * sure.margin:.1f} %"
        assert cells[4] == f"[{100 * sure.low:.1f}, {100 * sure.high:.1f}] %"
        assert cells[5] == f"{sure.p:.2g}"
        assert cells[1].endswith(f"{num(sure.median_i)} ({len(costs[i])})")


def test_vip_single_is_the_mean_over_its_points_and_checked_against_vip_i(store, tmp_path):
    """The paper: VIP-single (a VIP per force) is slightly worse than VIP-I. The report's
    VIP-single is the per-trial mean over its points, then the median over trials."""
    render(store, tmp_path / "docs", smoke=True)
    summary = json.loads((tmp_path / "docs" / "reproduction" / "summary.json").read_text())
    row = next(r for r in summary if r["figure"] == "5a")
    costs = trial_costs(store)
    points = [c for label, c in costs.items() if label.startswith("VIP-single")]
    assert len(points) == 2
    c_s = float(np.median([np.mean([p[i] for p in points]) for i in (0, 1)]))
    c_i = float(np.median(list(costs["VIP-I"].values())))
    assert f"VIP-single {num(c_s)} (mean over its points)" in row["ours"]
    verdict = "yes" if c_s > c_i else "**no**"
    assert f"VIP-single worse than VIP-I: {verdict}" in row["check"]
    # how sure: VIP-I's trials against VIP-single's per-trial means over its points
    md = (tmp_path / "docs" / "REPRODUCTION.md").read_text()
    section = md.split("## Figure 5a")[1].split("\n## ")[0].split("VIP-I against VIP-single, how")
    cells = next(r for r in section[1].splitlines() if r.startswith("| VIP-I against VIP-single"))
    cells = [c.strip() for c in cells.strip("| ").split(" | ")]
    single = [np.mean([p[i] for p in points]) for i in (0, 1)]
    sure = compare(list(costs["VIP-I"].values()), single)
    assert cells[2] == f"`VIP-single` {num(sure.median_m)} (2)"
    assert cells[3] == f"{100 * sure.margin:.1f} %" and cells[5] == f"{sure.p:.2g}"


def test_the_summary_names_each_lines_trial_count_where_they_differ():
    def line(name, n, reused=0):
        return Line(name, np.arange(2), {}, (1.0, 1.0, 1.0), n, 20, "b", 1.0, [], reused=reused)

    assert trials_column([line("A", 3), line("B", 3)]) == "3/20"
    assert (
        trials_column([line("VIP-I", 3, reused=3), line("VIP-M", 10), line("X best so far", 3)])
        == "VIP-I 3/20 (3 reused), VIP-M 10/20"
    )


def test_vip_i_is_compared_with_each_peer_and_nothing_else():
    from types import SimpleNamespace

    from sweep.report_5a import peer_comparisons

    def pts(learner):
        return [SimpleNamespace(learner=learner)]

    variants = {"VIP-I": pts("vip-i"), "VIP-M": pts("vip-m"), "C-REPS": pts("creps"),
                "C-CMA-ES": pts("ccmaes"), "C-REPS unfinished": pts("creps")}  # fmt: skip
    cost = {v: f"line {v}" for v in ("VIP-I", "VIP-M", "C-REPS", "C-CMA-ES")}
    assert peer_comparisons(variants, cost) == [
        ("VIP-I against C-REPS", "line VIP-I", "line C-REPS"),
        ("VIP-I against C-CMA-ES", "line VIP-I", "line C-CMA-ES"),
    ]
    assert peer_comparisons(variants, {"C-REPS": "line C-REPS"}) == []


def test_force_bands_replays_the_kept_plans_and_the_report_shows_the_bands(store, tmp_path):
    """``vip-sweep force-bands`` on the real store: each kept plan simulated once costs
    what the trial's last evaluation recorded, the pushes are counted in VIP-single's
    boxes as the trials' own curve.json files place them, and the report renders it."""
    from click.testing import CliRunner

    from sweep.cli import cli
    from sweep.report_data import StoreReader

    name = FIG5A["name"]
    args = ["force-bands", "--store", str(store), "--experiment", name]
    bad = CliRunner().invoke(cli, [*args, "--line", "VIP-single"])
    assert bad.exit_code == 2 and "need at least one line other than 'VIP-single'" in bad.output
    bad = CliRunner().invoke(cli, [*args, "--line", "nope"])
    assert bad.exit_code == 2 and "no finished trial of line 'nope'" in bad.output
    wide = "VIP-I range 0-27.5 N s"
    out = CliRunner().invoke(cli, [*args, "--line", "VIP-I", "--line", "VIP-M", "--line", wide])
    assert out.exit_code == 0, out.output
    reader = StoreReader(store)
    (run,) = [r for r in reader.runs_with_role(name, "force_bands") if r.info.status == "FINISHED"]
    summary = json.loads((reader.artifact_dir(run) / "force_bands.json").read_text())
    assert summary["final_cost_checked"] == 3 * 2 + 2 * 2  # 3 lines, VIP-single 2 points x 2
    assert summary["line_box"] == [0.0, 25.0]  # the range all three lines trained on
    assert summary["final_cost_agrees"] == summary["final_cost_checked"]
    assert summary["bands"] == [[3.75, 6.25], [18.75, 21.25]]
    assert summary["single"]["pushes"] == [2 * 3, 2 * 3]  # 2 trials x n_eval 3 a point
    pushes = []
    for r in reader.runs_with_role(name, "trial"):
        if reader.client.get_run(r.data.tags[tracking.PARENT]).data.params["variant"] == "VIP-I":
            result = json.loads((reader.artifact_dir(r) / "curve.json").read_text())
            pushes += [c[0] for c in result["policy_means"]["contexts"]]
    expected = [sum(lo <= f < hi for f in pushes) for lo, hi in summary["bands"]]
    assert summary["lines"]["VIP-I"]["pushes"] == expected
    md = render(store, tmp_path / "docs", smoke=True).read_text()
    section = md.split("## Figure 5a: the contextual lines against VIP-single")[1]
    assert "| VIP-I | 2 |" in section and "| VIP-M | 2 |" in section
    assert f"(to 1e-6 relative) in {summary['final_cost_checked']} of" in section
