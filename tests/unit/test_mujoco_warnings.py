"""MuJoCo's warnings reach the episode that caused them, not MuJoCo's log file (issue 12, item 6)."""

from __future__ import annotations

import dataclasses
import re

import mujoco
import numpy as np
import pytest

from coroboree.method.social import ProtocolParams, StageRun, run_pair
from coroboree.robot.bodies.mujoco_body import MujocoBody, warning_text
from coroboree.robot.bodies.registry import body_params
from coroboree.robot.control.controller import Controller
from coroboree.robot.genome import decode_controller
from coroboree.robot.sim.episode import SimulationError, run_episode, stage_at
from tests.conftest import random_genotypes

QACC = r"MuJoCo warning: Nan, Inf or huge value in QACC at DOF \d+"


def _spec(morph: str, seed: int):
    cb, f = random_genotypes(morph, seed)
    return decode_controller(morph, cb, f)


def _stiff_quad(kp: float) -> MujocoBody:
    return MujocoBody("quad", dataclasses.replace(body_params("quad"), kp=kp))


@pytest.mark.parametrize("engine", ["python", "compiled"])
@pytest.mark.parametrize("kp", [1e9, 3e5])
def test_an_unstable_episode_names_the_warning_robot_stage_and_frame(
    tmp_path, monkeypatch, capfd, engine, kp
):
    monkeypatch.chdir(tmp_path)
    body = _stiff_quad(kp)
    with pytest.raises(SimulationError) as err:
        run_episode(
            Controller(_spec("quad", 14)),
            body,
            400,
            seed=1,
            label="stiff-quad",
            stage="sync",
            engine=engine,
        )
    message = str(err.value)
    assert "\n" not in message
    assert re.fullmatch(QACC + r" \(robot stiff-quad, stage sync, frame \d+\)", message), message
    assert body.warning_counts().get("mjWARN_BADQACC", 0) >= 1
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists(), "MuJoCo wrote its log file"
    out, errs = capfd.readouterr()
    assert "Nan, Inf or huge value" not in out + errs, "MuJoCo printed its warning"


def test_both_loops_give_the_same_message():
    body = _stiff_quad(3e5)
    messages = []
    for engine in ("python", "compiled"):
        with pytest.raises(SimulationError) as err:
            run_episode(Controller(_spec("quad", 14)), body, 400, seed=1, engine=engine)
        messages.append(str(err.value))
    assert messages[0] == messages[1]
    assert re.fullmatch(QACC + r" \(robot robot, frame \d+\)", messages[0]), messages[0]


def test_the_protocol_names_the_stage_that_went_unstable(tmp_path, monkeypatch):
    """run_pair labels each stage: a learner whose free stage is given fails in its sync stage."""
    monkeypatch.chdir(tmp_path)
    spec = _spec("quad", 14)
    params = ProtocolParams(n_frames=400)
    free = run_episode(Controller(spec), MujocoBody("quad"), 400, seed=1, drive=params.drive)
    with pytest.raises(SimulationError, match=QACC + r" \(robot quad_14, stage sync, frame \d+\)$"):
        run_pair(
            Controller(spec),
            _stiff_quad(1e9),
            np.zeros(400),
            1,
            params,
            free=StageRun(free),
            label="quad_14",
        )
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_a_clean_episode_records_no_warnings():
    traj = run_episode(Controller(_spec("hex", 15)), MujocoBody("hex"), 300, seed=2)
    assert traj.mujoco_warnings == {}


def test_stage_names_and_warning_text():
    stages = ((0, "stage 1"), (100, "stage 2"), (200, "stage 3"))
    assert [stage_at(stages, t) for t in (0, 99, 100, 250)] == [
        "stage 1",
        "stage 1",
        "stage 2",
        "stage 3",
    ]
    assert stage_at("free", 7) == "free" and stage_at("", 7) == ""
    assert (
        warning_text(int(mujoco.mjtWarning.mjWARN_BADQACC), 3)
        == "Nan, Inf or huge value in QACC at DOF 3"
    )
