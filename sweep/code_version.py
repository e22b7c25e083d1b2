"""The version of the code a trial's result depends on, recorded with every run.

A hash of the Python source of ``vip/``, ``plants/`` (with its robot models) and the two
``sweep`` modules that run a trial (``trial.py``, ``plant_pool.py``), parsed, with
docstrings dropped, so that comments and documentation do not make stored trials stale but
any change to what runs does. A git commit is recorded too (``vip.git_commit``), but it
changes with every commit of anything, so it is not what resume compares (``sweep.stale``).
"""

from __future__ import annotations

import ast
import functools
import hashlib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SOURCES = ("vip", "plants", "sweep/trial.py", "sweep/plant_pool.py")
TAG = "vip.code_version"


def _strip_docstrings(tree: ast.AST) -> ast.AST:
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (
            isinstance(body, list)
            and body
            and isinstance(body[0], ast.Expr)
            and isinstance(body[0].value, ast.Constant)
            and isinstance(body[0].value.value, str)
        ):
            node.body = body[1:] or [ast.Pass()]
    return tree


def _files(root: Path) -> list[Path]:
    out = []
    for source in SOURCES:
        path = root / source
        if path.is_file():
            out.append(path)
        else:
            out += sorted(p for p in path.rglob("*") if p.is_file() and p.suffix != ".pyc")
    return [p for p in out if "__pycache__" not in p.parts]


@functools.cache
def code_version(root: Path = ROOT) -> str:
    """16 hex digits; equal for two trees whose result-relevant code is the same."""
    h = hashlib.sha256()
    for path in _files(root):
        h.update(str(path.relative_to(root)).encode() + b"\0")
        if path.suffix == ".py":
            text = ast.dump(_strip_docstrings(ast.parse(path.read_bytes())))
            h.update(text.encode())
        else:
            h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:16]
