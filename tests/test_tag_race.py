"""Two drivers setting the same new experiment tag at once (the race behind the CI
failure of test_two_drivers_on_one_sqlite_store_run_each_trial_once: MLflow's SQL store
writes a tag as select-then-insert, and the second insert hit the unique key)."""

import multiprocessing as mp

from mlflow import MlflowClient

from sweep import tracking


def _set_at_once(uri, exp_id, key, barrier, out):
    client = MlflowClient(uri)
    client.get_experiment(exp_id)  # connect before the barrier, so the writes collide
    barrier.wait()
    try:
        tracking.set_experiment_tag(client, exp_id, key, "shared")
        out.put("ok")
    except Exception as e:  # the test reports what failed
        out.put(f"{type(e).__name__}: {e}"[:300])


def test_drivers_setting_one_new_experiment_tag_at_once_all_succeed(tmp_path, monkeypatch):
    # no pooled SQLite connection survives the fork: each process opens its own, as drivers do
    monkeypatch.setenv("MLFLOW_SQLALCHEMYSTORE_POOLCLASS", "NullPool")
    uri = tracking.default_tracking_uri(tmp_path)
    exp_id = MlflowClient(uri).create_experiment("tag-race")
    ctx = mp.get_context("fork")
    for round_ in range(4):  # unprotected, about one write in six failed a round
        key = f"race.{round_}"
        barrier, out = ctx.Barrier(6), ctx.Queue()
        procs = [
            ctx.Process(target=_set_at_once, args=(uri, exp_id, key, barrier, out))
            for _ in range(6)
        ]
        for p in procs:
            p.start()
        for p in procs:
            p.join(timeout=120)
        results = [out.get(timeout=10) for _ in procs]
        assert results == ["ok"] * 6, results
        assert MlflowClient(uri).get_experiment(exp_id).tags[key] == "shared"
