"""Experiment configs: TOML files loaded into frozen dataclasses, validated once.

Every section and key is a field below; an unknown key, a value of the wrong
type or out of range is a ConfigError naming the key (``protocol.gammas``),
raised before anything runs. ``configs/quick.toml`` and ``configs/paper.toml``
are the two shipped experiments.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from coroboree.errors import ConfigError
from coroboree.robot.control.params import seconds_to_frames

BACKENDS = ("loky", "threading", "sequential", "dask", "ray")
ROBOT_SOURCES = ("evolved", "legacy", "study")
TEACHER_SIGNALS = ("as-recorded", "thinned")


def _check(cond: bool, key: str, message: str) -> None:
    if not cond:
        raise ConfigError(f"{key}: {message}")


@dataclass(frozen=True)
class RunnerConfig:
    """How jobs are run: joblib backend, worker processes, Dask scheduler address."""

    backend: str = "loky"
    workers: int = 2
    scheduler: str = ""

    def validate(self, key: str) -> None:
        _check(
            self.backend in BACKENDS,
            f"{key}.backend",
            f"unknown backend {self.backend!r}; expected one of {BACKENDS}",
        )
        _check(self.workers >= 1, f"{key}.workers", "must be at least 1")


@dataclass(frozen=True)
class RobotsConfig:
    """Which robots learn from each other: "evolved" (this config's evolution), "legacy" (the
    study's 36) or "study" (the study's 31: the 36 less the study's own foot-draggers)."""

    source: str = "evolved"
    legacy_path: str = "../shared/legacy"

    def validate(self, key: str) -> None:
        _check(
            self.source in ROBOT_SOURCES,
            f"{key}.source",
            f"expected one of {ROBOT_SOURCES}, got {self.source!r}",
        )


@dataclass(frozen=True)
class ProtocolConfig:
    """The learning protocol (METHOD §6); seconds per stage, Γ values in 1/s."""

    seconds: float = 60.0
    gammas: tuple[float, ...] = (10.0,)
    homeostasis: str = "paper"
    d_window: str = "paper"
    drive: float = 0.5
    stage_seeds: str = "learner"
    period: str = "ours"
    teacher_signal: str = "as-recorded"

    def validate(self, key: str) -> None:
        _check(
            self.seconds >= 10.0,
            f"{key}.seconds",
            "must be at least 10 s (the protocol needs > 300 frames)",
        )
        _check(len(self.gammas) > 0, f"{key}.gammas", "must list at least one value")
        for g in self.gammas:
            _check(g > 0, f"{key}.gammas", f"Γ must be positive, got {g}")
        _check(
            self.homeostasis in ("paper", "published"),
            f"{key}.homeostasis",
            "expected 'paper' or 'published'",
        )
        _check(
            self.d_window in ("paper", "published"),
            f"{key}.d_window",
            "expected 'paper' or 'published'",
        )
        _check(0 < self.drive <= 2, f"{key}.drive", "must be in (0, 2]")
        _check(
            self.stage_seeds in ("learner", "pair"),
            f"{key}.stage_seeds",
            "expected 'learner' or 'pair'",
        )
        _check(self.period in ("ours", "authors"), f"{key}.period", "expected 'ours' or 'authors'")
        _check(
            self.teacher_signal in TEACHER_SIGNALS,
            f"{key}.teacher_signal",
            f"expected one of {TEACHER_SIGNALS}",
        )

    @property
    def n_frames(self) -> int:
        return seconds_to_frames(self.seconds)


@dataclass(frozen=True)
class EvolutionConfig:
    """Locomotion evolution with NSGA-III (METHOD §4).

    lateral: "paper" penalises stage 1's sideways motion in F1–F3 as Eqs. 1–3
    print it; "published" each stage's own, as the authors' code does.
    """

    runs: int = 5
    population: int = 168
    generations: int = 200
    partitions: int = 8
    evaluations: int = 3
    final_evaluations: int = 15
    crossover_prob: float = 0.7
    mutation_gene_prob: float = 0.05
    stage_seconds: float = 10.0
    ramp_frames: int = 20
    lateral: str = "paper"

    def validate(self, key: str) -> None:
        from math import comb

        _check(
            self.lateral in ("paper", "published"),
            f"{key}.lateral",
            "expected 'paper' or 'published'",
        )
        _check(self.runs >= 1, f"{key}.runs", "must be at least 1")
        _check(self.generations >= 1, f"{key}.generations", "must be at least 1")
        _check(self.partitions >= 1, f"{key}.partitions", "must be at least 1")
        n_dirs = comb(self.partitions + 3, 3)
        _check(
            self.population >= n_dirs,
            f"{key}.population",
            f"{self.population} is smaller than the {n_dirs} reference directions of {self.partitions} partitions",
        )
        _check(self.evaluations >= 1, f"{key}.evaluations", "must be at least 1")
        _check(self.final_evaluations >= 1, f"{key}.final_evaluations", "must be at least 1")
        _check(0 <= self.crossover_prob <= 1, f"{key}.crossover_prob", "must be in [0, 1]")
        _check(0 <= self.mutation_gene_prob <= 1, f"{key}.mutation_gene_prob", "must be in [0, 1]")
        _check(self.stage_seconds > 0, f"{key}.stage_seconds", "must be positive")


@dataclass(frozen=True)
class FilterEvolutionConfig:
    """Filter evolution for entrainment (METHOD §5)."""

    population: int = 92
    generations: int = 150
    partitions: int = 12
    crossover_prob: float = 1.0
    mutation_prob: float = 1.0
    mutation_gene_prob: float = 0.05
    jitter_from: int = 50
    jitter: float = 0.02
    ratios: tuple[float, ...] = (0.618, 1.0, 1.618)
    seconds: float = 30.0

    def validate(self, key: str) -> None:
        from math import comb

        k = len(self.ratios)
        _check(k >= 1, f"{key}.ratios", "must list at least one ratio")
        _check(self.generations >= 1, f"{key}.generations", "must be at least 1")
        n_dirs = comb(self.partitions + k - 1, k - 1)
        _check(
            self.population >= n_dirs,
            f"{key}.population",
            f"{self.population} is smaller than the {n_dirs} reference directions of {self.partitions} partitions",
        )
        _check(0 <= self.jitter < 1, f"{key}.jitter", "must be in [0, 1)")
        _check(self.seconds > 0, f"{key}.seconds", "must be positive")


@dataclass(frozen=True)
class CalibrationConfig:
    """Fitting the bodies and step sensors to the study's free-run data (``coro calibrate``).

    order, rounds: the morphologies calibrated in turn, ``rounds`` times (each
    holds the other's latest body fixed); population, generations, sigma:
    CMA-ES offspring per generation, generations, initial step in units of
    each parameter's range; seconds, evaluations: free-run length and seeds per
    robot; weights: loss-term weights over ``calibration.DEFAULT_WEIGHTS``;
    quad, hex: the search space of each, parameter → [low, high]
    (``"sensor.impact_force"`` for the step sensor, ``"solref.0"`` for a
    tuple's element; [x, x] fixes a value); the search starts from the
    default body (clipped into the space), never from the config's ``[bodies]``.
    """

    order: tuple[str, ...] = ("quad", "hex")
    rounds: int = 1
    population: int = 10
    generations: int = 20
    sigma: float = 0.25
    seconds: float = 60.0
    evaluations: int = 1
    weights: dict[str, Any] = field(default_factory=dict)
    quad: dict[str, Any] = field(default_factory=dict)
    hex: dict[str, Any] = field(default_factory=dict)

    def validate(self, key: str) -> None:
        from coroboree.method.calibration import TERMS

        _check(
            len(self.order) > 0 and all(m in ("quad", "hex") for m in self.order),
            f"{key}.order",
            "expected a list of 'quad' and 'hex'",
        )
        _check(self.rounds >= 1, f"{key}.rounds", "must be at least 1")
        _check(self.population >= 2, f"{key}.population", "must be at least 2")
        _check(self.generations >= 1, f"{key}.generations", "must be at least 1")
        _check(0 < self.sigma <= 1, f"{key}.sigma", "must be in (0, 1]")
        _check(self.seconds >= 10.0, f"{key}.seconds", "must be at least 10 s")
        _check(self.evaluations >= 1, f"{key}.evaluations", "must be at least 1")
        for name, w in self.weights.items():
            _check(name in TERMS, f"{key}.weights.{name}", f"unknown term; expected one of {TERMS}")
            _check(
                isinstance(w, int | float)
                and not isinstance(w, bool)
                and math.isfinite(w)
                and w >= 0,
                f"{key}.weights.{name}",
                "must be a non-negative number",
            )
        for morph in ("quad", "hex"):
            self.space(morph, f"{key}.{morph}")

    def space(self, morphology: str, key: str = "") -> dict[str, tuple[float, float]]:
        """The search space of ``morphology``: parameter → (low, high), checked."""
        from coroboree.robot.bodies.registry import space_parameter

        out = {}
        for name, rng in sorted(getattr(self, morphology).items()):
            where = f"{key or 'calibration.' + morphology}.{name}"
            _check(
                isinstance(rng, list | tuple)
                and len(rng) == 2
                and all(isinstance(v, int | float) and not isinstance(v, bool) for v in rng)
                and all(math.isfinite(v) for v in rng)
                and rng[0] <= rng[1],
                where,
                "expected [low, high] with low <= high (equal: the value is fixed)",
            )
            try:
                space_parameter(morphology, name, rng[0])
                space_parameter(morphology, name, rng[1])
            except ConfigError as exc:
                raise ConfigError(f"{where}: {exc}") from None
            out[name] = (float(rng[0]), float(rng[1]))
        return out


TOPOLOGIES = ("ring", "random", "full")
MORPHOLOGY_FILTERS = ("", "quad", "hex")


@dataclass(frozen=True)
class ChainConfig:
    """Transmission chains (``coro chain``): ``chains`` chains of ``length`` links at Γ
    ``gamma``; link 1 learns from ``seed_teacher``'s free run (empty: one drawn per chain from
    the robots that step), link k from link k−1's learned gait; each chain's learners are drawn
    without replacement (seeded by ``seed`` and the chain's index), only of ``morphology``
    when it is set ("quad" or "hex")."""

    chains: int = 100
    length: int = 6
    gamma: float = 10.0
    seed_teacher: str = ""
    morphology: str = ""
    seed: int = 1

    def validate(self, key: str) -> None:
        _check(self.chains >= 1, f"{key}.chains", "must be at least 1")
        _check(self.length >= 1, f"{key}.length", "must be at least 1")
        _check(self.gamma > 0, f"{key}.gamma", "Γ must be positive")
        _check(self.morphology in MORPHOLOGY_FILTERS, f"{key}.morphology", "expected quad or hex")
        _check(self.seed >= 0, f"{key}.seed", "must be at least 0")


@dataclass(frozen=True)
class SocietyConfig:
    """An open population (``coro society``): ``size`` robots (the first of the robot set that
    step; 0: all of them) over ``rounds`` rounds at Γ ``gamma``; each round every robot learns
    from one neighbour (``topology``: ring — its two neighbours on a ring in robot order;
    random — ``degree`` neighbours drawn once; full — every other robot), chosen by a seeded
    rule, and adopts the learned gait when it succeeds. ``period_tolerance``: the relative
    gap that separates two period clusters in the diversity measure."""

    size: int = 0
    rounds: int = 10
    topology: str = "random"
    degree: int = 4
    gamma: float = 10.0
    seed: int = 1
    period_tolerance: float = 0.05

    def validate(self, key: str) -> None:
        _check(self.size == 0 or self.size >= 2, f"{key}.size", "must be 0 (all) or at least 2")
        _check(self.rounds >= 1, f"{key}.rounds", "must be at least 1")
        _check(self.topology in TOPOLOGIES, f"{key}.topology", f"expected one of {TOPOLOGIES}")
        _check(self.degree >= 1, f"{key}.degree", "must be at least 1")
        _check(self.gamma > 0, f"{key}.gamma", "Γ must be positive")
        _check(self.seed >= 0, f"{key}.seed", "must be at least 0")
        _check(0 < self.period_tolerance < 1, f"{key}.period_tolerance", "must be in (0, 1)")


@dataclass(frozen=True)
class ExperimentConfig:
    """One experiment: what runs, at what scale, where its results go."""

    name: str = "experiment"
    seed: int = 1
    store: str = ""
    robots: RobotsConfig = field(default_factory=RobotsConfig)
    protocol: ProtocolConfig = field(default_factory=ProtocolConfig)
    evolution: EvolutionConfig = field(default_factory=EvolutionConfig)
    filter_evolution: FilterEvolutionConfig = field(default_factory=FilterEvolutionConfig)
    bodies: dict[str, dict[str, Any]] = field(default_factory=dict)
    bodies_from: str = ""
    teacher_bodies_from: str = ""
    teacher_bodies: dict[str, dict[str, Any]] = field(default_factory=dict)
    calibration: CalibrationConfig = field(default_factory=CalibrationConfig)
    chain: ChainConfig = field(default_factory=ChainConfig)
    society: SocietyConfig = field(default_factory=SocietyConfig)
    runner: RunnerConfig = field(default_factory=RunnerConfig)

    def validate(self, key: str = "") -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if hasattr(value, "validate"):
                value.validate(f.name)
        for morph in self.bodies:
            _check(
                morph in ("quad", "hex"),
                f"bodies.{morph}",
                "expected a section [bodies.quad] or [bodies.hex]",
            )
            self.body(morph)  # unknown keys and bad values fail here, before anything runs
        for morph in self.teacher_bodies:
            _check(morph in ("quad", "hex"), f"teacher_bodies.{morph}", "expected quad or hex")
            self.teacher_body(morph)

    def body(self, morphology: str) -> Any:
        """The body parameters of ``morphology`` with this config's ``[bodies]`` overrides."""
        from coroboree.robot.bodies.registry import body_params

        return body_params(morphology, self.bodies.get(morphology))

    def teacher_body(self, morphology: str) -> Any:
        """The body a teacher of ``morphology`` runs its free run on: the config's body, unless
        ``teacher_bodies_from`` names another config's bodies (or "default")."""
        from coroboree.robot.bodies.registry import body_params

        if not self.teacher_bodies_from:
            return self.body(morphology)
        return body_params(morphology, self.teacher_bodies.get(morphology))


def _type_name(tp: Any) -> str:
    return {int: "an integer", float: "a number", str: "a string", bool: "true or false"}.get(
        tp, str(tp)
    )


def _coerce(value: Any, tp: Any, key: str) -> Any:
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise ConfigError(f"{key}: expected a table [{key}]")
        return _build(tp, value, key)
    if origin is tuple:
        (inner, _ellipsis) = typing.get_args(tp)
        if not isinstance(value, list):
            raise ConfigError(f"{key}: expected a list")
        return tuple(_coerce(v, inner, f"{key}[{i}]") for i, v in enumerate(value))
    if origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{key}: expected a table")
        return {k: dict(v) if isinstance(v, dict) else v for k, v in value.items()}
    if origin in (typing.Union, types.UnionType):
        raise AssertionError("configs use no optional fields")
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{key}: expected {_type_name(tp)}, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{key}: expected {_type_name(tp)}, got {value!r}")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{key}: expected {_type_name(tp)}, got {value!r}")
        if not math.isfinite(value):
            raise ConfigError(f"{key}: expected a finite number, got {value!r}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{key}: expected {_type_name(tp)}, got {value!r}")
        return value
    raise AssertionError(f"unsupported config type {tp}")


def _build(cls: type, data: dict[str, Any], prefix: str) -> Any:
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    kwargs = {}
    for k, v in data.items():
        key = f"{prefix}.{k}" if prefix else k
        if k not in names:
            raise ConfigError(f"{key}: unknown key")
        kwargs[k] = _coerce(v, hints[k], key)
    return cls(**kwargs)


def config_from_dict(data: dict[str, Any], source: str = "config") -> ExperimentConfig:
    """Build and validate a config from parsed TOML."""
    cfg = _build(ExperimentConfig, data, "")
    cfg.validate()
    return cfg


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``over`` on top of ``base``: tables merge key by key, other values replace."""
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _read_toml(
    path: Path, seen: tuple[Path, ...] = (), bodies_optional: bool = False
) -> dict[str, Any]:
    """A TOML file as a dict, with ``extends = "other.toml"`` (relative to this file) merged
    under it and ``teacher_bodies_from`` resolved into a ``teacher_bodies`` table."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(f"{path}: config file not found") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: malformed TOML ({exc})") from None
    if "bodies_from" in data and "bodies" in data:
        raise ConfigError(f"{path}: give either bodies_from or a [bodies] table, not both")
    own_bodies_from = data.get("bodies_from")
    if path.resolve() in seen:
        raise ConfigError(f"{path}: extends itself (through {' -> '.join(map(str, seen))})")
    seen = (*seen, path.resolve())
    base = data.pop("extends", None)
    if base is not None:
        if not isinstance(base, str):
            raise ConfigError(f"{path}: extends: expected a file name")
        data = _merge(_read_toml(path.parent / base, seen, bodies_optional), data)
    if isinstance(own_bodies_from, str) and own_bodies_from:
        source_path = path.parent / own_bodies_from
        if own_bodies_from == "default" or (bodies_optional and not source_path.exists()):
            data["bodies"] = {}
        else:
            data["bodies"] = _read_toml(source_path, seen).get("bodies", {})
    source = data.get("teacher_bodies_from")
    if isinstance(source, str) and source and "teacher_bodies" not in data:
        source_path = path.parent / source
        if source == "default" or (bodies_optional and not source_path.exists()):
            data["teacher_bodies"] = {}
        else:
            data["teacher_bodies"] = _read_toml(source_path, seen).get("bodies", {})
    return data


PACKAGED_CONFIGS = "coroboree.configs"  # the repository's configs/ folder, shipped in the package


def packaged_configs() -> dict[str, Path]:
    """The configs shipped with the package, by name (file stem) → path."""
    from importlib.resources import files

    try:
        folder = files(PACKAGED_CONFIGS)
    except ModuleNotFoundError:
        return {}
    return {
        Path(str(f)).stem: Path(str(f))
        for f in folder.iterdir()
        if str(f).endswith(".toml") and f.is_file()
    }


def resolve_config(arg: str | Path) -> Path:
    """A config argument as a file: an existing path, else a built-in config by name (``quick``,
    ``study.toml``), or ``configs/NAME.toml`` from outside the repository (the packaged copy)."""
    path = Path(arg)
    if path.exists():
        return path
    name = path.stem if path.suffix == ".toml" else path.name
    builtin = packaged_configs()
    if (path.parent in (Path("."), Path("configs"))) and name in builtin:
        return builtin[name]
    names = ", ".join(sorted(builtin)) or "none installed"
    raise ConfigError(f"{arg}: config file not found (give a path, or a built-in config: {names})")


def load_config(path: str | Path, bodies_optional: bool = False) -> ExperimentConfig:
    """Read, parse and validate a TOML experiment file (a path or a built-in config's name, see
    :func:`resolve_config`); errors name the file and key.

    ``extends = "base.toml"`` (relative to the file) starts from another
    config; ``bodies_from = "other.toml"`` (or "default") takes the bodies of
    another config (e.g. ``calibrated.toml``) instead of a ``[bodies]`` table;
    ``teacher_bodies_from = "other.toml"`` (or "default") lets the teachers'
    free runs use another config's bodies (an ablation: teacher signals from
    one body set, learners on another). With ``bodies_optional`` a missing
    ``bodies_from`` file means the default bodies (``coro calibrate`` writes it).
    """
    path = resolve_config(path)
    data = _read_toml(path, bodies_optional=bodies_optional)
    try:
        return config_from_dict(data, str(path))
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None
