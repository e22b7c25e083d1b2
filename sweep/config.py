"""Sweep configs: YAML in, a validated list of sweep points out, before any work starts.

The pipeline is in three modules: :mod:`sweep.loading` (the file and ``--set``),
:mod:`sweep.schema` (keys, values, :class:`Point`, :class:`Config` and the resume key) and
:mod:`sweep.expansion` (variants x grids, the warnings of :mod:`sweep.effect`, the dry
run). Learner hyperparameters are checked against their declarations (:mod:`vip.params`).
This module is the entry point the rest of ``sweep`` imports.
"""

from __future__ import annotations

from sweep.expansion import select_variants, validate
from sweep.loading import apply_overrides, load, parse_value, shadowed
from sweep.schema import Config, ConfigError, Point, full_hyper

__all__ = [
    "Config",
    "ConfigError",
    "Point",
    "apply_overrides",
    "full_hyper",
    "load",
    "parse_value",
    "select_variants",
    "shadowed",
    "validate",
]
