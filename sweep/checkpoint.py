"""Mid-trial checkpoints in the trial's own MLflow run (issue 10, item 2).

``vip.run_experiment`` hands a snapshot (learner, training generator, partial curve) to a
callback every ``budget.checkpoint_every`` episodes; :class:`TrialCheckpoints` is that
callback for a trial running in a Ray task. It pickles and gzips the snapshot and logs it
as the artifact ``checkpoint-<episodes>.pkl.gz`` of the trial's run, then points the run's
tag ``vip.checkpoint`` at it and deletes the previous one. Decision: a new name per
checkpoint plus the tag written last, so a kill in the middle of a write never leaves the
tag pointing at a torn file (MLflow's artifact copy is not atomic); the older file is
deleted after the tag moved, so the store keeps one checkpoint per trial, and
:func:`discard` deletes it when the trial is logged FINISHED.

The object is plain strings, so Ray ships it to the task; a retried task (a killed worker)
and a later ``vip-sweep run`` (a killed driver) both find the checkpoint through the run.
Writing a checkpoint must not kill a trial: a failed write is logged and the trial goes on
(it only loses the chance to resume); an unreadable checkpoint starts the trial over.
"""

from __future__ import annotations

import gzip
import logging
import pickle
import tempfile
from dataclasses import dataclass
from pathlib import Path

log = logging.getLogger(__name__)

TAG = "vip.checkpoint"  # artifact name of the latest complete checkpoint
EPISODE_TAG = "vip.checkpoint_episode"


@dataclass
class TrialCheckpoints:
    tracking_uri: str
    run_id: str
    every: int

    def client(self):
        from mlflow.tracking import MlflowClient

        return MlflowClient(self.tracking_uri)

    def save(self, state: dict) -> None:
        """``checkpoint(state)`` of ``run_experiment``: serialise now, then upload."""
        blob = gzip.compress(pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL), 6)
        name = f"checkpoint-{state['done']:08d}.pkl.gz"
        try:
            client = self.client()
            previous = client.get_run(self.run_id).data.tags.get(TAG)
            with tempfile.TemporaryDirectory() as tmp:
                path = Path(tmp, name)
                path.write_bytes(blob)
                client.log_artifact(self.run_id, str(path))
            client.set_tag(self.run_id, TAG, name)
            client.set_tag(self.run_id, EPISODE_TAG, str(state["done"]))
            if previous and previous != name:
                _delete(client, self.run_id, previous)
        except Exception as exc:  # noqa: BLE001 - a checkpoint is an optimisation
            log.warning("checkpoint at episode %s not written: %s", state["done"], exc)

    def load(self) -> dict | None:
        """The latest checkpoint of the run, or None (none yet, or unreadable)."""
        try:
            client = self.client()
            name = client.get_run(self.run_id).data.tags.get(TAG)
            if not name:
                return None
            with tempfile.TemporaryDirectory() as tmp:
                path = client.download_artifacts(self.run_id, name, tmp)
                return pickle.loads(gzip.decompress(Path(path).read_bytes()))
        except Exception as exc:  # noqa: BLE001 - start over rather than fail the trial
            log.warning("checkpoint of run %s not readable, starting over: %s", self.run_id, exc)
            return None


def discard(client, run_id: str) -> None:
    """Delete the run's checkpoint (best effort): a finished trial needs it no more."""
    name = client.get_run(run_id).data.tags.get(TAG)
    if name:
        try:
            _delete(client, run_id, name)
            client.delete_tag(run_id, TAG)
        except Exception as exc:  # noqa: BLE001 - only disk space
            log.warning("checkpoint %s of run %s not deleted: %s", name, run_id, exc)


def _delete(client, run_id: str, name: str) -> None:
    from mlflow.store.artifact.artifact_repository_registry import get_artifact_repository

    get_artifact_repository(client.get_run(run_id).info.artifact_uri).delete_artifacts(name)
