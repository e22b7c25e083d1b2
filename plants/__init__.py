"""Tasks for vip: the Cannon toy task and the Drake push-recovery robots.

``plants.make(name, **options)`` builds a plant by name, or a user's own plant class given
as ``"module:Class"``; see :mod:`plants.base` for the interface. The Drake plants are
imported lazily so that the Cannon needs no Drake.
"""

from __future__ import annotations

import importlib
import inspect

from plants.base import EvaluationResult, check_batch

# name -> "module:Class"; imported on first use.
_REGISTRY = {
    "cannon": "plants.cannon:Cannon",
    "two_link": "plants.two_link:TwoLinkPushRecovery",
    "four_link": "plants.four_link:FourLinkPushRecovery",
}


def names() -> list[str]:
    """The registered plant names."""
    return sorted(_REGISTRY)


def plant_class(name: str):
    """The class behind a registered name or a ``"module:Class"`` of the user's."""
    if name not in _REGISTRY and ":" not in name:
        raise ValueError(
            f"unknown plant {name!r}; known plants: {', '.join(names())} "
            "(or module:Class of your own)"
        )
    module_name, class_name = _REGISTRY.get(name, name).split(":", 1)
    try:
        return getattr(importlib.import_module(module_name), class_name)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"plant {name!r} cannot be imported: {exc}") from None


def make(name: str, **options):
    """Build the plant called ``name`` (or ``"module:Class"``) with keyword ``options``."""
    return plant_class(name)(**options)


def defaults(name: str) -> dict:
    """The plant's options with their default values (its constructor's keyword defaults)."""
    params = inspect.signature(plant_class(name).__init__).parameters.values()
    return {p.name: p.default for p in params if p.default is not inspect.Parameter.empty}


def keyed_options(name: str, options: dict) -> dict:
    """The defaults with ``options`` over them, less the options the plant class declares
    ``added_later`` that are unset (None): what a sweep point's key holds of its plant
    (unset, such an option does what the code did before it, so older keys stay valid)."""
    later = getattr(plant_class(name), "added_later", ())
    full = {**defaults(name), **options}
    return {k: v for k, v in full.items() if not (k in later and v is None)}


__all__ = [
    "EvaluationResult",
    "check_batch",
    "defaults",
    "keyed_options",
    "make",
    "names",
    "plant_class",
]
