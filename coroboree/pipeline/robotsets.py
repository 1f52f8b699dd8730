"""Robot sets: which robots a config or a ``--robots`` source means, and robots found in the store.

The robots live in the store's robot tables (``legacy-robots``: the study's 36 imported;
``robots``: an evolved selection) or in genotype files; this module is where the two meet,
so that ``robot/`` stays free of the store.
"""

from __future__ import annotations

import difflib
import re
from pathlib import Path
from typing import TYPE_CHECKING

from coroboree.errors import CoroError
from coroboree.pipeline.legacy_import import import_legacy, study_robot_ids
from coroboree.robot.robot import Robot, load_robot_file, robot_from_genes
from coroboree.store import schemas
from coroboree.store.store import Store
from coroboree.study.data import missing_data_hint

if TYPE_CHECKING:
    from coroboree.config import ExperimentConfig

ROBOT_TABLE_KINDS = tuple(k.name for k in schemas.ROBOT_KINDS)
LEGACY_KIND = (schemas.LEGACY_ROBOTS.name,)
SOURCES = ("legacy", "study", "evolved")


def robots_in_store(store: Store, kinds: tuple[str, ...] = ROBOT_TABLE_KINDS) -> list[Robot]:
    """Every robot in the store's robot tables (legacy imports and evolved selections),
    quadrupeds first, each by id."""
    out: dict[str, Robot] = {}
    for kind in kinds:
        for rec in store.iter_records(kind):
            for row in store.read_table(rec, "robots").to_pylist():
                r = robot_from_genes(
                    row["robot_id"],
                    row["morphology"],
                    row["cpg_body"],
                    row["filter"],
                    row["origin"],
                )
                if r.robot_id in out and out[r.robot_id] != r:
                    raise CoroError(
                        f"robot id {r.robot_id!r} names two different genotypes in the store "
                        f"{store.root}"
                    )
                out[r.robot_id] = r
    return sorted(out.values(), key=lambda r: (r.morphology != "quad", r.robot_id))


def find_robot(store: Store, ref: str, legacy: Path | None = None) -> Robot:
    """A robot by id in the store, or from a genotype file path. ``legacy``: the study's data
    folder the caller would have imported from, named in the error when it is missing."""
    path = Path(ref)
    if path.suffix == ".json" or path.exists():
        return load_robot_file(path)
    robots = {r.robot_id: r for r in robots_in_store(store)}
    if ref not in robots:
        raise CoroError(
            f"unknown robot {ref!r} in the store {store.root}{_robot_hint(ref, robots, legacy)}"
        )
    return robots[ref]


def _robot_hint(ref: str, robots: dict[str, Robot], legacy: Path | None) -> str:
    """What to say after "unknown robot": the closest known ids, or where robots come from."""
    if robots:
        padded = re.sub(r"_(\d)$", r"_0\1", ref)  # quad_1 → quad_01
        span = _number_range(ref, robots)
        if span:
            return span
        close = [padded] if padded in robots else []
        close = close or difflib.get_close_matches(ref, list(robots), n=3, cutoff=0.6)
        if close:
            return " (did you mean " + " or ".join(repr(c) for c in close) + "?)"
        known = ", ".join(sorted(robots)[:6])
        return f" (known: {known}{', …' if len(robots) > 6 else ''})"
    if legacy is not None and not legacy.is_dir():
        return f": the store has no robots, and {missing_data_hint(legacy)}"
    return " (the store has no robots: run 'coro import-legacy PATH' or 'coro run CONFIG')"


def _number_range(ref: str, robots: dict[str, Robot]) -> str:
    """For ``morph_NN`` with a number no robot of that morphology has: the numbers they have
    (" (the store's quad robots are quad_00 … quad_17)"); else ''."""
    m = re.fullmatch(r"([a-z]+)_(\d+)", ref)
    if m is None:
        return ""
    numbered = sorted(
        (int(n), rid)
        for rid in robots
        if (found := re.fullmatch(rf"{m.group(1)}_(\d+)", rid)) and (n := found.group(1))
    )
    if not numbered or numbered[0][0] <= int(m.group(2)) <= numbered[-1][0]:
        return ""
    first, last = numbered[0][1], numbered[-1][1]
    return f" (the store's {m.group(1)} robots are {first} … {last})"


def _legacy_or_fail(legacy: Path) -> Path:
    """``legacy`` when it is a folder, else an error saying where the data were looked for."""
    if not legacy.is_dir():
        raise CoroError(missing_data_hint(legacy))
    return legacy


def study_robots(store: Store, legacy_path: Path, kept_only: bool) -> list[Robot]:
    """The study's 36 robots (imported from ``legacy_path`` when the store lacks them); with
    ``kept_only`` its 31: the 36 less its own foot-draggers, by its published mean inputs."""
    robots = robots_in_store(store, LEGACY_KIND)
    if not robots:
        import_legacy(_legacy_or_fail(Path(legacy_path)), store)
        robots = robots_in_store(store, LEGACY_KIND)
    if not kept_only:
        return robots
    kept = set(study_robot_ids(store) or ())
    if not kept:
        raise CoroError(
            f"the study's published pair table is not in the store {store.root} "
            "(run 'coro import-legacy')"
        )
    return [r for r in robots if r.robot_id in kept]


def listed_robots(store: Store, legacy_path: Path, source: str) -> list[Robot]:
    """Robots named by id (or genotype file), comma-separated: at least two, none twice."""
    ids = [s.strip() for s in source.split(",") if s.strip()]
    if len(ids) < 2:
        raise CoroError(
            f"--robots needs 'legacy', 'study', 'evolved' or at least two robot ids, got {source!r}"
        )
    if len(set(ids)) != len(ids):
        raise CoroError(f"--robots lists a robot twice: {source!r}")
    legacy = Path(legacy_path)
    if not robots_in_store(store, LEGACY_KIND) and legacy.is_dir():
        import_legacy(legacy, store)  # the study's robots are a pure import: make them available
    return [find_robot(store, i, legacy) for i in ids]


def robot_set(cfg: ExperimentConfig, store: Store, source: str | None = None) -> list[Robot]:
    """The robots a config's sweep uses: 'legacy' (the study's 36), 'study' (its 31: the 36
    less its own foot-draggers, by its published mean inputs), 'evolved', or robot ids a,b,c."""
    if source is None and cfg.robots.ids:
        return listed_robots(store, cfg.robots.legacy_folder(), ",".join(cfg.robots.ids))
    source = source or cfg.robots.source
    if source in ("legacy", "study"):
        return study_robots(store, cfg.robots.legacy_folder(), kept_only=source == "study")
    if source == "evolved":
        robots = robots_in_store(store, (schemas.EVOLVED_ROBOTS.name,))
        if not robots:
            raise CoroError(
                f"no evolved robots in the store {store.root} "
                "(run 'coro evolve', 'coro select' and 'coro filter-evolve')"
            )
        return robots
    return listed_robots(store, cfg.robots.legacy_folder(), source)


def robot_or_import(cfg: ExperimentConfig, store: Store, ref: str) -> Robot:
    """A robot by id or genotype file; an id of the study's (quad_00 … hex_17) not in the store
    imports the study's robots first, when the config's study data folder exists (as
    :func:`robot_set` does)."""
    legacy = cfg.robots.legacy_folder()
    try:
        return find_robot(store, ref, legacy)
    except CoroError:
        study_id = re.fullmatch(r"(quad|hex)_\d\d", ref) is not None
        if not study_id or robots_in_store(store, LEGACY_KIND):
            raise
        if not legacy.is_dir():
            raise CoroError(
                f"unknown robot {ref!r} in the store {store.root}: {missing_data_hint(legacy)}"
            ) from None
    import_legacy(legacy, store)
    return find_robot(store, ref, legacy)
