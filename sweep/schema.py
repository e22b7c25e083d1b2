"""Sweep configs, step 2: what a config may contain, and the sweep point it describes.

A config names one plant, a base learner, optional ``variants`` (the lines of a figure,
e.g. VIP-I / VIP-M / CRKR) and a ``sweep`` block of grids. Sweep keys: ``projection``
(``I``/``M``, picks ``vip-i``/``vip-m``), ``learner`` (a learner name), ``plant.<option>``,
``budget.episodes`` / ``budget.batch_size``; any other key is a hyperparameter of the
learner, checked against the learner's declaration (:mod:`vip.params`). Errors are
:class:`ConfigError`, naming the file, the key and the value; the CLI exits with status 2.

The resume key of a sweep point (:meth:`Config.point_key`) hashes what determines its
trials' results: the learner, its hyperparameters with every declared default filled in,
the plant with its options likewise, the budget (not ``checkpoint_every``), the evaluation
and the base seed; :meth:`Config.written_key` hashes only what the config writes (the key
stores before the resolved key used, see :mod:`sweep.stale`).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field

import plants
import vip
from vip import params as hp


class ConfigError(ValueError):
    """A config that cannot run: which file, which key, which value, and why."""

    def __init__(self, path, key: str, value, reason: str):
        self.path, self.key, self.value, self.reason = str(path), key, value, reason
        super().__init__(f"{path}: key '{key}': value {value!r}: {reason}")


TOP_KEYS = {
    "name",
    "description",
    "seed",
    "trials",
    "plant",
    "learner",
    "variants",
    "budget",
    "evaluation",
    "metric",
    "sweep",
    "ray",
    "output",
}
PLANT_KEYS = {"name", "options", "actors"}
LEARNER_KEYS = {"name", "projection", "hyper"}
VARIANT_KEYS = {"learner", "projection", "hyper", "plant", "sweep"}
# ramp_from, ramp_episodes: the curriculum of vip.run_experiment (ours), both or neither
RAMP_KEYS = ("ramp_from", "ramp_episodes")
# hide_context: the learner sees zeros for the situations (vip.shown_contexts, ours)
RUN_KEYS = ("episodes", "batch_size", "situations_per_batch", "hide_context", *RAMP_KEYS)
BUDGET_KEYS = {*RUN_KEYS, "checkpoint_every"}
# checkpoint_every is per config, not swept
SWEEP_BUDGET_KEYS = set(RUN_KEYS)
EVAL_KEYS = {"every", "n_eval"}
RAY_KEYS = {"max_retries", "trial_cpus"}
OUTPUT_KEYS = {"plot", "table"}
PROJECTIONS = {"I": "vip-i", "M": "vip-m"}


@dataclass(frozen=True)
class Point:
    """One sweep point: everything a trial needs except its seed."""

    label: str
    variant: str
    assignment: dict  # the grid values of this point (sweep key -> value)
    learner: str
    hyper: dict  # as written (type-normalised): what the trial passes to the learner
    plant: str
    plant_options: dict
    actors: int
    episodes: int
    batch_size: int
    eval_every: int
    n_eval: int
    # distinct situations per batch (vip.run_experiment); None: one per episode
    situations_per_batch: int | None = None
    # the training situations' scale from ramp_from to 1 by ramp_episodes; None: no ramp
    ramp_from: float | None = None
    ramp_episodes: int | None = None
    # the learner is shown zeros for the situations (vip.shown_contexts); False: shown them
    hide_context: bool = False

    def spec(self) -> dict:
        """What a trial is run from (apart from its seed), as plain data.

        ``situations_per_batch``, the ramp and ``hide_context`` enter only where they are
        set, so the points (and keys) of every config written before them stay what they
        were.
        """
        out = {
            "learner": self.learner,
            "hyper": self.hyper,
            "plant": self.plant,
            "plant_options": self.plant_options,
            "episodes": self.episodes,
            "batch_size": self.batch_size,
            "eval_every": self.eval_every,
            "n_eval": self.n_eval,
        }
        if self.situations_per_batch is not None:
            out["situations_per_batch"] = self.situations_per_batch
        if self.ramp_from is not None:
            out["ramp_from"], out["ramp_episodes"] = self.ramp_from, self.ramp_episodes
        if self.hide_context:
            out["hide_context"] = True
        return out

    def resolved(self) -> dict:
        """:meth:`spec` with every learner and plant default filled in."""
        return {
            **self.spec(),
            "hyper": full_hyper(self.learner, self.hyper),
            "plant_options": plants.keyed_options(self.plant, self.plant_options),
        }


@dataclass(frozen=True)
class Config:
    path: str
    name: str
    description: str
    seed: int
    trials: int
    metric: str | None
    points: list[Point]
    max_retries: int
    trial_cpus: float
    plot: str | None
    table: str | None
    raw: dict = field(repr=False)
    # episodes between mid-trial checkpoints (None: off); not in the point key, since a
    # checkpointed trial gives bitwise the result of one that is not
    checkpoint_every: int | None = None
    # swept keys that cannot change a result (sweep.expansion.ineffective_keys)
    warnings: list[str] = field(default_factory=list)

    def point_key(self, point: Point) -> str:
        """Identity of a sweep point: its resolved settings and the base seed (not ``trials``)."""
        return digest({"seed": self.seed, **point.resolved()})

    def written_key(self, point: Point) -> str:
        """The settings as written in the config only (the point key of older stores)."""
        return digest({"seed": self.seed, **point.spec()})


def digest(obj) -> str:
    return hashlib.sha1(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()[:16]


def full_hyper(learner: str, hyper: dict) -> dict:
    """Explicit hyperparameters plus the declared defaults, type-normalised as a config's are
    (what the resume key hashes and what gets logged as params)."""
    decl = vip.learner_parameters(learner)
    keyed = keyed_hyper(learner, vip.resolve_hyper(learner, hyper))
    return {k: decl[k].coerce(k, v) for k, v in keyed.items()}


def keyed_hyper(learner: str, values: dict) -> dict:
    """``values`` without the parameters declared ``added_later`` that are unset: what the
    resume key holds of a learner's settings (unset, they do what the code did before)."""
    decl = vip.learner_parameters(learner)
    return {k: v for k, v in values.items() if not (decl[k].added_later and v is None)}


def check_keys(path, where: str, mapping, allowed: set[str]) -> dict:
    if mapping is None:
        return {}
    if not isinstance(mapping, dict):
        raise ConfigError(path, where or "<top level>", mapping, "must be a mapping")
    for key in mapping:
        if key not in allowed:
            full = f"{where}.{key}" if where else str(key)
            raise ConfigError(
                path, full, mapping[key], f"unknown key; allowed here: {', '.join(sorted(allowed))}"
            )
    return mapping


def check_int(path, key, value, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ConfigError(path, key, value, f"must be an integer >= {minimum}")
    return value


def check_hyper(path, key_prefix: str, learner: str, hyper: dict) -> dict:
    """Names, types and ranges against the learner's declaration, then its constraints.

    Returns the type-normalised values (``1`` -> ``1.0`` for a number); a bad value raises
    a ConfigError at ``key_prefix.<name>``.
    """
    decl = vip.learner_parameters(learner)
    out = {}
    for name, value in hyper.items():
        key = f"{key_prefix}.{name}"
        if name not in decl:
            raise ConfigError(
                path,
                key,
                value,
                f"learner {learner!r} has no hyperparameter {name!r}; "
                f"it takes: {', '.join(sorted(decl)) or 'none'}",
            )
        try:
            out[name] = decl[name].coerce(name, value)
            decl[name].validate(name, out[name])
        except ValueError as exc:
            raise ConfigError(path, key, value, str(exc)) from None
    try:
        checked = hp.validate_all(decl, hp.resolve(decl, out))
        vip.learner_class(learner).check_params(checked)
    except hp.ParamError as exc:
        raise ConfigError(path, f"{key_prefix}.{exc.name}", exc.value, str(exc)) from None
    return out


def resolve_learner(path, name_key: str, proj_key: str, name, projection) -> str:
    """The registered learner name from a ``learner`` and a ``projection`` entry."""
    if projection is not None:
        if projection not in PROJECTIONS:
            raise ConfigError(path, proj_key, projection, "projection must be I or M")
        if name not in (None, "vip", "vip-i", "vip-m"):
            raise ConfigError(path, proj_key, projection, f"learner {name!r} has no projection")
        return PROJECTIONS[projection]
    if name == "vip":
        return "vip-i"
    if not isinstance(name, str) or name not in vip.learner_names():
        raise ConfigError(
            path, name_key, name, f"unknown learner; known: {', '.join(vip.learner_names())}"
        )
    return name


def check_plant_name(path, name) -> str:
    try:
        if not isinstance(name, str):
            raise ValueError("must be a string")
        plants.plant_class(name)
    except ValueError as exc:
        raise ConfigError(
            path,
            "plant.name",
            name,
            f"unknown plant; known: {', '.join(plants.names())} (or module:Class of your "
            f"own): {exc}",
        ) from None
    return name
