"""Benchmarks measured within one process (coro bench bodies, pairs): ratios against a
baseline in the same run; and the candidate bodies of ``--physics``. The evolution's
throughput (coro bench evolve, generation) is in :mod:`coroboree.pipeline.bench.evolution`."""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from coroboree.config import ExperimentConfig, RunnerConfig
from coroboree.errors import ConfigError, CoroError
from coroboree.pipeline import plan
from coroboree.pipeline.social.freerun import FreeRuns
from coroboree.robot.morphology import MORPHOLOGY_NAMES
from coroboree.robot.robot import Robot, assemble
from coroboree.robot.sim.compiled import replay_physics
from coroboree.robot.sim.episode import run_episode
from coroboree.store.store import JobSpec, Store


def best_of(fn: Callable[[], object], repeats: int) -> float:
    """The shortest wall time of ``repeats`` calls, s."""
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


@dataclass(frozen=True)
class BodyBench:
    """Frames per second (one process, one core) of one body; ``physics``: "reference" (the
    config's bodies) or "candidate" (with ``--physics`` overrides)."""

    robot_id: str
    morphology: str
    frames: int
    physics_fps: float
    closed_loop_fps: float
    python_loop_fps: float
    physics: str = "reference"
    steps_per_frame: int = 3
    profile: tuple[tuple[str, float], ...] = ()  # MuJoCo's timers: (stage, share of mj_step)

    @property
    def step_us(self) -> float:
        """Microseconds per physics step, from the timed physics replay."""
        return 1e6 / (self.physics_fps * self.steps_per_frame)

    @property
    def ratio(self) -> float:
        """Closed loop / physics alone (1.0: the controller costs nothing)."""
        return self.closed_loop_fps / self.physics_fps

    def to_dict(self) -> dict[str, Any]:
        """``coro bench --json``'s entry: every field (the profile as stage → share), then
        the ratio."""
        return {**vars(self), "ratio": self.ratio, "profile": dict(self.profile)}


def interleaved(fns: dict[str, Callable[[], object]], repeats: int) -> dict[str, float]:
    """Best CPU time of each function (this process), timed in turn ``repeats`` times so
    that drifts in machine speed hit all of them alike, s."""
    best = dict.fromkeys(fns, float("inf"))
    for _ in range(repeats):
        for name, fn in fns.items():
            t = time.process_time()
            fn()
            best[name] = min(best[name], time.process_time() - t)
    return best


#: MuJoCo's timers read by ``mujoco_profile``: our name → mjtTimer member.
MUJOCO_TIMERS = {
    "position": "mjTIMER_POSITION",
    "collision": "mjTIMER_POS_COLLISION",
    "broad phase": "mjTIMER_COL_BROAD",
    "narrow phase": "mjTIMER_COL_NARROW",
    "velocity": "mjTIMER_VELOCITY",
    "actuation": "mjTIMER_ACTUATION",
    "constraint solver": "mjTIMER_CONSTRAINT",
    "advance": "mjTIMER_ADVANCE",
}


def mujoco_profile(ctl: Any, body: Any, frames: int) -> tuple[tuple[str, float], ...]:
    """One closed-loop episode with MuJoCo's timers from zero: the share of ``mj_step``'s time
    of each stage of ``MUJOCO_TIMERS`` (collision is part of position). The timers' own
    clock reads slow the steps they time, so their durations are shares, not speeds."""
    import mujoco

    run_episode(ctl, body, frames, seed=1)  # the episode resets the data, and the timers with it
    timers = body.data.timer
    step = timers[mujoco.mjtTimer.mjTIMER_STEP]
    if step.number == 0 or step.duration <= 0:
        return ()
    return tuple(
        (name, timers[getattr(mujoco.mjtTimer, member)].duration / step.duration)
        for name, member in MUJOCO_TIMERS.items()
    )


def bench_body(
    robot: Robot, body_params: Any, frames: int = 4000, repeats: int = 9, candidate: Any = None
) -> list[BodyBench]:
    """(a) physics replaying recorded targets, (b) the compiled closed loop, (c) the Python
    loop; with ``candidate`` body parameters the same on them too, (a) and (b) of both bodies
    timed in turn (one list: the reference's bench, then the candidate's)."""
    bodies = {"reference": body_params} | ({"candidate": candidate} if candidate else {})
    fns: dict[str, Callable[[], object]] = {}
    loops = {}
    profiles = {}
    steps = {}
    for name, params in bodies.items():
        ctl, body = assemble(robot, params)
        run_episode(ctl, body, 50, seed=1)  # compile and warm up
        actions = run_episode(ctl, body, frames, seed=1).actions.copy()
        replay_physics(body, actions[:50])
        fns[f"{name} physics"] = partial(replay_physics, body, actions)
        fns[f"{name} closed"] = partial(run_episode, ctl, body, frames, seed=1)
        loops[name] = partial(run_episode, ctl, body, frames, seed=1, engine="python")
        profiles[name] = mujoco_profile(ctl, body, frames)
        steps[name] = body.n_substeps
    t = interleaved(fns, repeats)
    return [
        BodyBench(
            robot.robot_id,
            robot.morphology,
            frames,
            frames / t[f"{name} physics"],
            frames / t[f"{name} closed"],
            frames / best_of(loops[name], 1),
            name,
            steps[name],
            profiles[name],
        )
        for name in bodies
    ]


def demo_robot(morphology: str, seed: int = 7) -> Robot:
    """A seeded random robot, for benchmarks when the store has no robots."""
    from coroboree.robot.morphology import get_morphology

    layout = get_morphology(morphology)
    rng = np.random.default_rng(seed)
    return Robot(
        f"random_{morphology}",
        morphology,
        tuple(int(g) for g in rng.integers(1, 11, layout.genotype_length)),
        tuple(int(g) for g in rng.integers(1, 11, layout.filter_genes)),
        "random",
    )


@dataclass(frozen=True)
class PairsBench:
    """Pairs run in one process and the projection to a sweep."""

    pairs: int
    frames: int
    seconds: float
    sweep_pairs: int
    workers: int

    @property
    def frames_per_second(self) -> float:
        return self.frames / self.seconds

    @property
    def projected_sweep_seconds(self) -> float:
        """Wall time of ``sweep_pairs`` pairs on ``workers`` cores at this rate."""
        return self.sweep_pairs * (self.seconds / self.pairs) / self.workers

    def to_dict(self) -> dict[str, Any]:
        """``coro bench pairs --json``: every field, then the rate and the projection."""
        return {
            **vars(self),
            "frames_per_second": self.frames_per_second,
            "projected_sweep_seconds": self.projected_sweep_seconds,
        }


def bench_pairs(store: Store, specs: list[JobSpec], n_frames: int, workers: int) -> PairsBench:
    """Time the pair jobs ``specs`` (three simulated stages each) in this process.

    Their free runs must be done; the first pair is run once more beforehand
    to compile and build models.
    """
    from coroboree.pipeline.social.pairs import simulate_pair

    simulate_pair(specs[0], store)  # warm up: compile, build models
    t = time.perf_counter()
    for spec in specs:
        simulate_pair(spec, store)
    wall = time.perf_counter() - t
    return PairsBench(len(specs), len(specs) * 3 * n_frames, wall, 930, workers)


def bench_bodies(
    cfg: ExperimentConfig,
    store: Store,
    robots: str,
    seconds: float,
    physics: dict[str, dict[str, Any]] | None = None,
) -> list[BodyBench]:
    """``coro bench bodies``: physics alone vs the closed loop, per robot (``robots``: ids,
    comma-separated; default quad_01 and hex_03 of the store, else seeded random robots) over
    ``seconds`` s; with ``physics`` overrides also on the candidate bodies, timed in turn."""
    from coroboree.pipeline.robotsets import find_robot, robots_in_store
    from coroboree.robot.control.params import seconds_to_frames

    if robots:
        chosen = [find_robot(store, r.strip()) for r in robots.split(",")]
    else:
        have = {r.robot_id: r for r in robots_in_store(store)}
        chosen = [
            have.get("quad_01") or demo_robot("quad"),
            have.get("hex_03") or demo_robot("hex"),
        ]
    frames = seconds_to_frames(seconds)
    cand = candidate_config(cfg, physics)
    return [
        b
        for r in chosen
        for b in bench_body(
            r, cfg.body(r.morphology), frames, candidate=cand and cand.body(r.morphology)
        )
    ]


#: The robots ``coro bench pairs`` times by default.
PAIR_ROBOTS = "quad_01,quad_05,hex_03,hex_08"


def one_core(cfg: ExperimentConfig) -> ExperimentConfig:
    """``cfg`` on the sequential runner with one worker (what ``coro bench pairs`` times)."""
    return dataclasses.replace(cfg, runner=RunnerConfig(backend="sequential", workers=1))


def time_pairs(
    cfg: ExperimentConfig, store: Store, teachers: FreeRuns, learners: FreeRuns, n_pairs: int
) -> PairsBench:
    """``coro bench pairs``: the first ``n_pairs`` pair jobs at the config's first Γ among the
    stored free runs (``teachers`` teach ``learners``), timed in this process and projected to
    the 930-pair sweep on the config's workers."""
    planned = plan.pair_specs(one_core(cfg), teachers, cfg.protocol.gammas[0], learners)
    planned = planned[:n_pairs]
    if not planned:
        raise CoroError("no pairs to time")
    return bench_pairs(store, [p.spec for p in planned], cfg.protocol.n_frames, cfg.runner.workers)


# --- candidate bodies (--physics) ----------------------------------------------------------------


def parse_physics(items: list[str]) -> dict[str, dict[str, Any]]:
    """``--physics`` items ``[quad.|hex.]field=value`` → body overrides per morphology (an item
    without a morphology applies to both); values are JSON numbers or bare strings."""
    out: dict[str, dict[str, Any]] = {"quad": {}, "hex": {}}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name.strip() or not text.strip():
            raise CoroError(f"--physics expects field=value, got {item!r}")
        morph, _, field = name.strip().rpartition(".")
        if morph and morph not in out:
            raise CoroError(
                f"--physics {item!r}: unknown morphology {morph!r}; expected quad or hex"
            )
        try:
            value = json.loads(text)
        except json.JSONDecodeError:
            value = text.strip()
        for m in (morph,) if morph else tuple(out):
            out[m][field] = value
    return out


def with_physics(cfg: ExperimentConfig, physics: dict[str, dict[str, Any]]) -> ExperimentConfig:
    """``cfg`` with the body overrides ``physics`` on top of its own (learners' and teachers'),
    checked as a config's ``[bodies]`` would be."""

    def merged(bodies: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
        return {m: {**bodies.get(m, {}), **physics.get(m, {})} for m in MORPHOLOGY_NAMES}

    out = dataclasses.replace(cfg, bodies=merged(cfg.bodies))
    if cfg.teacher_bodies_from:
        out = dataclasses.replace(out, teacher_bodies=merged(cfg.teacher_bodies))
    try:
        out.validate()
    except ConfigError as exc:
        raise CoroError(f"--physics: {exc}") from None
    return out


def candidate_config(
    cfg: ExperimentConfig, physics: dict[str, dict[str, Any]] | None
) -> ExperimentConfig | None:
    """:func:`with_physics` of ``cfg``, or None when ``physics`` sets nothing."""
    return with_physics(cfg, physics) if physics and any(physics.values()) else None
