"""Every table schema of the store, and the registry of job kinds (name → version, tables).

Pair tables from the study's published data and from our own sweeps share one
schema, so one analysis reads both. Measures follow METHOD §6; the symbols of
the paper are given beside each column. Missing values are nulls.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import pyarrow as pa

ROBOTS = pa.schema(
    [
        pa.field("robot_id", pa.string(), nullable=False),
        pa.field("morphology", pa.string(), nullable=False),  # "quad" | "hex"
        pa.field("origin", pa.string(), nullable=False),  # "legacy" | "evolved"
        pa.field("source", pa.string()),  # file or job the genotype came from
        pa.field("run", pa.int32()),  # evolution run, when known
        pa.field("objective", pa.int32()),  # Eq. 5 objective it weights (1..4), when known
        pa.field("cpg_body", pa.list_(pa.int8()), nullable=False),
        pa.field("filter", pa.list_(pa.int8())),
        pa.field("base_period", pa.float64()),  # as published (see unit)
        pa.field("base_period_unit", pa.string()),  # "cpg" (CPG time units) | "s"
    ]
)

# The measures of one teacher–learner pair (METHOD §6). Periods in seconds,
# stability = autocorrelation peak height (0…1), heights normalised.
PAIR_MEASURES: dict[str, str] = {
    "mean_input": "mean of z_T",
    "mean_feedback": "mean of z_L in the self-synchronised stage",
    "free_height": "mean height, free stage",
    "sync_height": "mean height, sync stage",
    "learn_height": "mean height, learned stage",
    "free_period": "period, free stage (s)",
    "sync_period": "period, sync stage (s)",
    "learn_period": "period, learned stage (s)",
    "free_stability": "autocorrelation peak, free stage",
    "sync_stability": "autocorrelation peak, sync stage",
    "learn_stability": "autocorrelation peak, learned stage",
    "d_free_target": "d(x_F, z_T)",
    "d_sync_target": "d(x_S, z_T)",
    "d_sync_free": "d(x_S, x_F)",
    "d_learn_target": "d(x_L, z_T)",
    "d_learn_free": "d(x_L, x_F)",
    "d_learn_sync": "d(x_L, x_S)",
    "d_feedback_target": "d(z_L, z_T)",
    "learn_speed": "mean speed, learned stage (m/s)",
    "learn_turning": "mean turning rate, learned stage (rad/s)",
    "free_speed": "mean speed, free stage (m/s)",
    "free_turning": "mean turning rate, free stage (rad/s)",
    "final_threshold": "LIF threshold b at the end of the learned stage",
}

PAIRS = pa.schema(
    [
        pa.field("teacher", pa.string(), nullable=False),
        pa.field("learner", pa.string(), nullable=False),
        pa.field("teacher_morphology", pa.string(), nullable=False),
        pa.field("learner_morphology", pa.string(), nullable=False),
        pa.field("gamma", pa.float64(), nullable=False),  # LIF decay Γ, 1/s
        pa.field("status", pa.string(), nullable=False),  # "learned" | "no_delays" | "published"
        *[pa.field(name, pa.float64()) for name in PAIR_MEASURES],
        pa.field("delays_s", pa.list_(pa.list_(pa.float64()))),  # per limb, s
        pa.field("thresholds", pa.list_(pa.int32())),  # θ_i per limb
        pa.field("weights", pa.list_(pa.float64())),  # learned w_i per limb
    ]
)

# The study's file stems (singlet_adaptthreshN_<stem>.txt) and our columns.
LEGACY_MEASURES: dict[str, str] = {
    "mean_input": "mean_input",
    "mean_feedback": "mean_feedback",
    "free_height": "free_height",
    "sync_height": "sync_height",
    "learn_height": "learn_height",
    "free_period": "free_period",
    "sync_period": "sync_period",
    "learn_period": "learn_period",
    "free_autocorr": "free_stability",
    "sync_autocorr": "sync_stability",
    "learn_autocorr": "learn_stability",
    "free_target_diff": "d_free_target",
    "sync_target_diff": "d_sync_target",
    "sync_free_diff": "d_sync_free",
    "learn_target_diff": "d_learn_target",
    "learn_free_diff": "d_learn_free",
    "learn_sync_diff": "d_learn_sync",
    "feedback_target_diff": "d_feedback_target",
}


def table_from_rows(rows: Iterable[Mapping[str, Any]], schema: pa.Schema) -> pa.Table:
    """Build a table with exactly ``schema`` from dict rows; absent keys are null."""
    rows = list(rows)
    unknown = {k for r in rows for k in r} - set(schema.names)
    if unknown:
        raise ValueError(f"columns not in the schema: {sorted(unknown)}")
    columns = {name: [r.get(name) for r in rows] for name in schema.names}
    return pa.Table.from_pydict(columns, schema=schema)


# --- free runs (record-free) ------------------------------------------------------------

FREE_SUMMARY = pa.schema(
    [
        pa.field("robot_id", pa.string(), nullable=False),
        pa.field("morphology", pa.string(), nullable=False),
        pa.field("seed", pa.int64(), nullable=False),
        pa.field("mean_input", pa.float64()),  # mean of z_raw low-passed with the robot's own γ
        pa.field("period_s", pa.float64()),
        pa.field("fundamental_s", pa.float64()),
        pa.field("stability", pa.float64()),
        pa.field("mean_height", pa.float64()),
        pa.field("forward_m", pa.float64()),
        pa.field("sideways_m", pa.float64()),
        pa.field("speed_m_s", pa.float64()),
        pa.field("steps_per_foot", pa.list_(pa.int32())),
        pa.field("steps_per_period", pa.list_(pa.float64())),
        pa.field("dragger", pa.bool_(), nullable=False),
    ]
)

FREE_TRACE = pa.schema(
    [
        pa.field("frame", pa.int32(), nullable=False),
        pa.field("z_raw", pa.float64(), nullable=False),  # 50 × feet with a step event
        pa.field("events", pa.list_(pa.bool_()), nullable=False),  # per foot, body order
        pa.field("motor_re", pa.list_(pa.float64()), nullable=False),  # relu(A) per limb
        pa.field("motor_im", pa.list_(pa.float64()), nullable=False),  # relu(B) per limb
        pa.field("height", pa.float64(), nullable=False),  # normalised
        pa.field("x", pa.float64(), nullable=False),
        pa.field("y", pa.float64(), nullable=False),
        pa.field("heading", pa.float64(), nullable=False),
    ]
)

# --- one pair's time series (pair-trace) --------------------------------------------------

PAIR_TRACE = pa.schema(
    [
        pa.field("frame", pa.int32(), nullable=False),
        pa.field("z_teacher", pa.float64(), nullable=False),  # z_T
        pa.field("x_free", pa.float64(), nullable=False),  # x_F
        pa.field("x_sync", pa.float64(), nullable=False),  # x_S
        pa.field("x_learned", pa.float64()),  # x_L (null when feedback did not run)
        pa.field("z_learned", pa.float64()),  # z_L in the self-sync stage
        pa.field("weights", pa.list_(pa.float64())),  # w_i during weight learning
        pa.field("threshold", pa.float64()),  # b(t) in the self-sync stage
        pa.field("speed_free", pa.float64(), nullable=False),  # m/s
        pa.field("speed_learned", pa.float64()),
        pa.field("turning_free", pa.float64(), nullable=False),  # rad/s
        pa.field("turning_learned", pa.float64()),
    ]
)

# A learned gait as a teacher signal (a pair job's optional table, for transmission chains).
LEARNED_SIGNAL = pa.schema(
    [
        pa.field("frame", pa.int32(), nullable=False),
        pa.field("z_raw", pa.float64(), nullable=False),  # 50 × feet with a step event
        pa.field("events", pa.list_(pa.bool_()), nullable=False),  # per foot, self-sync stage
        pa.field("motor_re", pa.list_(pa.float64()), nullable=False),
        pa.field("motor_im", pa.list_(pa.float64()), nullable=False),
        pa.field("x_learned", pa.float64(), nullable=False),  # x_L: the learner's LPF step train
    ]
)

# --- evolution -----------------------------------------------------------------------------

POPULATION = pa.schema(
    [
        pa.field("generation", pa.int32(), nullable=False),
        pa.field("index", pa.int32(), nullable=False),
        pa.field("genes", pa.list_(pa.int8()), nullable=False),
        pa.field("objectives", pa.list_(pa.float64()), nullable=False),  # maximised
    ]
)
LOGBOOK = pa.schema(
    [
        pa.field("generation", pa.int32(), nullable=False),
        pa.field("evaluations", pa.int32(), nullable=False),
        pa.field("min", pa.list_(pa.float64()), nullable=False),
        pa.field("median", pa.list_(pa.float64()), nullable=False),
        pa.field("max", pa.list_(pa.float64()), nullable=False),
    ]
)
FINAL = pa.schema(
    [
        pa.field("index", pa.int32(), nullable=False),
        pa.field("genes", pa.list_(pa.int8()), nullable=False),
        pa.field("objectives", pa.list_(pa.float64()), nullable=False),  # F1..F4, median of k
    ]
)
SELECTED = pa.schema(
    [
        pa.field("robot_id", pa.string(), nullable=False),
        pa.field("morphology", pa.string(), nullable=False),
        pa.field("run", pa.int32(), nullable=False),
        pa.field("objective", pa.int32(), nullable=False),  # the m of Eq. 5 it weights (1..4)
        pa.field("index", pa.int32(), nullable=False),  # in the final population
        pa.field("cpg_body", pa.list_(pa.int8()), nullable=False),
        pa.field("objectives", pa.list_(pa.float64()), nullable=False),
        pa.field("z", pa.int32(), nullable=False),  # the Eq. 5 weight that separated the argmaxes
        pa.field("free_period_s", pa.float64(), nullable=False),  # 0: no periodic gait
    ]
)
CHOSEN = pa.schema(
    [
        pa.field("filter", pa.list_(pa.int8()), nullable=False),
        pa.field("scores", pa.list_(pa.float64()), nullable=False),  # one per stimulus ratio
        pa.field("mean_score", pa.float64(), nullable=False),
    ]
)


# --- body calibration ---------------------------------------------------------------------

STUDY_FREE = pa.schema(
    [
        pa.field("robot_id", pa.string(), nullable=False),
        pa.field("morphology", pa.string(), nullable=False),
        pa.field("mean_input", pa.float64()),  # as a teacher: mean over its learners
        pa.field("free_period_s", pa.float64()),  # as a learner (the study's reported lag)
        pa.field("free_height", pa.float64()),  # as a learner, the study's own units
    ]
)
STUDY_FREE_TARGET = pa.schema(
    [
        pa.field("teacher", pa.string(), nullable=False),
        pa.field("learner", pa.string(), nullable=False),
        pa.field("d_free_target", pa.float64(), nullable=False),  # d(x_F, z_T)
    ]
)
CANDIDATES = pa.schema(
    [
        pa.field("generation", pa.int32(), nullable=False),
        pa.field("index", pa.int32(), nullable=False),
        pa.field("x", pa.list_(pa.float64()), nullable=False),  # in the unit cube of the space
        pa.field("overrides", pa.string(), nullable=False),  # JSON: the body's overrides
        pa.field("loss", pa.float64(), nullable=False),
        pa.field("terms", pa.string(), nullable=False),  # JSON: weighted loss terms
        pa.field("targets", pa.string(), nullable=False),  # JSON: the target measures reached
    ]
)
CALIBRATED = pa.schema(
    [
        pa.field("morphology", pa.string(), nullable=False),
        pa.field("overrides", pa.string(), nullable=False),  # JSON, as [bodies.<m>] takes them
        pa.field("body", pa.string(), nullable=False),  # JSON: every body parameter
        pa.field("loss", pa.float64(), nullable=False),
        pa.field("terms", pa.string(), nullable=False),
        pa.field("targets", pa.string(), nullable=False),
        pa.field("evaluations", pa.int32(), nullable=False),
    ]
)


# --- analysis (one per sweep) ------------------------------------------------------------

_COUNTS = {"n_robots", "n_pairs", "feedback_ran", "sync_success_count", "learn_success_count"}
# METHOD §7's statistics of one sweep (``analysis.sweep_statistics``), in the order of
# `coro analyze --json`.
STAT_KEYS = (
    "gamma",
    "n_robots",
    "n_pairs",
    "feedback_ran",
    "sync_success_count",
    "sync_success",
    "learn_success_count",
    "learn_success",
    "learn_success_ran",
    "median_stability_sync",
    "median_stability_learned",
    "mannwhitney_p",
    "within_learner_std_sync",
    "within_teacher_std_sync",
    "within_learner_std_learned",
    "within_teacher_std_learned",
)
SWEEP_STATISTICS = pa.schema(
    [
        pa.field("sweep_kind", pa.string(), nullable=False),
        pa.field("sweep_key", pa.string(), nullable=False),
        *[pa.field(k, pa.int64() if k in _COUNTS else pa.float64()) for k in STAT_KEYS],
    ]
)
# Per robot and role over its pairs with kept partners (analysis.robot_aggregates).
ROBOT_AGGREGATES = pa.schema(
    [
        pa.field("robot_id", pa.string(), nullable=False),
        pa.field("morphology", pa.string(), nullable=False),
        pa.field("role", pa.string(), nullable=False),  # "teacher" | "learner"
        pa.field("kept", pa.bool_(), nullable=False),  # passes the foot-dragger rule
        pa.field("pairs", pa.int64(), nullable=False),
        pa.field("feedback_ran", pa.int64(), nullable=False),
        pa.field("sync_success", pa.int64(), nullable=False),
        pa.field("learn_success", pa.int64(), nullable=False),
        pa.field("median_sync_stability", pa.float64()),
        pa.field("median_learn_stability", pa.float64()),  # pairs with mean feedback > 0
        pa.field("median_d_sync_free", pa.float64()),
        pa.field("median_d_learn_free", pa.float64()),
        pa.field("mean_input", pa.float64()),  # as a teacher: mean over its learners
    ]
)


# --- transmission chains and societies (coro chain, coro society) -------------------------

# One row per link of a chain. d_origin = d(x_L,k, z_T,0): the learned gait against the
# chain's original rhythm; d_free_origin = d(x_F,k, z_T,0): the learner's own free gait against
# it (the null); d_teacher = d(x_L,k, z_T,k); d_free = d(x_L,k, x_F,k). Periods in s.
CHAIN_LINKS = pa.schema(
    [
        pa.field("chain", pa.int32(), nullable=False),
        pa.field("link", pa.int32(), nullable=False),  # 1 … length
        pa.field("origin", pa.string(), nullable=False),  # the robot whose free gait starts it
        pa.field("teacher", pa.string(), nullable=False),
        pa.field("learner", pa.string(), nullable=False),
        pa.field("learner_morphology", pa.string(), nullable=False),
        pa.field("pair_key", pa.string(), nullable=False),
        pa.field("status", pa.string(), nullable=False),  # "learned" | "broken"
        pa.field("success", pa.bool_(), nullable=False),  # d(x_L, x_F) > d(x_L, z_T)
        pa.field("sync_success", pa.bool_(), nullable=False),
        pa.field("mean_feedback", pa.float64()),
        pa.field("d_origin", pa.float64()),
        pa.field("d_free_origin", pa.float64(), nullable=False),
        pa.field("d_teacher", pa.float64()),
        pa.field("d_free", pa.float64()),
        pa.field("learn_period_s", pa.float64()),
        pa.field("learn_stability", pa.float64()),
        pa.field("origin_period_s", pa.float64(), nullable=False),
        pa.field("learner_free_period_s", pa.float64(), nullable=False),
    ]
)

# A society after one round: each robot's current gait (coroboree.method.culture.Gait) and what it
# did this round (null in round 0).
SOCIETY_STATE = pa.schema(
    [
        pa.field("round", pa.int32(), nullable=False),
        pa.field("robot", pa.string(), nullable=False),
        pa.field("morphology", pa.string(), nullable=False),
        pa.field("source", pa.string(), nullable=False),  # "own" | "learned"
        pa.field("gait_key", pa.string(), nullable=False),  # record-free or pair job
        pa.field("teacher", pa.string(), nullable=False),  # whom the gait came from ("" own)
        pa.field("origin", pa.string(), nullable=False),  # root of its lineage
        pa.field("hops", pa.int32(), nullable=False),
        pa.field("since", pa.int32(), nullable=False),  # round adopted (0: own)
        pa.field("period_s", pa.float64()),
        pa.field("stability", pa.float64()),
        pa.field("learned_from", pa.string()),  # this round's teacher
        pa.field("pair_key", pa.string()),  # this round's pair job
        pa.field("success", pa.bool_()),  # this round's learning succeeded
    ]
)
SOCIETY_SUMMARY = pa.schema(
    [
        pa.field("round", pa.int32(), nullable=False),
        pa.field("robots", pa.int32(), nullable=False),
        pa.field("period_clusters", pa.int32(), nullable=False),
        pa.field("mean_pairwise_d", pa.float64()),  # mean d between current gaits
        pa.field("adopted", pa.int32(), nullable=False),  # robots with a learned gait
        pa.field("successes", pa.int32(), nullable=False),  # learnings that succeeded this round
        pa.field("largest_origin", pa.string(), nullable=False),  # most widespread lineage
        pa.field("largest_size", pa.int32(), nullable=False),
    ]
)


# --- sounds as teachers (coro listen, coro pairs --teachers-wav) ---------------------------

# A sound file's onsets as a teacher signal (coroboree.method.audio): the file's sha256, its onsets,
# the impulse train fitted to a stage (looped or cut), its period and stability (s).
SOUND_SUMMARY = pa.schema(
    [
        pa.field("sha256", pa.string(), nullable=False),  # of the file's bytes
        pa.field("sample_rate", pa.int64(), nullable=False),  # Hz
        pa.field("channels", pa.int64(), nullable=False),
        pa.field("duration_s", pa.float64(), nullable=False),
        pa.field("n_onsets", pa.int64(), nullable=False),  # onsets found in the file
        pa.field("n_frames", pa.int64(), nullable=False),  # the stage the signal is fitted to
        pa.field("length_rule", pa.string(), nullable=False),  # "loop" | "cut" | "exact"
        pa.field("impulses", pa.int64(), nullable=False),  # onsets in the fitted signal
        pa.field("impulse", pa.float64(), nullable=False),  # z_raw per onset
        pa.field("mean_input", pa.float64(), nullable=False),  # mean z_raw (≈ mean z_T, any γ)
        pa.field("period_s", pa.float64(), nullable=False),  # audio.sound_period; 0: none
        pa.field("peak_period_s", pa.float64(), nullable=False),  # the highest peak's lag
        pa.field("stability", pa.float64(), nullable=False),  # the highest peak's height
    ]
)
SOUND_ONSETS = pa.schema(
    [
        pa.field("time_s", pa.float64(), nullable=False),  # from the start of the file
        pa.field("strength", pa.float64(), nullable=False),  # librosa's onset strength
    ]
)
SOUND_SIGNAL = pa.schema(
    [
        pa.field("frame", pa.int32(), nullable=False),
        pa.field("z_raw", pa.float64(), nullable=False),  # impulse × onsets in the frame
        pa.field("onsets", pa.int32(), nullable=False),
    ]
)
# The sound teachers of a sound sweep: the teacher id its pair rows use, its sound job.
SOUND_TEACHERS = pa.schema(
    [
        pa.field("teacher", pa.string(), nullable=False),
        pa.field("sound_key", pa.string(), nullable=False),
        *SOUND_SUMMARY,
    ]
)


# --- the job kinds ---------------------------------------------------------------------------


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
ANALYSIS = JobKind(
    "analysis",
    1,
    {"statistics": SWEEP_STATISTICS, "robots": ROBOT_AGGREGATES},
    "METHOD §7's statistics of one pair sweep and its per-robot aggregates",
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
