"""The step sensor's rules on synthetic readings (bodies.sensor), and on the MuJoCo bodies."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from coroboree.errors import ConfigError
from coroboree.robot.bodies.mujoco_body import MujocoBody
from coroboree.robot.bodies.registry import body_params, params_dict
from coroboree.robot.bodies.sensor import StepSensor
from coroboree.robot.control.controller import Controller
from coroboree.robot.genome import decode_controller
from coroboree.robot.sim.episode import StepDetector, run_episode
from tests.conftest import random_genotypes

FAR = 1.0  # m: a foot height well above any clearance


def events_of(readings, sensor: StepSensor, heights=None, uniforms=None) -> list[int]:
    readings = np.asarray(readings, dtype=float)
    heights = np.full(len(readings), FAR) if heights is None else np.asarray(heights, float)
    u = None if uniforms is None else np.asarray(uniforms, float).reshape(-1, 1)
    det = StepDetector(1, sensor, u)
    return [
        int(det.update(readings[t : t + 1], heights[t : t + 1], t)[0]) for t in range(len(readings))
    ]


def test_plain_onsets_without_debounce():
    s = StepSensor(debounce=1)
    assert events_of([0, 1, 1, 0, 1, 0, 0, 1], s) == [0, 1, 0, 0, 1, 0, 0, 1]


def test_a_foot_down_at_the_start_does_not_step():
    assert events_of([1, 1, 0, 1], StepSensor(debounce=1)) == [0, 0, 0, 1]
    assert events_of([1, 1, 0, 0, 1], StepSensor(debounce=2)) == [0, 0, 0, 0, 1]


def test_debounce_ignores_chatter_shorter_than_the_window():
    readings = [0, 0, 1, 1, 0, 1, 1, 1, 0, 0, 0, 1, 0, 1]
    assert events_of(readings, StepSensor(debounce=2)) == [0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0]
    assert events_of(readings, StepSensor(debounce=1)) == [0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 1]


def test_a_contact_force_threshold_ignores_light_touches():
    readings = [0, 0, 3, 0, 0, 20, 20, 0, 0, 8]
    assert events_of(readings, StepSensor(contact_force=5.0)) == [0, 0, 0, 0, 0, 1, 0, 0, 0, 1]
    assert events_of(readings, StepSensor()) == [0, 0, 1, 0, 0, 1, 0, 0, 0, 1]


def test_clearance_keeps_a_hovering_foot_in_stance():
    # the foot bounces off (reading 0) but stays within 5 mm of the floor: one step, not two
    readings = [0, 0, 10, 0, 0, 10, 10, 0, 0, 0, 10]
    heights = [0.05, 0.05, 0.0, 0.003, 0.004, 0.0, 0.0, 0.02, 0.03, 0.02, 0.0]
    assert events_of(readings, StepSensor(clearance=0.005), heights) == [
        0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1
    ]  # fmt: skip
    assert events_of(readings, StepSensor(), heights) == [0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 1]


def test_an_impact_threshold_waits_for_the_impact_within_its_window():
    readings = [0, 0, 10, 40, 40, 0, 0, 10, 10, 10, 0, 0, 50]
    one = events_of(readings, StepSensor(impact_force=30.0))
    two = events_of(readings, StepSensor(impact_force=30.0, impact_window=2))
    assert one == [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1]  # only a hard landing counts
    assert two == [0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 1]  # registered when the impact comes


def test_a_lossy_sensor_keeps_onsets_with_its_probability():
    readings = np.tile([0, 0, 0, 20], 2000)
    u = np.random.default_rng(3).random(len(readings))
    kept = np.array(events_of(readings, StepSensor(keep=0.3), uniforms=u))
    full = np.array(events_of(readings, StepSensor()))
    assert kept.sum() <= full.sum() == 2000 and np.all(kept <= full)
    assert abs(kept.sum() / full.sum() - 0.3) < 0.03
    np.testing.assert_array_equal(kept, full & (u < 0.3))  # deterministic given the numbers
    # with keep_force, hard landings are kept more often than soft ones
    soft = np.array(events_of(np.tile([0, 0, 0, 5], 2000), StepSensor(keep_force=10.0), uniforms=u))
    hard = np.array(
        events_of(np.tile([0, 0, 0, 30], 2000), StepSensor(keep_force=10.0), uniforms=u)
    )
    assert soft.sum() < 0.35 * 2000 < 0.95 * 2000 < hard.sum()


@pytest.mark.parametrize(
    "kw,needle",
    [
        ({"debounce": 0}, "debounce"),
        ({"keep": 0.0}, "keep"),
        ({"sampling": "always"}, "sampling"),
        ({"impact_force": -1.0}, "impact_force"),
        ({"impact_window": 0}, "impact_window"),
    ],
)
def test_bad_sensor_settings_are_rejected(kw, needle):
    with pytest.raises(ValueError, match=needle):
        StepSensor(**kw)


def test_the_sensor_is_a_body_parameter_read_from_configs():
    p = body_params("hex", {"kp": 11, "sensor": {"debounce": 4, "impact_force": 30}})
    assert p.sensor == StepSensor(debounce=4, impact_force=30.0)
    assert body_params("hex", params_dict(p)) == p  # the job key's JSON gives the same body
    with pytest.raises(ConfigError, match=r"bodies.hex.sensor.debonce: unknown key"):
        body_params("hex", {"sensor": {"debonce": 4}})
    with pytest.raises(ConfigError, match=r"bodies.hex.sensor.keep must be in"):
        body_params("hex", {"sensor": {"keep": 2.0}})
    with pytest.raises(ConfigError, match="finite"):
        body_params("quad", {"kp": float("nan")})


def _spec(morph: str):
    cb, f = random_genotypes(morph, 12)
    return decode_controller(morph, cb, f)


SENSORS = [
    StepSensor(),
    StepSensor(debounce=4, contact_force=2.0, impact_force=15.0, impact_window=2),
    StepSensor(clearance=0.006, sampling="substep", keep=0.6, keep_force=20.0),
]


@pytest.mark.parametrize("morph", ["quad", "hex"])
@pytest.mark.parametrize("sensor", SENSORS, ids=["default", "impact", "lossy-substep"])
def test_both_loops_sense_alike(morph, sensor):
    body = MujocoBody(morph, dataclasses.replace(body_params(morph), sensor=sensor))
    ctl = Controller(_spec(morph))
    a = run_episode(ctl, body, 500, seed=3, engine="python")
    b = run_episode(ctl, body, 500, seed=3, engine="compiled")
    np.testing.assert_array_equal(a.events, b.events)
    np.testing.assert_array_equal(a.contacts, b.contacts)
    np.testing.assert_array_equal(a.motor, b.motor)
    again = run_episode(ctl, body, 500, seed=3)
    np.testing.assert_array_equal(again.events, b.events)  # a lossy sensor is seeded


def test_a_stricter_sensor_sees_fewer_steps_of_the_same_gait():
    spec = _spec("hex")
    counts, motors = [], []
    for sensor in (StepSensor(debounce=1), StepSensor(), StepSensor(impact_force=20.0)):
        body = MujocoBody("hex", dataclasses.replace(body_params("hex"), sensor=sensor))
        traj = run_episode(Controller(spec), body, 600, seed=2)
        counts.append(int(traj.events.sum()))
        motors.append(traj.motor)
    assert counts[0] >= counts[1] >= counts[2] and counts[0] > counts[2]
    # a free run's steps feed nothing back: the sensor does not change the gait
    assert all(np.array_equal(motors[0], m) for m in motors[1:])
