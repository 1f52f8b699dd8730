"""Reading the study's published data folder (laid out as ``../shared/legacy``).

- ``paper2_data/unityshort_run<r>_brain<b>.txt`` (quadruped) and
  ``hexdata/unityhex_run<r>_brain<b>.txt`` (hexapod): a header with the
  CPG+body genotype and the base period, then the filter evolution log.
- ``..._final3.txt`` (quadruped) / ``..._final.txt`` (hexapod): the final
  filter population re-evaluated, a genotype line then a fitness-tuple line.
- ``paper4_data/singlet_adaptthresh<N>_<measure>.txt``: the pair tables,
  N = 3, 4, 5, 6 for Γ = 5, 10, 15, 20 s⁻¹, with ``_indlist`` naming the robots.

Everything is parsed and checked before anything is stored, so a bad folder
changes nothing. Errors name the file and, where it applies, the line.
"""

from __future__ import annotations

import ast
import hashlib
import re
from dataclasses import dataclass
from pathlib import Path

from coroboree.errors import LegacyDataError
from coroboree.robot.genome import GenotypeError, check_genes
from coroboree.robot.morphology import get_morphology
from coroboree.store.schemas import LEGACY_MEASURES
from coroboree.study.paper import FOOT_DRAGGER_INPUT

GAMMA_BY_SWEEP = {3: 5.0, 4: 10.0, 5: 15.0, 6: 20.0}


@dataclass(frozen=True)
class MorphologyFiles:
    """Where one morphology's files live and the study's selection threshold."""

    morphology: str
    folder: str
    prefix: str
    final_suffix: str
    min_height: float
    period_unit: str


MORPHOLOGY_FILES = (
    MorphologyFiles("quad", "paper2_data", "unityshort", "_final3", 0.75, "cpg"),
    MorphologyFiles("hex", "hexdata", "unityhex", "_final", 1.0, "s"),
)

_RUN_RE = re.compile(r"_run(\d+)_brain(\d+)$")
_SWEEP_RE = re.compile(r"^singlet_adaptthresh(\d+)_(.+)\.txt$")
PAIR_LINES = 72
ROBOTS_PER_MORPHOLOGY = 18


@dataclass(frozen=True)
class LegacyRobot:
    """One published robot: genotypes, source file and published base period."""

    robot_id: str
    morphology: str
    index: int
    run: int
    source: str
    cpg_body: tuple[int, ...]
    filter: tuple[int, ...]
    base_period: float
    base_period_unit: str


def file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _read_lines(path: Path) -> list[str]:
    try:
        return path.read_text().splitlines()
    except OSError as exc:
        raise LegacyDataError(f"{path}: cannot read ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise LegacyDataError(f"{path}: not a text file") from None


def _parse_genes(text: str, path: Path, lineno: int, length: int, what: str) -> tuple[int, ...]:
    try:
        value = ast.literal_eval(text.strip())
    except (ValueError, SyntaxError):
        raise LegacyDataError(f"{path}:{lineno}: malformed genotype line") from None
    if not isinstance(value, list):
        raise LegacyDataError(f"{path}:{lineno}: malformed genotype line (not a list)")
    try:
        return check_genes(value, length, what)
    except GenotypeError as exc:
        raise LegacyDataError(f"{path}:{lineno}: {exc}") from None


def parse_header(path: Path, morphology: str) -> tuple[tuple[int, ...], float]:
    """The CPG+body genotype and the base period from an evolution log's header."""
    layout = get_morphology(morphology)
    lines = _read_lines(path)
    if not lines or "body parameters:" not in lines[0]:
        raise LegacyDataError(f"{path}:1: expected a 'body parameters:[...]' header")
    genes = _parse_genes(
        lines[0].split("body parameters:", 1)[1],
        path,
        1,
        layout.genotype_length,
        f"{morphology} CPG+body",
    )
    for lineno, line in enumerate(lines, start=1):
        if line.startswith("Base period:"):
            try:
                return genes, float(line.split(":", 1)[1])
            except ValueError:
                raise LegacyDataError(f"{path}:{lineno}: malformed base period") from None
    raise LegacyDataError(f"{path}: no 'Base period:' line")


def parse_final(path: Path, morphology: str) -> list[tuple[tuple[int, ...], tuple[float, ...]]]:
    """The re-evaluated final filter population: (genotype, fitness tuple) pairs."""
    layout = get_morphology(morphology)
    lines = [(i, t) for i, t in enumerate(_read_lines(path), start=1) if t.strip()]
    if not lines:
        raise LegacyDataError(f"{path}: empty file")
    if len(lines) % 2:
        raise LegacyDataError(
            f"{path}:{lines[-1][0]}: genotype line without a fitness line (truncated?)"
        )
    entries = []
    for (gl, gtext), (fl, ftext) in zip(lines[0::2], lines[1::2], strict=True):
        genes = _parse_genes(gtext, path, gl, layout.filter_genes, f"{morphology} filter")
        try:
            fitness = ast.literal_eval(ftext.strip())
            fitness = tuple(float(v) for v in fitness)
        except (ValueError, SyntaxError, TypeError):
            raise LegacyDataError(f"{path}:{fl}: malformed fitness line") from None
        if not fitness or len(fitness) % 2:
            raise LegacyDataError(f"{path}:{fl}: fitness line should hold (height, score) pairs")
        entries.append((genes, fitness))
    return entries


def select_filter(
    entries: list[tuple[tuple[int, ...], tuple[float, ...]]], min_height: float
) -> tuple[int, ...] | None:
    """The study's rule: from the last genotype backwards, the first whose heights are all ≥ min_height."""
    for genes, fitness in reversed(entries):
        if all(h >= min_height for h in fitness[0::2]):
            return genes
    return None


def _run_files(folder: Path, spec: MorphologyFiles) -> list[tuple[int, int, Path, Path]]:
    sub = folder / spec.folder
    if not sub.is_dir():
        raise LegacyDataError(f"{sub}: folder not found")
    found = []
    for final in sub.glob(f"{spec.prefix}_run*_brain*{spec.final_suffix}.txt"):
        stem = final.name[: -len(f"{spec.final_suffix}.txt")]
        m = _RUN_RE.search(stem)
        if not m:
            continue
        header = sub / f"{stem}.txt"
        if not header.exists():
            raise LegacyDataError(f"{header}: missing (needed beside {final.name})")
        found.append((int(m.group(1)), int(m.group(2)), header, final))
    if not found:
        raise LegacyDataError(f"{sub}: no {spec.prefix}_run*_brain*{spec.final_suffix}.txt files")
    return sorted(found)


def load_robots(folder: Path) -> tuple[list[LegacyRobot], dict[str, str]]:
    """The published robots and the digests of the files they came from."""
    if not folder.is_dir():
        raise LegacyDataError(f"{folder}: folder not found")
    robots: list[LegacyRobot] = []
    digests: dict[str, str] = {}
    for spec in MORPHOLOGY_FILES:
        index = 0
        for run, _brain, header, final in _run_files(folder, spec):
            cpg_body, period = parse_header(header, spec.morphology)
            entries = parse_final(final, spec.morphology)
            chosen = select_filter(entries, spec.min_height)
            for p in (header, final):
                digests[f"{spec.folder}/{p.name}"] = file_digest(p)
            if chosen is None:
                continue
            robots.append(
                LegacyRobot(
                    robot_id=f"{spec.morphology}_{index:02d}",
                    morphology=spec.morphology,
                    index=index,
                    run=run,
                    source=f"{spec.folder}/{final.name}",
                    cpg_body=cpg_body,
                    filter=chosen,
                    base_period=period,
                    base_period_unit=spec.period_unit,
                )
            )
            index += 1
    return robots, digests


@dataclass(frozen=True)
class LegacySweep:
    """One published pair sweep: Γ, its measure matrices and source digests.

    matrices[measure] is a 36×36 teacher × learner list of lists (None where
    the study wrote −1), in the order of ``robot_ids``.
    """

    gamma: float
    sweep_number: int
    robot_ids: tuple[str, ...]
    matrices: dict[str, list[list[float | None]]]
    digests: dict[str, str]


def _parse_matrix(path: Path, n_robots: int) -> list[list[float | None]]:
    half = n_robots // 2
    lines = [(i, t) for i, t in enumerate(_read_lines(path), start=1) if t.strip()]
    if len(lines) != 2 * n_robots:
        raise LegacyDataError(
            f"{path}: expected {2 * n_robots} lines, found {len(lines)} (truncated?)"
        )
    rows = []
    for lineno, text in lines:
        try:
            values = [float(v) for v in text.split(",")]
        except ValueError:
            raise LegacyDataError(f"{path}:{lineno}: malformed number") from None
        if len(values) != half:
            raise LegacyDataError(f"{path}:{lineno}: expected {half} values, found {len(values)}")
        rows.append([None if v == -1.0 else v for v in values])
    # Lines 0..n-1: learners of the first morphology; n..2n-1: of the second.
    return [rows[r] + rows[n_robots + r] for r in range(n_robots)]


def _parse_indlist(path: Path, robots: list[LegacyRobot]) -> tuple[str, ...]:
    by_file = {Path(r.source).name: r.robot_id for r in robots}
    ids = []
    for lineno, text in enumerate(_read_lines(path), start=1):
        if not text.strip():
            continue
        name = Path(text.split(",")[0].strip()).name
        if name not in by_file:
            raise LegacyDataError(f"{path}:{lineno}: robot {name} is not among the imported robots")
        ids.append(by_file[name])
    if len(ids) != len(robots):
        raise LegacyDataError(f"{path}: lists {len(ids)} robots, expected {len(robots)}")
    return tuple(ids)


def load_sweeps(folder: Path, robots: list[LegacyRobot]) -> list[LegacySweep]:
    """Every pair sweep in ``paper4_data`` (one per Γ found)."""
    sub = folder / "paper4_data"
    if not sub.is_dir():
        raise LegacyDataError(f"{sub}: folder not found")
    by_sweep: dict[int, dict[str, Path]] = {}
    for p in sorted(sub.iterdir()):
        m = _SWEEP_RE.match(p.name)
        if m:
            by_sweep.setdefault(int(m.group(1)), {})[m.group(2)] = p
    if not by_sweep:
        raise LegacyDataError(f"{sub}: no singlet_adaptthresh<N>_<measure>.txt files")
    sweeps = []
    for number in sorted(by_sweep):
        files = by_sweep[number]
        if number not in GAMMA_BY_SWEEP:
            raise LegacyDataError(f"{sub}: sweep adaptthresh{number} has no known Γ (expected 3-6)")
        for needed in ("indlist", "mean_input"):
            if needed not in files:
                raise LegacyDataError(f"{sub}/singlet_adaptthresh{number}_{needed}.txt: missing")
        robot_ids = _parse_indlist(files["indlist"], robots)
        matrices = {}
        for stem, column in LEGACY_MEASURES.items():
            if stem in files:
                matrices[column] = _parse_matrix(files[stem], len(robots))
        digests = {f"paper4_data/{p.name}": file_digest(p) for p in files.values()}
        sweeps.append(LegacySweep(GAMMA_BY_SWEEP[number], number, robot_ids, matrices, digests))
    return sweeps


#: The only files of ``paper4_data`` the body calibration may read: the study's free-run
#: measures (its robots' teacher signals and free gaits). Everything measured in the sync
#: and learned stages is the held-out test and stays unread.
CALIBRATION_STEMS = ("indlist", "mean_input", "free_period", "free_height", "free_target_diff")
CALIBRATION_SWEEP = 4  # Γ = 10 s⁻¹: the sweep whose free-run tables are published


@dataclass(frozen=True)
class StudyFreeRuns:
    """What the study published about each robot's free run (Γ = 10 tables).

    Per robot id: its mean input as a teacher (row mean over learners), its free
    period (s, the study's reported lag: one frame less than the true lag) and
    free height (the study's own units) as a learner; per (teacher, learner)
    d(x_F, z_T); draggers: mean input ≤ FOOT_DRAGGER_INPUT; digests of the files read.
    """

    robot_ids: tuple[str, ...]
    mean_input: dict[str, float]
    free_period_s: dict[str, float]
    free_height: dict[str, float]
    d_free_target: dict[tuple[str, str], float]
    digests: dict[str, str]

    @property
    def draggers(self) -> tuple[str, ...]:
        return tuple(r for r in self.robot_ids if self.mean_input[r] <= FOOT_DRAGGER_INPUT)


def _median(values: list[float | None]) -> float:
    finite = sorted(v for v in values if v is not None)
    n = len(finite)
    if not n:
        return float("nan")
    return finite[n // 2] if n % 2 else 0.5 * (finite[n // 2 - 1] + finite[n // 2])


def sweep_files(folder: Path, stems: tuple[str, ...]) -> dict[str, Path]:
    """The files of ``stems`` of the Γ = 10 sweep (``CALIBRATION_SWEEP``) under ``folder``,
    stem → path; a LegacyDataError names the first one missing."""
    sub = folder / "paper4_data"
    files = {s: sub / f"singlet_adaptthresh{CALIBRATION_SWEEP}_{s}.txt" for s in stems}
    for path in files.values():
        if not path.exists():
            raise LegacyDataError(f"{path}: missing")
    return files


def load_study_free_runs(folder: Path) -> StudyFreeRuns:
    """The study's free-run measures of its 36 robots, reading only ``CALIBRATION_STEMS``."""
    robots, _ = load_robots(folder)
    files = sweep_files(folder, CALIBRATION_STEMS)
    ids = _parse_indlist(files["indlist"], robots)
    n = len(ids)
    mats = {s: _parse_matrix(files[s], n) for s in CALIBRATION_STEMS if s != "indlist"}
    mean_input, period, height, d = {}, {}, {}, {}
    for ti, t in enumerate(ids):
        row = [v for v in mats["mean_input"][ti] if v is not None]
        mean_input[t] = sum(row) / len(row) if row else float("nan")
    for li, learner in enumerate(ids):
        period[learner] = _median([mats["free_period"][ti][li] for ti in range(n)])
        height[learner] = _median([mats["free_height"][ti][li] for ti in range(n)])
        for ti, t in enumerate(ids):
            v = mats["free_target_diff"][ti][li]
            if v is not None and ti != li:
                d[(t, learner)] = v
    digests = {f"paper4_data/{p.name}": file_digest(p) for p in files.values()}
    return StudyFreeRuns(ids, mean_input, period, height, d, digests)
