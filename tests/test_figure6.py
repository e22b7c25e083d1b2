"""Figure 5b's exact count and Figure 6, end to end: a tiny real 4-link sweep (Drake) on a
local Ray into a real MLflow store, ``vip-sweep figure6`` on it, then ``vip-sweep report``."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from click.testing import CliRunner

from sweep import tracking
from sweep.cli import cli
from sweep.figure6 import balanced_at_the_end
from sweep.report import render
from sweep.report_data import StoreReader
from tests.conftest import write_store

FIG5B = {
    "name": "fig5b-four-link-smoke",
    "seed": 0,
    "trials": 2,
    "plant": {"name": "four_link", "options": {"n_forces": 16, "force_noise": 2.5}},
    "budget": {"episodes": 20, "batch_size": 10},
    "evaluation": {"every": 10, "n_eval": 4},
    "metric": "success",
    "learner": {
        "name": "vip-i",
        "hyper": {"L": 2, "n_act": 10, "P_z": 1e5, "learn_sigma": False, "init_action_var": 0.05},
    },
}
SINGLE = {
    "name": "four-link-single-push-smoke",
    "seed": 0,
    "trials": 2,
    "plant": {"name": "four_link", "options": {"n_forces": 1, "force_noise": 0.0}},
    "budget": {"episodes": 20, "batch_size": 10},
    "evaluation": {"every": 10, "n_eval": 1},
    "metric": "success",
    "sweep": {"plant.force_seed": [0, 1]},
    "variants": {
        "VIP-diag": {"learner": "vip-i", "hyper": FIG5B["learner"]["hyper"]},
        "CMA-ES": {"learner": "cmaes", "hyper": {"popsize": 10, "report": "mean"}},
    },
}
LADDER = {
    **SINGLE,
    "name": "four-link-push-ladder-smoke",
    "trials": 1,
    "plant": {"name": "four_link", "options": {"n_forces": 1, "force_seed": 0, "force_noise": 0.0}},
    "sweep": {"plant.force_norm": [2.5, 5.0]},
}

STIFF = {"start_kp": 0.7, "start_kd": 1.0}
FIG5B_START = {
    **FIG5B,
    "name": "fig5b-four-link-start-smoke",
    "trials": 1,
    "plant": {"name": "four_link", "options": {**FIG5B["plant"]["options"], **STIFF}},
}


@pytest.fixture(scope="module")
def store(ray_cluster, tmp_path_factory):
    """A store with the tiny sweeps, written by the real runner on the session's Ray."""
    return write_store(
        ray_cluster,
        tmp_path_factory.mktemp("store5b"),
        (FIG5B, SINGLE, LADDER, FIG5B_START),
    )


def test_the_count_at_the_16_pushes_is_each_final_mean_simulated_once(store):
    import plants

    reader = StoreReader(store)
    counts = balanced_at_the_end(reader, FIG5B["name"])
    assert list(counts) == ["vip-i"] and [r["trial"] for r in counts["vip-i"]] == [0, 1]
    plant = plants.make("four_link", n_forces=16, force_noise=2.5)
    for row in counts["vip-i"]:
        assert row["of"] == 16
        result = json.loads(
            (reader.artifact_dir(reader.client.get_run(row["run"])) / "curve.json").read_text()
        )
        means = result["policy_means"]["means"]
        # independently: one rollout per push, balanced = still up at the episode's end
        up = [
            i
            for i, (f, m) in enumerate(zip(plant.forces, means, strict=True))
            if m is not None and plant.rollout(f, np.clip(m, 0, 1)).fall_time >= 5.0
        ]
        assert row["balanced"] == len(up) and row["which"] == up


def test_figure6_logs_the_counts_and_the_report_states_them(store, tmp_path):
    out = CliRunner().invoke(cli, ["figure6", "--smoke", "--n", "2", "--store", str(store)])
    assert out.exit_code == 0, out.output
    md = render(store, tmp_path / "docs", smoke=True).read_text()
    counts = balanced_at_the_end(StoreReader(store), FIG5B["name"])["vip-i"]
    per_trial = ", ".join(str(r["balanced"]) for r in counts)
    assert f"| vip-i | {np.median([r['balanced'] for r in counts]):g} [" in md
    which = ", ".join("[" + " ".join(map(str, r["which"])) + "]" for r in counts)
    assert f"| {per_trial} | {which} |" in md
    summary = json.loads((tmp_path / "docs" / "reproduction" / "summary.json").read_text())
    row = next(r for r in summary if r["figure"] == "5b")
    assert "counted at the 16 pushes" in row["ours"] and "(counted)" in row["check"]
    assert (tmp_path / "docs" / "reproduction" / "figure6_four_link.png").stat().st_size > 10_000


def test_without_figure6_the_report_says_how_to_count(store, tmp_path):
    from mlflow.tracking import MlflowClient

    copy = tmp_path / "store"
    shutil.copytree(store, copy)
    client = MlflowClient(tracking.default_tracking_uri(copy))
    exp = client.get_experiment_by_name(FIG5B["name"])
    for run in tracking.search(client, [exp.experiment_id], f"tags.`{tracking.ROLE}` = 'figure6'"):
        client.delete_run(run.info.run_id)
    md = render(copy, tmp_path / "docs", smoke=True).read_text()
    assert "The exact count at the 16 pushes comes with Figure 6" in md


def test_the_count_counts_balanced_pushes_and_a_missing_policy_as_fallen(store, tmp_path):
    copy = tmp_path / "store"
    shutil.copytree(store, copy)
    reader = StoreReader(copy)
    row = balanced_at_the_end(reader, FIG5B["name"])["vip-i"][0]
    path = reader.artifact_dir(reader.client.get_run(row["run"])) / "curve.json"
    result = json.loads(path.read_text())
    half = [0.5] * len(result["policy_means"]["means"][0])
    # no push: the plan of 0.5s stays up; 3 N s on the shank: it falls (T = 2.85 s)
    result["policy_means"] = {"contexts": [[0.0] * 4, [3.0, 0, 0, 0], [0.0] * 4],
                              "means": [half, half, None]}  # fmt: skip
    path.write_text(json.dumps(result))
    row = balanced_at_the_end(reader, FIG5B["name"])["vip-i"][0]
    assert (row["balanced"], row["of"], row["which"]) == (1, 3, [0])


def test_the_single_push_diagnostic_has_a_row_per_point(store, tmp_path):
    md = render(store, tmp_path / "docs", smoke=True).read_text()
    section = md.split("## 4-link, one push at a time")[1].split("\n## ")[0]
    rows = [
        r for r in section.splitlines() if r.startswith("| VIP-diag") or r.startswith("| CMA-ES")
    ]
    assert len(rows) == 4 and all("| 2/2 |" in r for r in rows)
    cma = [r for r in rows if r.startswith("| CMA-ES")]
    assert all(r.split(" | ")[3] != "-" for r in cma)  # CMA-ES's best training cost so far


def test_the_push_ladder_has_a_row_per_magnitude_and_learner(store, tmp_path):
    md = render(store, tmp_path / "docs", smoke=True).read_text()
    section = md.split("## 4-link, one push direction at growing magnitudes")[1].split("\n## ")[0]
    assert "configs/four_link_ladder_smoke.yaml" in section
    rows = [r for r in section.splitlines() if r.startswith(("| VIP-diag", "| CMA-ES"))]
    assert len(rows) == 4 and all("| 1/1 |" in r for r in rows)
    assert {r.split(" | ")[0].split("force_norm=")[1] for r in rows} == {"2.5", "5.0"}


def test_figure_5b_lists_an_unfinished_trial_with_its_checkpoint(store, tmp_path):
    """A long trial stopped part-way is named with how far it got, not counted."""
    from mlflow.tracking import MlflowClient

    from sweep import checkpoint

    copy = tmp_path / "store"
    shutil.copytree(store, copy)
    client = MlflowClient(tracking.default_tracking_uri(copy))
    exp = client.get_experiment_by_name(FIG5B["name"])
    trials = tracking.search(client, [exp.experiment_id], f"tags.`{tracking.ROLE}` = 'trial'")
    run = next(r for r in trials if r.data.tags["vip.trial"] == "1")
    client.update_run(run.info.run_id, status="RUNNING")  # as a stopped driver leaves it
    client.set_tag(run.info.run_id, checkpoint.TAG, "checkpoint-00000010.pkl.gz")
    client.set_tag(run.info.run_id, checkpoint.EPISODE_TAG, "10")
    md = render(copy, tmp_path / "docs", smoke=True).read_text()
    section = md.split("## Figure 5b (")[1].split("\n## ")[0]
    assert f"- {run.info.run_name}: checkpoint at 10 of 20 episodes (resumes there)" in section
    assert "| 1/2 |" in section  # the line counts its finished trial only
    status = CliRunner().invoke(cli, ["status", "--store", str(copy)])
    assert f"  unfinished {run.info.run_name}: checkpoint at 10 of 20 episodes" in status.output
    # a trial left RUNNING under a point key that no point has any more (stopped before
    # --rerun-stale replaced its point) is not one a run resumes: counted apart, not listed
    other = next(r for r in trials if r.data.tags["vip.trial"] == "0")
    client.update_run(other.info.run_id, status="RUNNING")
    client.set_tag(other.info.run_id, tracking.POINT_KEY, "0123456789abcdef")
    status = CliRunner().invoke(cli, ["status", "--store", str(copy)]).output
    head = next(x for x in status.splitlines() if x.startswith(FIG5B["name"] + ":"))
    assert "1 unfinished, 1 abandoned under an old point key" in head, head
    assert f"unfinished {other.info.run_name}:" not in status
    md = render(copy, tmp_path / "docs2", smoke=True).read_text()
    assert f"- {other.info.run_name}:" not in md


def test_figure_5b_shows_each_lines_final_cost(store, tmp_path):
    """Where nothing balances, the cost is what tells the lines apart: a table of it."""
    from mlflow.tracking import MlflowClient

    from sweep.report_lines import num

    md = render(store, tmp_path / "docs", smoke=True).read_text()
    section = md.split("## Figure 5b")[1].split("\n## ")[0]
    assert "ours: final cost" in section
    client = MlflowClient(tracking.default_tracking_uri(store))
    exp = client.get_experiment_by_name(FIG5B["name"])
    trials = tracking.search(client, [exp.experiment_id], f"tags.`{tracking.ROLE}` = 'trial'")
    finals = [r.data.metrics["final_cost"] for r in trials if r.info.status == "FINISHED"]
    assert len(finals) == 2
    cost_row = next(r for r in section.splitlines() if r.startswith("| vip-i") and "e+0" in r)
    assert f"| {num(float(np.median(finals)))} [" in cost_row


def test_figure6_draws_the_vip_line_unless_told_otherwise(store):
    from sweep.figure6 import pick_trial

    reader = StoreReader(store)
    run, _ = pick_trial(reader, FIG5B["name"])  # the smoke store's only line is VIP's
    assert run.data.tags["vip.trial"] in ("0", "1")
    with pytest.raises(LookupError, match="no finished cmaes trial"):
        pick_trial(reader, FIG5B["name"], learner="cmaes")


def test_figure_5b_from_the_stiff_start_is_drawn_beside_the_default_start(store, tmp_path):
    md = render(store, tmp_path / "docs", smoke=True).read_text()
    section = md.split("## Figure 5b from the stiff upright start")[1].split("\n## ")[0]
    assert "configs/four_link_fig5b_start_smoke.yaml" in section
    rows = [r for r in section.splitlines() if r.startswith("| vip-i")]
    assert [r.split(" | ")[0] for r in rows] == ["| vip-i, stiff start", "| vip-i, default start"]
    assert "| 1/1 |" in rows[0] and "| 2/2 |" in rows[1]
    summary = json.loads((tmp_path / "docs" / "reproduction" / "summary.json").read_text())
    row = next(r for r in summary if r["figure"] == "5b (start)")
    assert row["ours"].startswith("balanced at the end: ") and row["trials"] == "1/1"
    assert (tmp_path / "docs" / "reproduction" / "figure5b_start.png").stat().st_size > 10_000
    assert "`vip-sweep figure6 --figure 5b-start --store results --smoke`" in section


def test_figure6_counts_figure_5b_from_the_stiff_start_on_request(store, tmp_path):
    copy = tmp_path / "store"
    shutil.copytree(store, copy)
    args = ["figure6", "--smoke", "--figure", "5b-start", "--n", "1", "--store", str(copy)]
    out = CliRunner().invoke(cli, args)
    assert out.exit_code == 0, out.output
    assert f"of {FIG5B_START['name']}" in out.output
    counts = balanced_at_the_end(StoreReader(copy), FIG5B_START["name"])["vip-i"]
    md = render(copy, tmp_path / "docs", smoke=True).read_text()
    section = md.split("## Figure 5b from the stiff upright start")[1].split("\n## ")[0]
    assert f"| vip-i | {counts[0]['balanced']} [" in section and "of 16 (1 trial)" in section
    # the run is logged to the start experiment, not to Figure 5b's
    reader = StoreReader(copy)
    assert len(reader.runs_with_role(FIG5B_START["name"], "figure6")) == 1


def test_cma_es_trials_of_the_clipped_mean_code_are_marked(store, tmp_path):
    """A CMA-ES trial computed under a code version whose policy() clipped cma's internal
    mean (sweep.report_data.CLIPPED_MEAN) is counted beside its line; today's are not."""
    from mlflow.tracking import MlflowClient

    from sweep.code_version import TAG

    assert " clipped mean) |" not in render(store, tmp_path / "a", smoke=True).read_text()
    copy = tmp_path / "store"
    shutil.copytree(store, copy)
    client = MlflowClient(tracking.default_tracking_uri(copy))
    exp = client.get_experiment_by_name(SINGLE["name"])
    trials = tracking.search(client, [exp.experiment_id], f"tags.`{tracking.ROLE}` = 'trial'")
    cma = [r for r in trials if r.info.run_name.startswith("CMA-ES plant.force_seed=0")]
    client.set_tag(cma[0].info.run_id, TAG, "e755b40a3b444e66")
    vip_run = next(r for r in trials if r.info.run_name.startswith("VIP-diag"))
    client.set_tag(vip_run.info.run_id, TAG, "e755b40a3b444e66")  # VIP: not affected
    md = render(copy, tmp_path / "b", smoke=True).read_text()
    section = md.split("## 4-link, one push at a time")[1].split("\n## ")[0]
    marked = [r for r in section.splitlines() if " clipped mean) |" in r]
    assert len(marked) == 1 and marked[0].startswith("| CMA-ES plant.force_seed=0")
    assert "| 2/2 (1 clipped mean) |" in marked[0]


def test_one_page_plays_the_drawn_pushes_in_turn_and_a_new_run_supersedes_the_old(store):
    from sweep.meshcat_html import commands

    reader = StoreReader(store)
    for _ in range(2):
        out = CliRunner().invoke(cli, ["figure6", "--smoke", "--n", "2", "--store", str(store)])
        assert out.exit_code == 0, out.output
    (run,) = reader.runs_with_role(FIG5B["name"], "figure6")  # the earlier ones deleted
    directory = reader.artifact_dir(run)
    assert sorted(p.name for p in directory.glob("*.html")) == ["figure6_four_link.html"]
    pushes = json.loads((directory / "figure6.json").read_text())["pushes"]
    assert len(pushes) == 2 and {p["html"] for p in pushes} == {"figure6_four_link.html"}
    (first_start, first_end), (second_start, second_end) = (p["play"] for p in pushes)
    assert first_start == 0 and first_end < second_start < second_end
    page = (directory / "figure6_four_link.html").read_text()
    (animation,) = [c for c in commands(page) if c["type"] == "set_animation"]
    fps = animation["animations"][0]["clip"]["fps"]
    last = max(
        k["time"] for a in animation["animations"] for t in a["clip"]["tracks"] for k in t["keys"]
    )
    assert last / fps == pytest.approx(second_end + 1.0)  # the second part, then its pause
    # the camera faces the robot's middle, not the foot (StaticHtml leaves out the target)
    assert commands(page)[-1] == {"type": "set_target", "value": [0.2, 0.9, -0.0]}


def test_figure_6_prefers_the_trials_that_learned_the_most_pushes():
    """A 1-direction diagnostic with a lower cost must not displace the 16-push lines."""
    from sweep.figure6 import trial_rank

    one = trial_rank({"final_success": 0.25, "final_cost": 21_850.0}, 1)
    sixteen = trial_rank({"final_success": 0.125, "final_cost": 25_400.0}, 16)
    better = trial_rank({"final_success": 0.125, "final_cost": 25_000.0}, 16)
    assert sorted([one, sixteen, better]) == [better, sixteen, one]
    assert trial_rank({}, 16) > better  # no metrics: last among its kind
    # a trial on the robot with scaled torque limits comes after every one on ours
    stronger = trial_rank({"final_success": 1.0, "final_cost": 900.0}, 16, other_task=True)
    assert stronger > one > better


def test_the_counts_table_lists_each_trials_balanced_pushes_and_dashes_older_counts():
    from sweep.report_robots import counts_table

    new = {
        "A": [{"balanced": 2, "of": 16, "which": [0, 5]}, {"balanced": 0, "of": 16, "which": []}]
    }
    old = {"B": [{"balanced": 3, "of": 16}]}  # counted before figure6 recorded the indices
    rows = counts_table({**new, **old}, "cmd").splitlines()
    assert "| A | 1 [0, 2] of 16 (2 trials) | 2, 0 | [0 5], [] |" in rows
    assert "| B | 3 [3, 3] of 16 (1 trial) | 3 | - |" in rows


def test_every_plan_is_played_at_every_push_and_checked_by_independent_rollouts(store):
    """figure6.json's swap matrices (sweep.strategies): entry [i, j] is plan j at push i."""
    import plants
    from plants.push_recovery import episode_cost

    out = CliRunner().invoke(cli, ["figure6", "--smoke", "--n", "1", "--store", str(store)])
    assert out.exit_code == 0, out.output
    reader = StoreReader(store)
    (run,) = reader.runs_with_role(FIG5B["name"], "figure6")
    summary = json.loads((reader.artifact_dir(run) / "figure6.json").read_text())
    swap = summary["swap"]
    balanced, cost = np.array(swap["balanced"]), np.array(swap["cost"])
    assert balanced.shape == cost.shape == (16, 16) and swap["own"] == np.trace(balanced)
    assert swap["most_balanced"] == balanced.sum(axis=0).max()
    trial = reader.client.get_run(summary["trial_run"])
    result = json.loads((reader.artifact_dir(trial) / "curve.json").read_text())
    means = result["policy_means"]["means"]
    plant = plants.make("four_link", n_forces=16, force_noise=2.5)
    pairs = [(i, j) for i, j in [(0, 0), (3, 7), (15, 2), (9, 12)] if means[j] is not None]
    assert len(pairs) >= 2
    for i, j in pairs:
        r = plant.rollout(plant.forces[i], np.clip(means[j], 0, 1))
        assert balanced[i, j] == (r.fall_time >= 5.0)
        assert cost[i, j] == pytest.approx(float(episode_cost(r.fall_time, r.effort)), abs=0.1)
    assert np.mean(np.diag(cost)) == pytest.approx(swap["own_cost"], rel=1e-3)
    usable = np.array([np.clip(m, 0, 1) for m in means if m is not None])
    mean_plan = usable.mean(axis=0)  # averaged after the clipping: the plans as played
    up = [plant.rollout(f, mean_plan).fall_time >= 5.0 for f in plant.forces]
    assert swap["mean_plan"] == sum(up)
    # a row per trial of the learner, without the matrices
    rows = summary["swap_by_trial"]["vip-i"]
    assert [r["trial"] for r in rows] == [0, 1] and "balanced" not in rows[0]
    drawn = {k: v for k, v in swap.items() if k not in ("balanced", "cost")}
    assert rows[int(summary["trial"])] == drawn and drawn["run"] == summary["trial_run"]


def test_a_plan_that_could_not_be_computed_balances_nothing():
    import plants
    from sweep.strategies import NO_PLAN_COST, swap_summary

    plant = plants.make("four_link", n_forces=2, force_noise=0.0, force_norm=2.0)
    means = np.vstack([np.full(plant.param_dim, 0.5), np.full(plant.param_dim, np.nan)])
    swap = swap_summary(plant, np.asarray(plant.forces), means, {"init_action_var": "0.002"})
    assert np.array(swap["balanced"])[:, 1].tolist() == [0, 0] and swap["no_plan"] == [1]
    assert np.array(swap["cost"])[:, 1].tolist() == [NO_PLAN_COST] * 2  # a fall at once
    assert np.isfinite(swap["own_cost"]) and swap["own_cheapest"] <= 1  # push 1 has no plan
    assert swap["best_plan"] == 0 and swap["exploration_sd"] is None  # learn_sigma not given
    assert swap["spread"] == {"median": 0.0, "max": 0.0}  # one usable plan: no spread
    # held out: push 0 gets plan 1 (none), push 1 gets plan 0
    assert swap["held_out_cost"] == pytest.approx((NO_PLAN_COST + swap["cost"][1][0]) / 2)


def test_the_held_out_plan_is_chosen_without_the_push_it_is_scored_on():
    from sweep.strategies import held_out_single

    rng = np.random.default_rng(3)
    cost = rng.uniform(100, 1000, size=(5, 5))
    cost[:, 2] = 50.0  # plan 2 is the cheapest everywhere...
    cost[2, 2] = 10.0
    balanced = cost < 400
    ok, got = held_out_single(balanced, cost)
    for i in range(5):  # ... and a brute-force loop picks the same
        others = [j for j in range(5) if j != i]
        j = min(others, key=lambda j: np.mean([cost[r, j] for r in range(5) if r != i]))
        assert got[i] == cost[i, j] and ok[i] == balanced[i, j]
    assert got[2] != 10.0  # push 2 never scores its own plan
    assert held_out_single(np.ones((1, 1), bool), np.full((1, 1), 7.0))[0].tolist() == [False]


def test_the_own_plans_beat_another_by_pushes_then_by_cost():
    from sweep.report_figure6 import own_beats

    row = {"own": 10, "mean_plan": 9, "own_cost": 900.0, "mean_plan_cost": 500.0}
    assert own_beats(row, "mean_plan")
    assert not own_beats({**row, "mean_plan": 10}, "mean_plan")  # as many pushes, dearer
    assert own_beats({**row, "mean_plan": 10, "own_cost": 400.0}, "mean_plan")
    assert not own_beats({**row, "own": 8}, "mean_plan")
    assert own_beats({**row, "held_out": 3, "held_out_cost": 1.0}, "held_out")


def test_the_swap_table_names_each_rows_experiment_and_the_reading_one_plans_reach():
    from sweep.report_figure6 import _reading, swap_table

    row = {
        "trial": 0, "of": 16, "own": 12, "own_cost": 900.0, "held_out": 12,
        "held_out_cost": 800.0, "mean_plan": 11, "mean_plan_cost": 950.0,
        "most_balanced": 12, "best_single": 12, "best_single_cost": 700.0, "best_plan": 4,
        "own_cheapest": 2, "spread": {"median": 0.01, "max": 0.03}, "exploration_sd": 0.0447,
    }  # fmt: skip
    rows = {("5b", "VIP-I"): [{**row, "own": 2}], ("5b from the stiff start", "VIP-I"): [row]}
    text = swap_table(rows)
    assert "| VIP-I (5b) | 0 | 2 / 12 / 11 / 12 of 16 |" in text
    assert "| VIP-I (5b from the stiff start) | 0 | 12 / 12 / 11 / 12 of 16 |" in text
    assert text.splitlines()[-1].endswith("| no | yes |")  # dearer than held out, beats mean
    reading = _reading(rows)
    assert "VIP-I (5b from the stiff start) trial 0" in reading
    assert "do not need several strategies" in reading
    rows[("5b from the stiff start", "VIP-I")] = [{**row, "most_balanced": 9, "best_single": 12}]
    assert "need more than one strategy" in _reading(rows)  # most_balanced, not best_single
