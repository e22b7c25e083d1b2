"""Figure 6 from the store: the learned 4-link strategies for several push directions.

    vip-sweep figure6 --store results [--smoke] [--n 4]

Takes the Figure 5b VIP trial (``--learner`` picks another line) with the highest final
balanced fraction (then the lowest final cost), reads the policy means it learned for the
plant's 16 fixed pushes (its ``curve.json``, see :func:`sweep.trial.final_policy_means`),
and simulates the plan of
``n`` of them: stick-figure panels in one PNG (like the paper's Figure 6) and one Meshcat
HTML animation playing the pushes in turn (``figure6_four_link.html``; each push's start
and end in ``figure6.json``, :mod:`sweep.meshcat_html`), all logged to MLflow as a
``figure6`` run of the Figure 5b experiment (``vip-sweep report`` shows them). A new
``figure6`` run deletes the experiment's earlier ones, which ``vip-sweep slim`` then leaves
out of the committed store. Decision: the pushes drawn are those with the
largest share on the shank, the thigh, the trunk and the arms in turn (the most different
directions), so that different strategies show if there are any. Whether they *are* different
strategies is measured by :func:`swap_plans`: every push's learned plan is also played at
every other push (:mod:`sweep.strategies`), for the drawn trial and for every finished
trial of the same learner. It also counts, for every
finished trial, how many of its nominal pushes (16 on Figure 5b's plant) its final policy balances
(:func:`balanced_at_the_end`), which the report states beside the curve's estimate.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np
import yaml

import plants
from plants.push_recovery import episode_cost
from sweep import tracking
from sweep.meshcat_html import aim_camera, play_in_turn
from sweep.report_data import StoreReader
from sweep.report_torque_scale import set_apart
from sweep.strategies import draw_swap, swap_summary

ROLE = "figure6"
# The 2-D view of the Meshcat page: from the side (looking along +y), centred on the robot's
# middle; z from -0.1 m (below the foot) to 1.9 m (above the head), x from -1.2 m to 1.6 m
# (it falls forward), widened by Meshcat to the browser window's shape.
VIEW_CENTRE = (0.2, 0.0, 0.9)
VIEW_BOUNDS = {"xmin": -1.4, "xmax": 1.4, "ymin": -1.0, "ymax": 1.0}


def finished_with_policy_means(reader: StoreReader, experiment: str):
    """``(run, curve.json)`` of every finished trial whose curve holds its policy means."""
    for run in reader.runs_with_role(experiment, "trial"):
        if run.info.status != "FINISHED":
            continue
        directory = reader.artifact_dir(run)
        if directory is None or not (directory / "curve.json").is_file():
            continue
        result = json.loads((directory / "curve.json").read_text())
        if result.get("policy_means"):
            yield run, result


def pick_trial(reader: StoreReader, experiment: str, learner: str = "vip-i"):
    """``(run, result)`` of the best finished trial of ``learner`` that logged its policy
    means. Decision: VIP's by default, as the paper's Figure 6 shows VIP's strategies; the
    peers of the same experiment log their means too and may have lower costs."""
    best = None
    parents: dict[str, dict] = {}
    for run, result in finished_with_policy_means(reader, experiment):
        parent_id = run.data.tags[tracking.PARENT]
        if parent_id not in parents:
            parents[parent_id] = reader.client.get_run(parent_id).data.params
        params = parents[parent_id]
        if params.get("learner") != learner:
            continue
        other = set_apart(params)
        key = trial_rank(run.data.metrics, len(result["policy_means"]["contexts"]), other)
        if best is None or key < best[0]:
            best = (key, run, result)
    if best is None:
        raise LookupError(f"no finished {learner} trial of {experiment!r} logged its policy means")
    return best[1], best[2]


def trial_rank(metrics: dict, n_pushes: int, other_task: bool = False) -> tuple:
    """Sort key of :func:`pick_trial`, best first: Figure 5b's task before another
    (``other_task``: scaled torque limits or the push hidden from the learner, diagnostics of
    ``four_link_fig5b_start``, :func:`sweep.report_torque_scale.set_apart`; Figure 6 shows
    VIP's ``pi(w | s0)`` on our robot), then the most nominal pushes (Figure 6 shows the
    strategies for several directions, so a line that learned 1 or 4 of them comes after the
    lines of 16), then the highest final success, then the lowest final cost."""
    success, cost = metrics.get("final_success", 0.0), metrics.get("final_cost", np.inf)
    return (bool(other_task), -n_pushes, -success, cost)


def pick_pushes(contexts: np.ndarray, n: int) -> list[int]:
    """Indices of the pushes with the largest share on each body part in turn."""
    share = contexts / np.maximum(contexts.sum(axis=1, keepdims=True), 1e-12)
    picks: list[int] = []
    for j in range(min(n, share.shape[1])):
        for i in np.argsort(-share[:, j]):
            if int(i) not in picks:
                picks.append(int(i))
                break
    for i in range(len(contexts)):
        if len(picks) >= n:
            break
        if i not in picks:
            picks.append(i)
    return picks[:n]


def plant_of_point(params: dict):
    """The plant a sweep point ran on, from its MLflow params (``plant``, ``plant.*``)."""
    options = {
        k[len("plant.") :]: yaml.safe_load(v) for k, v in params.items() if k.startswith("plant.")
    }
    # MLflow logs None as "None", which YAML reads as a string
    options = {k: None if v == "None" else v for k, v in options.items()}
    return plants.make(params["plant"], **options)


def trials_on_their_plants(reader: StoreReader, experiment: str, learner: str | None = None):
    """``(run, label, params, plant, policy_means)`` of every finished trial that logged its
    policy means (of ``learner`` only, if given); one plant built per sweep point."""
    parents: dict[str, tuple] = {}
    for run, result in finished_with_policy_means(reader, experiment):
        parent_id = run.data.tags[tracking.PARENT]
        if parent_id not in parents:
            parent = reader.client.get_run(parent_id)
            params = parent.data.params
            wanted = learner is None or params.get("learner") == learner
            plant = plant_of_point(params) if wanted else None
            parents[parent_id] = (parent.info.run_name, params, plant)
        label, params, plant = parents[parent_id]
        if plant is not None:
            yield run, label, params, plant, result["policy_means"]


def means_array(policy: dict, param_dim: int) -> np.ndarray:
    """A trial's logged policy means as rows, NaN where a mean could not be computed."""
    return np.array(
        [m if m is not None else np.full(param_dim, np.nan) for m in policy["means"]],
        dtype=float,
    )


def balanced_at_the_end(reader: StoreReader, experiment: str) -> dict[str, list[dict]]:
    """Every finished trial's final policy mean simulated at each of its plant's nominal
    pushes (Figure 5b's 16; 4 or 1 on the diagnostics' plants with fewer ``n_forces``).

    The learning curve's balanced fraction is an estimate: each evaluation draws its 16
    situations from the nominal directions with replacement, with their noise. This counts
    exactly: the final policy's mean at each nominal push (no noise; the means a trial
    logs in its ``curve.json``, clipped to [0, 1] as the evaluation does), one simulation
    each. A push whose policy could not be
    computed counts as not balanced. Returns ``{point label: [{trial, run, balanced,
    of, which}, ...]}`` for every point (VIP and the peers alike); ``which`` lists the
    balanced pushes' indices, so the report can say whether a line's trials fail the same
    directions.
    """
    out: dict[str, list[dict]] = {}
    for run, label, _, plant, policy in trials_on_their_plants(reader, experiment):
        contexts = np.asarray(policy["contexts"], dtype=float)
        usable = [i for i, m in enumerate(policy["means"]) if m is not None]
        which: list[int] = []  # the nominal pushes' indices (the plant's order) it balances
        if usable:
            means = np.clip(np.array([policy["means"][i] for i in usable]), 0.0, 1.0)
            success = plant.evaluate(contexts[usable], means).success
            which = [i for i, ok in zip(usable, success, strict=True) if ok]
        out.setdefault(label, []).append(
            {
                "trial": int(run.data.tags.get("vip.trial", -1)),
                "run": run.info.run_id,
                "balanced": len(which),
                "of": len(contexts),
                "which": which,
            }
        )
    for rows in out.values():
        rows.sort(key=lambda r: r["trial"])
    return out


def swap_by_trial(reader: StoreReader, experiment: str, learner: str) -> dict[str, list[dict]]:
    """:func:`swap_summary` for every finished trial of ``learner`` with more than one
    nominal push: ``{point label: [{trial, run, own, ..., balanced, cost}, ...]}``, the
    matrices included (:func:`figure6` keeps the drawn trial's only)."""
    out: dict[str, list[dict]] = {}
    for run, label, params, plant, policy in trials_on_their_plants(reader, experiment, learner):
        if len(policy["contexts"]) < 2:
            continue
        means = means_array(policy, plant.param_dim)
        row = swap_summary(plant, np.asarray(policy["contexts"], dtype=float), means, params)
        out.setdefault(label, []).append(
            {"trial": int(run.data.tags.get("vip.trial", -1)), "run": run.info.run_id, **row}
        )
    for rows in out.values():
        rows.sort(key=lambda r: r["trial"])
    return out


def figure6(reader: StoreReader, experiment: str, n: int = 4, learner: str = "vip-i") -> dict:
    """Simulate, draw and log; returns what was logged (paths are artifact names)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from pydrake.geometry import Meshcat
    from pydrake.math import RigidTransform

    from sweep.render import draw_sticks, simulate

    run, result = pick_trial(reader, experiment, learner)
    parent = reader.client.get_run(run.data.tags[tracking.PARENT])
    plant = plant_of_point(parent.data.params)
    contexts = np.asarray(result["policy_means"]["contexts"], dtype=float)
    usable = [i for i, m in enumerate(result["policy_means"]["means"]) if m is not None]
    if not usable:
        raise LookupError(f"trial {run.info.run_id}: no policy mean could be computed")
    means = means_array(result["policy_means"], plant.param_dim)
    picks = [usable[k] for k in pick_pushes(contexts[usable], n)]
    fig, axes = plt.subplots(1, len(picks), figsize=(3.6 * len(picks), 4.2), squeeze=False)
    summary = {"trial_run": run.info.run_id, "trial": run.data.tags.get("vip.trial")}
    summary["line"] = parent.info.run_name
    summary["balanced_at_end"] = balanced_at_the_end(reader, experiment)
    summary["swap_by_trial"] = swap_by_trial(reader, experiment, learner)
    for row in (r for rows in summary["swap_by_trial"].values() for r in rows):
        matrices = {"balanced": row.pop("balanced"), "cost": row.pop("cost")}
        if row["run"] == run.info.run_id:
            summary["swap"] = {**row, **matrices}
    if "swap" not in summary:  # a trial of a single push: nothing to swap
        summary["swap"] = swap_summary(plant, contexts, means, parent.data.params)
    summary["pushes"] = []
    with tempfile.TemporaryDirectory() as tmp:
        pages = []
        for ax, i in zip(axes[0], picks, strict=True):
            meshcat = Meshcat()  # a local server, only to record the animation
            x, y, z = VIEW_CENTRE
            meshcat.Set2dRenderMode(RigidTransform([x, y - 3.0, z]), **VIEW_BOUNDS)
            sim, rollout = simulate(plant, contexts[i], means[i], meshcat)
            draw_sticks(ax, sim, "four_link", rollout, plant.pushes(contexts[i]))
            cost = float(episode_cost(rollout.fall_time, rollout.effort))
            ax.set_title(
                f"push {i}: F = {np.round(contexts[i], 1).tolist()} N s\n"
                f"{rollout.status} (T = {rollout.fall_time:.2f} s), C = {cost:.0f}",
                fontsize=8,
            )
            pages.append(meshcat.StaticHtml())
            summary["pushes"].append(
                {
                    "index": i,
                    "force": contexts[i].tolist(),
                    "status": rollout.status,
                    "fall_time": rollout.fall_time,
                    "cost": cost,
                }
            )
        html = Path(tmp) / "figure6_four_link.html"
        page, windows = play_in_turn(pages)
        page = aim_camera(page, VIEW_CENTRE)  # StaticHtml leaves the target at the origin
        html.write_text(page)
        for push, (start, end) in zip(summary["pushes"], windows, strict=True):
            push.update(html=html.name, play=[start, end])
        fig.suptitle(
            f"Figure 6: learned 4-link strategies ({summary['line']} trial {summary['trial']} "
            f"of {experiment})",
            fontsize=10,
        )
        fig.tight_layout()
        png = Path(tmp) / "figure6_four_link.png"
        fig.savefig(png, dpi=100)
        plt.close(fig)
        (Path(tmp) / "figure6.json").write_text(json.dumps(summary, indent=1))
        swap_png = Path(tmp) / "figure6_swap.png"
        draw_swap(swap_png, summary["swap"], f"{summary['line']} trial {summary['trial']}")
        new = tracking.log_superseding(
            reader.client,
            experiment,
            ROLE,
            [png, swap_png, Path(tmp) / "figure6.json", html],
            {"vip.source_run": run.info.run_id},
        )
    summary["run"] = new
    return summary
