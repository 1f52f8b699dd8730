"""What the CLI calls: typed functions of a config and a store; they return results, never print.

One module per family (study, pairs, culture, sound, evolution, pipeline, robot, bench,
calibration, store, report); this package names their public functions and classes, so
``from coroboree import api; api.run_pairs(...)`` reads the same whatever module holds a
function. Progress (bars, stage lines) goes to the
:class:`~coroboree.pipeline.jobs.Progress` the caller hands in.

The names are resolved on first use (PEP 562, from :data:`_HOMES`): a command imports only the
families it calls, so ``coro status`` does not import the simulator, SciPy's signal package or
the report's plotting (about 3 s of imports that every command paid before). A new family adds
its public names to :data:`_HOMES`; ``tests/unit/test_api_names.py`` checks the table.
"""

from __future__ import annotations

import importlib
from typing import Any

#: Each public name and the module that holds it: a module of this package, or (a dotted
#: path) the pipeline's own function where the api would only pass its arguments on.
_HOMES: dict[str, str] = {
    "BodyBench": "bench",
    "EvolveBenchResult": "bench",
    "GaitCheckResult": "bench",
    "GenerationBench": "bench",
    "PairsBench": "bench",
    "bench_bodies": "bench",
    "bench_evolve": "bench",
    "bench_generations": "bench",
    "bench_pairs": "bench",
    "candidate_config": "bench",
    "gait_check": "bench",
    "parse_physics": "bench",
    "with_physics": "bench",
    "CalibrationResult": "calibration",
    "calibration_target": "coroboree.pipeline.calibration.run",
    "check_calibration": "calibration",
    "run_calibrate": "coroboree.pipeline.calibration.run",
    "PairFitResult": "calibration",
    "run_pair_fit": "calibration",
    "run_chains": "coroboree.pipeline.culture.run",
    "run_society": "coroboree.pipeline.culture.run",
    "society_summaries": "culture",
    "evolved_robots": "evolution",
    "init_configs": "evolution",
    "run_evolve": "evolution",
    "run_filter_evolve": "evolution",
    "run_select": "evolution",
    "FreeRunsResult": "pairs",
    "LearnResult": "pairs",
    "PairsResult": "pairs",
    "SweepResult": "pairs",
    "check_gammas": "coroboree.pipeline.social.run",
    "learn_pair": "pairs",
    "record_free": "pairs",
    "robot_set": "coroboree.pipeline.robotsets",
    "run_pairs": "pairs",
    "with_learned_stages": "pairs",
    "RunResult": "pipeline",
    "pipeline_dag": "pipeline",
    "pipeline_status": "pipeline",
    "run_pipeline": "pipeline",
    "build_report": "report",
    "report_inputs": "report",
    "SimResult": "robot",
    "simulate": "robot",
    "SonifyResult": "sound",
    "SoundPairsResult": "sound",
    "SoundSweepResult": "sound",
    "learn_from_sound": "sound",
    "listen": "coroboree.pipeline.sound.run",
    "listen_settings": "coroboree.pipeline.sound.run",
    "run_sound_pairs": "sound",
    "sonify": "sound",
    "collect_garbage": "store",
    "existing_store": "store",
    "explain": "store",
    "sql_query": "store",
    "sql_schema": "store",
    "SweepAgreement": "study",
    "SweepStats": "study",
    "agreements": "study",
    "analyze": "study",
    "import_legacy": "coroboree.pipeline.legacy_import",
    "pair_sweeps": "study",
}

__all__ = sorted(_HOMES)


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(home if "." in home else f"{__name__}.{home}"), name)
    globals()[name] = value  # the next lookup is a plain global
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOMES))
