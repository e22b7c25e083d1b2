"""The house rules: no import cycle, vip/ and plants/ independent, modules under 400 lines,
and the README's layout table naming what is in the tree."""

from __future__ import annotations

import ast
import re

import pytest

from tests.conftest import ROOT

PACKAGES = ("vip", "plants", "sweep")
# being split on the `sweeps` branch; the test below fails once they are, to drop them here
PENDING_SPLIT: set[str] = set()  # modules over the limit with a split under way (none now)


def modules() -> dict[str, object]:
    out = {}
    for pkg in PACKAGES:
        for path in (ROOT / pkg).rglob("*.py"):
            rel = path.relative_to(ROOT).with_suffix("")
            parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
            out[".".join(parts)] = path
    return out


def imports(path, known) -> set[str]:
    """Project modules ``path`` imports anywhere (also inside functions)."""
    deps = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            deps.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            subs = {f"{node.module}.{a.name}" for a in node.names} & set(known)
            deps.update(subs)
            if len(subs) < len(node.names):
                deps.add(node.module)
    return {d for d in deps if d in known}


def test_no_import_cycle_and_the_layers_hold():
    mods = modules()
    graph = {name: imports(path, mods) - {name} for name, path in mods.items()}
    for name, deps in graph.items():
        if name.split(".")[0] == "vip":
            assert not {d for d in deps if d.split(".")[0] != "vip"}, (name, deps)
        if name.split(".")[0] == "plants":
            assert not {d for d in deps if d.split(".")[0] == "sweep"}, (name, deps)
    # depth-first search for a cycle
    state: dict[str, int] = {}

    def visit(node, trail):
        state[node] = 1
        for dep in graph[node]:
            if state.get(dep) == 1:
                pytest.fail("import cycle: " + " -> ".join([*trail, node, dep]))
            if dep not in state:
                visit(dep, [*trail, node])
        state[node] = 2

    for name in graph:
        if name not in state:
            visit(name, [])


def test_every_module_is_under_400_lines():
    for path in modules().values():
        rel = str(path.relative_to(ROOT))
        n = len(path.read_text().splitlines())
        if rel in PENDING_SPLIT:
            assert n >= 400, f"{rel} is split now: drop it from PENDING_SPLIT"
        else:
            assert n < 400, f"{rel} has {n} lines"


def test_the_readme_layout_table_names_the_tree():
    text = (ROOT / "README.md").read_text()
    table = text[text.index("## Layout") : text.index("## The interface")]
    rows = {m.group(1): m.group(2) for m in re.finditer(r"^\| `(\w+)/` \| (.*) \|$", table, re.M)}
    for pkg in PACKAGES:
        row = rows[pkg]
        for path in sorted((ROOT / pkg).rglob("*.py")):
            if path.name == "__init__.py" or path.name.startswith("report"):
                continue  # report*.py is named as a pattern
            assert f"`{path.name}`" in row or f"`{path.parent.name}/`" in row, (pkg, path.name)
        for sub in (p for p in (ROOT / pkg).iterdir() if p.is_dir() and p.name != "__pycache__"):
            assert f"`{sub.name}/`" in row, (pkg, sub.name)
        for named in re.findall(r"`([\w*]+\.py)`", row):
            assert list((ROOT / pkg).rglob(named)), f"README names {pkg}/{named}, not in the tree"
    for folder in rows:
        assert (ROOT / folder).is_dir(), folder
