"""Figure 5b's budget per push direction against what one 25 N s push takes alone (ours).

Figure 5b gives its learner 60,000 episodes for 16 directions, 3750 a direction if nothing
learned for one direction helps another. The single-push diagnostics (``four_link_single``,
``four_link_start``, ``four_link_sigma``) learn one 25 N s push at a time from scratch; the
episode of each run's first evaluation that balanced says what one direction costs on our
robot. Read from the store's curves, like everything in the report.
"""

from __future__ import annotations

import numpy as np

from sweep.report_lines import Context, table

SINGLE_PUSH = ("single", "start", "sigma")  # report_lines.EXPERIMENTS keys
FORCE = 25.0


def first_balanced(points) -> list[tuple[str, float | None, float]]:
    """``(label, episode, budget)`` per trial of every 25 N s point: the first evaluation
    with every push balanced (``success`` 1), ``None`` for a trial that never balanced."""
    out = []
    for p in points:
        force = p.param("plant.force_norm")
        if force is None or float(force) != FORCE:
            continue
        success = p.series("success")
        if success is None:
            continue
        episodes = p.episodes
        for row in success:
            hit = np.flatnonzero(np.asarray(row) >= 1.0)
            first = float(episodes[hit[0]]) if hit.size else None
            out.append((p.label, first, float(episodes[-1])))
    return out


def per_direction_text(ctx: Context, key: str = "5b") -> str:
    """A paragraph: the budget a direction against the single pushes' first balance."""
    exp = ctx.exp(key)
    if exp is None or not exp.points:
        return ""
    p0 = exp.points[0]
    n_forces, episodes = p0.param("plant.n_forces"), p0.param("episodes")
    if n_forces is None or episodes is None:
        return ""
    budget = float(episodes) / float(n_forces)
    runs = []
    for k in SINGLE_PUSH:
        single = ctx.exp(k)
        if single is not None:
            runs += [(f"`{ctx.config(k)}` {x[0]}", *x[1:]) for x in first_balanced(single.points)]
    if not runs:
        return ""
    hit = sorted(ep for _, ep, _ in runs if ep is not None)
    within = sum(ep <= budget for ep in hit)
    median = f"median {episodes_text(float(np.median(hit)))}" if hit else "none"
    rows = [
        [label, "never" if ep is None else episodes_text(ep), episodes_text(total)]
        for label, ep, total in runs
    ]
    return (
        f"Budget a direction (ours): {episodes_text(float(episodes))} episodes over "
        f"{n_forces} directions are {episodes_text(budget)} a direction, if nothing learned "
        f"for one direction helps another. One {FORCE:g} N s push learned alone (the "
        f"single-push diagnostics below, {len(runs)} runs, one direction a run) was first "
        f"balanced in {len(hit)} of them ({median} episodes), within "
        f"{episodes_text(budget)} episodes in {within}:\n\n"
        + table(["single-push run", "first balanced at episode", "episodes run"], rows)
    )


def episodes_text(x: float) -> str:
    return f"{int(round(x)):,}"
