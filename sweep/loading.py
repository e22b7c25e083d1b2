"""Sweep configs, step 1: the YAML file and the ``--set`` overrides, as a raw mapping.

``load(path, overrides)`` is the whole pipeline: this module reads, :mod:`sweep.schema`
checks every key and value, :mod:`sweep.expansion` crosses variants and grids into sweep
points and builds every plant and learner once (the dry run).
"""

from __future__ import annotations

import copy
import logging
import re
from pathlib import Path

import yaml

from sweep.schema import Config, ConfigError

log = logging.getLogger("sweep.config")


class _Loader(yaml.SafeLoader):
    """SafeLoader that reads ``1e5`` as a float (YAML 1.1 needs ``1.0e+5``), as users expect."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def parse_value(text: str):
    """A ``--set`` value, read as YAML (``3``, ``1e5``, ``[5, 10]``, ``true``, ``vip-m``)."""
    return yaml.load(text, Loader=_Loader)


def apply_overrides(raw: dict, overrides: list[str], path) -> dict:
    """Apply ``key.sub=value`` overrides from the command line to the raw YAML mapping."""
    raw = copy.deepcopy(raw)
    for item in overrides:
        if "=" not in item:
            raise ConfigError(path, item, item, "--set expects key=value")
        key, text = item.split("=", 1)
        parts = key.strip().split(".")
        node = raw
        for part in parts[:-1]:
            if part == "sweep" and node is raw:
                node = node.setdefault("sweep", {})
                # sweep keys may contain dots (plant.x): the rest of the path is one key
                rest = ".".join(parts[1:])
                node[rest] = parse_value(text)
                break
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(path, key, text, f"'{part}' is not a mapping")
        else:
            node[parts[-1]] = parse_value(text)
    return raw


def read(path) -> dict:
    """The file's YAML mapping; a missing, empty or non-mapping file is a ConfigError."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(path, "<file>", str(path), "no such file") from None
    except IsADirectoryError:
        raise ConfigError(path, "<file>", str(path), "is a directory, not a config") from None
    try:
        raw = yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        raise ConfigError(path, "<file>", str(path), f"not valid YAML: {exc}") from None
    if raw is None:
        raise ConfigError(path, "<file>", str(path), "the file is empty (or only comments)")
    if not isinstance(raw, dict):
        raise ConfigError(path, "<top level>", raw, "a config must be a mapping")
    return raw


def load(path, overrides: list[str] | None = None, dry_run: bool = True, only=None) -> Config:
    """Read, override, validate and expand a config; construct every learner once (dry run).
    ``only``: the variants that will run (``vip-sweep run --only``), for the warnings."""
    from sweep.expansion import validate

    raw = apply_overrides(read(path), overrides or [], path)
    config = validate(raw, Path(path), dry_run=dry_run)
    for item in overrides or []:
        where = shadowed(raw, item.split("=", 1)[0].strip(), only)
        if where:
            message = (
                f"--set {item} does not reach {len(where)} place(s) whose own setting "
                f"their points keep: {'; '.join(where)}"
            )
            log.warning("%s: %s", path, message)
            config.warnings.append(message)
    return config


_ABSENT = object()


def shadowed(raw: dict, key: str, only=None) -> list[str]:
    """Where a ``--set key`` does not reach: the sweep axes and the variants' own settings
    that replace the overridden value for their points (a variant's ``sweep: {budget.episodes:
    [15000]}`` keeps its 15,000 under ``--set budget.episodes=3000``; a variant's
    ``projection: I`` keeps I under ``--set learner.projection=M``). Said, not changed: a
    variant's setting is what defines it. ``only``: the variants to look at (all if None)."""
    parts = key.split(".")
    sweep_keys, own = [], None
    if parts[0] == "budget" and len(parts) == 2:
        sweep_keys = [key]
    elif parts[:2] == ["plant", "options"] and len(parts) == 3:
        sweep_keys, own = [f"plant.{parts[2]}"], ("plant", "options", parts[2])
    elif parts[:2] == ["learner", "hyper"] and len(parts) == 3:
        sweep_keys, own = [parts[2]], ("hyper", parts[2])
    elif parts[0] == "learner" and len(parts) == 2 and parts[1] in ("name", "projection"):
        field = "learner" if parts[1] == "name" else "projection"
        sweep_keys, own = [field], (field,)
    elif parts[0] == "sweep" and len(parts) > 1:
        sweep_keys = [".".join(parts[1:])]
    top = raw.get("sweep") if isinstance(raw.get("sweep"), dict) else {}
    out = [
        f"the sweep's axis {k} {top[k]!r}" for k in sweep_keys if k in top and parts[0] != "sweep"
    ]
    variants = raw.get("variants") if isinstance(raw.get("variants"), dict) else {}
    for label, variant in variants.items():
        if only and label not in only:
            continue
        variant = variant if isinstance(variant, dict) else {}
        axes = variant.get("sweep") if isinstance(variant.get("sweep"), dict) else {}
        for k in sweep_keys:
            if k in axes:
                out.append(f"variant {label!r} (sweep {k}: {axes[k]!r})")
        node = variant
        for part in own or ():
            node = node.get(part, _ABSENT) if isinstance(node, dict) else _ABSENT
        if own and node is not _ABSENT:
            out.append(f"variant {label!r} ({'.'.join(own)}: {node!r})")
    return out
