"""MuJoCo bodies: models, determinism, the compiled loop equal to the readable one, robustness."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from coroboree.errors import ConfigError
from coroboree.method.social import Delays, LIFFeedback, ProtocolParams
from coroboree.robot.bodies.mujoco_body import MujocoBody, substeps_per_frame
from coroboree.robot.bodies.registry import body_params
from coroboree.robot.bodies.standin import StandInBody
from coroboree.robot.control.controller import Controller
from coroboree.robot.genome import decode_controller
from coroboree.robot.sim.episode import SimulationError, run_episode
from tests.conftest import random_genotypes

FIELDS = (
    "events",
    "contacts",
    "motor",
    "filter_out",
    "actions",
    "height",
    "x",
    "y",
    "heading",
    "side_tilt",
    "front_tilt",
    "filter_input",
)


def same(a, b) -> bool:
    return all(np.array_equal(getattr(a, f), getattr(b, f)) for f in FIELDS)


def _spec(morph: str, seed: int):
    cb, f = random_genotypes(morph, seed)
    return decode_controller(morph, cb, f)


def stepping_spec(morph: str):
    """The first seeded random robot whose feet step at least 30 times in 300 frames."""
    body = MujocoBody(morph)
    for seed in range(100, 200):
        spec = _spec(morph, seed)
        if run_episode(Controller(spec), body, 300, seed=1).events.sum() >= 30:
            return spec
    raise AssertionError("no stepping random robot found")


@pytest.mark.parametrize("morph,m", [("quad", 4), ("hex", 6)])
def test_model_layout(morph, m):
    body = MujocoBody(morph)
    assert body.n_limbs == m and body.model.nu == 3 * m and body.n_substeps == 3
    assert len(body.touch_adr) == m and body.obs_size == 6 + 2 * m
    assert body.standing_height > 0.05


def test_frame_must_be_a_whole_number_of_steps():
    assert substeps_per_frame(0.005) == 3
    with pytest.raises(ValueError, match="whole number"):
        substeps_per_frame(0.004)


@pytest.mark.parametrize("morph", ["quad", "hex"])
def test_same_seed_same_trajectory_other_seed_other(morph):
    spec = _spec(morph, 11)
    body = MujocoBody(morph)
    a = run_episode(Controller(spec), body, 300, seed=5)
    b = run_episode(Controller(spec), body, 300, seed=5)
    c = run_episode(Controller(spec), body, 300, seed=6)
    assert same(a, b)
    assert not np.array_equal(a.motor, c.motor)


@pytest.mark.parametrize("morph", ["quad", "hex"])
def test_compiled_loop_equals_the_python_loop(morph):
    spec = _spec(morph, 12)
    body, ctl = MujocoBody(morph), Controller(spec)
    z = np.where(np.arange(400) % 17 == 0, 50.0, 0.0)
    for kw in (
        {},
        {"inputs": z},
        {"drive": np.linspace(1.0, 0.5, 400), "direction": -1.0 if morph == "hex" else -0.015},
    ):
        a = run_episode(ctl, body, 400, seed=3, engine="python", **kw)
        b = run_episode(ctl, body, 400, seed=3, engine="compiled", **kw)
        assert same(a, b), kw


@pytest.mark.parametrize("morph", ["quad", "hex"])
@pytest.mark.parametrize("learning", [True, False])
def test_compiled_feedback_equals_the_python_feedback(morph, learning):
    spec = stepping_spec(morph)
    m = spec.layout.n_limbs
    body, ctl = MujocoBody(morph), Controller(spec)
    params = ProtocolParams(n_frames=700, homeostasis="paper")
    delays = Delays(tuple(tuple(range(2, 40, 3)) for _ in range(m)), (0.1,) * m, (1,) * m)
    teacher = 0.5 + 0.5 * np.sin(np.arange(700) / 5.0)  # weak input: random robots keep stepping
    out = []
    for engine in ("python", "compiled"):
        fb = LIFFeedback(
            delays,
            np.full(m, 0.4),
            spec.filter.decay,
            params,
            teacher=teacher if learning else None,
            teacher_mean=None if learning else 12.0,
        )
        traj = run_episode(ctl, body, 700, seed=4, feedback=fb, engine=engine)
        out.append((traj, fb))
    (ta, fa), (tb, fb) = out
    assert same(ta, tb)
    for name in ("S", "zsub", "w", "state"):
        assert np.array_equal(getattr(fa, name), getattr(fb, name)), name
    assert np.array_equal(fa.weights, fb.weights, equal_nan=True)
    assert np.array_equal(fa.threshold, fb.threshold, equal_nan=True)
    assert fa.S.any()


@pytest.mark.parametrize("morph", ["quad", "hex"])
def test_random_controllers_neither_explode_nor_sink(morph):
    body = MujocoBody(morph)
    for seed in range(20, 24):
        traj = run_episode(Controller(_spec(morph, seed)), body, 400, seed=seed)
        assert np.isfinite(traj.x).all() and np.isfinite(traj.motor).all()
        assert traj.height.min() > 0.0
        assert np.abs(traj.x[-1]) < 10 and np.abs(traj.y[-1]) < 10


def test_an_unstable_simulation_raises_with_robot_and_frame():
    params = dataclasses.replace(body_params("quad"), kp=1e9)
    body = MujocoBody("quad", params)
    with pytest.raises(SimulationError, match=r"\(robot stiff-quad, frame \d+\)$"):
        run_episode(Controller(_spec("quad", 14)), body, 400, seed=1, label="stiff-quad")


@pytest.mark.parametrize("kp", [1e9, 3e5])
def test_both_loops_stop_at_the_same_unstable_frame(kp):
    """One instability rule (bodies.kernels.unstable): the compiled loop reports the frame
    where MuJoCo flagged the state, as the readable loop does."""
    body = MujocoBody("quad", dataclasses.replace(body_params("quad"), kp=kp))
    frames = []
    for engine in ("python", "compiled"):
        with pytest.raises(SimulationError) as err:
            run_episode(Controller(_spec("quad", 14)), body, 400, seed=1, engine=engine)
        frames.append(int(str(err.value).split("frame ")[1].rstrip(")")))
        assert body.unstable()
    assert frames[0] == frames[1] < 399
    body.reset()
    assert not body.unstable()  # the warning counters are cleared with the state


def test_body_overrides_are_validated():
    assert body_params("hex", {"kp": 20}).kp == 20.0
    assert body_params("quad", {"torso_size": [0.5, 0.2, 0.1]}).torso_size == (0.5, 0.2, 0.1)
    with pytest.raises(ConfigError, match="bodies.hex.kpp: unknown key"):
        body_params("hex", {"kpp": 20})
    with pytest.raises(ConfigError, match="bodies.quad.torso_size"):
        body_params("quad", {"torso_size": [0.5]})
    with pytest.raises(ConfigError, match="bodies.quad.kp: expected a number"):
        body_params("quad", {"kp": "stiff"})


def test_standin_sensor_rule():
    spec = _spec("hex", 15)
    body = StandInBody(spec)
    ctl = Controller(spec)
    traj = run_episode(ctl, body, 200, seed=2, engine="python")
    u = traj.actions[:, :6] - np.array(spec.layout.limb_sign_leg) * spec.body.leg_zero
    want = np.zeros_like(traj.events)
    want[2:] = (u[:-2] < 0) & (u[1:-1] >= 0)
    np.testing.assert_array_equal(traj.events, want)


def _segment_contacts(body: MujocoBody) -> dict[str, tuple[int, int]]:
    import mujoco

    m = body.model
    return {
        mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g): (
            int(m.geom_contype[g]),
            int(m.geom_conaffinity[g]),
        )
        for g in range(m.ngeom)
    }


@pytest.mark.parametrize("morph", ["quad", "hex"])
def test_collision_feet_keeps_only_feet_and_torso_on_the_floor(morph):
    every = _segment_contacts(MujocoBody(morph, body_params(morph)))
    feet = _segment_contacts(MujocoBody(morph, body_params(morph, {"collision": "feet"})))
    assert every.keys() == feet.keys()
    touching = {n for n, (t, a) in feet.items() if t or a}
    assert touching == {n for n in feet if n.endswith("_foot") or n in ("torso", "floor")}
    assert all(t or a for t, a in every.values())  # "all": every geom can touch the floor
    with pytest.raises(ConfigError, match="bodies.hex.collision: expected one of all, feet"):
        body_params("hex", {"collision": "legs"})


@pytest.mark.parametrize("morph", ["quad", "hex"])
def test_a_torque_limit_caps_every_servo(morph):
    free = MujocoBody(morph, body_params(morph))
    capped = MujocoBody(morph, body_params(morph, {"torque_limit": 0.2}))
    assert not free.model.actuator_forcelimited.any()
    assert capped.model.actuator_forcelimited.all()
    assert np.allclose(capped.model.actuator_forcerange, [-0.2, 0.2])
    torques = {}
    for name, body in (("free", free), ("capped", capped)):
        body.reset()
        peak = 0.0
        for t in range(60):  # full-range targets, swapped every 10 frames
            body.set_targets(np.full(body.model.nu, 0.4 if (t // 10) % 2 else -0.4))
            body.advance()
            peak = max(peak, float(np.abs(body.data.actuator_force).max()))
        torques[name] = peak
    assert torques["capped"] <= 0.2 + 1e-9 < torques["free"]
    with pytest.raises(ConfigError, match=f"bodies.{morph}.torque_limit"):
        body_params(morph, {"torque_limit": -1.0})


def test_a_neutral_new_field_stays_out_of_job_keys():
    from coroboree.robot.bodies.registry import KEY_NEUTRAL, body_from_key, params_dict

    for morph in ("quad", "hex"):
        default = body_params(morph)
        assert default.collision == KEY_NEUTRAL["collision"]
        assert "collision" not in params_dict(default)  # keys from before the field exist
        assert default.torque_limit == KEY_NEUTRAL["torque_limit"]
        assert "torque_limit" not in params_dict(default)
        capped = body_params(morph, {"torque_limit": 1.5})
        assert params_dict(capped)["torque_limit"] == 1.5
        assert body_from_key(morph, params_dict(capped)) == capped
        feet = body_params(morph, {"collision": "feet", "timestep": 0.0075})
        assert params_dict(feet)["collision"] == "feet"
        assert body_from_key(morph, params_dict(feet)) == feet
        assert body_from_key(morph, params_dict(default)) == default
