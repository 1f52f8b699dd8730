"""``coro bench`` as a sub-app: every invocation of the one-command days still works (the name
after options, ``bodies``, no name at all), each sub-command takes only its own options."""

from __future__ import annotations

import pytest
from coroboree.cli.commands.bench import name_first
from coroboree.cli.main import app
from typer.testing import CliRunner

from coroboree.pipeline.bench.evolution import EvolveBenchResult
from coroboree.pipeline.bench.frames import PairsBench

VALUES = {"--config", "--store", "--physics", "--pairs", "--seconds"}


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        ([], []),
        (["evolve"], ["evolve"]),
        (["--config", "paper", "evolve"], ["evolve", "--config", "paper"]),
        (["--json", "pairs", "--pairs", "3"], ["pairs", "--json", "--pairs", "3"]),
        (["--seconds=5", "physics"], ["physics", "--seconds=5"]),
        (
            ["--physics", "a=1", "--physics", "b=2", "gaits"],
            ["gaits", "--physics", "a=1"] + ["--physics", "b=2"],
        ),
        (["--seconds", "1", "--json"], ["--seconds", "1", "--json"]),
        (["--", "evolve"], ["--", "evolve"]),
    ],
)
def test_name_first(args, expected):
    assert name_first(args, VALUES) == expected


@pytest.fixture
def calls(monkeypatch):
    """The api's bench functions replaced by recorders: which ran, with what."""
    from coroboree import api

    seen: list[tuple[str, tuple, dict]] = []

    def recorder(name, result):
        def record(*args, **kw):
            seen.append((name, args, kw))
            return result

        monkeypatch.setattr(api, name, record)

    recorder("bench_bodies", [])
    recorder("bench_pairs", PairsBench(pairs=1, frames=10, seconds=1.0, sweep_pairs=2, workers=1))
    recorder("bench_evolve", EvolveBenchResult(benches=(), frames={}, hours={}))
    recorder("bench_generations", [])
    return seen


def invoke(tmp_path, *args: str):
    return CliRunner().invoke(app, [*args, "--store", str(tmp_path / "store")])


@pytest.mark.parametrize(
    "args",
    [
        ["bench"],
        ["bench", "physics"],
        ["bench", "bodies"],
        ["bench", "--seconds", "2", "--robots", "quad_01"],
        ["bench", "--seconds", "2", "physics", "--robots", "quad_01"],
        ["bench", "bodies", "--seconds", "2", "--robots", "quad_01"],
    ],
)
def test_without_a_name_and_by_either_name_the_physics_bench_runs(tmp_path, calls, args):
    r = invoke(tmp_path, *args)
    assert r.exit_code == 0, r.output
    [(name, call, _)] = calls
    assert name == "bench_bodies"
    seconds = 2.0 if "--seconds" in args else 60.0
    assert call[2:4] == ("quad_01" if "--robots" in args else "", seconds)


@pytest.mark.parametrize(
    ("args", "called", "check"),
    [
        (["bench", "pairs", "--pairs", "3"], "bench_pairs", lambda a, k: a[2:] == ("", 3)),
        (["bench", "--pairs", "3", "pairs"], "bench_pairs", lambda a, k: a[2:] == ("", 3)),
        (["bench", "--config", "quick", "pairs"], "bench_pairs", lambda a, k: a[0].name == "quick"),
        (["bench", "evolve", "--individuals", "2"], "bench_evolve", lambda a, k: a[1] == 2),
        (
            ["bench", "--physics", "timestep=0.0075", "evolve"],
            "bench_evolve",
            lambda a, k: k["physics"]["quad"] == {"timestep": 0.0075},
        ),
        (
            ["bench", "generation", "--generations", "3"],
            "bench_generations",
            lambda a, k: a[1] == 3,
        ),
        (
            ["bench", "--json", "--config", "paper", "generation"],
            "bench_generations",
            lambda a, k: a[0].name == "paper",
        ),
    ],
)
def test_each_name_runs_its_bench_with_options_before_or_after_it(
    tmp_path, calls, args, called, check
):
    r = invoke(tmp_path, *args)
    assert r.exit_code == 0, r.output
    [(name, call, kw)] = calls
    assert name == called and check(call, kw)


def test_json_before_the_name_applies(tmp_path, calls):
    r = invoke(tmp_path, "bench", "--json", "pairs")
    assert r.exit_code == 0, r.output
    assert r.output.startswith("{\n")


@pytest.mark.parametrize(
    "args", [["bench", "evolve", "--seconds", "3"], ["bench", "generation", "--robots", "x"]]
)
def test_a_name_takes_only_its_own_options(tmp_path, calls, args):
    r = invoke(tmp_path, *args)
    assert r.exit_code == 2
    assert not calls


@pytest.mark.parametrize("args", [["bench", "frobnicate"], ["bench", "--json", "frobnicate"]])
def test_an_unknown_name_is_one_error_line(tmp_path, calls, args):
    r = invoke(tmp_path, *args)
    assert r.exit_code == 2  # a usage error, like an unknown command
    assert r.output == (
        "coro: usage error: unknown benchmark 'frobnicate'; "
        "expected 'bodies', 'pairs', 'evolve', 'generation' or 'gaits' (see 'coro bench --help')\n"
    )
    assert not calls
