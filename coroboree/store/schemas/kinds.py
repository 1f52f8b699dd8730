"""The registry of job kinds: name → code version and the tables each writes."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import pyarrow as pa

from coroboree.store.schemas.analysis import (
    ROBOT_AGGREGATES,
    SWEEP_BOOTSTRAP,
    SWEEP_DECOMPOSITION,
    SWEEP_INTERVALS,
    SWEEP_MIXED_MODEL,
    SWEEP_STATISTICS,
)
from coroboree.store.schemas.calibration import (
    CALIBRATED,
    CANDIDATES,
    STUDY_FREE,
    STUDY_FREE_TARGET,
)
from coroboree.store.schemas.culture import CHAIN_LINKS, SOCIETY_STATE, SOCIETY_SUMMARY
from coroboree.store.schemas.evolution import CHOSEN, FINAL, LOGBOOK, POPULATION, SELECTED
from coroboree.store.schemas.pairs import LEARNED_SIGNAL, PAIR_TRACE, PAIRS
from coroboree.store.schemas.robots import FREE_SUMMARY, FREE_TRACE, ROBOTS
from coroboree.store.schemas.sound import SOUND_ONSETS, SOUND_SIGNAL, SOUND_SUMMARY, SOUND_TEACHERS


@dataclass(frozen=True)
class JobKind:
    """A kind of job: its name in the store, its code version and the tables it writes.

    Bump ``version`` when the computation changes, so that old results are
    not reused (the version is part of every job key of the kind). Version 2
    of the simulating kinds: one instability rule (``bodies.kernels.unstable``)
    in both episode loops, the compiled one stopping at the frame it happens.
    Version 3 of ``pair``: z_L is recorded (and heard by the self-sync filter)
    at the feedback stages' last frame too, instead of 0 (``control.lif``).
    """

    name: str
    version: int
    tables: Mapping[str, pa.Schema]
    doc: str


LEGACY_ROBOTS = JobKind("legacy-robots", 1, {"robots": ROBOTS}, "the study's 36 published robots")
LEGACY_PAIRS = JobKind("legacy-pairs", 1, {"pairs": PAIRS}, "one published pair sweep (one Γ)")
EVOLVE = JobKind(
    "evolve",
    2,
    {"population": POPULATION, "logbook": LOGBOOK, "final": FINAL},
    "one NSGA-III locomotion run (one morphology, one run)",
)
REEVALUATE = JobKind("reevaluate", 2, {"final": FINAL}, "a run's final population re-evaluated")
SELECT = JobKind("select", 2, {"selected": SELECTED}, "Eq. 5's controllers of one run")
FILTER_EVOLVE = JobKind(
    "filter-evolve",
    2,
    {"population": POPULATION, "logbook": LOGBOOK, "final": FINAL, "chosen": CHOSEN},
    "filter evolution of one selected robot",
)
EVOLVED_ROBOTS = JobKind("robots", 1, {"robots": ROBOTS}, "the evolved robot set of a config")
RECORD_FREE = JobKind(
    "record-free", 2, {"summary": FREE_SUMMARY, "trace": FREE_TRACE}, "one robot's free run"
)
PAIR = JobKind(
    "pair",
    3,
    {"pair": PAIRS, "learned_signal": LEARNED_SIGNAL},
    "one teacher–learner pair through the protocol (learned_signal: only when asked for)",
)
PAIR_SWEEP = JobKind("pair-sweep", 1, {"pairs": PAIRS}, "the pair rows of one Γ, gathered")
PAIR_TRACE_KIND = JobKind("pair-trace", 1, {"trace": PAIR_TRACE}, "the time series of one pair")
STUDY_FREE_RUNS = JobKind(
    "study-free-runs",
    1,
    {"robots": STUDY_FREE, "free_target": STUDY_FREE_TARGET},
    "the study's published free-run measures (the calibration's only data)",
)
CALIBRATE = JobKind(
    "calibrate",
    2,
    {"candidates": CANDIDATES, "logbook": LOGBOOK, "best": CALIBRATED},
    "one morphology's body and step sensor fitted to the study's free runs",
)
PAIR_FIT = JobKind(
    "pair-fit",
    1,
    {"candidates": CANDIDATES, "best": CALIBRATED},
    "the calibration's second stage: body parameters fitted to the study's training split of pairs",
)
# Version 2 of analysis: the finding decomposed, the crossed bootstrap's intervals and the
# crossed random-effects model (issue 22), with the bootstrap's draws and seed as parameters.
ANALYSIS = JobKind(
    "analysis",
    2,
    {
        "statistics": SWEEP_STATISTICS,
        "robots": ROBOT_AGGREGATES,
        "decomposition": SWEEP_DECOMPOSITION,
        "bootstrap": SWEEP_BOOTSTRAP,
        "intervals": SWEEP_INTERVALS,
        "mixed_model": SWEEP_MIXED_MODEL,
    },
    "the study's statistics of one pair sweep, its per-robot aggregates, the finding "
    "decomposed and its intervals with robots as the unit of replication",
)
CHAIN = JobKind(
    "chain", 1, {"links": CHAIN_LINKS}, "one transmission chain: its links and their measures"
)
SOCIETY_ROUND = JobKind(
    "society-round",
    1,
    {"state": SOCIETY_STATE, "summary": SOCIETY_SUMMARY},
    "a robot society after one round of learning from neighbours",
)
SOUND = JobKind(
    "sound",
    1,
    {"summary": SOUND_SUMMARY, "onsets": SOUND_ONSETS, "signal": SOUND_SIGNAL},
    "a sound file's onsets as a teacher signal (keyed by its sha256 and the detection settings)",
)
SOUND_SWEEP = JobKind(
    "sound-sweep",
    1,
    {"pairs": PAIRS, "sounds": SOUND_TEACHERS},
    "the pairs of learners with sound teachers at one Γ, gathered, and the sounds",
)

KINDS: dict[str, JobKind] = {
    k.name: k
    for k in (
        LEGACY_ROBOTS,
        LEGACY_PAIRS,
        EVOLVE,
        REEVALUATE,
        SELECT,
        FILTER_EVOLVE,
        EVOLVED_ROBOTS,
        RECORD_FREE,
        PAIR,
        PAIR_SWEEP,
        PAIR_TRACE_KIND,
        STUDY_FREE_RUNS,
        CALIBRATE,
        PAIR_FIT,
        ANALYSIS,
        CHAIN,
        SOCIETY_ROUND,
        SOUND,
        SOUND_SWEEP,
    )
}

#: Kinds whose ``robots`` table lists robots (``--robots`` ids are looked up in them).
ROBOT_KINDS = (LEGACY_ROBOTS, EVOLVED_ROBOTS)
#: Kinds whose ``pairs`` table is a whole sweep (what analyze and report read).
SWEEP_KINDS = (LEGACY_PAIRS, PAIR_SWEEP)


def table_schema(kind: str, table: str) -> pa.Schema | None:
    """The schema of ``table`` of jobs of ``kind``; None for a kind this registry does not know."""
    k = KINDS.get(kind)
    return None if k is None else k.tables.get(table)
