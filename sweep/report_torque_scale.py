"""Figure 5b-start on a robot with larger torque limits (ours, a diagnostic of the robot).

On our robot the 25 N s recoveries the trajectory oracle finds keep the ankle torque at its
limit most of the time (``docs/FEASIBILITY.md``), and from the stiff start VIP balances at
best 3 of Figure 5b's 16 pushes. The lines named "<a line> torque x<k>"
(``configs/four_link_fig5b_start.yaml``) run a Figure 5b-start line unchanged on a robot
whose torque limits are ``k`` times ours (the plant option ``torque_scale``,
:func:`plants.push_recovery.plant.scaled_torques`). This section sets each beside its line
on our robot: is it the robot's limits that keep VIP from the paper's "almost all"?

Decisions:

- A line is on another robot where its sweep point logged ``plant.torque_scale`` (any value
  but None); its twin is the line named by what comes before " torque x".
- A line with the push hidden from its learner (``budget.hide_context``, logged as the param
  ``hide_context``; :func:`vip.shown_contexts`) learns one plan for all pushes, not
  Figure 5b's ``pi(w | s0)``.
- Both pose another task, so the report's other Figure 5b-start rows, checks and sections
  (the summary's best lines, the 90 % check, the directions beside the oracle, the context
  per push size, Figure 6) count only the lines on our robot with the push shown
  (:func:`set_apart`); the section's own table lists every line on another robot.
- A line with the push hidden (named "<a line> push hidden torque x<k>") is set beside the
  same line with the push shown on the same robot (the name without " push hidden": the
  same training draws), and beside each one-plan CMA-ES line with the same plant options
  and no ramp (the same evaluation pushes; CMA-ES draws 30 pushes a batch, as on our
  robot): does VIP use the push, and does VIP learning one plan match the peer that learns
  one plan? It has no line on our robot.
- A VIP line with the push shown is set beside each such one-plan CMA-ES line too, in a
  table of its own: does VIP's ``pi(w | s0)`` beat one plan for all pushes on that robot?
- Two lines with the push hidden (or two with it shown, the row saying "push shown") whose
  logged params differ in one learner hyperparameter alone (as "sigma2 0.005 ... push
  hidden" and "sigma2 0.002 ... push hidden" differ in ``init_action_var``, VIP-diag's
  fixed exploration) are set side by side, the larger value first (``True`` before
  ``False``), or the line that sets an option beside the one that leaves it unset (as "C_0
  bounded" sets ``c0_growth_max``): what that setting changes in what VIP learns
  (:func:`single_difference`).
- The summary row "5b (robot)" applies the issue's check (>= 90 % of the 16 counted) to the
  VIP lines on the other robot with the push shown; a line with the push hidden is listed
  in the row as such and left out of the check, which is about ``pi(w | s0)``. It is not
  Figure 5b's check: the paper's robot is neither ours nor this one, whose limits are ours
  scaled, not a human's measured.
"""

from __future__ import annotations

import numpy as np
import yaml

import vip
from sweep import report_stats
from sweep.effect import ONE_PLAN_LEARNERS
from sweep.report_lines import Context, context_hidden, line, n_trials, row, table, yes
from sweep.report_robots import TARGET, count_text, counted_fraction, cpu_text, exact_counts

N_DIRECTIONS = 16  # Figure 5b's nominal pushes
MARKER = " torque x"  # how the configs name a line on the robot with scaled limits
VIP = "VIP"  # the prefix of the VIP lines' names in the configs
HIDDEN = " push hidden"  # how the configs name a line with the push hidden from the learner


def torque_scale(point) -> str | None:
    """The ``torque_scale`` a sweep point's plant ran with, as logged; None: our robot (unset,
    or a scale of 1 at every joint)."""
    return logged_torque_scale(point.params)


def logged_torque_scale(params: dict) -> str | None:
    """:func:`torque_scale` from a point's logged MLflow params."""
    value = params.get("plant.torque_scale")
    if _unset(value):
        return None
    read = yaml.safe_load(str(value))
    scales = read if isinstance(read, list) else [read]
    return None if all(v == 1 for v in scales) else str(value)


def set_apart(params: dict) -> bool:
    """Whether a sweep point (its logged params) poses another task than Figure 5b's on our
    robot: another robot's torque limits, or the push hidden from the learner."""
    return logged_torque_scale(params) is not None or context_hidden(params)


def set_apart_labels(exp) -> set[str]:
    """The labels of an experiment's sweep points that :func:`set_apart` sets apart."""
    if exp is None:
        return set()
    return {p.label for p in exp.points if set_apart(p.params)}


def robot_section(ctx: Context) -> str:
    """Each "torque x" line beside its line on our robot, and the summary's row; empty
    before such a line has a finished trial."""
    exp = ctx.exp("5b-start")
    if exp is None:
        return ""
    counts = exact_counts(ctx, "5b-start")
    by_variant = exp.by_variant()
    rows, ours, pairs, vip_counts, lines = [], [], [], [], []
    hidden, shown, settings = [], [], []
    for variant, points in by_variant.items():
        scale = torque_scale(points[0])
        cost = line(variant, points, "cost")
        if scale is None or cost is None:
            continue
        twin = variant.split(MARKER, 1)[0]
        twin_points = by_variant.get(twin)
        twin_cost = None if twin_points is None else line(twin, twin_points, "cost")
        own = counts.get(points[0].label, [])
        theirs = [] if twin_points is None else counts.get(twin_points[0].label, [])
        balanced = line(variant, points, "success")
        rows.append(
            [
                f"`{variant}`",
                f"x{scale}",
                count_text(own) if own else "-",
                count_text(theirs) if theirs else "-",
                "-" if balanced is None else balanced.final_text,
                cost.final_text,
                "-" if twin_cost is None else twin_cost.final_text,
                cost.trials_text,
                cpu_text(points),
            ]
        )
        if twin_cost is not None:
            pairs.append((f"x{scale} against ours", cost, twin_cost))
        is_hidden = context_hidden(points[0].params)
        if variant.startswith(VIP):  # the pairs' names say VIP
            against_other, against_setting = _pairs(variant, points[0], cost, by_variant, scale)
            (hidden if is_hidden else shown).extend(against_other)
            settings += against_setting
        if own and own[0]["of"] != N_DIRECTIONS:
            continue  # a line of fewer directions: the table's, not the summary's
        lines.append(cost)
        mine = "-" if not own else f"{_median(own):g} ({len(own)})"
        base = "-" if not theirs else f"{_median(theirs):g} ({len(theirs)})"
        ours.append(f"{variant}: {mine} (push hidden: one plan)" if is_hidden
                    else f"{variant}: {mine} vs {base}")  # fmt: skip
        if variant.startswith(VIP) and own and not is_hidden:
            vip_counts.append((variant, own))
    if not rows:
        return ""
    hits = [
        f"{v} ({_median(c):g} of 16, {n_trials(len(c))})"
        for v, c in vip_counts
        if counted_fraction(c) >= TARGET
    ]
    check = "-"
    if vip_counts:
        check = f">= 90 % of the 16 (counted), VIP: {yes(bool(hits))}"
        check += (": " + "; ".join(hits)) if hits else ""
    if ours:
        row(ctx, "5b (robot)", "(not in the paper: our robot with larger torque limits)",
            "counted of 16 (trials), on the stronger robot vs ours: " + "; ".join(ours),
            check, lines)  # fmt: skip
    header = ["line", "torque limits", "counted", "its line on our robot: counted"]
    header += ["balanced at the end", "final cost", "its line on our robot: final cost"]
    header += ["trials", "CPU/trial"]
    text = (
        "## Figure 5b-start on a robot with larger torque limits (ours, "
        f"`{ctx.config('5b-start')}`)\n\n"
        "Ours, a diagnostic of the robot, not of VIP: each line is a Figure 5b-start line "
        "unchanged but for the plant option `torque_scale` (every joint's torque limits "
        "times the factor; at the ankle, where the limit is the centre of pressure's range "
        "on the foot, a longer foot). On the x1.25 robot the saturated LQR holds 5 of the 16 "
        "nominal 25 N s pushes (on ours 1) and the stiff start plan none (ours: none), so "
        "most pushes still need a strategy (`tests/test_four_link.py`). Counted: the final "
        "policy mean at each of the 16 nominal pushes (`vip-sweep figure6 --figure "
        '5b-start`), median [min, max] over trials, of 16, or of 1 for a "1 direction" line '
        '(the summary\'s row has the lines of 16 only). A "push hidden" line is VIP shown '
        "zeros for the push (`budget.hide_context`): one plan for all 16 pushes, learned by "
        "VIP; it has no line on our robot and is set beside the same line with the push "
        "shown and beside one-plan CMA-ES on its robot (the second test below). The "
        "report's other Figure 5b-start rows and sections count only the lines on our "
        "robot.\n\n" + table(header, rows)
    )
    tests = (
        (pairs, "stronger robot", "our robot", "; each line's costs are at its own evaluation "
         "pushes, the same pushes on both robots"),
        (hidden, "push hidden", "the other line", "; the same robot and evaluation pushes on "
         "both sides, and against the shown line the same training draws"),
        (shown, "VIP, push shown", "one-plan CMA-ES", "; the same robot and evaluation "
         "pushes on both sides; VIP learns pi(w | s0), CMA-ES one plan for all pushes"),
        (settings, "the first line", "the second line", "; both lines have the push hidden "
         '(or, where the row says "push shown", both shown) and differ in the one setting '
         "the row names, the first line's value first; the same robot, evaluation pushes "
         "and training draws on both sides"),
    )  # fmt: skip
    for found, first, second, note in tests:
        if found:
            text += "\n\n" + report_stats.how_sure_text(
                found, note=note, first=first, second=second
            )
    return text


def _pairs(variant: str, point, cost, by_variant: dict, scale: str) -> tuple:
    """A VIP line's how-sure pairs on its robot: ``(against other lines, against a setting)``.

    The first: with the push hidden, against the same line with it shown; and against each
    one-plan CMA-ES line with the same plant options and no ramp (where they have trials).
    The second, apart: against each line with the push hidden, or shown, as this one's, that
    differs from it in one learner setting (both sides hidden, or both shown, so the first
    table's "push hidden" side would mislead)."""
    is_hidden = context_hidden(point.params)
    shown = variant.replace(HIDDEN, "", 1)
    others = [("hidden against shown", shown)] if is_hidden and shown != variant else []
    setting_others = []
    plant = _plant_params(point.params)
    versus = "VIP one plan" if is_hidden else "contextual VIP"  # no "|": a table cell
    for other, points in by_variant.items():
        params = points[0].params
        if (
            points[0].learner in ONE_PLAN_LEARNERS
            and _plant_params(params) == plant
            and params.get("ramp_from") is None
        ):
            others.append((f"{versus} against CMA-ES one plan", other))
    suffix = "" if is_hidden else ", push shown"
    for other, points in by_variant.items():
        key = single_difference(point.params, points[0].params)
        if key in vip.learner_parameters(point.learner):  # so both hidden or both shown
            mine, theirs = point.params.get(key), points[0].params.get(key)
            if _unset(theirs) and not _unset(mine):  # an option set against its default
                setting_others.append((f"{key} {mine} against unset{suffix}", other))
            elif not _unset(mine) and not _unset(theirs) and _larger(mine, theirs):
                setting_others.append((f"{key} {mine} against {theirs}{suffix}", other))
    return (
        _with_costs(others, cost, by_variant, scale),
        _with_costs(setting_others, cost, by_variant, scale),
    )


def _with_costs(named: list, cost, by_variant: dict, scale: str) -> list:
    """``(name, other line)`` pairs as how-sure pairs ``(name (x scale), cost, its cost)``,
    leaving out other lines without finished trials."""
    out = []
    for name, other in named:
        points = by_variant.get(other)
        other_cost = None if points is None else line(other, points, "cost")
        if other_cost is not None:
            out.append((f"{name} (x{scale})", cost, other_cost))
    return out


# logged params that name or run a point rather than set what it learns
NOT_SETTINGS = {"label", "variant", "trials", "actors"}


def single_difference(params: dict, other: dict) -> str | None:
    """The one setting two points' logged params differ in, if they differ in exactly one
    (the names, the trial count, the worker layout and ``vip.*`` bookkeeping aside)."""
    keys = {k for k in params.keys() | other.keys() if k not in NOT_SETTINGS}
    differ = [k for k in keys if not k.startswith("vip.") and params.get(k) != other.get(k)]
    return differ[0] if len(differ) == 1 else None


def _unset(value) -> bool:
    """Whether a logged param is unset (absent: declared after the point ran, or None)."""
    return value in (None, "None")


def _larger(a, b) -> bool:
    """Whether logged value ``a`` is above ``b`` (as numbers where both read as numbers)."""
    try:
        return float(a) > float(b)
    except (TypeError, ValueError):
        return str(a) > str(b)


def _plant_params(params: dict) -> dict:
    """The plant and its options, as a point logged them."""
    return {k: v for k, v in params.items() if k == "plant" or k.startswith("plant.")}


def _median(rows: list[dict]) -> float:
    """The median over a line's trials of the pushes counted balanced."""
    return float(np.median([r["balanced"] for r in rows]))
