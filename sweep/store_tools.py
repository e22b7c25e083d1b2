"""Keeping an MLflow store in the repository: ``vip-sweep slim`` and ``vip-sweep relocate``.

The report's store (``results/``) is committed, so it must stay small and must work
wherever the repository is cloned.

- ``slim(src, dst)``: a copy of ``src`` without the per-trial metric *histories*. Each
  trial's whole curve stays in its ``curve.json`` artifact (what ``report`` reads and what
  ``run`` reads to resume), its final values stay in the database (``compare``), and the
  sweep points keep their median / quartile curves. The histories are most of the
  database: about 270 bytes a row, 150,000 rows for every figure at the paper's budget.
  The sweep points' ``learning_curve.png`` (6 of the store's 47 MB) are rewritten as
  256-colour palette PNGs (:func:`repack_png`): line plots on white use far fewer colours,
  and the file is about a third (measured: 52 kB to 21 kB). Decision: only those; the
  density images of Figures 1 and 2 and Figure 6's panels keep every colour (a palette
  would band a colour map), and they are few.
- ``slim(src, dst, max_steps=K)`` also thins the sweep points' median / quartile curves to
  at most ``K`` evaluation steps each, evenly spaced, the first and the last kept. They
  are what the MLflow UI charts when points are compared; the report and ``compare`` do
  not read them (the trials' ``curve.json`` and the final values hold every step), and the
  points' ``learning_curve.png`` keep every step. They were most of what was left of the
  database at the end of 2026-12-18 (77,000 rows, about 20 MB with MLflow's three
  indexes): a 4-link point logs 101 steps of 12 series. Decision: opt-in, since it is
  lossy for the UI; ``results/README.md`` uses ``K = 26`` (every 4th step of a 4-link
  point, every 2nd of a 2-link one, all 21 of a Cannon one).
- ``slim`` also rewrites each trial's ``curve.json`` without the indentation MLflow's
  ``log_dict`` gives it (:func:`compact_json`): the same JSON, read back equal (Python's
  float ``repr`` round-trips), a third of the bytes less (measured on the shipped store at
  the end of 2026-12-21: 9.4 MiB of 1223 files to 6.0 MiB).
- ``slim`` then purges the deleted runs themselves (withdrawn claims, superseded figure6,
  robustness and trial runs) with MLflow's own ``mlflow gc`` (:func:`purge_deleted_runs`):
  their tags, parameters and latest values were 4.2 of the store's 30.0 MB database at the
  end of 2026-12-24 (473 of 2131 runs). The report, ``compare``, ``status`` and a resumed
  ``run`` read active runs only, and the parents of active runs are kept.
- ``slim`` copies the database with SQLite's online backup (:func:`copy_database`), so a
  store can be slimmed while a driver writes to it; artifacts written after that moment
  are copied too, but the copy's database does not name them.
- ``relocate(store)``: MLflow records absolute artifact URIs; this rewrites the ones of
  runs and experiments to ``store/mlruns`` where the store is now, so that a later
  ``vip-sweep run --store`` extends the moved store in place (``report`` does not need it:
  it resolves artifacts relative to the store anyway).

Both edit MLflow's SQLite schema directly (``metrics``, ``tags``, ``runs``, ``experiments``
of MLflow 3.18, the pinned version); MLflow's API has no call that deletes a metric
history or moves an artifact root. Deleted runs are purged through ``mlflow gc``.
"""

from __future__ import annotations

import logging
import shutil
import sqlite3
from contextlib import closing
from pathlib import Path
from urllib.parse import unquote, urlparse

log = logging.getLogger(__name__)

KEEP = ("seconds", "cpu_seconds")  # one-off trial metrics, logged at step 0


def repack_png(path: Path) -> int:
    """Rewrite the opaque PNG ``path`` with a palette of 256 colours (median cut) if that is
    smaller; returns the bytes saved. An image with transparency is left as it is. Pillow
    comes with matplotlib. (Measured on a learning curve: 40 kB to 15 kB, the mean pixel
    off by 0.006 of 255, none by more than 3; Pillow's octree, the only method for RGBA,
    moved the white background and every pixel by 1.2 on average.)"""
    import io

    import numpy as np
    from PIL import Image

    with Image.open(path) as image:
        if "A" in image.getbands() and np.asarray(image.getchannel("A")).min() < 255:
            return 0
        buffer = io.BytesIO()
        image.convert("RGB").quantize(256, method=Image.Quantize.MEDIANCUT).save(
            buffer, "PNG", optimize=True
        )
    saved = path.stat().st_size - buffer.tell()
    if saved > 0:
        path.write_bytes(buffer.getvalue())
    return max(saved, 0)


def compact_json(path: Path) -> int:
    """Rewrite the JSON file ``path`` without whitespace if that is smaller (the parsed
    value unchanged); returns the bytes saved."""
    import json

    text = path.read_text()
    compact = json.dumps(json.loads(text), separators=(",", ":"))
    saved = len(text.encode()) - len(compact.encode())
    if saved > 0:
        path.write_text(compact)
    return max(saved, 0)


def _size(path: Path) -> int:
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file())


def _rebase(uri: str, mlruns: Path) -> str:
    """``.../mlruns/<rest>`` -> ``file://<mlruns>/<rest>``; other URIs unchanged."""
    parsed = urlparse(uri)
    if parsed.scheme not in ("", "file"):
        return uri
    parts = Path(unquote(parsed.path)).parts
    if "mlruns" not in parts:
        return uri
    rest = parts[len(parts) - parts[::-1].index("mlruns") :]
    return (mlruns.joinpath(*rest) if rest else mlruns).as_uri()


def relocate(store) -> int:
    """Point the store's artifact URIs at ``store/mlruns``; returns how many changed."""
    store = Path(store).resolve()
    db = store / "mlflow.db"
    if not db.is_file():
        raise FileNotFoundError(f"no MLflow store at {store} (no mlflow.db)")
    mlruns = store / "mlruns"
    changed = 0
    with sqlite3.connect(db) as con:
        for table, key, column in (
            ("experiments", "experiment_id", "artifact_location"),
            ("runs", "run_uuid", "artifact_uri"),
        ):
            rows = con.execute(f"SELECT {key}, {column} FROM {table}").fetchall()
            for ident, uri in rows:
                new = None if uri is None else _rebase(uri, mlruns)
                if new != uri:
                    con.execute(f"UPDATE {table} SET {column} = ? WHERE {key} = ?", (new, ident))
                    changed += 1
    return changed


def copy_database(src: Path, dst: Path) -> None:
    """Copy the SQLite database ``src`` to ``dst`` with SQLite's online backup, so that the
    copy is one committed state even while a sweep driver writes to ``src`` (a file copy
    can catch a transaction's pages half written: ``tests/test_store_copy.py``). A WAL
    database's uncheckpointed commits are included. The backup waits for a writer's lock
    as long as it is held (CPython's ``backup`` retries on SQLITE_BUSY without a limit;
    an MLflow write holds it for milliseconds)."""
    with closing(sqlite3.connect(src)) as source, closing(sqlite3.connect(dst)) as target:
        source.backup(target)


def thinned_steps(steps: list[int], max_steps: int) -> set[int]:
    """At most ``max_steps`` of the sorted ``steps``, evenly spaced by index, the first and
    the last always among them."""
    n = len(steps)
    if n <= max_steps:
        return set(steps)
    return {steps[int(i * (n - 1) / (max_steps - 1) + 0.5)] for i in range(max_steps)}


def thin_point_histories(con: sqlite3.Connection, max_steps: int) -> int:
    """Thin every sweep point's metric histories to ``max_steps`` steps (see the module's
    docstring); the rows deleted. The one-off metrics at step 0 (``final_*``,
    ``trials_finished``) have one step and stay."""
    histories = con.execute(
        "SELECT run_uuid, key, group_concat(DISTINCT step) FROM metrics WHERE run_uuid IN "
        "(SELECT run_uuid FROM tags WHERE key = 'vip.role' AND value = 'point') "
        "GROUP BY run_uuid, key"
    ).fetchall()
    deleted = 0
    for run_uuid, key, steps in histories:
        steps = sorted(int(s) for s in str(steps).split(","))
        keep = thinned_steps(steps, max_steps)
        for step in (s for s in steps if s not in keep):
            deleted += con.execute(
                "DELETE FROM metrics WHERE run_uuid = ? AND key = ? AND step = ?",
                (run_uuid, key, step),
            ).rowcount
    return deleted


def purge_deleted_runs(store: Path) -> int:
    """Permanently delete the runs of ``store`` in MLflow's ``deleted`` stage with ``mlflow
    gc`` (a subprocess of this interpreter: the CLI is MLflow's public way to do it); the
    number purged, counted after it. Kept: a deleted run that an active run names as its
    parent (``get_run`` on a finished trial's parent must keep working: figure6,
    robustness). Not run at all if an experiment is deleted, since ``gc`` would then purge
    that experiment and its active runs too (logged). Each run to purge is first pointed at
    its folder in ``store`` (already gone), so that ``gc`` deletes no artifacts elsewhere
    whatever its URI was. A failing ``gc``, or a run it should have purged and did not,
    raises with its output."""
    import subprocess
    import sys

    from sweep.tracking import default_tracking_uri

    store = Path(store).resolve()
    uri = default_tracking_uri(store)
    con = sqlite3.connect(store / "mlflow.db")
    try:
        (experiments,) = con.execute(
            "SELECT count(*) FROM experiments WHERE lifecycle_stage = 'deleted'"
        ).fetchone()
        if experiments:
            log.warning("%s: %d deleted experiments; deleted runs not purged", store, experiments)
            return 0
        doomed = [
            (run, exp)
            for run, exp in con.execute(
                "SELECT run_uuid, experiment_id FROM runs WHERE lifecycle_stage = 'deleted' "
                "AND run_uuid NOT IN (SELECT t.value FROM tags t JOIN runs r ON "
                "r.run_uuid = t.run_uuid WHERE t.key = 'mlflow.parentRunId' "
                "AND r.lifecycle_stage = 'active')"
            )
        ]
        with con:
            for run, exp in doomed:
                here = (store / "mlruns" / str(exp) / run / "artifacts").as_uri()
                con.execute("UPDATE runs SET artifact_uri = ? WHERE run_uuid = ?", (here, run))
    finally:
        con.close()
    if not doomed:
        return 0
    done = subprocess.run(
        [sys.executable, "-m", "mlflow", "gc", "--backend-store-uri", uri, "--tracking-uri", uri]
        + ["--run-ids", ",".join(run for run, _ in doomed)],
        capture_output=True,
        text=True,
    )
    con = sqlite3.connect(store / "mlflow.db")
    marks = ",".join("?" for _ in doomed)
    (left,) = con.execute(
        f"SELECT count(*) FROM runs WHERE run_uuid IN ({marks})", [run for run, _ in doomed]
    ).fetchone()
    con.close()
    if done.returncode != 0 or left:
        output = (done.stdout + done.stderr).strip()[-2000:]
        raise RuntimeError(f"mlflow gc on {store} left {left} of {len(doomed)} runs: {output}")
    return len(doomed)


def slim(src, dst, max_steps: int | None = None) -> dict:
    """Copy the store ``src`` to ``dst`` without per-trial metric histories and without
    deleted runs (their artifacts, then the runs: :func:`purge_deleted_runs`), and with the
    sweep points' histories thinned to ``max_steps`` steps if given; sizes in bytes."""
    if max_steps is not None and max_steps < 2:
        raise ValueError(f"max_steps must keep the first and the last step (>= 2), got {max_steps}")
    src, dst = Path(src).resolve(), Path(dst).resolve()
    if not (src / "mlflow.db").is_file():
        raise FileNotFoundError(f"no MLflow store at {src} (no mlflow.db)")
    if (dst / "mlflow.db").exists() or (dst / "mlruns").exists():
        raise FileExistsError(f"{dst} already holds a store; slim writes a fresh copy")
    dst.mkdir(parents=True, exist_ok=True)
    copy_database(src / "mlflow.db", dst / "mlflow.db")
    if (src / "mlruns").is_dir():
        shutil.copytree(src / "mlruns", dst / "mlruns")
    with sqlite3.connect(dst / "mlflow.db") as con:
        marks = ",".join("?" for _ in KEEP)
        deleted = con.execute(
            "DELETE FROM metrics WHERE run_uuid IN "
            "(SELECT run_uuid FROM tags WHERE key = 'vip.role' AND value = 'trial') "
            f"AND key NOT LIKE 'final\\_%' ESCAPE '\\' AND key NOT IN ({marks})",
            KEEP,
        ).rowcount
        # deleted runs (withdrawn claims, superseded figure6 runs) are not worth shipping (a
        # figure6 run holds ~9 MB; each withdrawn point claim keeps its point's curves, which
        # were a third of the metric rows at the end of 2026-12-18): their histories and
        # artifacts go here, the runs themselves with purge_deleted_runs below.
        deleted += con.execute(
            "DELETE FROM metrics WHERE run_uuid IN "
            "(SELECT run_uuid FROM runs WHERE lifecycle_stage = 'deleted')"
        ).rowcount
        if max_steps is not None:
            deleted += thin_point_histories(con, max_steps)
        gone = [
            r for (r,) in con.execute("SELECT run_uuid FROM runs WHERE lifecycle_stage = 'deleted'")
        ]
    dropped = 0
    for run_id in gone:
        for directory in (dst / "mlruns").glob(f"*/{run_id}"):
            shutil.rmtree(directory)
            dropped += 1
    relocate(dst)
    purged = purge_deleted_runs(dst)
    con = sqlite3.connect(dst / "mlflow.db")
    con.execute("VACUUM")
    con.close()
    repacked = sum(repack_png(p) for p in sorted((dst / "mlruns").rglob("learning_curve.png")))
    compacted = sum(compact_json(p) for p in sorted((dst / "mlruns").rglob("curve.json")))
    return {
        "rows_deleted": deleted,
        "artifact_dirs_dropped": dropped,
        "runs_purged": purged,
        "png_bytes_saved": repacked,
        "json_bytes_saved": compacted,
        "before": (src / "mlflow.db").stat().st_size + _size(src / "mlruns"),
        "after": (dst / "mlflow.db").stat().st_size + _size(dst / "mlruns"),
    }
