"""The sweep layer end to end on a real Ray (the session's 2-CPU head) and real SQLite
stores: the MLflow layout, bitwise reproducibility, resume, failing trials, simulator
actors, the CLI (local Ray by default), an ``mlflow server`` and a two-node cluster."""

from __future__ import annotations

import json

import numpy as np
import pytest
import ray
import yaml
from mlflow.tracking import MlflowClient

import plants
from plants.cannon import Cannon
from sweep import aggregates, leases, runner, tracking
from sweep import config as cfg
from sweep.runner import run_sweep
from sweep.trial import run_trial, trial_seeds
from tests.conftest import MlflowServer, RayCluster, run_cli


class ExplodingCannon(Cannon):
    """A user's own plant (``module:Class``) whose rollouts raise when ``explode`` is set."""

    def __init__(self, explode: bool = False, **options):
        super().__init__(**options)
        self.explode = explode

    def evaluate(self, contexts, params):
        if self.explode:
            raise RuntimeError("boom: the simulator diverged")
        return super().evaluate(contexts, params)


def small_config(tmp_path, name="t", trials=2, **extra) -> tuple[cfg.Config, object]:
    data = {
        "name": name,
        "seed": 3,
        "trials": trials,
        "plant": {"name": "cannon"},
        "budget": {"episodes": 40},
        "evaluation": {"every": 20, "n_eval": 5},
        "metric": "distance",
        "variants": {
            "VIP-M": {"learner": "vip-m", "hyper": {"n_act": 5, "P_z": 10, "N": 200}},
            "VIP-I": {"learner": "vip-i", "hyper": {"n_act": 5, "P_z": 10, "N": 200}},
        },
        **extra,
    }
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return cfg.load(path), path


def sweep(config, tmp_path, **kw):
    uri = tracking.default_tracking_uri(tmp_path)
    report = run_sweep(
        config,
        tracking_uri=uri,
        artifact_root=tmp_path / "mlruns",
        output_dir=tmp_path / "outputs",
        store_dir=tmp_path,
        echo=lambda m: None,
        show_progress=False,
        **kw,
    )
    return report, MlflowClient(uri)


def runs(client, exp_id, role, status=None):
    out = tracking.search(client, [exp_id], f"tags.`vip.role` = '{role}'")
    return [r for r in out if status is None or r.info.status == status]


def local_curve(config, point, index) -> dict:
    """The same trial computed here, without Ray: the reference for bitwise equality."""
    spec = {**point.spec(), "actors": 0}
    return run_trial(spec, trial_seeds(config.seed, index))["curve"]


def test_layout_aggregates_and_bitwise_reproducibility(ray_client, tmp_path):
    config, path = small_config(tmp_path)
    report, client = sweep(config, tmp_path)
    assert (report.ran, report.skipped, report.failed) == (4, 0, 0)
    exp = client.get_experiment(report.experiment_id)
    assert exp.name == "t" and exp.tags["vip.config"] == str(path)

    parents = runs(client, exp.experiment_id, "point")
    assert sorted(p.data.params["label"] for p in parents) == ["VIP-I", "VIP-M"]
    for parent in parents:
        p = parent.data.params
        assert parent.info.status == "FINISHED"
        # integral values as integers (n_act and P_z are declared float)
        assert (p["n_act"], p["P_z"], p["N"], p["trials"]) == ("5", "10", "200", "2")
        assert p["projection"] == p["learner"][-1].upper()
        assert parent.data.tags["vip.version.ray"] == ray.__version__
        assert "vip.git_commit" in parent.data.tags
        arts = {a.path for a in client.list_artifacts(parent.info.run_id)}
        assert {"config.yaml", "point.json", "learning_curve.png"} <= arts

        point = next(x for x in config.points if x.label == p["label"])
        children = [
            c
            for c in runs(client, exp.experiment_id, "trial")
            if c.data.tags["mlflow.parentRunId"] == parent.info.run_id
        ]
        assert sorted(int(c.data.tags["vip.trial"]) for c in children) == [0, 1]
        curves = []
        for child in children:
            index = int(child.data.tags["vip.trial"])
            assert child.info.status == "FINISHED"
            seeds = trial_seeds(config.seed, index)
            assert int(child.data.params["learner_seed"]) == seeds["learner_seed"]
            assert int(child.data.params["env_seed"]) == seeds["env_seed"]
            stored = tracking.load_result(client, child)["curve"]
            reference = local_curve(config, point, index)
            assert stored["cost"] == reference["cost"]  # bitwise, through Ray and JSON
            assert stored["metrics"] == reference["metrics"]
            history = client.get_metric_history(child.info.run_id, "cost")
            assert [m.step for m in history] == [0, 20, 40]
            assert [m.value for m in history] == reference["cost"]
            curves.append(reference)
        med = client.get_metric_history(parent.info.run_id, "cost_median")
        assert [m.step for m in med] == [0, 20, 40]
        expected = np.median([c["cost"] for c in curves], axis=0)
        assert np.allclose([m.value for m in med], expected, rtol=1e-12)
        assert parent.data.metrics["final_cost_median"] == pytest.approx(expected[-1])
        assert "final_distance_q75" in parent.data.metrics

    rows = aggregates.summary_rows(client, exp.experiment_id, "distance")
    assert [r["cost_median"] for r in rows] == sorted(r["cost_median"] for r in rows)
    assert all(r["trials"] == 2 and r["failed"] == 0 for r in rows)
    assert runs(client, exp.experiment_id, "summary") == []  # no per-config summary run
    assert exp.tags["mlflow.experimentKind"] == "custom_model_development"
    assert (tmp_path / "outputs" / "t.png").stat().st_size > 1000


def test_resume_runs_only_missing_trials_and_replaces_half_written_runs(ray_client, tmp_path):
    config, path = small_config(tmp_path, name="resume", trials=1)
    report, client = sweep(config, tmp_path)
    assert report.ran == 2
    exp_id = report.experiment_id
    # a half-written child: created, tagged, never FINISHED (as if the driver died mid-write)
    point = config.points[0]
    parent = runs(client, exp_id, "point")[0]
    bogus = client.create_run(
        exp_id,
        tags={
            "vip.role": "trial",
            "vip.point_key": config.point_key(point),
            "vip.trial_key": tracking.trial_key(config, point, 1),
            "vip.trial": "1",
            "mlflow.parentRunId": parent.info.run_id,
        },
    ).info.run_id

    config2 = cfg.load(path, ["trials=2"])
    report, client = sweep(config2, tmp_path)
    assert (report.ran, report.skipped) == (2, 2)
    assert client.get_run(bogus).info.lifecycle_stage == "deleted"
    children = runs(client, exp_id, "trial")
    keys = [c.data.tags["vip.trial_key"] for c in children]
    assert len(keys) == 4 and len(set(keys)) == 4
    assert all(c.info.status == "FINISHED" for c in children)
    parents = runs(client, exp_id, "point")
    assert len(parents) == 2 and all(p.data.metrics["trials_finished"] == 2 for p in parents)
    ids = {p.info.run_id for p in parents}
    assert {c.data.tags["mlflow.parentRunId"] for c in children} == ids
    # each parent's median curve was logged exactly once (no duplicated history)
    for p in parents:
        assert len(client.get_metric_history(p.info.run_id, "cost_median")) == 3

    report, _ = sweep(config2, tmp_path)
    assert (report.ran, report.skipped) == (0, 4)


def test_trials_are_submitted_trial_major_so_a_stopped_sweep_leaves_whole_trial_indices(
    ray_client, tmp_path
):
    """The submission order: every point's trial k before any point's trial k + 1, on a
    new store and on a resumed one (``trials`` raised from 1 to 3)."""
    config, path = small_config(tmp_path, name="order", trials=1)
    report, client = sweep(config, tmp_path)
    assert report.ran == 2
    config3 = cfg.load(path, ["trials=3"])
    _, jobs, skipped = runner._plan(client, report.experiment_id, config3, leases.new_owner())
    assert skipped == 2
    labels = [p.label for p in config3.points]
    assert [(j.index, j.point.label) for j in jobs] == [(i, v) for i in (1, 2) for v in labels]
    fresh, _ = small_config(tmp_path, name="order-new", trials=2)
    exp_id = tracking.experiment_id(client, fresh.name, artifact_root=tmp_path / "mlruns")
    _, jobs, _ = runner._plan(client, exp_id, fresh, leases.new_owner())
    assert [j.index for j in jobs] == [0, 0, 1, 1]
    assert [j.point.label for j in jobs[:2]] == [p.label for p in fresh.points]


def test_only_runs_the_named_variants_and_the_whole_config_resumes_the_rest(ray_client, tmp_path):
    """``run --only VIP-I`` runs that variant's points; the whole config then runs just the
    other variant's, the first trials counted as finished (their resume keys unchanged)."""
    config, path = small_config(tmp_path, name="only", trials=1, sweep={"N": [200, 300]})
    some = cfg.select_variants(config, ["VIP-I"])
    assert [p.label for p in some.points] == ["VIP-I N=200", "VIP-I N=300"]
    report, client = sweep(some, tmp_path)
    assert (report.ran, report.skipped) == (2, 0)
    done = {r.data.tags["vip.point_key"] for r in runs(client, report.experiment_id, "trial")}
    assert done == {config.point_key(p) for p in config.points if p.variant == "VIP-I"}
    report, _ = sweep(config, tmp_path)
    assert (report.ran, report.skipped) == (2, 2)
    assert cfg.select_variants(config, []) is config
    out = run_cli(["run", str(path), "--only", "VIP-X"], cwd=tmp_path)
    assert out.returncode == 2
    assert "only.yaml: key '--only': value 'VIP-X': no such variant" in out.stderr
    assert "['VIP-M', 'VIP-I']" in out.stderr


def test_a_raising_trial_is_reported_and_the_others_go_on(ray_client, tmp_path):
    config, path = small_config(
        tmp_path,
        name="boom",
        plant={"name": "tests.test_sweep:ExplodingCannon"},
        variants={
            "ok": {"learner": "vip-m", "plant": {"options": {"explode": False}}},
            "bad": {"learner": "vip-m", "plant": {"options": {"explode": True}}},
        },
    )
    messages = []
    uri = tracking.default_tracking_uri(tmp_path)
    report = run_sweep(
        config,
        tracking_uri=uri,
        artifact_root=tmp_path / "mlruns",
        output_dir=tmp_path / "outputs",
        echo=messages.append,
        show_progress=False,
    )
    assert report.failed == 2 and len(report.errors) == 2
    for index, message in enumerate(sorted(report.errors)):
        assert str(path) in message and "'bad'" in message and f"trial {index}" in message
        seeds = trial_seeds(config.seed, index)
        assert f"learner_seed={seeds['learner_seed']}" in message
        assert "RuntimeError: boom: the simulator diverged" in message
    client = MlflowClient(uri)
    children = runs(client, report.experiment_id, "trial")
    status = sorted((c.data.params.get("label", "bad"), c.info.status) for c in children)
    assert [s for _, s in status].count("FINISHED") == 2
    failed = [c for c in children if c.info.status == "FAILED"]
    assert len(failed) == 2 and all("boom" in c.data.tags["vip.error"] for c in failed)
    rows = {r["point"]: r for r in report.rows}
    assert rows["ok"]["trials"] == 2 and rows["bad"]["failed"] == 2


def test_actor_plant_matches_the_local_plant(ray_client):
    from sweep.plant_pool import ActorPlant

    rng = np.random.default_rng(0)
    local = plants.make("cannon", max_wind=0.5)
    proxy = ActorPlant("cannon", {"max_wind": 0.5}, n_actors=2)
    try:
        assert (proxy.context_dim, proxy.param_dim) == (local.context_dim, local.param_dim)
        contexts = local.sample_contexts(7, rng)
        params = rng.uniform(size=(7, 2))
        a, b = local.evaluate(contexts, params), proxy.evaluate(contexts, params)
        assert np.array_equal(a.cost, b.cost) and np.array_equal(a.distance, b.distance)
        one = proxy.evaluate(contexts[:1], params[:1])  # fewer rows than actors
        assert np.array_equal(one.cost, a.cost[:1])
    finally:
        proxy.close()


def test_drake_plant_sweep_with_simulator_actors(ray_client, tmp_path):
    """A two_link smoke trial whose rollouts run in a Drake simulator actor (placement
    group: 1 CPU for the trial, 1 for the actor), equal to the same trial run locally."""
    data = {
        "name": "twolink",
        "trials": 1,
        "plant": {"name": "two_link", "options": {"force": 20.0}, "actors": 1},
        "learner": {"name": "vip-m", "hyper": {"n_act": 5, "P_z": 300, "learn_sigma": False}},
        "budget": {"episodes": 60, "batch_size": 30},
        "evaluation": {"every": 30, "n_eval": 2},
        "metric": "success",
    }
    path = tmp_path / "twolink.yaml"
    path.write_text(yaml.safe_dump(data))
    config = cfg.load(path)
    report, client = sweep(config, tmp_path)
    assert report.failed == 0, report.errors
    (child,) = runs(client, report.experiment_id, "trial")
    stored = tracking.load_result(client, child)["curve"]
    reference = local_curve(config, config.points[0], 0)
    assert stored["cost"] == reference["cost"]
    assert set(stored["metrics"]) >= {"success", "fall_time"}


def test_cli_default_local_ray_compare_and_status(tmp_path):
    """``vip-sweep run`` as users type it: its own local Ray, SQLite in the working dir;
    ``compare --format csv|json`` carries every swept key as a typed column."""
    _, path = small_config(tmp_path, name="cli", trials=1, sweep={"N": [200, 300]})
    out = run_cli(["run", str(path), "--workers", "2"], cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "VIP-M N=200" in out.stdout and "distance median" in out.stdout
    assert "0 already finished in MLflow, running 4" in out.stderr
    assert (tmp_path / "mlflow.db").exists() and (tmp_path / "outputs" / "cli.png").exists()

    out = run_cli(["compare", "--format", "json"], cwd=tmp_path)
    rows = json.loads(out.stdout)
    assert len(rows) == 4 and all(r["trials"] == 1 for r in rows)
    assert rows[0]["cost_median"] <= rows[1]["cost_median"]
    by_point = {r["point"]: r for r in rows}
    assert by_point["VIP-I N=300"]["N"] == 300  # an integer, not "300" or 300.0
    assert by_point["VIP-I N=300"]["projection"] == "I"
    assert by_point["VIP-M N=200"]["learner"] == "vip-m"
    assert "n_act" not in by_point["VIP-M N=200"]  # the same at every point: not swept
    csv_out = run_cli(["compare", "--experiment", "cli", "--format", "csv"], cwd=tmp_path).stdout
    header = csv_out.splitlines()[0].split(",")
    assert header[:3] == ["point", "learner", "projection"] and "N" in header
    assert header.index("N") < header.index("trials")
    assert {line.split(",")[header.index("N")] for line in csv_out.splitlines()[1:]} == {
        "200",
        "300",
    }
    status = run_cli(["status"], cwd=tmp_path).stdout
    assert "cli: 4/4 points complete, 4/4 trials finished, 0 failed, 0 unfinished" in status
    again = run_cli(["run", str(path), "--workers", "2"], cwd=tmp_path)
    assert again.returncode == 0 and "4 already finished in MLflow, running 0" in again.stderr
    # the config now declares more than the store holds: status reads it and says what
    small_config(tmp_path, name="cli", trials=2, sweep={"N": [200, 300, 400]})
    status = run_cli(["status"], cwd=tmp_path).stdout
    assert "cli: 4/4 points complete, 4/4 trials finished" in status
    assert "  never started: 2 of the config's 6 points: VIP-M N=400, VIP-I N=400" in status
    assert "  run to fewer trials than the config's 2: 4 points (to 1)" in status
    path.write_text("name: [")  # no longer reads: said, and status still ends well
    broken = run_cli(["status"], cwd=tmp_path)
    assert broken.returncode == 0 and "  config not read: " in broken.stdout


def test_two_node_cluster_and_mlflow_tracking_server(tmp_path):
    """``ray start --head`` plus a second ``ray start --address`` node with its own
    resources, and an ``mlflow server`` on 127.0.0.1: the smoke sweep joins the cluster with
    ``--ray-address``, runs on both nodes and logs over HTTP; ``compare`` reads it back."""
    server, cluster = MlflowServer(tmp_path), None
    try:
        cluster = RayCluster(head_cpus=1, head_resources='{"head_node": 1}')
        cluster.add_node(cpus=1, resources='{"second_node": 1}')
        server.wait()
        _, path = small_config(tmp_path, name="two-nodes", trials=2)
        args = ["--tracking-uri", server.uri]
        out = run_cli(["run", str(path), "--ray-address", cluster.address, *args], tmp_path)
        assert out.returncode == 0, out.stderr[-3000:]
        client = MlflowClient(server.uri)
        exp = client.get_experiment_by_name("two-nodes")
        nodes = {c.data.tags["vip.node_id"] for c in runs(client, exp.experiment_id, "trial")}
        assert len(nodes) == 2, nodes
        parent = runs(client, exp.experiment_id, "point")[0]
        assert "learning_curve.png" in {a.path for a in client.list_artifacts(parent.info.run_id)}
        assert not (tmp_path / "mlflow.db").exists()  # everything went to the server
        table = run_cli(["compare", "--experiment", "two-nodes", *args], cwd=tmp_path).stdout
        assert "VIP-I" in table and "VIP-M" in table and "2/2" in table
    finally:
        if cluster is not None:
            cluster.stop()
        server.stop()
