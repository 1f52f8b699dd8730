"""Bad input at the command line: one line, exit 1 (usage errors 2), no traceback, store untouched."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.conftest import (
    assert_one_line_error,
    assert_usage_error,
    coro,
    random_genotypes,
    snapshot,
)


@pytest.fixture(scope="module")
def robots(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("robots")
    out = []
    for morph, seed in (("quad", 1), ("hex", 2)):
        cb, f = random_genotypes(morph, seed)
        path = folder / f"{morph}_random.json"
        path.write_text(json.dumps({"morphology": morph, "cpg_body": cb, "filter": f}))
        out.append(path)
    return tuple(out)


@pytest.fixture
def store(tmp_path, robots) -> Path:
    """A store holding one done job, to check that bad commands leave it alone."""
    st = tmp_path / "store"
    cfg = tmp_path / "ok.toml"
    cfg.write_text("[protocol]\nseconds = 10.0\n[runner]\nbackend = 'sequential'\n")
    r = coro("record-free", str(cfg), "--robots", f"{robots[0]},{robots[1]}", "--store", str(st))
    assert r.returncode == 0, r.stderr
    return st


@pytest.mark.parametrize(
    "text,needle",
    [
        ("[protocol\n", "malformed TOML"),
        ("[protocol]\nsecs = 60\n", "protocol.secs: unknown key"),
        ("[protocol]\nseconds = 'a minute'\n", "protocol.seconds: expected a number"),
        ("[protocol]\nseconds = 1.0\n", "protocol.seconds: must be at least 10 s"),
        ("[runner]\nbackend = 'spark'\n", "runner.backend: unknown backend"),
        (
            "[protocol]\nlearned_stages = ['paper', 'forever']\n",
            "protocol.learned_stages: expected each of",
        ),
    ],
)
def test_bad_config(tmp_path, store, robots, text, needle):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    before = snapshot(store)
    assert_one_line_error(
        coro("pairs", str(cfg), "--robots", f"{robots[0]},{robots[1]}", "--store", str(store)),
        needle,
    )
    assert snapshot(store) == before


def test_unknown_backend_option(tmp_path, store, robots):
    cfg = tmp_path / "ok.toml"
    before = snapshot(store)
    r = coro(
        "pairs",
        str(cfg),
        "--robots",
        f"{robots[0]},{robots[1]}",
        "--store",
        str(store),
        "--backend",
        "spark",
    )
    assert_one_line_error(r, "unknown backend 'spark'")
    assert snapshot(store) == before


def test_unknown_learned_stage_option(tmp_path, store, robots):
    before = snapshot(store)
    r = coro(
        "pairs",
        str(tmp_path / "ok.toml"),
        "--robots",
        f"{robots[0]},{robots[1]}",
        "--store",
        str(store),
        "--learned-stage",
        "paper,forever",
    )
    assert_one_line_error(r, "--learned-stage: expected each of")
    assert "'forever'" in r.stderr
    assert snapshot(store) == before


def test_unreachable_scheduler(tmp_path, robots):
    cfg = tmp_path / "ok.toml"
    cfg.write_text("[protocol]\nseconds = 10.0\n")
    r = coro(
        "record-free",
        str(cfg),
        "--robots",
        f"{robots[0]},{robots[1]}",
        "--store",
        str(tmp_path / "s"),
        "--scheduler",
        "tcp://127.0.0.1:9",
    )
    assert_one_line_error(r, "cannot reach the Dask scheduler at tcp://127.0.0.1:9")


def test_missing_store(tmp_path):
    assert_one_line_error(coro("report", "--store", str(tmp_path / "nope")), "does not exist")
    assert_one_line_error(coro("analyze", "--store", str(tmp_path / "nope")), "does not exist")
    (tmp_path / "empty").mkdir()
    assert_one_line_error(coro("analyze", "--store", str(tmp_path / "empty")), "no pair sweeps")
    assert not (tmp_path / "nope").exists()


def test_missing_config(tmp_path):
    assert_one_line_error(
        coro("run", str(tmp_path / "none.toml"), "--store", str(tmp_path)), "config file not found"
    )


def test_usage_errors_exit_2(tmp_path):
    assert coro("pairs").returncode == 2
    assert coro("sim", "x", "--seconds", "abc").returncode == 2
    assert coro("frobnicate").returncode == 2


def test_sim_bad_robots(tmp_path, robots, store):
    before = snapshot(store)
    assert_one_line_error(
        coro("sim", "no_such_robot", "--store", str(store)), "unknown robot 'no_such_robot'"
    )
    short = tmp_path / "short.json"
    short.write_text(json.dumps({"morphology": "hex", "cpg_body": [1] * 10, "filter": None}))
    assert_one_line_error(coro("sim", str(short), "--store", str(store)), "genes, expected 37")
    high = tmp_path / "high.json"
    cb, _ = random_genotypes("quad", 3)
    high.write_text(json.dumps({"morphology": "quad", "cpg_body": [12] + cb[1:]}))
    assert_one_line_error(coro("sim", str(high), "--store", str(store)), "outside 0..10")
    assert_usage_error(
        coro("sim", str(robots[0]), "--seconds", "0", "--store", str(store)),
        "Invalid value for '--seconds': expected a number > 0, got '0'",
    )
    assert snapshot(store) == before


def test_sim_prints_the_summary(robots, tmp_path):
    png = tmp_path / "run.png"
    r = coro(
        "sim", str(robots[1]), "--seconds", "3", "--plot", str(png), "--store", str(tmp_path / "s")
    )
    assert r.returncode == 0, r.stderr
    for word in ("distance", "speed", "mean height", "period", "stability", "steps/period"):
        assert word in r.stdout
    assert png.read_bytes()[:4] == b"\x89PNG"


NUMBER = "expected a number > 0, got"
WHOLE = "expected a whole number ≥ 1, got"


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["sim", "quad_01", "--drive", "nan"], "'--drive': expected a number in (0, 2], got 'nan'"),
        (["sim", "quad_01", "--drive", "inf"], "'--drive': expected a number in (0, 2], got 'inf'"),
        (["sim", "quad_01", "--drive", "2.5"], "'--drive': expected a number in (0, 2], got '2.5'"),
        (["sim", "quad_01", "--drive", "0"], "'--drive': expected a number in (0, 2], got '0'"),
        (["sim", "quad_01", "--seconds", "-3"], f"'--seconds': {NUMBER} '-3'"),
        (["sim", "quad_01", "--seconds", "-inf"], f"'--seconds': {NUMBER} '-inf'"),
        (["sim", "quad_01", "--direction", "nan"], "'--direction': expected a finite number"),
        (["sim", "quad_01", "--seed", "-1"], "'--seed': expected a whole number ≥ 0, got '-1'"),
        (["sim", "quad_01", "--seed", "1.5"], "'--seed': expected a whole number ≥ 0, got '1.5'"),
        (["learn", "quad_01", "hex_03", "--gamma", "nan"], f"'--gamma': {NUMBER} 'nan'"),
        (["learn", "quad_01", "hex_03", "--gamma", "-10"], f"'--gamma': {NUMBER} '-10'"),
        (["learn", "quad_01", "hex_03", "--gamma", "abc"], f"'--gamma': {NUMBER} 'abc'"),
        (["pairs", "configs/quick.toml", "--gamma", "abc"], f"'--gamma': {NUMBER} 'abc'"),
        (["pairs", "configs/quick.toml", "--gamma", "10,inf"], f"'--gamma': {NUMBER} 'inf'"),
        (["pairs", "configs/quick.toml", "--gamma", "nan"], f"'--gamma': {NUMBER} 'nan'"),
        (["pairs", "configs/quick.toml", "--gamma", "5,,10"], f"'--gamma': {NUMBER} ''"),
        (["pairs", "configs/quick.toml", "--workers", "0"], f"'--workers': {WHOLE} '0'"),
        (["chain", "configs/chain.toml", "--chains", "0"], f"'--chains': {WHOLE} '0'"),
        (["society", "configs/society.toml", "--size", "-1"], "'--size': expected a whole"),
        (["bench", "pairs", "--pairs", "0"], f"'--pairs': {WHOLE} '0'"),
        (["bench", "bodies", "--seconds", "nan"], f"'--seconds': {NUMBER} 'nan'"),
        (["bench", "physics", "--seconds", "nan"], f"'--seconds': {NUMBER} 'nan'"),
        (["bench", "--seconds", "-1"], f"'--seconds': {NUMBER} '-1'"),
        (["bench", "--pairs", "0", "pairs"], f"'--pairs': {WHOLE} '0'"),
        (["bench", "frobnicate"], "unknown benchmark 'frobnicate'"),
        (["frobnicate"], "No such command 'frobnicate'"),
        (["sim", "quad_01", "--bogus"], "No such option: --bogus"),
    ],
)
def test_bad_option_values_are_one_usage_error_before_any_work(tmp_path, args, needle):
    """The same mistake gets the same words and exit code 2 in every command."""
    store = tmp_path / "store"
    assert_usage_error(coro(*args, "--store", str(store)), needle)
    assert not store.exists()  # nothing was written, not even the store's folder


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[protocol]\nseconds = -60.0\n", "protocol.seconds"),
        ("[protocol]\ngammas = [10.0, 0.0]\n", "protocol.gammas"),
        ("[protocol]\ndrive = nan\n", "protocol.drive: expected a finite number"),
        ("[protocol]\ngammas = [inf]\n", "protocol.gammas[0]: expected a finite number"),
        ("[runner]\nworkers = 0\n", "runner.workers"),
        ("[evolution]\npopulation = 0\n", "evolution.population"),
        ("[evolution]\nstage_seconds = -inf\n", "evolution.stage_seconds"),
        ("[filter_evolution]\nseconds = 0.0\n", "filter_evolution.seconds"),
    ],
)
def test_config_values_that_make_no_sense_are_refused(tmp_path, text, needle):
    config = tmp_path / "bad.toml"
    config.write_text('name = "bad"\n' + text)
    store = tmp_path / "store"
    assert_one_line_error(coro("record-free", str(config), "--store", str(store)), needle)
    assert not store.exists()
