"""``vip-sweep report``: renders from a real MLflow store (a tiny real sweep on a local Ray),
from a moved copy of the store, and with figures that were never run."""

from __future__ import annotations

import json
import re
import shutil
import sqlite3

import numpy as np
import pytest
from click.testing import CliRunner
from mlflow.tracking import MlflowClient

from sweep import aggregates, tracking
from sweep.cli import cli
from sweep.report import render
from sweep.report_data import (
    Point,
    StoreReader,
    averaged_over_points,
    current_points,
    resolve_artifact_dir,
)
from sweep.trial import with_best_train_cost
from tests.conftest import write_store

FIG3 = {
    "name": "fig3-cannon-smoke",
    "seed": 0,
    "trials": 2,
    "plant": {"name": "cannon"},
    "budget": {"episodes": 20, "batch_size": 10},
    "evaluation": {"every": 10, "n_eval": 3},
    "metric": "distance",
    "variants": {
        "VIP-M": {"learner": "vip-m", "hyper": {"n_act": 5, "P_z": 10, "L": 2}},
        "CRKR": {"learner": "crkr", "hyper": {"bandwidth": 1.0, "lam": 1.0}},
    },
}
FIG4A = {
    "name": "fig4a-two-link-single-force-smoke",
    "seed": 0,
    "trials": 2,
    "plant": {"name": "two_link", "options": {"force": 25.0}},
    "budget": {"episodes": 12, "batch_size": 6},
    "evaluation": {"every": 6, "n_eval": 1},
    "metric": "success",
    "variants": {
        # a line without CMA-ES's best-so-far series, first: the summary table must take both
        "VIP-diag": {
            "learner": "vip-i",
            "hyper": {"L": 2, "learn_sigma": False, "init_action_var": 0.05},
        },
        "VIP-full": {
            "learner": "vip-i",
            "hyper": {"L": 2, "P_z": 300, "learn_sigma": True, "init_action_var": 0.05},
        },
        "CMA-ES": {"learner": "cmaes", "hyper": {"popsize": 6, "report": "mean"}},
    },
}
# Figure 4a's VIP-diag over its fixed sigma^2 (two_link_sigma.yaml in small)
SIGMA_4A = {
    **FIG4A,
    "name": "two-link-sigma-smoke",
    "trials": 1,
    "variants": {
        "VIP-diag": {
            "learner": "vip-i",
            "hyper": {"L": 2, "learn_sigma": False},
            "sweep": {"init_action_var": [0.005, 0.02]},
        }
    },
}
# Figure 4a's VIP-full over n_act x N (two_link_settings.yaml in small)
SETTINGS_4A = {
    **FIG4A,
    "name": "two-link-settings-smoke",
    "trials": 1,
    "variants": {
        "VIP-full": {
            "learner": "vip-i",
            "hyper": {"L": 2, "P_z": 300, "learn_sigma": True, "init_action_var": 0.05},
            "sweep": {"n_act": [2, 5], "N": [12, 1000]},  # 5, 1000: Figure 4a's VIP-full
        }
    },
}

# Figure 5a's VIP-I and VIP-M, and the 2-link sweep around them (sweep_two_link.yaml in small)
FIG5A = {
    "name": "fig5a-two-link-multi-force-smoke",
    "seed": 0,
    "trials": 1,
    "plant": {"name": "two_link", "options": {"force_range": [0.0, 25.0]}},
    "budget": {"episodes": 12, "batch_size": 6},
    "evaluation": {"every": 6, "n_eval": 2},
    "metric": "success",
    "learner": {
        "name": "vip-i",
        "hyper": {"L": 2, "n_act": 5, "P_z": 300, "learn_sigma": False, "init_action_var": 0.05},
    },
    "variants": {"VIP-I": {"projection": "I"}, "VIP-M": {"projection": "M"}},
}
SWEEP_2L = {
    **FIG5A,
    "name": "sweep-two-link-nact-pz-smoke",
    "sweep": {"n_act": [2, 5]},
    "variants": {
        "VIP-I": {"projection": "I", "sweep": {"P_z": [10, 300]}},
        "VIP-M": {"projection": "M"},
    },
}

LINE_SEARCH = {
    "name": "cannon-line-search-smoke",
    "seed": 0,
    "trials": 2,
    "plant": {"name": "cannon"},
    "budget": {"episodes": 20, "batch_size": 10},
    "evaluation": {"every": 10, "n_eval": 3},
    "metric": "distance",
    "learner": {"name": "vip-i", "hyper": {"L": 2}},
    "sweep": {"line_search": ["double", "bb"]},
}


@pytest.fixture(scope="module")
def store(ray_cluster, tmp_path_factory):
    """A store with the tiny sweeps, written by the real runner on the session's Ray."""
    return write_store(
        ray_cluster,
        tmp_path_factory.mktemp("store"),
        (FIG3, FIG4A, SIGMA_4A, SETTINGS_4A, LINE_SEARCH, FIG5A, SWEEP_2L),
    )


def test_report_renders_the_store_and_its_numbers_are_the_stores(store, tmp_path):
    md = render(store, tmp_path / "docs", smoke=True).read_text()
    assert (tmp_path / "docs" / "reproduction" / "figure3_cannon.png").stat().st_size > 10_000
    assert (tmp_path / "docs" / "reproduction" / "figure4a_two_link.png").stat().st_size > 10_000
    # the report's final median distance (from curve.json) is the one MLflow's final_distance
    # metrics give (read independently by aggregates.summary_rows)
    client = MlflowClient(tracking.default_tracking_uri(store))
    exp = client.get_experiment_by_name("fig3-cannon-smoke")
    rows = {r["point"]: r for r in aggregates.summary_rows(client, exp.experiment_id)}
    for label in ("VIP-M", "CRKR"):
        expected = f"| {label} | " in md and f"{rows[label]['distance_median']:.3g} ["
        assert expected and expected in md, (label, rows[label])
    assert "| CMA-ES best so far |" in md  # the paper's CMA-ES curve, from the trials' costs
    summary = json.loads((tmp_path / "docs" / "reproduction" / "summary.json").read_text())
    by_figure = {r["figure"]: r for r in summary}
    assert by_figure["3"]["trials"] == "2/2" and by_figure["3"]["budget"] == "20 ep x 10"
    assert "not run yet" in by_figure["5b"]["ours"] and "not run yet" in by_figure["1"]["ours"]


def rendered(store, tmp_path, title) -> tuple[str, str]:
    """The smoke report, and its section under ``title`` (up to the next section)."""
    md = render(store, tmp_path / "docs", smoke=True).read_text()
    return md, md.split(title)[1].split("\n## ")[0]


def test_figure_4a_spread_diagnostic_follows_figure_4a_and_enters_its_check(store, tmp_path):
    from sweep.report_lines import num

    title = "## Figure 4a, VIP-diag's exploration spread"
    md, section = rendered(store, tmp_path, title)
    assert "configs/two_link_sigma_smoke.yaml" in section
    rows = [r for r in section.splitlines() if r.startswith("| VIP-diag")]
    assert [r.split(" | ")[0].split("init_action_var=")[1] for r in rows] == ["0.005", "0.02"]
    assert all("| 1/1 |" in r for r in rows)
    assert md.index("## Figure 4a (") < md.index(title)
    # the summary's 4a check names the spread with the lowest final cost and compares it
    points = StoreReader(store).experiment("two-link-sigma-smoke").points
    finals = {p.label: float(np.median(p.series("cost")[:, -1])) for p in points}
    best = min(finals, key=finals.get)
    summary = json.loads((tmp_path / "docs" / "reproduction" / "summary.json").read_text())
    check = next(r for r in summary if r["figure"] == "4a")["check"]
    spread = best.split("init_action_var=")[1]
    assert (
        f"VIP-diag at sigma^2 {spread} (spread diagnostic, 1/1, lowest of 2): {num(finals[best])}"
        in check
    )


def test_figure_4a_settings_diagnostic_has_its_heat_map_and_enters_the_check(store, tmp_path):
    from sweep.report_lines import num

    title = "## Figure 4a, VIP-full's n_act and history window N"
    md, section = rendered(store, tmp_path, title)
    assert "configs/two_link_settings_smoke.yaml" in section
    rows = [r for r in section.splitlines() if r.startswith("| VIP-full")]
    assert len(rows) == 4 and all("| 1/1 |" in r for r in rows)
    png = tmp_path / "docs" / "reproduction" / "two_link_settings_heatmap.png"
    assert "(reproduction/two_link_settings_heatmap.png)" in section and png.stat().st_size > 5000
    assert md.index("## Figure 4a, VIP-diag's") < md.index(title) < md.index("## Figure 4b")
    points = StoreReader(store).experiment("two-link-settings-smoke").points
    finals = {p.label: float(np.median(p.series("cost")[:, -1])) for p in points}
    best = min(finals, key=finals.get)
    assert f"the lowest of the 4 points here {num(finals[best])}" in section
    # the point at Figure 4a's settings is Figure 4a's VIP-full: the same seed, the same code
    fig4a = StoreReader(store).experiment("fig4a-two-link-single-force-smoke").points
    (full,) = [p for p in fig4a if p.label == "VIP-full"]
    there = float(full.series("cost")[0, -1])
    (point,) = [p for p in points if (float(p.param("n_act")), float(p.param("N"))) == (5, 1000)]
    here = finals[point.label]
    assert (
        here == there
        and f"(final cost here / there): trial 0 {num(here)} / {num(there)}" in section
    )
    summary = json.loads((tmp_path / "docs" / "reproduction" / "summary.json").read_text())
    check = next(r for r in summary if r["figure"] == "4a")["check"]
    assert f"; {best} (settings diagnostic, 1/1, lowest of 4): {num(finals[best])}" in check


def test_two_link_sweep_has_its_heat_map_table_and_figure_5a_beside_its_setting(store, tmp_path):
    from sweep.report_lines import num

    title = "## The sweep the paper does not show, 2-link multi-force"
    md, section = rendered(store, tmp_path, title)
    assert "configs/sweep_two_link_smoke.yaml" in section
    rows = [r for r in section.splitlines() if r.startswith(("| VIP-I |", "| VIP-M |"))]
    assert len(rows) == 6 and all("| 1/1 |" in r for r in rows)
    assert "| time/trial | CPU/trial | commit |" in section
    assert all(re.search(r"\| [0-9.]+ (s|min|h) \(1 trial\) \|", r) for r in rows)
    assert "but for the swept value (12 ep x 6)" in section
    assert [r.split(" | ")[2] for r in rows if r.startswith("| VIP-M |")] == ["-", "-"]
    png = tmp_path / "docs" / "reproduction" / "sweep_two_link_heatmap.png"
    assert "(reproduction/sweep_two_link_heatmap.png)" in section and png.stat().st_size > 5000
    assert "| P_z (VIP-I only) |" in section and "| n_act |" in section
    # the points at Figure 5a's settings are Figure 5a's lines: the same seed, the same code
    points = {
        p.label: p for p in StoreReader(store).experiment("sweep-two-link-nact-pz-smoke").points
    }
    fig5a = StoreReader(store).experiment("fig5a-two-link-multi-force-smoke").by_variant()
    for name, label in (("VIP-I", "VIP-I n_act=5 P_z=300"), ("VIP-M", "VIP-M n_act=5")):
        (mine,) = [p for lbl, p in points.items() if lbl.replace(",", "") == label]
        here, there = mine.series("cost")[0, -1], fig5a[name][0].series("cost")[0, -1]
        assert here == there
        assert (
            f"is Figure 5a's {name} (final cost here / there): trial 0 {num(here)} / {num(there)}"
            in section
        )
    summary = json.loads((tmp_path / "docs" / "reproduction" / "summary.json").read_text())
    (sweep_row,) = [r for r in summary if r["figure"] == "sweep (2-link)"]
    assert sweep_row["check"] == ">= 3 trials a point: **no**" and "6 points" in sweep_row["ours"]


def test_best_train_cost_is_the_running_minimum_of_the_trials_costs(store):
    reader = StoreReader(store)
    points = reader.experiment("fig4a-two-link-single-force-smoke").points
    (cmaes,) = [p for p in points if p.learner == "cmaes"]
    best = cmaes.series("best_train_cost")
    assert best.shape == (2, 3)
    assert np.all(np.diff(best[:, 1:], axis=1) <= 0)  # never rises once episodes are in
    curve = with_best_train_cost(
        {
            "episodes": [0, 2, 4],
            "cost": [9.0, 9.0, 9.0],
            "metrics": {},
            "train_cost": [np.inf, 5.0, 3.0, 4.0],
        }
    )
    assert curve["metrics"]["best_train_cost"] == [9.0, 5.0, 3.0] and "train_cost" not in curve


def test_report_renders_from_a_moved_store(store, tmp_path):
    """MLflow recorded absolute artifact URIs; a moved copy must not depend on them."""
    before = render(store, tmp_path / "a", smoke=True).read_text()
    moved = tmp_path / "elsewhere" / "results"
    shutil.copytree(store, moved)
    hidden = store.with_name(store.name + "-hidden")
    store.rename(hidden)  # the recorded paths now lead nowhere
    try:
        reader = StoreReader(moved)
        run = tracking.search(reader.client, ["1", "2"], "tags.`vip.role` = 'trial'")[0]
        assert str(store) in run.info.artifact_uri  # what the database says ...
        assert resolve_artifact_dir(run.info.artifact_uri, moved).is_relative_to(moved)
        after = render(moved, tmp_path / "b", smoke=True).read_text()
    finally:
        hidden.rename(store)
    assert after == before


def test_figures_not_in_the_store_show_as_not_run(store, tmp_path):
    md = render(store, tmp_path / "docs").read_text()  # the full experiments: none ran
    for figure in ("3", "4a", "4b", "5a", "5b", "sweep"):
        assert f"| {figure} |" in md
    assert md.count("not run yet") >= 8
    assert "no experiments in this store yet" in md


def test_report_cli_refuses_a_missing_store_and_shows_feasibility(store, tmp_path):
    result = CliRunner().invoke(cli, ["report", "--store", str(tmp_path / "none")])
    assert result.exit_code == 2 and "no MLflow store" in result.output
    out = tmp_path / "docs"
    out.mkdir()
    feasible = {
        "force_norm": 25.0,
        "forces": [{"index": 0, "balanced": True}, {"index": 1, "balanced": False}],
    }
    (out / "feasibility_four_link.json").write_text(json.dumps(feasible))
    result = CliRunner().invoke(
        cli, ["report", "--store", str(store), "--out", str(out), "--smoke"]
    )
    assert result.exit_code == 0, result.output
    md = (out / "REPRODUCTION.md").read_text()
    assert "### feasibility_four_link.json" in md and "| 1 | False |" in md


def _point(indices, values):
    curves = [{"episodes": [0, 10], "cost": list(v), "metrics": {}} for v in values]
    return Point("e", "p", "VIP-single", "vip-i", {}, 3, curves, indices, [], [], False)


def test_vip_single_is_the_per_trial_mean_over_its_points():
    a = _point([0, 1, 2], [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    b = _point([0, 2], [[3.0, 4.0], [7.0, 8.0]])  # trial 1 missing at this point
    episodes, mean = averaged_over_points([a, b], "cost")
    np.testing.assert_array_equal(episodes, [0, 10])
    np.testing.assert_allclose(mean, [[2.0, 3.0], [6.0, 7.0]])  # trials 0 and 2 only


def test_a_slim_copy_renders_the_same_report_and_points_at_itself(store, tmp_path):
    from PIL import Image

    from sweep.store_tools import relocate, slim

    source = tmp_path / "source"
    shutil.copytree(store, source)
    relocate(source)  # so that the new artifact lands in the copy
    client = MlflowClient(tracking.default_tracking_uri(source))
    doomed = client.create_run("1").info.run_id  # a deleted run with an artifact
    (tmp_path / "big.txt").write_text("x" * 1000)
    client.log_artifact(doomed, str(tmp_path / "big.txt"))
    for step in range(3):
        client.log_metric(doomed, "median_cost", 10.0 - step, step=step)
    client.log_param(doomed, "label", "withdrawn")
    client.delete_run(doomed)
    # a deleted run that an active run names as its parent is kept (get_run on it must work)
    parent = client.create_run("1").info.run_id
    child = client.create_run("1", tags={"mlflow.parentRunId": parent}).info.run_id
    client.delete_run(parent)
    assert list(source.glob(f"mlruns/*/{doomed}"))
    store = source
    before = render(store, tmp_path / "a", smoke=True).read_text()
    sizes = slim(store, tmp_path / "results")
    assert sizes["artifact_dirs_dropped"] == 1
    assert not list((tmp_path / "results").glob(f"mlruns/*/{doomed}"))
    with sqlite3.connect(tmp_path / "results" / "mlflow.db") as con:  # its history too
        assert con.execute(
            "SELECT count(*) FROM metrics WHERE run_uuid = ?", (doomed,)
        ).fetchone() == (0,)
        for table in ("runs", "tags", "params", "latest_metrics"):  # purged by mlflow gc
            assert con.execute(
                f"SELECT count(*) FROM {table} WHERE run_uuid = ?", (doomed,)
            ).fetchone() == (0,)
        assert con.execute("SELECT count(*) FROM runs").fetchone()[0] > 0
        assert con.execute(
            "SELECT run_uuid, lifecycle_stage FROM runs WHERE run_uuid IN (?, ?) ORDER BY "
            "lifecycle_stage",
            (child, parent),
        ).fetchall() == [(child, "active"), (parent, "deleted")]
    assert sizes["runs_purged"] == 1
    # the source is untouched: its artifact and its deleted run
    assert list(source.glob(f"mlruns/*/{doomed}/artifacts/big.txt"))
    assert client.get_run(doomed).info.lifecycle_stage == "deleted"
    assert sizes["rows_deleted"] > 0 and sizes["after"] < sizes["before"]
    reader = StoreReader(tmp_path / "results")
    runs = tracking.search(reader.client, ["1", "2"], "tags.`vip.role` = 'trial'")
    assert all(r.info.artifact_uri.startswith((tmp_path / "results").as_uri()) for r in runs)
    assert reader.client.get_metric_history(runs[0].info.run_id, "cost") == []  # dropped ...
    assert "final_cost" in runs[0].data.metrics  # ... but the final values stay
    assert render(tmp_path / "results", tmp_path / "b", smoke=True).read_text() == before
    # the trials' curve.json without MLflow's indentation: smaller, and the same JSON
    curves = sorted((tmp_path / "results").glob("mlruns/*/*/artifacts/curve.json"))
    assert curves and sizes["json_bytes_saved"] > 0
    for path in curves:
        original = source / path.relative_to(tmp_path / "results")
        assert path.stat().st_size < original.stat().st_size
        assert json.loads(path.read_text()) == json.loads(original.read_text())
    # the points' curves are palette images now, a third of the size, and the same picture
    pngs = sorted((tmp_path / "results").glob("mlruns/*/*/artifacts/learning_curve.png"))
    assert pngs
    before_bytes = sum((source / p.relative_to(tmp_path / "results")).stat().st_size for p in pngs)
    assert sizes["png_bytes_saved"] > before_bytes / 2
    for png in pngs:
        original = source / png.relative_to(tmp_path / "results")
        with Image.open(png) as small, Image.open(original) as big:
            assert small.mode == "P"
            a = np.asarray(small.convert("RGB"), dtype=float)
            b = np.asarray(big.convert("RGB"), dtype=float)
        diff = np.abs(a - b)
        assert a.shape == b.shape and diff.mean() < 0.1 and diff.max() <= 16
    with pytest.raises(FileExistsError):
        slim(store, tmp_path / "results")
    # thinned: every point's curves keep 2 of their 3 steps, the first and the last; the
    # report (from curve.json) is the same and the points' final values stay
    thin = slim(store, tmp_path / "thin", max_steps=2)
    assert thin["rows_deleted"] > sizes["rows_deleted"] and thin["after"] < sizes["after"]
    thin_reader = StoreReader(tmp_path / "thin")
    points = tracking.search(thin_reader.client, ["1", "2"], "tags.`vip.role` = 'point'")
    assert points
    for run in points:
        full = reader.client.get_metric_history(run.info.run_id, "cost_median")
        kept = thin_reader.client.get_metric_history(run.info.run_id, "cost_median")
        steps = sorted(m.step for m in full)
        assert len(steps) == 3 and sorted(m.step for m in kept) == [steps[0], steps[-1]]
        assert run.data.metrics == reader.client.get_run(run.info.run_id).data.metrics
    assert render(tmp_path / "thin", tmp_path / "c", smoke=True).read_text() == before
    with pytest.raises(ValueError, match="max_steps"):
        slim(store, tmp_path / "none", max_steps=1)


def test_thinned_steps_are_evenly_spaced_with_both_ends():
    from sweep.store_tools import thinned_steps

    four_link = list(range(0, 60001, 600))  # 101 evaluations
    assert sorted(thinned_steps(four_link, 26)) == list(range(0, 60001, 2400))
    assert sorted(thinned_steps(list(range(0, 15001, 300)), 26)) == list(range(0, 15001, 600))
    assert thinned_steps([0, 50, 100], 26) == {0, 50, 100}  # short ones stay whole
    assert sorted(thinned_steps(list(range(10)), 3)) == [0, 5, 9]


class FixedPushes:
    """A contextual quadratic with fixed situations, as the 4-link plant's 16 pushes."""

    context_dim, param_dim = 2, 3
    context_low, context_high = np.zeros(2), np.ones(2)
    forces = np.array([[0.1, 0.9], [0.8, 0.2], [0.5, 0.5]])

    def sample_contexts(self, n, rng):
        return self.forces[rng.integers(len(self.forces), size=n)]

    def evaluate(self, contexts, params):
        from plants import EvaluationResult

        target = np.hstack([contexts, contexts[:, :1]])
        return EvaluationResult(cost=np.sum((params - target) ** 2, axis=1))


def test_a_trial_keeps_its_policy_means_at_the_plants_fixed_pushes():
    from sweep.trial import run_trial, trial_seeds

    spec = {
        "learner": "crkr",
        "hyper": {},
        "plant": "test_report:FixedPushes",
        "plant_options": {},
        "episodes": 20,
        "batch_size": 10,
        "eval_every": 10,
        "n_eval": 3,
    }
    result = run_trial(spec, trial_seeds(0, 0))
    means = np.asarray(result["policy_means"]["means"])
    assert result["policy_means"]["contexts"] == FixedPushes.forces.tolist()
    assert means.shape == (3, 3) and np.all((means >= 0) & (means <= 1))
    assert result["policy_means"]["kind"] == "forces"
    # a plant without fixed situations keeps the means at the run's evaluation situations
    import plants
    import vip

    cannon = run_trial({**spec, "plant": "cannon"}, trial_seeds(0, 0))["policy_means"]
    seed = trial_seeds(0, 0)["env_seed"]
    expected = vip.evaluation_contexts(plants.make("cannon"), 3, seed)
    assert cannon["kind"] == "evaluation" and cannon["contexts"] == expected.tolist()
    assert np.asarray(cannon["means"]).shape == (3, 2)


def test_figure_6_draws_the_pushes_on_each_body_part_in_turn():
    from sweep.figure6 import pick_pushes

    contexts = np.array([[1, 0, 0, 0], [0, 0, 0, 1], [0, 1, 0, 0], [1, 1, 1, 1], [0, 0, 1, 0.1]])
    assert pick_pushes(contexts.astype(float), 4) == [0, 2, 4, 1]
    assert pick_pushes(contexts.astype(float), 5) == [0, 2, 4, 1, 3]


def test_a_failed_policy_at_one_push_keeps_the_others(caplog):
    from sweep.trial import final_policy_means

    class Learner:
        def policy(self, context):
            if context[0] > 0.7:
                raise np.linalg.LinAlgError("Matrix is not positive definite")
            return np.full(3, 0.5), np.eye(3)

        def policies(self, contexts):  # a batch fails where any of its situations does
            pairs = [self.policy(c) for c in contexts]
            return np.array([m for m, _ in pairs]), np.array([c for _, c in pairs])

    out = final_policy_means(Learner(), FixedPushes())
    assert out["means"][1] is None and out["means"][0] == [0.5, 0.5, 0.5]
    assert "batched policies failed (LinAlgError" in caplog.text
    assert "not positive definite" in out["errors"]["1"] and "situation 1 failed" in caplog.text


# a short VIP-I trial on the Cannon, as sweep.trial.run_trial takes it
CANNON_TRIAL = {
    "learner": "vip-i",
    "hyper": {"n_act": 5, "P_z": 10, "N": 300},
    "plant": "cannon",
    "plant_options": {},
    "episodes": 60,
    "batch_size": 10,
    "eval_every": 30,
    "n_eval": 8,
}


def test_the_kept_plans_are_the_evaluated_plans_bit_for_bit():
    """VIP's kept means are the batch the last evaluation simulated, not a second rounding
    path (which, at a push where the I-projection has near-equal optima, can keep another
    plan: 9 of 20 VIP-I (v) trials of Figure 5a did not cost what they recorded)."""
    import plants
    from sweep.trial import run_trial, trial_seeds

    result = run_trial(CANNON_TRIAL, trial_seeds(3, 1))
    kept = result["policy_means"]
    assert kept["errors"] == {} and len(kept["means"]) == 8
    replay = plants.make("cannon").evaluate(np.asarray(kept["contexts"]), np.asarray(kept["means"]))
    assert float(np.mean(replay.cost)) == result["curve"]["cost"][-1]


def test_with_the_context_hidden_the_kept_plans_are_one_plan_at_the_real_situations():
    """``hide_context``: the kept means are asked at zeros, as the evaluation asks, and kept
    beside the real situations, so re-simulating them gives the recorded cost."""
    import plants
    from sweep.trial import run_trial, trial_seeds

    result = run_trial({**CANNON_TRIAL, "hide_context": True}, trial_seeds(3, 1))
    kept = result["policy_means"]
    means, contexts = np.asarray(kept["means"]), np.asarray(kept["contexts"])
    assert np.ptp(contexts, axis=0).min() > 0  # the real, varied situations
    np.testing.assert_allclose(means, np.repeat(means[:1], len(means), axis=0), rtol=1e-12)
    replay = plants.make("cannon").evaluate(contexts, means)
    assert float(np.mean(replay.cost)) == result["curve"]["cost"][-1]


def test_figures_1_and_2_go_through_the_store_into_the_report(store, tmp_path):
    from sweep.density_figures import figures

    copy = tmp_path / "store"
    shutil.copytree(store, copy)
    numbers = figures(tmp_path / "figs", tracking.default_tracking_uri(copy), (300, 300))
    assert {p["s0"] for p in numbers["figure2"].values()} >= {0.5}
    md = render(copy, tmp_path / "docs", smoke=True).read_text()
    assert "![figure2_nonconcave.png](reproduction/figure2_nonconcave.png)" in md
    assert (tmp_path / "docs" / "reproduction" / "figure1_bimodal.png").is_file()
    assert "| 0.5 |" in md  # the clamped s0 = 0.5 row of Figure 2's table


def test_the_line_search_section_compares_both_rules_with_their_cpu_time(store, tmp_path):
    md = render(store, tmp_path / "docs", smoke=True).read_text()
    section = md.split("## VIP-I's line search")[1].split("\n## ")[0]
    reader = StoreReader(store)
    points = {p.param("line_search"): p for p in reader.experiment(LINE_SEARCH["name"]).points}
    assert set(points) == {"double", "bb"}
    for rule, p in points.items():
        assert len(p.cpu_seconds) == 2 and all(c > 0 for c in p.cpu_seconds)
        row = next(r for r in section.splitlines() if r.startswith(f"| {rule} |"))
        assert "2/2" in row
    assert "CPU per trial" in md  # the summary row compares the two


def test_an_empty_point_run_of_an_older_key_is_not_a_second_point(store, tmp_path):
    """A driver stopped before a point's first trial finished, under a key since replaced,
    leaves a parent run without trials; it must not turn one line into two points, in the
    report (Figure 5a's 2x2 took such a line for "not run"), `compare` or `status`."""
    copy = tmp_path / "store"
    shutil.copytree(store, copy)
    client = MlflowClient(tracking.default_tracking_uri(copy))
    exp = client.get_experiment_by_name("fig3-cannon-smoke")
    parents = tracking.search(client, [exp.experiment_id], "tags.`vip.role` = 'point'")
    (vip_m,) = [p for p in parents if p.data.params.get("label") == "VIP-M"]
    for _ in range(2):  # two leftovers: both dropped, the line keeps its one point
        old = client.create_run(exp.experiment_id, run_name="VIP-M", tags={
            "vip.role": "point", tracking.POINT_KEY: "0123456789abcdef"})  # fmt: skip
        for k, v in vip_m.data.params.items():
            client.log_param(old.info.run_id, k, v)
    points = StoreReader(copy).experiment("fig3-cannon-smoke").by_variant()
    assert len(points["VIP-M"]) == 1 and points["VIP-M"][0].n_trials == 2
    # and `compare`'s rows (sweep.aggregates) drop them too
    rows = [r for r in aggregates.summary_rows(client, exp.experiment_id) if r["point"] == "VIP-M"]
    assert [(r["trials"], r["of"]) for r in rows] == [(2, 2)]
    status = CliRunner().invoke(cli, ["status", "--store", str(copy)]).output  # and `status`
    n = len(parents)
    assert f"fig3-cannon-smoke: {n}/{n} points complete, {2 * n}/{2 * n} trials" in status
    # a point with no trial at all is still listed, once
    b = Point("e", "not run", "X", "vip-i", {}, 3, [], [], [], [], False)
    a = Point("e", "not run", "X", "vip-i", {}, 3, [], [], [], [], False)
    assert len(current_points([a, b])) == 1
    assert current_points([a, b])[0] is b


def test_curves_with_long_legends_stack_their_panels_and_do_not_repeat_colours():
    """Side by side, two panels' long legends ran into each other (Figure 5b-start's 11
    lines); stacked, each legend has the figure's width, and 13 lines get 13 colours."""
    from sweep.report_plots import LONG_LABEL, curves_figure

    episodes = np.arange(0, 601, 300)
    agg = {"median": np.ones(3), "q25": np.ones(3), "q75": np.ones(3)}

    def panels(label_length, n_lines):
        labels = [f"{k:02d}" + "x" * (label_length - 2) for k in range(n_lines)]
        lines = [(episodes, agg, label, "-") for label in labels]
        return [{"ylabel": "a", "lines": lines}, {"ylabel": "b", "lines": lines}]

    short = curves_figure(panels(LONG_LABEL - 10, 3), "short")
    (a, b) = short.axes[:2]
    assert a.get_position().y0 == pytest.approx(b.get_position().y0)  # side by side
    assert a.get_position().x1 < b.get_position().x0
    long = curves_figure(panels(LONG_LABEL + 10, 13), "long")
    (a, b) = long.axes[:2]
    assert a.get_position().y0 > b.get_position().y1  # stacked, the first on top
    colours = {line.get_color() for line in a.get_lines()}
    assert len(colours) == 13
