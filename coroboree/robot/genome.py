"""Decoding of the study's integer genotypes into frozen controller specs (METHOD §1).

Every gene is an integer, decoded as p = g / 10. The order in which genes are
read differs per part and matters: the quadruped CPG is read front to back,
the hexapod CPG, the body and the filter back to front.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from coroboree.robot.morphology import Morphology, get_morphology

Matrix = tuple[tuple[float, ...], ...]
Vector = tuple[float, ...]

GENE_MIN = 0
GENE_MAX = 10

# Coupling ranges (METHOD §1): n0 + n1·p and n2 + n3·p.
_N0, _N1 = -2.2, 2.0
_N2, _N3 = -2.2, 4.0

FILTER_NEURONS = 6


class GenotypeError(ValueError):
    """A genotype of the wrong length or with genes outside 0..10."""


@dataclass(frozen=True)
class NeuronParams:
    """Constants of the modified Matsuoka neuron (dimensionless, CPG time units).

    a: adaptation gain; b: adaptation drive; c: slope of the sigmoid gate;
    x0: gate centre; gam: adaptation decay rate.
    """

    a: float
    b: float
    c: float
    x0: float
    gam: float


# Fixed constants of the filter's neurons (METHOD §1).
FILTER_NEURON = NeuronParams(a=2.0, b=0.3, c=4.0, x0=1.0, gam=0.03)
FILTER_OUTPUT_BIAS = -0.15


@dataclass(frozen=True)
class CPGSpec:
    """A modular CPG: one module of three neurons (A, B, interneuron) per limb.

    adj: m×m coupling between the modules' interneurons; w: 3×3 coupling within
    a module; bias: per-neuron bias; drive: per-neuron coefficient of the
    brain-stem drive.
    """

    neuron: NeuronParams
    adj: Matrix
    w: Matrix
    bias: Vector
    drive: Vector

    @property
    def n_modules(self) -> int:
        return len(self.adj)


@dataclass(frozen=True)
class BodySpec:
    """Joint mapping and tilt feedback (angles in rad).

    zeros: leg (upper), knee and hip/coxa zero angles; leg_amp, knee_amp,
    hip_amp: weights of the (A, B, interneuron) output changes for each joint;
    a_side, a_front, b_side, b_front: tilt-feedback gains for neurons A and B;
    limits: squash limits of the leg, knee and hip targets.
    """

    hip_zero: float
    leg_zero: float
    knee_zero: float
    leg_amp: Vector
    knee_amp: Vector
    hip_amp: Vector
    b_front: float
    b_side: float
    a_front: float
    a_side: float
    limits: Vector


@dataclass(frozen=True)
class FilterSpec:
    """The recurrent input filter: n neurons, one output per CPG module.

    adj: n×n recurrent weights (inhibitory, zero diagonal); bias: shared
    bias; input_weights: weight of the filter input for each neuron; outw: m×n
    output matrix; decay: the input low-pass decay γ (per CPG time unit);
    out_bias: added to x before the output relu.
    """

    neuron: NeuronParams
    adj: Matrix
    bias: float
    input_weights: Vector
    outw: Matrix
    decay: float
    out_bias: float


@dataclass(frozen=True)
class ControllerSpec:
    """Everything that defines one robot's controller."""

    morphology: str
    cpg: CPGSpec
    body: BodySpec
    filter: FilterSpec | None

    @property
    def layout(self) -> Morphology:
        return get_morphology(self.morphology)


def check_genes(genes: Sequence[int], length: int, what: str) -> tuple[int, ...]:
    """Return ``genes`` as a tuple of ints after checking length and range."""
    values = tuple(genes)
    if len(values) != length:
        raise GenotypeError(f"{what} genotype has {len(values)} genes, expected {length}")
    out = []
    for i, g in enumerate(values):
        if isinstance(g, bool) or int(g) != g:
            raise GenotypeError(f"{what} gene {i} is {g!r}, expected an integer")
        if not GENE_MIN <= g <= GENE_MAX:
            raise GenotypeError(f"{what} gene {i} is {g}, outside {GENE_MIN}..{GENE_MAX}")
        out.append(int(g))
    return tuple(out)


class _Reader:
    """Yields p = g/10 from a gene list, front to back or back to front."""

    def __init__(self, genes: Sequence[int], from_back: bool) -> None:
        seq = list(genes)
        self._p = [g / 10 for g in (reversed(seq) if from_back else seq)]
        self._i = 0

    def next(self) -> float:
        p = self._p[self._i]
        self._i += 1
        return p

    def take(self, n: int) -> list[float]:
        return [self.next() for _ in range(n)]

    def rest(self) -> list[float]:
        out = self._p[self._i :]
        self._i = len(self._p)
        return out


def _neuron(r: _Reader) -> NeuronParams:
    b = 0.2 * r.next()
    gam = 0.1 * r.next()
    x0 = r.next()
    c = 5 * r.next()
    a = 2 * r.next()
    return NeuronParams(a=a, b=b, c=c, x0=x0, gam=gam)


def _module_tail(r: _Reader) -> tuple[Vector, Vector, Matrix]:
    bias = tuple(1 + p for p in r.take(3))
    drive = tuple(2 * (p - 0.55) for p in r.take(3))
    p = r.take(6)
    w = (
        (0.0, _N0 + _N1 * p[0], _N2 + _N3 * p[1]),
        (_N0 + _N1 * p[2], 0.0, _N2 + _N3 * p[3]),
        (_N2 + _N3 * p[4], _N2 + _N3 * p[5], 0.0),
    )
    return bias, drive, w


def _block(a: list[list[float]], c: list[list[float]]) -> Matrix:
    """Return [[A, C], [C, A]] as a tuple matrix."""
    top = [ra + rc for ra, rc in zip(a, c, strict=True)]
    bottom = [rc + ra for ra, rc in zip(a, c, strict=True)]
    return tuple(tuple(float(v) for v in row) for row in top + bottom)


def decode_cpg(morphology: str, genes: Sequence[int]) -> CPGSpec:
    """Decode the CPG genes (23 for the quadruped, 28 for the hexapod)."""
    layout = get_morphology(morphology)
    genes = check_genes(genes, layout.cpg_genes, f"{morphology} CPG")

    def coupling(p: float) -> float:
        return _N0 + _N1 * p

    if morphology == "quad":
        r = _Reader(genes, from_back=False)
        neuron = _neuron(r)
        a_b, a_f = (coupling(p) for p in r.take(2))
        a = [[0.0, a_b], [a_f, 0.0]]
        l00, l01, l10, l11 = (coupling(p) for p in r.take(4))
        c = [[l00, l01], [l10, l11]]
    else:
        r = _Reader(genes, from_back=True)
        neuron = _neuron(r)
        a_b, a_f, b_b, b_f = (coupling(p) for p in r.take(4))
        a = [[0.0, a_b, 0.0], [a_f, 0.0, b_b], [0.0, b_f, 0.0]]
        c00, c01, c10, c11, c12, c21, c22 = (coupling(p) for p in r.take(7))
        c = [[c00, c01, 0.0], [c10, c11, c12], [0.0, c21, c22]]
    bias, drive, w = _module_tail(r)
    return CPGSpec(neuron=neuron, adj=_block(a, c), w=w, bias=bias, drive=drive)


def decode_body(morphology: str, genes: Sequence[int]) -> BodySpec:
    """Decode the 9 body genes, read back to front."""
    genes = check_genes(genes, 9, f"{morphology} body")
    r = _Reader(genes, from_back=True)
    if morphology == "quad":
        hip_zero = -0.3 * r.next()
        leg_zero = 0.5 * r.next()
        knee_zero = -0.8 * r.next()
        leg_amp = (0.05 * r.next(), 0.0, 0.0)
        knee_amp = (0.0, 0.05 * r.next(), 0.0)
        hip_amp = (0.0, 0.0, 0.0)
        limits = (1.0, 1.0, 1.0)
    elif morphology == "hex":
        hip_zero = 0.0
        leg_zero = 0.3 * (r.next() - 0.55)
        knee_zero = 0.3 * (r.next() - 0.55)
        leg_amp = (0.1 * (r.next() - 0.55), 0.0, 0.0)
        knee_amp = (0.1 * (r.next() - 0.55), 0.0, 0.0)
        hip_amp = (0.0, 0.1 * r.next(), 0.0)
        limits = (0.5, 0.5, 0.3)
    else:
        get_morphology(morphology)
        raise AssertionError("unreachable")
    b_front, b_side, a_front, a_side = (-0.55 + p for p in r.take(4))
    return BodySpec(
        hip_zero=hip_zero,
        leg_zero=leg_zero,
        knee_zero=knee_zero,
        leg_amp=leg_amp,
        knee_amp=knee_amp,
        hip_amp=hip_amp,
        b_front=b_front,
        b_side=b_side,
        a_front=a_front,
        a_side=a_side,
        limits=limits,
    )


def decode_filter(morphology: str, genes: Sequence[int]) -> FilterSpec:
    """Decode the filter genes (38 + 6m), taken from the back.

    The last gene is the input decay, then the shared bias, n input weights,
    n(n−1) recurrent weights row by row over i≠j; the first n·m genes, in their
    original order, are the m×n output matrix.
    """
    layout = get_morphology(morphology)
    genes = check_genes(genes, layout.filter_genes, f"{morphology} filter")
    n, m = FILTER_NEURONS, layout.n_limbs
    r = _Reader(genes, from_back=True)
    decay = 0.05 + 0.5 * r.next()
    bias = 2.5 - 0.5 * r.next()
    input_weights = tuple(-1 + 2 * p for p in r.take(n))
    amax = 6 / (n - 1)
    adj = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for j in range(n):
            if i != j:
                adj[i][j] = -amax + amax * r.next()
    out = [g / 10 for g in genes[: n * m]]
    outw = tuple(tuple(-10 + 20 * out[i * n + j] for j in range(n)) for i in range(m))
    return FilterSpec(
        neuron=FILTER_NEURON,
        adj=tuple(tuple(row) for row in adj),
        bias=bias,
        input_weights=input_weights,
        outw=outw,
        decay=decay,
        out_bias=FILTER_OUTPUT_BIAS,
    )


def decode_controller(
    morphology: str, cpg_body: Sequence[int], filter_genes: Sequence[int] | None
) -> ControllerSpec:
    """Decode a CPG+body genotype and (optionally) a filter genotype."""
    layout = get_morphology(morphology)
    genes = check_genes(cpg_body, layout.genotype_length, f"{morphology} CPG+body")
    cpg = decode_cpg(morphology, genes[: layout.cpg_genes])
    body = decode_body(morphology, genes[layout.cpg_genes :])
    filt = None if filter_genes is None else decode_filter(morphology, filter_genes)
    return ControllerSpec(morphology=morphology, cpg=cpg, body=body, filter=filt)
