"""What the CLI calls: typed functions of a config and a store; they return results, never print.

One module per family (study, pairs, culture, sound, evolution, pipeline, robot, bench,
calibration, store, report);
this package re-exports their public names, so ``from coroboree import api; api.run_pairs(...)``
reads the same whatever module holds a function. Progress (bars, stage lines) goes to the
:class:`~coroboree.pipeline.jobs.Progress` the caller hands in.
"""

from coroboree.api.bench import (
    BodyBench,
    EvolveBenchResult,
    GaitCheckResult,
    GenerationBench,
    PairsBench,
    bench_bodies,
    bench_evolve,
    bench_generations,
    bench_pairs,
    candidate_config,
    gait_check,
    parse_physics,
    with_physics,
)
from coroboree.api.calibration import (
    CalibrationResult,
    calibration_target,
    check_calibration,
    run_calibrate,
)
from coroboree.api.culture import (
    run_chains,
    run_society,
    society_summaries,
)
from coroboree.api.evolution import (
    evolved_robots,
    init_configs,
    run_evolve,
    run_filter_evolve,
    run_select,
)
from coroboree.api.pairs import (
    FreeRunsResult,
    LearnResult,
    PairsResult,
    SweepResult,
    check_gammas,
    learn_pair,
    record_free,
    robot_set,
    run_pairs,
    with_learned_stages,
)
from coroboree.api.pipeline import (
    RunResult,
    pipeline_dag,
    pipeline_status,
    run_pipeline,
)
from coroboree.api.report import build_report, report_inputs
from coroboree.api.robot import SimResult, simulate
from coroboree.api.sound import (
    SonifyResult,
    SoundPairsResult,
    SoundSweepResult,
    learn_from_sound,
    listen,
    listen_settings,
    run_sound_pairs,
    sonify,
)
from coroboree.api.store import (
    collect_garbage,
    existing_store,
    explain,
    sql_query,
    sql_schema,
)
from coroboree.api.study import (
    SweepAgreement,
    SweepStats,
    agreements,
    analyze,
    import_legacy,
    pair_sweeps,
)
