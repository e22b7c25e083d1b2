"""One trial as a pure function: (point spec, trial seeds) -> learning curve as plain data.

Seeds come from the config's base seed and the trial index only (``numpy.random.SeedSequence``),
never from which worker runs the trial, so a sweep gives bitwise the same curves on 1 worker,
2 workers or a cluster. Trial ``i`` gets the same seeds at every sweep point (common random
numbers), so sweep points are compared on the same situations.
"""

from __future__ import annotations

import logging
import os
import socket
import time

import numpy as np

import plants
import vip

log = logging.getLogger(__name__)


def trial_seeds(base_seed: int, index: int) -> dict[str, int]:
    """The learner's seed and the experiment's (situations) seed for trial ``index``."""
    learner_seed, env_seed = np.random.SeedSequence(
        entropy=base_seed, spawn_key=(index,)
    ).generate_state(2)
    return {"learner_seed": int(learner_seed), "env_seed": int(env_seed)}


def build_plant(spec: dict, placement_group=None):
    """The trial's plant: local, or a proxy over simulator actors when ``actors`` > 0."""
    if spec.get("actors", 0) > 0:
        from sweep.plant_pool import ActorPlant

        return ActorPlant(
            spec["plant"],
            spec["plant_options"],
            n_actors=spec["actors"],
            placement_group=placement_group,
        )
    return plants.make(spec["plant"], **spec["plant_options"])


# what a plant may tell a learner: the plant's attribute -> the learner's hyperparameter
PLANT_GIVES = {
    "context_low": "context_low",
    "context_high": "context_high",
    "start_params": "mean0",
}


def plant_given(learner: str, plant, hyper: dict) -> dict:
    """What the plant knows and the learner takes: its box and its start plan.

    ``context_low``/``context_high``: a learner that builds features over the situations
    (FD-PG's grid of centres) must know the box the situations come from, not guess it from
    its first batch (with ``batch_size: 1`` that is a single point). ``start_params`` (a
    nominal plan, e.g. the push-recovery robots' ``start_kp``/``start_kd``) becomes ``mean0``
    of every learner that has one, so all lines of a config start from the same plan. A
    value given in the config's ``hyper`` wins.
    """
    accepted = vip.learner_parameters(learner)
    given = {}
    for attr, key in PLANT_GIVES.items():
        if key in accepted and key not in hyper and getattr(plant, attr, None) is not None:
            given[key] = [float(x) for x in getattr(plant, attr)]
    return given


def run_trial(
    spec: dict, seeds: dict, placement_group=None, progress=None, checkpoints=None
) -> dict:
    """Build plant and learner, run the experiment, return the curve and where it ran.

    ``progress(done, total, last_eval_cost)`` is called after every evaluation.
    ``checkpoints`` (``sweep.checkpoint.TrialCheckpoints`` or anything with ``every``,
    ``save(state)`` and ``load()``): the trial resumes from the latest checkpoint if there
    is one, and saves one every ``checkpoints.every`` episodes; ``resumed_at`` in the result
    is the episode it resumed at (0: from the start).
    """
    started, cpu_started = time.time(), time.process_time()
    resume = checkpoints.load() if checkpoints is not None else None
    plant = build_plant(spec, placement_group)
    try:
        learner = (
            resume["learner"]
            if resume is not None
            else vip.make_learner(
                spec["learner"],
                context_dim=plant.context_dim,
                param_dim=plant.param_dim,
                seed=seeds["learner_seed"],
                **plant_given(spec["learner"], plant, spec["hyper"]),
                **spec["hyper"],
            )
        )
        curve = vip.run_experiment(
            learner,
            plant,
            n_episodes=spec["episodes"],
            batch_size=spec["batch_size"],
            situations_per_batch=spec.get("situations_per_batch"),
            ramp_from=spec.get("ramp_from"),
            ramp_episodes=spec.get("ramp_episodes"),
            hide_context=spec.get("hide_context", False),
            eval_every=spec["eval_every"],
            n_eval=spec["n_eval"],
            seed=seeds["env_seed"],
            progress=progress,
            checkpoint_every=checkpoints.every if checkpoints is not None else None,
            checkpoint=checkpoints.save if checkpoints is not None else None,
            resume=resume,
        )
        policies = final_policy_means(
            learner,
            plant,
            vip.evaluation_contexts(plant, spec["n_eval"], seeds["env_seed"]),
            hide_context=spec.get("hide_context", False),
        )
    finally:
        close = getattr(plant, "close", None)
        if close is not None:
            close()
    curve = curve.to_dict()
    if spec["learner"] in BEST_SO_FAR_LEARNERS:
        curve = with_best_train_cost(curve)
    else:
        curve.pop("train_cost", None)
    out = {
        "curve": curve,
        "host": socket.gethostname(),
        "pid": os.getpid(),
        "node_id": _node_id(),
        "wall_seconds": time.time() - started,
        "cpu_seconds": time.process_time() - cpu_started,  # this process only (not actors)
    }
    if checkpoints is not None:
        out["resumed_at"] = resume["done"] if resume is not None else 0
    if policies is not None:
        out["policy_means"] = policies
    return out


def final_policy_means(learner, plant, eval_contexts=None, hide_context=False) -> dict | None:
    """The learned policy's mean at each of the plant's fixed situations, or else at the
    run's evaluation situations; ``kind`` says which.

    The 4-link plant's 16 push vectors (``plant.forces``): Figure 6 draws the learned
    strategies for several of them (``vip-sweep figure6``). Plants without fixed situations
    (Cannon, 2-link) keep the means the final curve point evaluated, so that
    ``vip-sweep robustness`` and ``vip-sweep force-bands`` can re-simulate the plans a trial
    learned. A trial keeps them in its ``curve.json``; None if there is neither.

    The means come from one batched ``policies`` call, the call the evaluation makes
    (:func:`vip.experiment.evaluate_policy_mean`), so at the evaluation situations they are
    the evaluated plans bit for bit. Until 2026-12-21 they came from one ``policy`` call per
    situation, and in 9 of 20 VIP-I (v) trials of Figure 5a the kept plans did not cost what
    the curve recorded (up to 50 %). Traced: VIP's policy is not a continuous function of
    its samples at every situation. On a VIP-I (v) window (Figure 5a's trial 18 seed, 4500
    episodes), multiplying the costs by ``1 + 1e-15 * N(0, 1)`` moved one push's mean by
    0.27 (of the [0, 1] box) in 3 of 5 draws, the same 0.2718 each time, while the final KL
    agreed to 7 digits: two optima of the same KL, and rounding picks one (the I-projection
    is mode-seeking, Section 3.2). On a VIP-M (model) window (trial 10's seed) there are no jumps
    but the same perturbation moved means by up to 5e-7: rounding amplified 1e8 (up to 107
    tempering halvings in an iteration), enough for 0.3 % at a push on the edge of a fall.
    The sequential and batched computations are two rounding paths, so they could differ.
    Only where the batch fails (a singular covariance) are the situations computed one by
    one, so that one failure keeps the others. ``hide_context``: the learner is asked at
    :func:`vip.shown_contexts` (the run's own view), the real situations are kept.
    """
    forces = getattr(getattr(plant, "local", plant), "forces", None)
    kind = "forces" if forces is not None else "evaluation"
    if forces is None:
        forces = eval_contexts
    if forces is None:
        return None
    forces = np.asarray(forces, dtype=float)
    shown = vip.shown_contexts(forces, hide_context)
    try:
        means = np.clip(learner.policies(shown)[0], 0.0, 1.0).tolist()
        return {"contexts": forces.tolist(), "means": means, "errors": {}, "kind": kind}
    except (np.linalg.LinAlgError, ValueError, FloatingPointError) as exc:
        log.warning("batched policies failed (%s: %s): one situation at a time",
                    type(exc).__name__, exc)  # fmt: skip
    means, errors = [], {}
    for i, s in enumerate(shown):
        try:
            means.append(np.clip(learner.policy(s)[0], 0.0, 1.0).tolist())
        except (np.linalg.LinAlgError, ValueError, FloatingPointError) as exc:
            # the curve is done and must not be lost to one failed policy computation
            log.warning("policy at situation %d failed: %s: %s", i, type(exc).__name__, exc)
            means.append(None)
            errors[str(i)] = f"{type(exc).__name__}: {exc}"
    return {"contexts": forces.tolist(), "means": means, "errors": errors, "kind": kind}


# Learners whose curve the paper also plots as the best cost seen so far (Figure 4: "we use
# the maximum value seen so far for the plot of CMA-ES"); only they log the extra series,
# which keeps the store small.
BEST_SO_FAR_LEARNERS = {"cmaes"}


def with_best_train_cost(curve: dict) -> dict:
    """The curve with ``metrics["best_train_cost"]`` and without the per-episode train costs.

    ``best_train_cost[k]``: the lowest cost of the episodes learned from before evaluation
    ``k`` (the paper plots CMA-ES so: "the maximum value seen so far"). Decision: before any
    episode (and while every episode so far failed with cost ``inf``) it is the evaluation
    ``cost[k]`` itself, so the series stays finite (JSON, MLflow and plots need no NaN). The
    per-episode ``train_cost`` is dropped from what a trial returns and
    logs (for every learner): 10^5 floats per FD-PG trial would make the store (kept in the
    repository) large, and the evaluations are the learning curve.
    """
    train = np.asarray(curve.pop("train_cost", []), dtype=float)
    finite = np.where(np.isfinite(train), train, np.inf)
    running = np.minimum.accumulate(finite) if finite.size else finite
    best = []
    for done, cost in zip(curve["episodes"], curve["cost"], strict=True):
        value = running[done - 1] if 0 < done <= running.size else np.inf
        best.append(float(value) if np.isfinite(value) else float(cost))
    curve["metrics"] = {**curve["metrics"], "best_train_cost": best}
    return curve


def _node_id() -> str:
    try:
        import ray

        if ray.is_initialized():
            return ray.get_runtime_context().get_node_id()
    except Exception:  # noqa: BLE001 - only informational
        pass
    return "local"
