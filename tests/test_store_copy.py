"""``sweep.store_tools.copy_database``: slim's copy of a store a driver is writing to."""

import shutil
import sqlite3
import threading

import pytest

from sweep.store_tools import copy_database

ROWS = 400


def _writing(path):
    """A writer halfway through a transaction whose pages have spilled into the file (a
    one-page cache), committed 0.5 s later, as a driver's MLflow write can be."""
    con = sqlite3.connect(path, check_same_thread=False, isolation_level=None)
    con.execute("CREATE TABLE t (i INTEGER, pad BLOB)")
    con.execute("PRAGMA cache_size = 1")
    con.execute("BEGIN")
    for i in range(ROWS):
        con.execute("INSERT INTO t VALUES (?, ?)", (i, b"x" * 2000))
    timer = threading.Timer(0.5, lambda: (con.execute("COMMIT"), con.close()))
    timer.start()
    return timer


def _rows(path):
    con = sqlite3.connect(path)
    try:
        assert con.execute("PRAGMA integrity_check").fetchone() == ("ok",)
        return con.execute("SELECT count(*) FROM t").fetchone()[0]
    finally:
        con.close()


def test_the_copy_is_the_committed_state_while_a_driver_writes(tmp_path):
    src = tmp_path / "mlflow.db"
    timer = _writing(src)
    copy_database(src, tmp_path / "copy.db")  # waits for the writer's lock
    timer.join()
    assert _rows(tmp_path / "copy.db") == ROWS


def test_a_file_copy_would_not_be(tmp_path):
    # the control: what slim did before copy_database (shutil.copy2)
    src = tmp_path / "mlflow.db"
    timer = _writing(src)
    shutil.copy2(src, tmp_path / "copy.db")
    timer.join()
    with pytest.raises((AssertionError, sqlite3.DatabaseError)):
        assert _rows(tmp_path / "copy.db") == ROWS
