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


def _signature(point: Point) -> str:
    return digest(
        {
            "learner": point.learner,
            "hyper": vip.effective_hyper(point.learner, point.hyper, point.episodes),
            "plant": point.plant,
            "plant_options": {**plants.defaults(point.plant), **point.plant_options},
            "budget": [point.episodes, point.batch_size],
            "evaluation": [point.eval_every, point.n_eval],
        }
    )


def _reason(point: Point, key: str) -> str:
    decl = vip.learner_class(point.learner).parameters.get(key)
    if decl is not None and decl.only_if is not None:
        other, wanted = decl.only_if
        return f"{key} is used only with {other} {wanted} ({point.learner} has not)"
    if decl is not None and decl.window:
        return (
            f"{key} is a sample window, and with budget.episodes = {point.episodes} the "
            f"history never holds more than {point.episodes} samples"
        )
    return f"{key} makes no difference here"


def ineffective_keys(points: list[Point]) -> list[str]:
    """One message per group of sweep points that cannot differ."""
    groups: dict[str, list[Point]] = {}
    for point in points:
        groups.setdefault(_signature(point), []).append(point)
    messages = []
    for group in groups.values():
        if len(group) < 2:
            continue
        keys = sorted(
            k for k in group[0].assignment if len({str(p.assignment.get(k)) for p in group}) > 1
        )
        reasons = "; ".join(_reason(group[0], k) for k in keys) or "they are the same"
        labels = ", ".join(f"'{p.label}'" for p in group)
        messages.append(
            f"sweep points {labels} give the same trials: {reasons}; "
            f"sweep {', '.join(f'sweep.{k}' for k in keys)} only where it matters (variants)"
        )
    return messages
