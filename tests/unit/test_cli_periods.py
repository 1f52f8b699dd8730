"""One free run, one period: ``coro sim`` and ``coro learn`` name the period convention of
what they print, and under a config whose pairs use the authors' convention ``coro sim``
prints that period too (the number ``coro learn`` reports as free_period)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from coroboree.cli.commands.robot import learn_row, sim_summary

from coroboree.method.gaits import period_by
from coroboree.robot.control.params import FRAME_SECONDS


def _trajectory(period_frames: int = 20, n: int = 4000) -> SimpleNamespace:
    t = np.arange(n)
    phases = np.arange(4)[:, None] * np.pi / 2
    motor = np.exp(1j * (2 * np.pi * t[None, :] / period_frames + phases)).T
    return SimpleNamespace(
        motor=np.maximum(motor.real, 0) + 1j * np.maximum(motor.imag, 0), n_frames=n
    )


def test_the_two_conventions_are_one_frame_apart_on_a_clean_rhythm():
    traj = _trajectory()
    assert period_by(traj, "ours") == pytest.approx(20 * FRAME_SECONDS)
    assert period_by(traj, "authors") == pytest.approx(19 * FRAME_SECONDS)


def _result(traj: SimpleNamespace) -> SimpleNamespace:
    summary = SimpleNamespace(
        robot_id="hex_03", seconds=60.0, forward_m=1.0, sideways_m=0.0, speed_m_s=0.02,
        mean_height=1.0, period_s=period_by(traj, "ours"), fundamental_s=0.3, stability=0.9,
        mean_input=2.0, steps_per_period=(1.0,) * 4,
    )  # fmt: skip
    return SimpleNamespace(
        summary=summary, robot=SimpleNamespace(morphology="hex"), trajectory=traj
    )


def test_sim_prints_the_authors_period_where_the_config_reports_it(capsys):
    res = _result(_trajectory())
    sim_summary(res, 0.5, "ours")
    ours = capsys.readouterr().out
    assert "0.300 s, the true lag" in ours and "authors" not in ours
    sim_summary(res, 0.5, "authors")
    both = capsys.readouterr().out
    assert "0.300 s, the true lag" in both and "0.285 s by the authors' convention" in both


def test_learn_names_the_convention_of_its_periods(capsys):
    row = {"status": "learned", "teacher": "quad_01", "learner": "hex_03", "free_period": 0.285}
    learn_row(row, 10.0, "authors")
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if "free_period" in x)
    assert "0.2850" in line and "authors' convention" in line
    learn_row(row, 10.0, "ours")
    assert "the true lag" in capsys.readouterr().out
