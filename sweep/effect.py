"""Swept values that cannot change a result, flagged before anything runs.

Two sweep points run alike when what can still matter is equal: each learner's
hyperparameters after :func:`vip.effective_hyper` (options of the other projection dropped,
sample windows capped at ``budget.episodes``: the history never holds more samples than
episodes), the plant with its options, the budget and the evaluation. Such points give
bitwise the same trials; the warning says which swept keys differ and why they cannot
matter.
"""

from __future__ import annotations

import plants
import vip
from sweep.schema import Point, digest

# learners of one plan, which ignore the situations (vip.cmaes: "inherently unaware of the
# state s0"), so hiding them from the learner (budget.hide_context) cannot change a trial
ONE_PLAN_LEARNERS = {"cmaes"}


def _signature(point: Point) -> str:
    # as many situations as episodes a batch is the per-episode draw (vip.batch_situations)
    situations = point.situations_per_batch
    budget = [point.episodes, point.batch_size]
    if situations is not None and situations < point.batch_size:
        budget.append(situations)
    if point.ramp_from is not None:
        budget += [point.ramp_from, point.ramp_episodes]
    if point.hide_context and point.learner not in ONE_PLAN_LEARNERS:
        budget.append("hide_context")
    return digest(
        {
            "learner": point.learner,
            "hyper": vip.effective_hyper(point.learner, point.hyper, point.episodes),
            "plant": point.plant,
            "plant_options": plants.keyed_options(point.plant, point.plant_options),
            "budget": budget,
            "evaluation": [point.eval_every, point.n_eval],
        }
    )


def _reason(point: Point, key: str) -> str:
    if key == "budget.hide_context":
        return f"{point.learner} learns one plan and ignores the situations"
    decl = vip.learner_class(point.learner).parameters.get(key)
    if decl is not None and decl.only_if is not None:
        other, wanted = decl.only_if
        return f"{key} is used only with {other} {wanted}, not by {point.learner}"
    if decl is not None and decl.window:
        return (
            f"{key} is a sample window, and with budget.episodes = {point.episodes} the "
            f"history never holds more than {point.episodes} samples"
        )
    return f"{key} makes no difference here"


def ineffective_keys(points: list[Point]) -> list[str]:
    """One message per swept key that cannot matter somewhere, with an example and why."""
    groups: dict[str, list[Point]] = {}
    for point in points:
        groups.setdefault(_signature(point), []).append(point)
    by_key: dict[str, list[list[Point]]] = {}
    for group in groups.values():
        if len(group) < 2:
            continue
        keys = [
            k for k in group[0].assignment if len({str(p.assignment.get(k)) for p in group}) > 1
        ]
        for key in keys or ["<none>"]:
            by_key.setdefault(key, []).append(group)
    messages = []
    for key, found in by_key.items():
        example = found[0]
        labels = ", ".join(f"'{p.label}'" for p in example[:3])
        reason = _reason(example[0], key) if key != "<none>" else "they are the same"
        messages.append(
            f"sweep.{key} cannot matter at {sum(len(g) for g in found)} sweep points "
            f"({len(found)} groups that give the same trials, e.g. {labels}): {reason}; "
            "sweep it only where it matters (variants with their own sweep, or another budget)"
        )
    return messages
