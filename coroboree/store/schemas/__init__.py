"""Every table schema of the store, and the registry of job kinds (name → version, tables).

One module per family of tables: ``robots`` (robot sets, free runs), ``pairs`` (pair rows,
traces, learned signals), ``evolution``, ``calibration``, ``analysis``, ``culture`` (chains,
societies), ``sound``; ``kinds`` registers the job kinds (``KINDS``, ``table_schema``) and
``rows`` builds a table of one schema. Declarations only (no I/O): the science may import
this package (the one piece of the store it may import). Every name is re-exported here, so
``from coroboree.store import schemas; schemas.PAIR`` reads the same whatever module holds it.
"""

from coroboree.store.schemas.analysis import (
    DECOMPOSITION_SECTIONS,
    ROBOT_AGGREGATES,
    STAT_KEYS,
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
from coroboree.store.schemas.culture import (
    CHAIN_LINKS,
    SOCIETY_STATE,
    SOCIETY_SUMMARY,
)
from coroboree.store.schemas.evolution import (
    CHOSEN,
    FINAL,
    LOGBOOK,
    POPULATION,
    SELECTED,
)
from coroboree.store.schemas.kinds import (
    ANALYSIS,
    CALIBRATE,
    CHAIN,
    EVOLVE,
    EVOLVED_ROBOTS,
    FILTER_EVOLVE,
    KINDS,
    LEGACY_PAIRS,
    LEGACY_ROBOTS,
    PAIR,
    PAIR_FIT,
    PAIR_SWEEP,
    PAIR_TRACE_KIND,
    RECORD_FREE,
    REEVALUATE,
    ROBOT_KINDS,
    SELECT,
    SOCIETY_ROUND,
    SOUND,
    SOUND_SWEEP,
    STUDY_FREE_RUNS,
    SWEEP_KINDS,
    JobKind,
    table_schema,
)
from coroboree.store.schemas.pairs import (
    LEARNED_SIGNAL,
    LEGACY_MEASURES,
    PAIR_MEASURES,
    PAIR_TRACE,
    PAIRS,
)
from coroboree.store.schemas.robots import (
    FREE_SUMMARY,
    FREE_TRACE,
    ROBOTS,
)
from coroboree.store.schemas.rows import (
    table_from_rows,
)
from coroboree.store.schemas.sound import (
    SOUND_ONSETS,
    SOUND_SIGNAL,
    SOUND_SUMMARY,
    SOUND_TEACHERS,
)

__all__ = [
    "ANALYSIS",
    "CALIBRATE",
    "CALIBRATED",
    "CANDIDATES",
    "CHAIN",
    "CHAIN_LINKS",
    "CHOSEN",
    "DECOMPOSITION_SECTIONS",
    "EVOLVE",
    "EVOLVED_ROBOTS",
    "FILTER_EVOLVE",
    "FINAL",
    "FREE_SUMMARY",
    "FREE_TRACE",
    "JobKind",
    "KINDS",
    "LEARNED_SIGNAL",
    "LEGACY_MEASURES",
    "LEGACY_PAIRS",
    "LEGACY_ROBOTS",
    "LOGBOOK",
    "PAIR",
    "PAIRS",
    "PAIR_MEASURES",
    "PAIR_FIT",
    "PAIR_SWEEP",
    "PAIR_TRACE",
    "PAIR_TRACE_KIND",
    "POPULATION",
    "RECORD_FREE",
    "REEVALUATE",
    "ROBOTS",
    "ROBOT_AGGREGATES",
    "ROBOT_KINDS",
    "SELECT",
    "SELECTED",
    "SOCIETY_ROUND",
    "SOCIETY_STATE",
    "SOCIETY_SUMMARY",
    "SOUND",
    "SOUND_ONSETS",
    "SOUND_SIGNAL",
    "SOUND_SUMMARY",
    "SOUND_SWEEP",
    "SOUND_TEACHERS",
    "STAT_KEYS",
    "STUDY_FREE",
    "STUDY_FREE_RUNS",
    "STUDY_FREE_TARGET",
    "SWEEP_BOOTSTRAP",
    "SWEEP_DECOMPOSITION",
    "SWEEP_INTERVALS",
    "SWEEP_KINDS",
    "SWEEP_MIXED_MODEL",
    "SWEEP_STATISTICS",
    "table_from_rows",
    "table_schema",
]
