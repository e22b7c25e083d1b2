"""Sweep configs, step 3: check every section, cross variants and grids into sweep points.

Every key is checked where it is written, even where a variant overrides it (a top-level
``learner: nope`` fails although every variant names its own learner). Then each variant
is crossed with the product of the grids; each combination is a sweep point, run for
``trials`` seeds. :func:`sweep.effect.ineffective_keys` flags swept values that cannot
change a result, and the dry run builds every plant and learner once, so their own checks
fail here and not in a worker.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import logging
from pathlib import Path

import plants
import vip
from sweep.effect import ineffective_keys
from sweep.schema import (
    BUDGET_KEYS,
    EVAL_KEYS,
    LEARNER_KEYS,
    OUTPUT_KEYS,
    PLANT_KEYS,
    RAMP_KEYS,
    RAY_KEYS,
    SWEEP_BUDGET_KEYS,
    TOP_KEYS,
    VARIANT_KEYS,
    Config,
    ConfigError,
    Point,
    check_hyper,
    check_int,
    check_keys,
    check_plant_name,
    resolve_learner,
)

log = logging.getLogger("sweep.config")


def validate(raw: dict, path="<config>", dry_run: bool = True) -> Config:
    check_keys(path, "", raw, TOP_KEYS)
    name = raw.get("name", Path(str(path)).stem)
    if not isinstance(name, str) or not name.strip():
        raise ConfigError(path, "name", name, "must be a non-empty string")
    description = raw.get("description", "")
    if not isinstance(description, str):
        raise ConfigError(path, "description", description, "must be a string")
    seed = check_int(path, "seed", raw.get("seed", 0), 0)
    trials = check_int(path, "trials", raw.get("trials", 20), 1)

    plant_cfg = check_keys(path, "plant", raw.get("plant"), PLANT_KEYS)
    plant_name = check_plant_name(path, plant_cfg.get("name"))
    plant_options = plant_cfg.get("options") or {}
    if not isinstance(plant_options, dict):
        raise ConfigError(path, "plant.options", plant_options, "must be a mapping")
    actors = check_int(path, "plant.actors", plant_cfg.get("actors", 0), 0)

    learner_cfg = raw.get("learner")
    if isinstance(learner_cfg, str):
        learner_cfg = {"name": learner_cfg}
    learner_cfg = check_keys(path, "learner", learner_cfg, LEARNER_KEYS)
    base_hyper = learner_cfg.get("hyper") or {}
    if not isinstance(base_hyper, dict):
        raise ConfigError(path, "learner.hyper", base_hyper, "must be a mapping")
    _check_base_learner(path, learner_cfg, base_hyper)

    budget = check_keys(path, "budget", raw.get("budget"), BUDGET_KEYS)
    if "episodes" not in budget:
        raise ConfigError(path, "budget.episodes", None, "required: the episodes per trial")
    episodes = check_int(path, "budget.episodes", budget["episodes"], 1)
    batch_size = check_int(path, "budget.batch_size", budget.get("batch_size", 1), 1)
    situations = budget.get("situations_per_batch")
    if situations is not None:
        situations = check_int(path, "budget.situations_per_batch", situations, 1)
    ramp = {k: _budget_value(path, f"budget.{k}", k, budget[k]) for k in RAMP_KEYS if k in budget}
    hide = _budget_value(
        path, "budget.hide_context", "hide_context", budget.get("hide_context", False)
    )
    checkpoint_every = budget.get("checkpoint_every")
    if checkpoint_every is not None:
        checkpoint_every = check_int(path, "budget.checkpoint_every", checkpoint_every, 1)
    evaluation = check_keys(path, "evaluation", raw.get("evaluation"), EVAL_KEYS)
    eval_every = check_int(path, "evaluation.every", evaluation.get("every", 50), 1)
    n_eval = check_int(path, "evaluation.n_eval", evaluation.get("n_eval", 20), 1)
    ray_cfg = check_keys(path, "ray", raw.get("ray"), RAY_KEYS)
    max_retries = check_int(path, "ray.max_retries", ray_cfg.get("max_retries", 3), 0)
    trial_cpus = ray_cfg.get("trial_cpus", 1)
    if isinstance(trial_cpus, bool) or not isinstance(trial_cpus, (int, float)) or trial_cpus < 0:
        raise ConfigError(path, "ray.trial_cpus", trial_cpus, "must be a number >= 0")
    output = check_keys(path, "output", raw.get("output"), OUTPUT_KEYS)
    for key in OUTPUT_KEYS:
        if output.get(key) is not None and not isinstance(output[key], str):
            raise ConfigError(path, f"output.{key}", output[key], "must be a path string")
    metric = raw.get("metric")
    if metric is not None and not isinstance(metric, str):
        raise ConfigError(path, "metric", metric, "must be a metric name (e.g. distance)")

    sweep = raw.get("sweep") or {}
    if not isinstance(sweep, dict):
        raise ConfigError(path, "sweep", sweep, "must be a mapping of key: [values]")
    variants = raw.get("variants")
    if variants is None:
        variants = {"": {}}
    if not isinstance(variants, dict) or not variants:
        raise ConfigError(path, "variants", variants, "must be a non-empty mapping label: {...}")

    common = dict(
        plant_name=plant_name, actors=actors, eval_every=eval_every, n_eval=n_eval
    )  # fmt: skip
    points: list[Point] = []
    for label, variant in variants.items():
        vkey = f"variants.{label}" if label else "learner"
        variant = check_keys(path, vkey if label else "variants", variant or {}, VARIANT_KEYS)
        # a variant naming another learner than the base's does not inherit its hyperparameters
        own = "learner" in variant and variant["learner"] != learner_cfg.get("name")
        v_hyper = variant.get("hyper") or {}
        if not isinstance(v_hyper, dict):
            raise ConfigError(path, f"{vkey}.hyper", v_hyper, "must be a mapping")
        v_hyper = {**({} if own else base_hyper), **v_hyper}
        v_plant = check_keys(path, f"{vkey}.plant", variant.get("plant") or {}, {"options"})
        v_options = {**plant_options, **(v_plant.get("options") or {})}
        v_sweep = {**sweep, **(variant.get("sweep") or {})}
        for skey, values in v_sweep.items():
            if not isinstance(values, list) or not values:
                raise ConfigError(path, f"sweep.{skey}", values, "must be a non-empty list")
        grid_keys = list(v_sweep)
        for combo in itertools.product(*(v_sweep[k] for k in grid_keys)):
            assignment = dict(zip(grid_keys, combo, strict=True))
            points.append(
                _make_point(
                    path,
                    label=str(label),
                    vkey=vkey,
                    learner_name=variant.get("learner", learner_cfg.get("name")),
                    # a variant naming its own learner does not inherit the base projection
                    projection=variant.get(
                        "projection",
                        None if "learner" in variant else learner_cfg.get("projection"),
                    ),
                    hyper=dict(v_hyper),
                    plant_options=dict(v_options),
                    budget={
                        "episodes": episodes,
                        "batch_size": batch_size,
                        "situations_per_batch": situations,
                        **dict.fromkeys(RAMP_KEYS),
                        **ramp,
                        "hide_context": hide,
                    },
                    assignment=assignment,
                    **common,
                )
            )
    labels = [p.label for p in points]
    dupes = {x for x in labels if labels.count(x) > 1}
    if dupes:
        raise ConfigError(path, "sweep", sorted(dupes), "two sweep points have the same label")
    config = Config(
        path=str(path),
        name=name,
        description=description,
        seed=seed,
        trials=trials,
        metric=metric,
        points=points,
        max_retries=max_retries,
        trial_cpus=float(trial_cpus),
        plot=output.get("plot"),
        table=output.get("table"),
        raw=raw,
        checkpoint_every=checkpoint_every,
    )
    keys = [config.point_key(p) for p in points]
    if len(set(keys)) != len(keys):
        raise ConfigError(path, "sweep", labels, "two sweep points are identical")
    for message in ineffective_keys(points):
        log.warning("%s: %s", path, message)
        config.warnings.append(message)
    if dry_run:
        _dry_run(config, plant_name, plant_options)
    return config


def select_variants(config: Config, names) -> Config:
    """The config with only the points of the variants ``names`` (``vip-sweep run --only``).

    For running some lines of a figure (e.g. Figure 5a's VIP-I and VIP-M before its ten
    VIP-single points). Nothing else changes, so the trials keep their resume keys and a
    later run of the whole config counts them as finished. An unknown name is an error
    naming the config and the variants it has.
    """
    names = list(names)
    if not names:
        return config
    have = list(dict.fromkeys(p.variant for p in config.points))
    unknown = [n for n in names if n not in have]
    if unknown:
        raise ConfigError(
            config.path, "--only", unknown[0], f"no such variant; the config has {have}"
        )
    return dataclasses.replace(config, points=[p for p in config.points if p.variant in names])


def _budget_value(path, key: str, sub: str, value):
    """A budget value checked as ``sub`` wants: ``ramp_from`` a number in (0, 1],
    ``hide_context`` true or false, the rest integers >= 1."""
    if sub == "hide_context":
        if not isinstance(value, bool):
            raise ConfigError(path, key, value, "must be true or false")
        return value
    if sub != "ramp_from":
        return check_int(path, key, value, 1)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value <= 1:
        raise ConfigError(path, key, value, "must be a number in (0, 1]: the start's scale")
    return float(value)


def _check_base_learner(path, learner_cfg: dict, base_hyper: dict) -> None:
    """The top-level learner, projection and hyper are checked even if variants override them."""
    name, projection = learner_cfg.get("name"), learner_cfg.get("projection")
    if name is None and projection is None:
        if base_hyper:
            raise ConfigError(path, "learner.hyper", base_hyper, "hyper without a learner name")
        return
    learner = resolve_learner(path, "learner", "learner.projection", name, projection)
    check_hyper(path, "learner.hyper", learner, base_hyper)


def _make_point(
    path,
    *,
    label,
    vkey,
    learner_name,
    projection,
    hyper,
    plant_name,
    plant_options,
    actors,
    budget,
    eval_every,
    n_eval,
    assignment,
) -> Point:
    skeys = {}
    for skey, value in assignment.items():
        key = f"sweep.{skey}"
        if skey == "projection":
            projection = value
            skeys["projection"] = key
        elif skey == "learner":
            learner_name = value
            skeys["learner"] = key
        elif skey.startswith("plant."):
            plant_options[skey.split(".", 1)[1]] = value
        elif skey.startswith("budget."):
            sub = skey.split(".", 1)[1]
            if sub not in SWEEP_BUDGET_KEYS:
                raise ConfigError(path, key, value, f"sweepable: {sorted(SWEEP_BUDGET_KEYS)}")
            budget[sub] = _budget_value(path, key, sub, value)
            skeys[sub] = key
        else:
            hyper[skey] = value
    situations = budget["situations_per_batch"]
    if situations is not None and situations > budget["batch_size"]:
        key = skeys.get("situations_per_batch", "budget.situations_per_batch")
        raise ConfigError(
            path, key, situations, f"must be <= budget.batch_size ({budget['batch_size']})"
        )
    if (budget["ramp_from"] is None) != (budget["ramp_episodes"] is None):
        given = "ramp_from" if budget["ramp_episodes"] is None else "ramp_episodes"
        key = skeys.get(given, f"budget.{given}")
        raise ConfigError(path, key, budget[given], "ramp_from and ramp_episodes go together")
    if learner_name is None and projection is None:
        raise ConfigError(path, "learner.name", None, "required: which learner to run")
    name_key = skeys.get("learner") or (f"{vkey}.learner" if vkey != "learner" else "learner")
    proj_key = skeys.get("projection") or f"{vkey}.projection"
    learner = resolve_learner(path, name_key, proj_key, learner_name, projection)
    prefix = f"{vkey}.hyper" if vkey != "learner" else "learner.hyper"
    try:
        hyper = check_hyper(path, prefix, learner, hyper)
    except ConfigError as exc:
        short = exc.key.rsplit(".", 1)[-1]
        if short in assignment:  # point at the sweep key the user wrote
            raise ConfigError(path, f"sweep.{short}", exc.value, exc.reason) from None
        raise
    parts = [label] if label else [learner]
    # budget keys without their prefix (plant. keeps its own: a label names its options)
    parts += [
        f"{k.removeprefix('budget.')}={v}"
        for k, v in assignment.items()
        if k not in ("projection", "learner")
    ]
    return Point(
        label=" ".join(parts),
        variant=label,
        assignment=assignment,
        learner=learner,
        hyper=hyper,
        plant=plant_name,
        plant_options=plant_options,
        actors=actors,
        episodes=budget["episodes"],
        batch_size=budget["batch_size"],
        eval_every=eval_every,
        n_eval=n_eval,
        situations_per_batch=situations,
        ramp_from=budget["ramp_from"],
        ramp_episodes=budget["ramp_episodes"],
        hide_context=budget["hide_context"],
    )


def _dry_run(config: Config, plant_name: str, base_options: dict) -> None:
    """Build every plant (also with the top-level options) and every learner once."""
    built = {}

    def plant(options: dict, key: str):
        pkey = json.dumps(options, sort_keys=True, default=str)
        if pkey not in built:
            try:
                built[pkey] = plants.make(plant_name, **options)
            except (TypeError, ValueError, ImportError) as exc:
                raise ConfigError(config.path, key, options, str(exc)) from None
        return built[pkey]

    plant(base_options, "plant.options")
    for point in config.points:
        p = plant(point.plant_options, "plant.options")
        try:
            vip.make_learner(
                point.learner,
                context_dim=p.context_dim,
                param_dim=p.param_dim,
                seed=0,
                **point.hyper,
            )
        except (TypeError, ValueError) as exc:
            raise ConfigError(
                config.path, f"{point.label}: learner {point.learner}", point.hyper, str(exc)
            ) from None
