"""``sweep.store_tools.purge_deleted_runs``: what ``mlflow gc`` may and may not take."""

import logging

from mlflow.tracking import MlflowClient

from sweep import tracking
from sweep.store_tools import purge_deleted_runs


def test_a_deleted_experiment_stops_the_purge_and_says_so(tmp_path, caplog):
    # gc without experiment ids would purge a deleted experiment and its active runs too
    client = MlflowClient(tracking.default_tracking_uri(tmp_path))
    kept = client.create_experiment("kept", artifact_location=(tmp_path / "mlruns/k").as_uri())
    gone = client.create_experiment("gone", artifact_location=(tmp_path / "mlruns/g").as_uri())
    withdrawn = client.create_run(kept).info.run_id
    client.delete_run(withdrawn)
    active = client.create_run(gone).info.run_id
    client.delete_experiment(gone)
    with caplog.at_level(logging.WARNING, logger="sweep.store_tools"):
        assert purge_deleted_runs(tmp_path) == 0
    assert "1 deleted experiments" in caplog.text
    assert client.get_run(withdrawn).info.lifecycle_stage == "deleted"
    assert client.get_run(active).info.run_id == active
    client.restore_experiment(gone)
    assert purge_deleted_runs(tmp_path) == 1  # now it goes, and only it
    assert [r.info.run_id for r in client.search_runs([kept, gone], run_view_type=3)] == [active]
