"""The two body layouts: limb order, sign conventions and gene counts.

Module order is the CPG's own. For the quadruped the modules are LH, RH, LF, RF
and the original body's action vector lists them reversed; for the hexapod both
orders are L front/middle/hind, R front/middle/hind (``reference/README.md``).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Morphology:
    """Static layout of one body type.

    Attributes:
        name: "quad" or "hex".
        n_limbs: number of CPG modules = legs (m).
        cpg_genes: length of the CPG part of the CPG+body genotype.
        body_genes: length of the body part (always 9).
        limb_names: names of the limbs in CPG module order.
        front: tilt-feedback sign per CPG module for the front tilt.
        right: tilt-feedback sign per CPG module for the side tilt.
        body_order: CPG module index for each slot of the action vector.
        limb_sign_leg, limb_sign_knee, limb_sign_hip: signs applied to the
            action vector (body order) for the three targets of each limb.
        direction_multiplies_hip: True for the hexapod (the direction scales
            the coxa target), False for the quadruped (the direction is an
            offset in rad added to the upper-leg target).
        default_direction: the study's forward direction value for free runs
            (quadruped upper-joint offset 0.015 rad, hexapod coefficient 1.0).
    """

    name: str
    n_limbs: int
    cpg_genes: int
    body_genes: int
    limb_names: tuple[str, ...]
    front: tuple[int, ...]
    right: tuple[int, ...]
    body_order: tuple[int, ...]
    limb_sign_leg: tuple[int, ...]
    limb_sign_knee: tuple[int, ...]
    limb_sign_hip: tuple[int, ...]
    direction_multiplies_hip: bool
    default_direction: float

    @property
    def genotype_length(self) -> int:
        """Length of the CPG+body genotype."""
        return self.cpg_genes + self.body_genes

    @property
    def filter_genes(self) -> int:
        """Length of the filter genotype: 38 + 6m."""
        return 38 + 6 * self.n_limbs


QUAD = Morphology(
    name="quad",
    n_limbs=4,
    cpg_genes=23,
    body_genes=9,
    limb_names=("LH", "RH", "LF", "RF"),
    front=(1, 1, -1, -1),
    right=(1, -1, 1, -1),
    body_order=(3, 2, 1, 0),
    # Body order is RF, LF, RH, LH: the right legs' upper and knee targets are negated.
    limb_sign_leg=(-1, 1, -1, 1),
    limb_sign_knee=(-1, 1, -1, 1),
    limb_sign_hip=(1, 1, 1, 1),
    direction_multiplies_hip=False,
    default_direction=0.015,
)

HEX = Morphology(
    name="hex",
    n_limbs=6,
    cpg_genes=28,
    body_genes=9,
    limb_names=("LF", "LM", "LH", "RF", "RM", "RH"),
    front=(1, 0, -1, 1, 0, -1),
    right=(-1, -1, -1, 1, 1, 1),
    body_order=(0, 1, 2, 3, 4, 5),
    limb_sign_leg=(1, 1, 1, 1, 1, 1),
    limb_sign_knee=(1, 1, 1, 1, 1, 1),
    limb_sign_hip=(1, 1, 1, 1, 1, 1),
    direction_multiplies_hip=True,
    default_direction=1.0,
)

MORPHOLOGIES: dict[str, Morphology] = {"quad": QUAD, "hex": HEX}
#: The morphologies' names, in the order every loop, table and figure uses.
MORPHOLOGY_NAMES: tuple[str, ...] = tuple(MORPHOLOGIES)


def get_morphology(name: str) -> Morphology:
    """Return the layout called ``name`` ("quad" or "hex")."""
    try:
        return MORPHOLOGIES[name]
    except KeyError:
        raise ValueError(f"unknown morphology {name!r}; expected 'quad' or 'hex'") from None
