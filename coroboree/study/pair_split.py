"""The study's Γ = 10 pair outcomes of one split of its learners (issue 21's declared second stage).

The split is by the learner's index in its morphology's list: learners quad_00, quad_02, …,
hex_00, hex_02, … (even) are the training split, the others the test split. The pair fit
(``coro fit-pairs``) reads the training split only: :func:`load_pair_split` parses the Γ = 10
files of :data:`PAIR_FIT_STEMS` and keeps, of every teacher's row, the values of the split's
learners; the other values are never put into a table, and each table lists the files it was
built from (``files``) and the (teacher, learner) cells it holds.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from coroboree.store.schemas import LEGACY_MEASURES
from coroboree.study.legacy import (
    CALIBRATION_SWEEP,
    GAMMA_BY_SWEEP,
    _parse_indlist,
    _parse_matrix,
    file_digest,
    load_robots,
    sweep_files,
)

SPLITS = ("train", "test")

#: The measures the pair fit compares (``agreement.side_measures`` of a pair table): the
#: teacher's input and feedback, both stages' stabilities and distances.
PAIR_FIT_STEMS = (
    "indlist",
    "mean_input",
    "mean_feedback",
    "sync_autocorr",
    "learn_autocorr",
    "sync_free_diff",
    "sync_target_diff",
    "learn_free_diff",
    "learn_target_diff",
)


def learner_split(robot_id: str) -> str:
    """ "train" for a learner with an even index in its morphology's list (quad_00, hex_02),
    "test" for an odd one."""
    _, _, number = robot_id.partition("_")
    if not number.isdigit():
        raise ValueError(f"{robot_id!r} is not one of the study's robots (quad_NN, hex_NN)")
    return "train" if int(number) % 2 == 0 else "test"


@dataclass(frozen=True)
class StudyPairSplit:
    """The study's pair rows of one split's learners (every teacher), at ``gamma``.

    table: one row per (teacher, learner), teacher ≠ learner, columns ``teacher``, ``learner``,
    ``gamma`` and the measures of :data:`PAIR_FIT_STEMS` under their store names; files: the
    files read (relative to the legacy folder) → digest.
    """

    split: str
    gamma: float
    table: pd.DataFrame
    files: dict[str, str]


def load_pair_split(folder: Path, split: str = "train") -> StudyPairSplit:
    """The study's Γ = 10 pair outcomes of the learners of ``split``, from ``folder`` (laid
    out as ``../shared/legacy``), reading the robots' genotype files and
    :data:`PAIR_FIT_STEMS` only."""
    if split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
    robots, _ = load_robots(folder)
    files = sweep_files(folder, PAIR_FIT_STEMS)
    ids = _parse_indlist(files["indlist"], robots)
    columns = [i for i, r in enumerate(ids) if learner_split(r) == split]
    values: dict[str, list[float | None]] = {"teacher": [], "learner": []}
    for stem in PAIR_FIT_STEMS[1:]:
        matrix = _parse_matrix(files[stem], len(ids))
        cells = [matrix[ti][li] for ti in range(len(ids)) for li in columns if ti != li]
        values[LEGACY_MEASURES[stem]] = cells
    for ti, teacher in enumerate(ids):
        for li in columns:
            if ti != li:
                values["teacher"].append(teacher)
                values["learner"].append(ids[li])
    table = pd.DataFrame(values)
    table.insert(2, "gamma", GAMMA_BY_SWEEP[CALIBRATION_SWEEP])
    for name in table.columns[3:]:
        table[name] = pd.to_numeric(table[name], errors="coerce").astype(float)
    digests = {f"paper4_data/{p.name}": file_digest(p) for p in files.values()}
    return StudyPairSplit(split, GAMMA_BY_SWEEP[CALIBRATION_SWEEP], table, digests)
