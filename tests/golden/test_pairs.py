"""The pair sweep at a tiny scale on three of the study's robots: run, resume, fail, analyze."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from coroboree import api
from coroboree.config import RunnerConfig, load_config
from coroboree.pipeline.social import pairs
from coroboree.store.schemas import PAIRS
from coroboree.store.store import Store
from tests.conftest import assert_usage_error, coro

pytestmark = pytest.mark.golden

ROBOTS = "quad_01,quad_05,hex_03"


@pytest.fixture(scope="module")
def config(legacy_dir, tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("cfg") / "tiny.toml"
    path.write_text(
        f'name = "tiny"\n[robots]\nsource = "legacy"\nlegacy_path = "{legacy_dir}"\n'
        "[protocol]\nseconds = 10.0\ngammas = [10.0]\n"
    )
    return path


@pytest.fixture(scope="module")
def swept(config, tmp_path_factory) -> Path:
    store = tmp_path_factory.mktemp("store")
    r = coro("pairs", str(config), "--robots", ROBOTS, "--store", str(store))
    assert r.returncode == 0, r.stderr
    assert "6 pairs, 0 already done, 6 run, 0 failed" in r.stdout
    return store


def test_sweep_table(swept):
    (path,) = list((swept / "jobs" / "pair-sweep").rglob("pairs.parquet"))
    table = pq.read_table(path)
    assert table.schema.equals(PAIRS, check_metadata=False)
    rows = table.to_pylist()
    assert len(rows) == 6
    assert {(r["teacher"], r["learner"]) for r in rows} == {
        (t, lr) for t in ROBOTS.split(",") for lr in ROBOTS.split(",") if t != lr
    }
    for r in rows:
        assert r["status"] in ("learned", "no_delays")
        assert r["d_sync_free"] >= 0 and 0 <= r["sync_stability"] <= 1
        if r["status"] == "learned":
            assert len(r["weights"]) == len(r["delays_s"]) == len(r["thresholds"])
            assert r["d_learn_free"] is not None and r["mean_feedback"] is not None
        else:
            assert r["d_learn_free"] is None and r["weights"] is None


def test_a_finished_sweep_runs_nothing(swept, config):
    r = coro("pairs", str(config), "--robots", ROBOTS, "--store", str(swept))
    assert r.returncode == 0 and "6 pairs, 6 already done, 0 run" in r.stdout


def test_analyze_reads_our_sweep(swept):
    r = coro("analyze", "--store", str(swept), "--json")
    assert r.returncode == 0, r.stderr
    ours = [s for s in json.loads(r.stdout) if s["n_pairs"] == 6]
    assert len(ours) == 1 and ours[0]["n_robots"] == 3


def test_failed_pair_is_recorded_and_retried_only_with_resume(config, tmp_path, monkeypatch):
    cfg = dataclasses.replace(
        load_config(config), runner=RunnerConfig(backend="sequential", workers=1)
    )
    st = Store(tmp_path)
    real = pairs.simulate_pair
    calls = []

    def flaky(spec, store):
        calls.append(spec.params["teacher_id"] + "->" + spec.params["learner_id"])
        if calls[-1] == "hex_03->quad_01":
            raise RuntimeError("injected failure")
        return real(spec, store)

    monkeypatch.setattr(pairs, "simulate_pair", flaky)
    res = api.run_pairs(cfg, st, source=ROBOTS)
    rep, key = res.sweeps[0].report, res.sweeps[0].sweep_key
    assert [f[0] for f in rep.failed] == ["hex_03->quad_01"] and "injected failure" in rep.failed[
        0
    ][2]
    assert rep.ran == 6 and key is None and not res.ok
    calls.clear()
    res = api.run_pairs(cfg, st, source=ROBOTS)
    assert calls == [] and not res.ok
    monkeypatch.setattr(pairs, "simulate_pair", lambda *a: (calls.append("retry"), real(*a))[1])
    res = api.run_pairs(cfg, st, source=ROBOTS, resume=True)
    assert res.ok and res.sweeps[0].sweep_key is not None
    # the failed pair once, then once more per trace job of the now whole sweep's telling pairs
    assert calls == ["retry"] * (1 + res.sweeps[0].traces.ran) and res.sweeps[0].traces.ran > 0


def test_learn_one_pair_with_its_figure(config, tmp_path):
    png = tmp_path / "pair.png"
    r = coro(
        "learn",
        "quad_01",
        "hex_03",
        "--config",
        str(config),
        "--store",
        str(tmp_path / "s"),
        "--plot",
        str(png),
    )
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000


@pytest.mark.parametrize(
    "args,needle",
    [
        (["pairs", "{cfg}", "--robots", "quad_01,nobody"], "unknown robot 'nobody'"),
        (["pairs", "{cfg}", "--robots", "quad_01,quad_01"], "lists a robot twice"),
        (["learn", "quad_01", "quad_01", "--config", "{cfg}"], "the same robot"),
    ],
)
def test_bad_input_is_one_line(config, tmp_path, args, needle):
    r = coro(*[a.replace("{cfg}", str(config)) for a in args], "--store", str(tmp_path))
    assert r.returncode == 1, (r.stdout, r.stderr)
    assert (
        needle in r.stderr
        and len(r.stderr.strip().splitlines()) == 1
        and "Traceback" not in r.stderr
    )


def test_bad_gamma_is_the_same_usage_error_in_pairs_and_learn(config, tmp_path):
    for value in ("0", "ten", "-1"):
        for args in (["pairs", str(config), "--robots", ROBOTS], ["learn", "quad_01", "hex_03"]):
            r = coro(*args, "--gamma", value, "--store", str(tmp_path / "s"))
            assert_usage_error(r, f"'--gamma': expected a number > 0, got '{value}'")
    assert not (tmp_path / "s").exists()


def test_variants_sweep_the_same_pairs_and_share_the_papers_jobs(swept, config):
    """`--learned-stage paper,afo,rehearse` over a done paper sweep: the paper's six pairs are
    found done (their keys are the paper's), each variant gets a sweep of its own over the
    same pairs with the same synchronised stage, and a different learned stage."""
    r = coro(
        "pairs",
        str(config),
        "--robots",
        ROBOTS,
        "--store",
        str(swept),
        "--learned-stage",
        "paper,afo,rehearse",
    )
    assert r.returncode == 0, r.stderr
    assert "Γ=10 paper: 6 pairs, 6 already done, 0 run" in r.stdout
    assert "Γ=10 afo: 6 pairs, 0 already done, 6 run" in r.stdout
    st = Store(swept)
    tables = {}
    for rec in st.iter_records("pair-sweep"):
        variant = rec.params["protocol"].get("learned_stage", "paper")
        df = st.read_table(rec, "pairs").to_pandas().sort_values(["teacher", "learner"])
        tables[variant] = df.reset_index(drop=True)
    assert set(tables) == {"paper", "afo", "rehearse"}
    for variant in ("afo", "rehearse"):
        assert tables[variant]["sync_stability"].equals(tables["paper"]["sync_stability"])
        assert tables[variant]["d_sync_free"].equals(tables["paper"]["d_sync_free"])
        ran = tables["paper"]["status"] == "learned"
        assert (
            not tables[variant]
            .loc[ran, "learn_stability"]
            .equals(tables["paper"].loc[ran, "learn_stability"])
        )
