"""F1–F4 on synthetic trajectories with known travel."""

from __future__ import annotations

import numpy as np
import pytest

from coroboree.method.objectives import X0, Y0, evaluation_schedule, objectives
from coroboree.robot.sim.episode import Trajectory


def straight(
    xs: np.ndarray, ys: np.ndarray, heading: np.ndarray, height: float = 1.0, tilt: float = 0.0
) -> Trajectory:
    n = len(xs)
    z = np.zeros((n, 4))
    return Trajectory(
        events=z.astype(bool),
        contacts=z.astype(bool),
        motor=z.astype(complex),
        filter_out=z,
        filter_input=np.zeros((n, 2)),
        actions=np.zeros((n, 12)),
        height=np.full(n, height),
        side_tilt=np.full(n, tilt),
        front_tilt=np.zeros(n),
        heading=heading,
        x=xs,
        y=ys,
    )


def test_schedule_stages():
    s = evaluation_schedule("hex", 100)
    assert s.bounds == (0, 100, 200, 300)
    assert s.drive[0] == 1.0 and s.drive[150] == 0.5 and s.drive[299] == pytest.approx(0.995)
    assert s.direction[50] == -1.0 and s.direction[150] == 1.0
    assert s.direction[100] == -1.0 and s.direction[110] == pytest.approx(
        0.0
    )  # 20-frame transition


def test_objectives_of_known_motion():
    n = 300
    # Stage 1: backward 1 m; stage 2: forward 2.5 m with 0.5 m sideways; stage 3: forward 3 m.
    xs = np.concatenate(
        [np.linspace(0, -1, 100), np.linspace(-1, 1.5, 100), np.linspace(1.5, 4.5, 100)]
    )
    ys = np.concatenate([np.zeros(100), np.linspace(0, 0.5, 100), np.full(100, 0.5)])
    traj = straight(xs, ys, np.zeros(n), height=0.8, tilt=0.1)
    bounds = (0, 100, 200, 300)
    f = objectives(traj, bounds, lateral="published")
    y2 = 2.5 * 99 / 99  # stage 2 travel measured between frames 100 and 200
    assert f[0] == pytest.approx(1.0 - 0.0, abs=0.02)
    assert f[1] == pytest.approx(2 * Y0 * y2 - y2**2 - (0.5 / X0) ** 2, abs=0.1)
    assert f[2] == pytest.approx(3.0, abs=0.05)
    assert f[3] == pytest.approx(Y0**2 * 0.8 / 1.1)
    paper = objectives(traj, bounds, lateral="paper")
    assert paper[1] > f[1]  # the paper's x_1 penalty ignores stage 2's sideways drift


def test_travel_is_along_the_heading_at_stage_start():
    n = 300
    h = np.full(n, np.pi / 2)  # facing +y
    traj = straight(np.zeros(n), np.linspace(0, 3, n), h)
    f = objectives(traj, (0, 100, 200, 300), lateral="published")
    assert f[2] == pytest.approx(1.0, abs=0.02)
    with pytest.raises(ValueError, match="lateral"):
        objectives(traj, (0, 100, 200, 300), lateral="x")
