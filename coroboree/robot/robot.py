"""Robots: genotypes with an id, found in the store or read from a genotype file, and
:func:`assemble`, the one place where a robot becomes a controller on a body."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from coroboree.errors import CoroError
from coroboree.robot.genome import ControllerSpec, GenotypeError, check_genes, decode_controller
from coroboree.robot.morphology import MORPHOLOGIES, get_morphology
from coroboree.store import schemas
from coroboree.store.store import Store

ROBOT_TABLE_KINDS = tuple(k.name for k in schemas.ROBOT_KINDS)


@dataclass(frozen=True)
class Robot:
    """A robot: morphology, CPG+body genotype and filter genotype (None: no filter)."""

    robot_id: str
    morphology: str
    cpg_body: tuple[int, ...]
    filter: tuple[int, ...] | None
    origin: str = "file"

    def spec(self) -> ControllerSpec:
        return decode_controller(self.morphology, self.cpg_body, self.filter)

    def key_params(self) -> dict[str, Any]:
        """What identifies the robot in a job key: its genes, not its name."""
        return {
            "morphology": self.morphology,
            "cpg_body": list(self.cpg_body),
            "filter": None if self.filter is None else list(self.filter),
        }


def assemble(robot: Robot, body_params: Any) -> tuple[Any, Any]:
    """The robot's controller (numba backend) on a MuJoCo body built from ``body_params``.

    body_params: a QuadrupedParams / HexapodParams (``bodies.registry.body_params``);
    the model is compiled once per process and parameter set.
    """
    from coroboree.robot.bodies.mujoco_body import MujocoBody
    from coroboree.robot.control.controller import Controller

    return Controller(robot.spec()), MujocoBody(robot.morphology, body_params)


def genotype_robot(
    morphology: str, cpg_body: Any, filt: Any = None, robot_id: str = "genotype"
) -> Robot:
    """A robot from bare genes (no checks beyond the decoder's): evolution's candidates."""
    return Robot(
        robot_id,
        morphology,
        tuple(int(g) for g in cpg_body),
        None if filt is None else tuple(int(g) for g in filt),
        "genotype",
    )


def robot_from_genes(
    robot_id: str, morphology: str, cpg_body: Any, filt: Any, origin: str
) -> Robot:
    """Build a robot after checking its genotype lengths and ranges."""
    layout = get_morphology(morphology)
    cb = check_genes(cpg_body, layout.genotype_length, f"{robot_id}: {morphology} CPG+body")
    f = (
        None
        if filt is None
        else check_genes(filt, layout.filter_genes, f"{robot_id}: {morphology} filter")
    )
    return Robot(robot_id, morphology, cb, f, origin)


def load_robot_file(path: Path) -> Robot:
    """A genotype file: JSON {"morphology": "quad"|"hex", "cpg_body": [...], "filter": [...]}."""
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise CoroError(f"{path}: genotype file not found") from None
    except (OSError, ValueError) as exc:
        raise CoroError(f"{path}: not a JSON genotype file ({exc})") from None
    if (
        not isinstance(data, dict)
        or data.get("morphology") not in MORPHOLOGIES
        or "cpg_body" not in data
    ):
        raise CoroError(
            f'{path}: expected {{"morphology": "quad"|"hex", "cpg_body": [...], "filter": [...]}}'
        )
    try:
        return robot_from_genes(
            str(data.get("robot_id", path.stem)),
            data["morphology"],
            data["cpg_body"],
            data.get("filter"),
            "file",
        )
    except GenotypeError as exc:
        raise CoroError(f"{path}: {exc}") from None


def robots_in_store(store: Store, kinds: tuple[str, ...] = ROBOT_TABLE_KINDS) -> list[Robot]:
    """Every robot in the store's robot tables (legacy imports and evolved selections)."""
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
                        f"robot id {r.robot_id!r} names two different genotypes in the store {store.root}"
                    )
                out[r.robot_id] = r
    return sorted(out.values(), key=lambda r: (r.morphology != "quad", r.robot_id))


def find_robot(store: Store, ref: str) -> Robot:
    """A robot by id in the store, or from a genotype file path."""
    path = Path(ref)
    if path.suffix == ".json" or path.exists():
        return load_robot_file(path)
    robots = {r.robot_id: r for r in robots_in_store(store)}
    if ref not in robots:
        known = ", ".join(sorted(robots)[:6])
        hint = (
            f" (known: {known}, …)"
            if robots
            else " (the store has no robots: run 'coro import-legacy')"
        )
        raise CoroError(f"unknown robot {ref!r} in the store {store.root}{hint}")
    return robots[ref]
