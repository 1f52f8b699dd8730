"""The figure of one free run (``coro sim --plot``): joint targets, foot contacts and tilt."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from coroboree.robot.control.params import FRAME_SECONDS
from coroboree.robot.robot import Robot
from coroboree.robot.sim.episode import Trajectory


def plot_run(robot: Robot, traj: Trajectory, path: Path, window_s: float = 5.0) -> None:
    """Joint targets, foot-contact raster and tilt over the last ``window_s`` seconds, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from coroboree.robot.morphology import get_morphology

    layout = get_morphology(robot.morphology)
    m = layout.n_limbs
    names = [layout.limb_names[i] for i in layout.body_order]
    first = max(0, traj.n_frames - int(round(window_s / FRAME_SECONDS)))
    sl = slice(first, traj.n_frames)
    t = np.arange(first, traj.n_frames) * FRAME_SECONDS
    fig, axes = plt.subplots(4, 1, figsize=(10, 9), sharex=True, height_ratios=[2, 2, 1.5, 1.5])
    labels = (
        ("upper leg", "knee") if robot.morphology == "quad" else ("femur (leg)", "tibia (knee)")
    )
    for ax, j, label in zip(axes[:2], (0, 1), labels, strict=True):
        for i in range(m):
            ax.plot(t, traj.actions[sl, j * m + i], lw=1.0, label=names[i])
        ax.set_ylabel(f"{label} target (rad)")
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))  # beside, not over
    ax = axes[2]
    for i in range(m):
        on = traj.contacts[sl, i]
        ax.fill_between(t, i - 0.4, i + 0.4, where=on, step="post", color="0.3", lw=0)
        ev = np.flatnonzero(traj.events[sl, i])
        ax.plot(t[ev], np.full(len(ev), i), "|", color="tab:red", ms=7)
    ax.set_yticks(range(m), names)
    ax.set_ylabel("foot contact\n(red: step)")
    ax = axes[3]
    ax.plot(t, traj.side_tilt[sl], lw=1.0, label="side tilt")
    ax.plot(t, traj.front_tilt[sl], lw=1.0, label="front tilt")
    ax.set_ylabel("tilt (rad)")
    ax.set_xlabel("time (s)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.suptitle(
        f"{robot.robot_id} ({robot.morphology}): free run, last {t[-1] - t[0] + FRAME_SECONDS:.1f} s"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
