"""Robots: genotypes with an id, read from a genotype file or built from genes, and
:func:`assemble`, the one place where a robot becomes a controller on a body (robots in the
store: ``pipeline.robotsets``)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from coroboree.errors import CoroError
from coroboree.robot.bodies.base import BodyParams
from coroboree.robot.genome import ControllerSpec, GenotypeError, check_genes, decode_controller
from coroboree.robot.morphology import MORPHOLOGIES, get_morphology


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


def assemble(robot: Robot, body_params: BodyParams) -> tuple[Any, Any]:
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
