"""Tasks for vip: the Cannon toy task and the Drake push-recovery robots.

``plants.make(name, **options)`` builds a plant by name; see :mod:`plants.base` for the
interface. The Drake plants are imported lazily so that the Cannon needs no Drake.
"""

from __future__ import annotations

import importlib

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


def make(name: str, **options):
    """Build the plant called ``name`` with keyword ``options``."""
    if name not in _REGISTRY:
        raise ValueError(f"unknown plant {name!r}; known plants: {', '.join(names())}")
    module_name, class_name = _REGISTRY[name].split(":")
    cls = getattr(importlib.import_module(module_name), class_name)
    return cls(**options)


__all__ = ["EvaluationResult", "check_batch", "make", "names"]
