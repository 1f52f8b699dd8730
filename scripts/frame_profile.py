"""Where a closed-loop frame's time goes beyond the physics, per robot.

Usage (from the repository root; about a minute on one core):

    .venv/bin/python scripts/frame_profile.py --config study-fast --store STORE quad_01 hex_03

STORE holds the robots (``coro import-legacy`` for the study's). Per robot, best of 7 runs of
4,000 frames (60 s), all in µs per frame: the physics alone (its recorded joint targets
replayed), the compiled closed loop, the controller's frame kernel alone (``control.fast.frame``
from the same state, fixed inputs), and the time its exponentials cost when timed alone (the
kernel's 2 × (3m + n) + 3m calls of ``1 / (1 + exp(·))``). The ratio is what ``coro bench``
reports; a closed loop at 0.93 of the physics leaves 0.075 × physics for everything else.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
from numba import njit

from coroboree.config.loading import load_config
from coroboree.pipeline.robotsets import find_robot
from coroboree.robot.control import fast
from coroboree.robot.robot import assemble
from coroboree.robot.sim.compiled import replay_physics
from coroboree.robot.sim.episode import run_episode
from coroboree.store.store import Store

FRAMES = 4000


@njit(cache=True)
def _frames(s, params, n, tilt):
    for _ in range(n):
        fast.frame(
            s.x, s.y, s.fx, s.fy, *params, 0.1, 0.09, tilt, tilt, 0.5, 1.0, 1.0,
            s.actions, s.work, True, s.relu_rec, s.fout_rec,
        )  # fmt: skip


@njit(cache=True)
def _gates(x, reps):
    s = 0.0
    for r in range(reps):
        for i in range(x.shape[0]):
            s += 1.0 / (1.0 + math.exp(x[i] * (1.0 + 1e-9 * r)))
    return s


def best(fn, repeats: int = 7) -> float:
    """The shortest of ``repeats`` calls, s."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def profile(cfg, store: Store, robot_id: str) -> dict[str, float]:
    robot = find_robot(store, robot_id)
    ctl, body = assemble(robot, cfg.body(robot.morphology))
    run_episode(ctl, body, 50, seed=1)
    actions = run_episode(ctl, body, FRAMES, seed=1).actions.copy()
    ctl.reset(1, 0.5, 100)
    params = ctl.p.kernel_args()
    _frames(ctl.state(), params, 10, 0.01)
    m, n = ctl.x.shape[0], ctl.fx.shape[0]
    args = np.random.default_rng(0).normal(0.0, 3.0, 2 * (3 * m + n) + 3 * m)
    _gates(args, 10)
    us = 1e6 / FRAMES
    physics = best(lambda: replay_physics(body, actions)) * us
    closed = best(lambda: run_episode(ctl, body, FRAMES, seed=1)) * us
    kernel = best(lambda: _frames(ctl.state(), params, FRAMES, 0.01)) * us
    exps = best(lambda: _gates(args, FRAMES)) * us
    return {"physics": physics, "closed": closed, "kernel": kernel, "exps": exps}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("robots", nargs="+")
    ap.add_argument("--config", default="study-fast")
    ap.add_argument("--store", type=Path, required=True)
    args = ap.parse_args()
    cfg, store = load_config(args.config), Store(args.store)
    print("robot    physics  closed loop  ratio  beyond physics  frame kernel  its exps (µs)")
    for rid in args.robots:
        p = profile(cfg, store, rid)
        print(
            f"{rid:8} {p['physics']:7.2f}  {p['closed']:11.2f}  {p['physics'] / p['closed']:.3f}"
            f"  {p['closed'] - p['physics']:14.2f}  {p['kernel']:12.2f}  {p['exps']:13.2f}"
        )


if __name__ == "__main__":
    main()
