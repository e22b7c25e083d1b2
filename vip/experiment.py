"""The experiment loop of Section 5: learn, and evaluate the policy's mean every 50 episodes.

``run_experiment`` works with any learner (ask/tell/policy) and any plant (see
``plants.base``); it holds no I/O, so ``sweep/`` can run it under Ray and log its result.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np


@dataclass
class LearningCurve:
    """What one trial produced.

    ``episodes[k]`` episodes had been learned from when the policy's mean was evaluated at
    the fixed evaluation situations; ``cost[k]`` is the mean cost there and ``metrics[name][k]``
    the mean of each plant metric (e.g. ``distance``, ``success``).
    """

    episodes: np.ndarray
    cost: np.ndarray
    metrics: dict[str, np.ndarray] = field(default_factory=dict)
    train_cost: np.ndarray = field(default_factory=lambda: np.empty(0))
    seconds: float = 0.0

    @property
    def final_cost(self) -> float:
        return float(self.cost[-1])

    def final(self, metric: str) -> float:
        return float(self.metrics[metric][-1])

    def to_dict(self) -> dict:
        return {
            "episodes": self.episodes.tolist(),
            "cost": self.cost.tolist(),
            "metrics": {k: v.tolist() for k, v in self.metrics.items()},
            "train_cost": self.train_cost.tolist(),
            "seconds": self.seconds,
        }


def evaluation_contexts(plant, n_eval: int, seed: int) -> np.ndarray:
    """The ``n_eval`` evaluation situations of a run seeded ``seed``, as
    :func:`run_experiment` draws them (Section 5: "20 randomly chosen states, fixed for
    every evaluation"): from the second of the two streams of ``SeedSequence(seed)``, the
    first being the training situations'."""
    eval_rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(2)[1])
    return np.atleast_2d(np.asarray(plant.sample_contexts(n_eval, eval_rng), dtype=float))


def ramp_scale(done: int, ramp_from: float | None, ramp_episodes: int | None) -> float:
    """The factor on the training situations of a batch after ``done`` episodes (ours).

    A curriculum over the situation's size, not in the paper: ``ramp_from`` at episode 0,
    rising linearly to 1 at ``ramp_episodes`` and 1 after it; ``None`` (the default): 1.
    Decision: the situation vector itself is scaled, which means "a smaller push" on the
    push-recovery plants (their situation is the push, noise included) and is meant for them.
    """
    if ramp_from is None:
        return 1.0
    return ramp_from + (1.0 - ramp_from) * min(1.0, done / ramp_episodes)


def shown_contexts(contexts, hide_context: bool = False) -> np.ndarray:
    """What the learner is told of the situations (ours, a diagnostic, not in the paper).

    ``hide_context`` False (the default): the situations themselves. True: zeros of the same
    shape, so a contextual learner sees one constant situation and learns one plan for all
    of them, while the plant still simulates the real ones. Decision: zeros, not the box's
    centre or a dropped dimension, so the learner keeps its context dimension and every
    learner runs unchanged (VIP's standardisation keeps a constant dimension at scale 1,
    ``vip.vip_learner.standardise``); it answers "does the learner use the situation?"
    with the learner, the budget and the draws all else equal.
    """
    contexts = np.asarray(contexts, dtype=float)
    return np.zeros_like(contexts) if hide_context else contexts


def batch_situations(plant, n: int, situations: int | None, rng: np.random.Generator):
    """The ``n`` situations of one training batch (:func:`run_experiment`).

    ``situations=None``: ``n`` draws of ``plant.sample_contexts``, one per episode (every
    stored result before this option). ``k``: ``min(k, n)`` draws, each repeated for a run
    of consecutive episodes, ``ceil(n / k)`` long, the batch cut at ``n``. With ``k = 1``
    the whole batch is one situation, so a learner that computes a policy per distinct
    situation (VIP) computes one, and the batch is ``n`` samples of it.
    """
    if situations is None:
        return plant.sample_contexts(n, rng)
    drawn = np.atleast_2d(np.asarray(plant.sample_contexts(min(situations, n), rng)))
    return np.repeat(drawn, -(-n // drawn.shape[0]), axis=0)[:n]


POLICY_SD = "policy_sd"  # the evaluation's metric of the policies' spread (policy_spread)


def policy_spread(covs) -> np.ndarray:
    """Per policy ``pi(w | s0)``, the root of the mean of ``Sigma``'s diagonal (ours, a
    diagnostic: how widely the learner explores when it is evaluated).

    Decision: one number a policy, the root mean variance over the parameters (they share
    the [0, 1] scale, Section 4), so VIP's ``Sigma_L`` (which adapts even in VIP-diag: only
    the factors ``sigma_i^2`` of ``C_0`` are fixed, Section 4.2) and CMA-ES's ``sigma^2 C``
    can be set side by side.
    """
    diagonals = np.diagonal(np.asarray(covs, dtype=float), axis1=-2, axis2=-1)
    return np.sqrt(np.mean(diagonals, axis=-1))


def evaluate_policy_mean(learner, plant, contexts: np.ndarray, hide_context: bool = False):
    """Evaluate the mean of ``pi(w | s0)`` (clipped to [0, 1]) at each of ``contexts``.

    The policies come from the learner's batched ``policies`` (one problem for all 20
    evaluation situations of Section 5, for VIP), asked at :func:`shown_contexts`. The
    plant's result comes back with the metric ``policy_sd`` added (:func:`policy_spread`
    of the same policies, so it costs no second policy computation)."""
    means, covs = learner.policies(shown_contexts(contexts, hide_context))
    result = plant.evaluate(contexts, np.clip(means, 0.0, 1.0))
    return replace(result, metrics={**result.metrics, POLICY_SD: policy_spread(covs)})


def run_experiment(
    learner,
    plant,
    n_episodes: int,
    batch_size: int = 1,
    situations_per_batch: int | None = None,
    eval_every: int = 50,
    n_eval: int = 20,
    seed: int = 0,
    eval_contexts: np.ndarray | None = None,
    progress: Callable[[int, int, float], None] | None = None,
    checkpoint_every: int | None = None,
    checkpoint: Callable[[dict], None] | None = None,
    resume: dict | None = None,
    ramp_from: float | None = None,
    ramp_episodes: int | None = None,
    hide_context: bool = False,
) -> LearningCurve:
    """Run ``n_episodes`` episodes in batches of ``batch_size`` episodes.

    ``situations_per_batch``: how many distinct situations a batch holds. ``None`` (the
    default): every episode of a batch its own situation (``batch_size`` draws). ``k``:
    ``k`` situations are drawn and each is repeated for ``batch_size / k`` consecutive
    episodes (the first ones once more where ``k`` does not divide the batch), so the
    learner computes ``k`` policies a batch and samples the rest from them. ``1`` is our
    reading of Section 5.1, "for performance reasons, we always create 30 samples from
    the currently estimated policy": one policy computation, 30 samples from it, which
    saves computation only if the 30 episodes share one situation (see
    :func:`batch_situations`).

    ``ramp_from``, ``ramp_episodes`` (ours, a curriculum): every training batch's situations
    are scaled by :func:`ramp_scale`, from ``ramp_from`` at the start to 1 at
    ``ramp_episodes``; the evaluation situations are not, so the curve always measures the
    task itself. Both or neither; the random draws are those of the unramped run.

    ``hide_context`` (ours, a diagnostic): the learner is asked, told and evaluated at
    :func:`shown_contexts` (zeros) while the plant runs the real situations; the random
    draws are those of the run that shows them.

    Training situations come from ``plant.sample_contexts`` with a generator seeded by
    ``seed``; the ``n_eval`` evaluation situations are drawn once from an independent
    stream of the same seed (Section 5: "20 randomly chosen states, fixed for every
    evaluation"). The policy's mean is evaluated before learning and whenever the episode
    count reaches a multiple of ``eval_every`` (and at the end). ``progress(done, total,
    last_eval_cost)`` is called after every evaluation.

    Checkpoints (pure: no I/O here). With ``checkpoint_every`` and ``checkpoint``,
    ``checkpoint(state)`` is called whenever the episode count has passed another multiple
    of ``checkpoint_every`` (after that batch's evaluation, if any) and not at the end.
    ``state`` (a dict: learner, training generator state, episodes done, the partial
    curve, elapsed seconds, the run's settings) holds the learner *object* itself, which keeps
    changing after the call: the callback must serialise it at once (``pickle``).
    ``resume=state`` (an unpickled snapshot) continues the run where it was taken; the
    caller passes the snapshot's learner as ``learner``. Decision: the plant is not in the
    snapshot, because every plant is stateless between ``evaluate`` calls (the Cannon is
    closed form; the Drake plants rebuild their simulator's state per rollout and draw all
    noise in ``sample_contexts`` from the training generator, which is in the snapshot).
    The result equals an uninterrupted run's bitwise, apart from ``seconds`` (the
    wall-clock time of all legs added up).
    """
    if situations_per_batch is not None and not 1 <= situations_per_batch <= batch_size:
        raise ValueError(
            f"situations_per_batch must lie in [1, batch_size={batch_size}], "
            f"got {situations_per_batch!r}"
        )
    if (ramp_from is None) != (ramp_episodes is None):
        raise ValueError(
            f"ramp_from and ramp_episodes go together, got {ramp_from!r} and {ramp_episodes!r}"
        )
    if ramp_from is not None and not (0.0 < ramp_from <= 1.0 and ramp_episodes >= 1):
        raise ValueError(
            f"ramp_from must lie in (0, 1] and ramp_episodes be >= 1, got {ramp_from!r} and "
            f"{ramp_episodes!r}"
        )
    if n_episodes < 1 or batch_size < 1 or eval_every < 1 or n_eval < 1:
        raise ValueError(
            "n_episodes, batch_size, eval_every and n_eval must be >= 1, got "
            f"{n_episodes}, {batch_size}, {eval_every}, {n_eval}"
        )
    if checkpoint_every is not None and (checkpoint_every < 1 or checkpoint is None):
        raise ValueError(
            f"checkpoint_every must be >= 1 and come with a checkpoint callback, got "
            f"{checkpoint_every!r}"
        )
    train_rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(2)[0])
    if resume is not None:
        if resume["learner"] is not learner:
            raise ValueError("resume: pass the snapshot's learner (resume['learner'])")
        given = {"n_episodes": n_episodes, "batch_size": batch_size, "eval_every": eval_every}
        given["seed"] = seed
        given["situations_per_batch"] = situations_per_batch
        given["ramp_from"], given["ramp_episodes"] = ramp_from, ramp_episodes
        given["hide_context"] = hide_context or None  # snapshots before the key: shown
        for key, value in given.items():
            if resume.get(key) != value:  # snapshots before the key have None
                raise ValueError(
                    f"resume: snapshot has {key}={resume.get(key)!r}, run has {value!r}"
                )
        train_rng.bit_generator.state = resume["train_rng"]
        eval_contexts = resume["eval_contexts"]
    elif eval_contexts is None:
        eval_contexts = evaluation_contexts(plant, n_eval, seed)
    eval_contexts = np.atleast_2d(np.asarray(eval_contexts, dtype=float))

    started = time.perf_counter()
    episodes, costs, metrics, train_costs = [], [], {}, []
    done, next_eval, spent = 0, eval_every, 0.0
    if resume is not None:
        done, next_eval, spent = resume["done"], resume["next_eval"], resume["seconds"]
        episodes, costs = list(resume["episodes"]), list(resume["cost"])
        metrics = {k: list(v) for k, v in resume["metrics"].items()}
        train_costs = list(resume["train_cost"])
    next_checkpoint = (done // checkpoint_every + 1) * checkpoint_every if checkpoint else None

    # a snapshot taken before policy_sd was recorded resumes without it: every series of a
    # curve keeps one value per evaluation
    spread_kept = resume is None or POLICY_SD in resume["metrics"]

    def evaluate(done: int) -> None:
        result = evaluate_policy_mean(learner, plant, eval_contexts, hide_context)
        episodes.append(done)
        costs.append(float(np.mean(result.cost)))
        for name, values in result.metrics.items():
            if name != POLICY_SD or spread_kept:
                metrics.setdefault(name, []).append(float(np.mean(values)))
        if progress is not None:
            progress(done, n_episodes, costs[-1])

    if resume is None:
        evaluate(0)
    elif progress is not None:
        progress(done, n_episodes, costs[-1])
    while done < n_episodes:
        n = min(batch_size, n_episodes - done)
        contexts = batch_situations(plant, n, situations_per_batch, train_rng)
        if ramp_from is not None:
            contexts = ramp_scale(done, ramp_from, ramp_episodes) * np.asarray(contexts)
        shown = shown_contexts(contexts, hide_context)
        params = learner.ask(shown)
        result = plant.evaluate(contexts, params)
        learner.tell(shown, params, result.cost)
        train_costs.extend(np.asarray(result.cost, dtype=float).tolist())
        done += n
        if done >= next_eval or done == n_episodes:
            evaluate(done)
            while next_eval <= done:
                next_eval += eval_every
        if next_checkpoint is not None and done >= next_checkpoint and done < n_episodes:
            while next_checkpoint <= done:
                next_checkpoint += checkpoint_every
            checkpoint(
                {
                    "learner": learner,
                    "train_rng": train_rng.bit_generator.state,
                    "eval_contexts": eval_contexts,
                    "done": done,
                    "next_eval": next_eval,
                    "episodes": list(episodes),
                    "cost": list(costs),
                    "metrics": {k: list(v) for k, v in metrics.items()},
                    "train_cost": np.array(train_costs),
                    "seconds": spent + time.perf_counter() - started,
                    "n_episodes": n_episodes,
                    "batch_size": batch_size,
                    "situations_per_batch": situations_per_batch,
                    "ramp_from": ramp_from,
                    "ramp_episodes": ramp_episodes,
                    "hide_context": hide_context or None,
                    "eval_every": eval_every,
                    "seed": seed,
                }
            )

    return LearningCurve(
        episodes=np.array(episodes),
        cost=np.array(costs),
        metrics={k: np.array(v) for k, v in metrics.items()},
        train_cost=np.array(train_costs),
        seconds=spent + time.perf_counter() - started,
    )
