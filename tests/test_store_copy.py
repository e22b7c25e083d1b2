"""``sweep.store_tools.copy_database``: slim's copy of a store a driver is writing to."""

import shutil
import sqlite3
import threading

from sweep.store_tools import copy_database

ROWS, SHIFT = 400, 1000


def _writing(path):
    """A committed table, then a writer halfway through a transaction that rewrites every
    row, its pages spilled over the committed ones in the file (a one-page cache), committed
    2 s later: a driver's MLflow write caught in the middle."""
    con = sqlite3.connect(path, check_same_thread=False, isolation_level=None)
    con.execute("CREATE TABLE t (i INTEGER, pad BLOB)")
    con.executemany("INSERT INTO t VALUES (?, ?)", ((i, b"x" * 2000) for i in range(ROWS)))
    con.execute("PRAGMA cache_size = 1")
    con.execute("BEGIN")
    con.execute("UPDATE t SET i = i + ?", (SHIFT,))
    timer = threading.Timer(2.0, lambda: (con.execute("COMMIT"), con.close()))
    timer.start()
    return timer


def _states(path) -> set[bool]:
    """Per row: has the transaction reached it? One committed state is one value."""
    con = sqlite3.connect(path)
    try:
        assert con.execute("SELECT count(*) FROM t").fetchone()[0] == ROWS
        return {i >= SHIFT for (i,) in con.execute("SELECT i FROM t")}
    finally:
        con.close()


def test_the_copy_is_one_committed_state_while_a_driver_writes(tmp_path):
    src = tmp_path / "mlflow.db"
    timer = _writing(src)
    copy_database(src, tmp_path / "copy.db")  # waits for the writer's lock
    timer.join()
    assert _states(tmp_path / "copy.db") == {True}  # after the commit, whole


def test_a_file_copy_is_not(tmp_path):
    # the control: what slim did before copy_database (shutil.copy2) copies some rows
    # rewritten and some not, though SQLite's integrity check passes on it
    src = tmp_path / "mlflow.db"
    timer = _writing(src)
    shutil.copy2(src, tmp_path / "copy.db")
    timer.join()
    assert _states(tmp_path / "copy.db") == {True, False}
