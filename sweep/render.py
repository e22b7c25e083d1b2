"""Pictures of a push-recovery rollout: a stick-figure PNG (like the paper's Figure 6) and a
self-contained HTML animation recorded with Drake's Meshcat. One command:

    python -m sweep.render two_link --force 25 --params lqr --out outputs/
    python -m sweep.render four_link --force-index 3 --params best.npy --out outputs/

``--params`` is ``lqr`` (the saturated LQR at the upright posture, a reference
controller), ``random`` (a uniform plan, seeded by ``--seed``), ``upright`` (the all-0.5
plan with the stiffest gains) or a file (``.npy`` or text) holding one parameter vector in
[0, 1]. The HTML is written from ``Meshcat.StaticHtml()`` after ``StartRecording`` /
``PublishRecording``: it opens in a browser without a server. The rollout is simulated
with the plant's own episode code on a diagram that adds a ``SceneGraph`` and a
``MeshcatVisualizer`` (the models have no collision geometry, so the dynamics and the
result are those of ``plant.evaluate``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import plants
from plants.push_recovery import EpisodeSimulator, episode_cost


def load_params(spec: str, plant, seed: int) -> np.ndarray | None:
    """The parameter vector named by ``--params`` (``None`` for the LQR)."""
    if spec == "lqr":
        return None
    if spec == "random":
        return np.random.default_rng(seed).uniform(size=plant.param_dim)
    if spec == "upright":
        w = np.full(plant.param_dim, 0.5)
        w[-2 * plant.spec.n :] = 1.0
        return w
    path = Path(spec)
    if not path.exists():
        raise ValueError(f"--params must be lqr, random, upright or an existing file, got {spec!r}")
    w = np.load(path) if path.suffix == ".npy" else np.loadtxt(path)
    return np.asarray(w, dtype=float).reshape(-1)


def simulate(plant, context: np.ndarray, params: np.ndarray | None, meshcat):
    """Run the episode on a visualised copy of the plant's diagram; returns the rollout.

    The start state and the controller (the plan, or the LQR for ``params=None``) are the
    plant's own (:meth:`plants.push_recovery.PushRecoveryPlant.controller`).
    """
    sim = EpisodeSimulator(plant.spec, plant.dt, plant.effort_dt, meshcat=meshcat)
    q0, v0 = plant.start_state(context, simulator=sim)
    D, trajectory = plant.controller(context[None], None if params is None else params[None])
    sim.visualizer.StartRecording(False)
    rollout = sim.rollout(q0, v0, D, trajectory)
    sim.visualizer.StopRecording()
    sim.visualizer.PublishRecording()
    return sim, rollout


def stick_points(sim, q: np.ndarray):
    """World (x, z) of every drawn segment and the head centre for posture ``q``; the
    segments and the head are the model file's visuals (``RobotSpec.segments``, ``head``)."""
    plant, ctx = sim.plant, sim.plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    segments = []
    for body, z0, z1 in sim.spec.segments:
        frame = plant.GetBodyByName(body).body_frame()
        p = plant.CalcPointsPositions(
            ctx, frame, np.array([[0, 0], [0, 0], [z0, z1]]), plant.world_frame()
        )
        segments.append(p[[0, 2]])
    head_body, head_z, _ = sim.spec.head
    head = plant.CalcPointsPositions(
        ctx,
        plant.GetBodyByName(head_body).body_frame(),
        np.array([[0], [0], [head_z]]),
        plant.world_frame(),
    )
    return segments, head[[0, 2], 0]


def draw_sticks(ax, sim, name: str, rollout, pushes) -> None:
    """The stick figure every 0.1 s up to the fall (or the first 2 s), and the pushes."""
    import matplotlib.pyplot as plt

    # Stick figures every 0.1 s up to the fall (or the first 2 s), light to dark.
    times = rollout.times
    t_show = min(rollout.fall_time, 2.0)
    picks = [k for k, t in enumerate(times) if t <= t_show + 1e-9][
        :: max(1, int(round(0.1 / sim.time_step)))
    ]
    cmap = plt.get_cmap("viridis_r")
    for i, k in enumerate(picks):
        colour = cmap(i / max(1, len(picks) - 1))
        segments, head = stick_points(sim, rollout.q[:, k])
        for seg in segments:
            ax.plot(seg[0], seg[1], "-o", color=colour, lw=2, ms=3, alpha=0.8)
        ax.add_patch(
            plt.Circle(head, sim.spec.head[2], fill=False, color=colour, lw=1.5, alpha=0.8)
        )
    ax.fill_between([-0.05, 0.21], 0, sim.spec.ankle_height, color="0.4")  # the foot
    ax.axhline(0, color="k", lw=1)
    ax.set_aspect("equal")
    ax.set_xlim(-1.0, 1.4)
    ax.set_ylim(-0.05, 1.9)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title(f"every 0.1 s, t = 0 (light) .. {t_show:.1f} s (dark)", fontsize=9)
    # The pushes: arrows ending at their points of application, 0.02 m per N s.
    plant, ctx = sim.plant, sim.plant.CreateDefaultContext()
    for body, p_BP, F in pushes:
        p = plant.CalcPointsPositions(
            ctx,
            plant.GetBodyByName(body).body_frame(),
            np.reshape(p_BP, (3, 1)),
            plant.world_frame(),
        )
        if abs(F[0]) > 1e-9:
            start = (p[0, 0] - 0.02 * F[0], p[2, 0])
            ax.annotate(
                "",
                xy=(p[0, 0], p[2, 0]),
                xytext=start,
                arrowprops={"arrowstyle": "->", "color": "r"},
            )


def draw(sim, name: str, rollout, pushes, title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, ax_q, ax_u) = plt.subplots(
        1, 3, figsize=(13, 4.5), gridspec_kw={"width_ratios": [1.1, 1, 1]}
    )
    draw_sticks(ax, sim, name, rollout, pushes)
    times = rollout.times

    spec = sim.spec
    for j, joint in enumerate(spec.joints):
        (line,) = ax_q.plot(times, rollout.q[j], label=joint)
        ax_q.axhline(spec.fall_lower[j], color=line.get_color(), ls=":", lw=0.8)
        ax_q.axhline(spec.fall_upper[j], color=line.get_color(), ls=":", lw=0.8)
    ax_q.axvline(rollout.fall_time, color="k", ls="--", lw=0.8)
    ax_q.set_xlabel("t [s]")
    ax_q.set_ylabel("joint angle [rad] (dotted: fall limits)")
    ax_q.legend(fontsize=8)
    u_t = np.arange(rollout.u.shape[1]) * sim.effort_dt
    for j, joint in enumerate(spec.joints):
        ax_u.step(u_t, rollout.u[j], where="post", label=joint)
    ax_u.set_xlabel("t [s]")
    ax_u.set_ylabel(f"torque [N m], sampled every {sim.effort_dt:g} s")
    ax_u.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description="Stick-figure PNG and Meshcat HTML of a rollout")
    parser.add_argument("robot", choices=["two_link", "four_link"])
    parser.add_argument(
        "--force", type=float, nargs="+", help="the context: F (2-link) or 4 values"
    )
    parser.add_argument("--force-index", type=int, default=0, help="4-link: which of the 16 forces")
    parser.add_argument("--params", default="lqr", help="lqr | random | upright | FILE")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("outputs"))
    args = parser.parse_args(argv)

    plant = plants.make(args.robot)
    if args.force is not None:
        context = np.asarray(args.force, dtype=float)
    elif args.robot == "two_link":
        context = np.array([25.0])
    else:
        context = plant.forces[args.force_index]
    if context.shape != (plant.context_dim,):
        parser.error(
            f"--force needs {plant.context_dim} value(s) for {args.robot}, got {context.size}"
        )
    params = load_params(args.params, plant, args.seed)

    from pydrake.geometry import Meshcat
    from pydrake.math import RigidTransform

    meshcat = Meshcat()  # a local server on 127.0.0.1, only to record the animation
    meshcat.Set2dRenderMode(
        RigidTransform([0.2, -3.0, 0.9]), xmin=-1.2, xmax=1.6, ymin=-0.9, ymax=1.0
    )
    sim, rollout = simulate(plant, context, params, meshcat)
    cost = float(episode_cost(rollout.fall_time, rollout.effort))

    args.out.mkdir(parents=True, exist_ok=True)
    tag = "lqr" if params is None else Path(args.params).stem
    force_tag = "_".join(f"{f:.1f}" for f in context)
    png = args.out / f"{args.robot}_F{force_tag}_{tag}.png"
    html = png.with_name(png.name[: -len(".png")] + ".html")
    title = (
        f"{args.robot}, push F = {np.round(context, 2).tolist()} N s, plan: {tag}; "
        f"T = {rollout.fall_time:.2f} s ({rollout.status}), C = {cost:.0f}"
    )
    draw(sim, args.robot, rollout, plant.pushes(context), title, png)
    html.write_text(meshcat.StaticHtml())
    print(title)
    print(f"wrote {png} and {html}")


if __name__ == "__main__":
    main()
