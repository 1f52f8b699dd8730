"""Result types know their JSON: ``coro bench … --json`` and ``coro sql --schema --json`` print
their ``to_dict()``, whose keys are pinned here (the output contract)."""

from __future__ import annotations

import json
import math

from coroboree.method.equivalence import CountCheck, Equivalence, MeasureCheck, Runs
from coroboree.pipeline.bench.evolution import EvolveBench, EvolveBenchResult, GenerationBench
from coroboree.pipeline.bench.frames import BodyBench, PairsBench
from coroboree.pipeline.bench.gaitcheck import GaitCheckResult
from coroboree.store.sql import ViewInfo

BUILDERS = {
    "bench_bodies": "coroboree.cli.commands.bench_output",
    "bench_pairs": "coroboree.cli.commands.bench_output",
    "bench_evolve": "coroboree.cli.commands.bench_output",
    "bench_gaits": "coroboree.cli.commands.bench_output",
    "bench_generations": "coroboree.cli.commands.bench_output",
    "sql_schema": "coroboree.cli.commands.store",
}


def builder(name: str):
    """The CLI's printer ``name`` (it prints ``json.dumps`` of the result's ``to_dict()``)."""
    import importlib

    return getattr(importlib.import_module(BUILDERS[name]), name)


def same_as_cli(capsys, name: str, args: tuple, expected: str) -> None:
    builder(name)(*args)
    assert capsys.readouterr().out == expected


def dumped(data, **kw) -> str:
    return json.dumps(data, indent=1, **kw) + "\n"


def body_benches() -> list[BodyBench]:
    profile = (("position", 0.25), ("collision", 0.125))
    return [
        BodyBench("quad_01", "quad", 133, 5000.5, 4000.25, 900.0, "reference", 3, profile),
        BodyBench("quad_01", "quad", 133, 7000.0, 5000.0, 950.0, "candidate", 2, ()),
    ]


def test_bench_bodies_json(capsys):
    results = body_benches()
    same_as_cli(
        capsys,
        "bench_bodies",
        (results, True),
        dumped([r.to_dict() for r in results]),
    )
    assert list(results[0].to_dict()) == [
        "robot_id",
        "morphology",
        "frames",
        "physics_fps",
        "closed_loop_fps",
        "python_loop_fps",
        "physics",
        "steps_per_frame",
        "profile",
        "ratio",
    ]
    assert results[0].to_dict()["profile"] == {"position": 0.25, "collision": 0.125}


def test_bench_pairs_json(capsys):
    r = PairsBench(12, 12 * 3 * 4000, 30.5, 930, 2)
    same_as_cli(
        capsys,
        "bench_pairs",
        (r, 4000, True),
        dumped(r.to_dict()),
    )
    assert list(r.to_dict()) == [
        "pairs",
        "frames",
        "seconds",
        "sweep_pairs",
        "workers",
        "frames_per_second",
        "projected_sweep_seconds",
    ]


def evolve_result(candidate: bool) -> EvolveBenchResult:
    sides = ("reference", "candidate") if candidate else ("reference",)
    benches = tuple(
        EvolveBench(m, 16, 1000, 2.0, 1.25, 2, 1, side) for m in ("quad", "hex") for side in sides
    )
    frames = {"quick": {"locomotion": 10, "reevaluate": 4, "filters": 6}}
    hours = {"quick": {2: 1.5, 16: 0.25}}
    return EvolveBenchResult(benches, frames, hours, {"quick": {2: 0.75}} if candidate else None)


def test_bench_evolve_json(capsys):
    for candidate in (False, True):
        res = evolve_result(candidate)
        same_as_cli(
            capsys,
            "bench_evolve",
            (res, True),
            dumped(res.to_dict()),
        )
        keys = ["bodies", "frames", "hours"] + (["candidate_hours"] if candidate else [])
        assert list(res.to_dict()) == keys
    assert list(res.benches[0].to_dict()) == [
        "morphology",
        "individuals",
        "frames_per_individual",
        "individuals_per_s_one_worker",
        "individuals_per_s_all_workers",
        "workers",
        "parallel_efficiency",
        "frames_per_s_one_worker",
        "scored_worst",
        "physics",
    ]


def test_bench_generations_json(capsys):
    results = [
        GenerationBench("quad", 20, 1000, 2, (3.5, 2.25)),
        GenerationBench("hex", 20, 900, 2, (4.0,)),
    ]
    same_as_cli(
        capsys,
        "bench_generations",
        (results, "quick", True),
        dumped([r.to_dict() for r in results]),
    )
    assert list(results[0].to_dict()) == [
        "morphology",
        "population",
        "frames_per_individual",
        "workers",
        "seconds",
        "frames_per_s",
    ]


def equivalence(spearman: float, falls: tuple[str, ...]) -> Equivalence:
    measures = (
        MeasureCheck("mean_input", "quad", 18, spearman, 2.0, 2.05),
        MeasureCheck("period_s", "hex", 2, math.nan, 0.0, 0.5),  # NaN and an infinite change
    )
    counts = (CountCheck("sync_success_count", 40.0, 42.5), CountCheck("learn_success_count", 3, 9))
    return Equivalence(("quad_01", "hex_03"), 3, measures, (), falls, (), ("hex_03",), counts)


def test_bench_gaits_json(capsys):
    ref = Runs(({}, {}), ((), ()), ({"n_pairs": 90}, {"n_pairs": 88}))
    res = GaitCheckResult(
        equivalence(0.97, ("quad_01",)),
        equivalence(0.9, ()),
        {"quad": {"timestep": 0.0075}, "hex": {}},
        ("quad_01", "hex_03"),
        10.0,
        ref,
    )
    same_as_cli(capsys, "bench_gaits", (res, True), dumped(res.to_dict()))
    data = res.to_dict()
    assert list(data) == [
        "physics",
        "replicates",
        "robots",
        "pair_robots",
        "gamma",
        "pairs_per_sweep",
        "within_noise",
        "candidate",
        "null",
    ]
    assert data["within_noise"] is res.within_noise
    assert list(data["candidate"]) == [
        "equivalent",
        "measures",
        "falls_reference",
        "falls_candidate",
        "failed_reference",
        "failed_candidate",
        "pairs",
    ]
    assert list(data["candidate"]["measures"][0]) == [
        "measure",
        "morphology",
        "robots",
        "spearman",
        "median_reference",
        "median_candidate",
        "median_change",
        "passed",
    ]
    assert data["candidate"]["measures"][1]["spearman"] is None
    assert data["candidate"]["measures"][1]["median_change"] is None
    assert list(data["candidate"]["pairs"][0]) == ["count", "reference", "candidate", "passed"]


def test_sql_schema_json(capsys):
    infos = [
        ViewInfo("jobs", ["job_kind", "job_key"], ["VARCHAR", "VARCHAR"], 3, 3, "every done job"),
        ViewInfo("robots", ["robot_id"], ["VARCHAR"], 0, 0, "the robots — Γ"),
    ]
    same_as_cli(
        capsys,
        "sql_schema",
        (infos, True),
        dumped([v.to_dict() for v in infos], ensure_ascii=False),
    )
    assert list(infos[0].to_dict()) == ["view", "jobs", "rows", "holds", "columns"]
    assert infos[0].to_dict()["columns"][0] == {"name": "job_kind", "type": "VARCHAR"}
