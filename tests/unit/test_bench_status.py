"""scripts/bench_status.py: its synthetic store is one the pipeline could have written (pair
jobs, one real sweep per Γ block, its analysis), and --json holds every call it times."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

from coroboree.pipeline import analysis as analysis_jobs
from coroboree.store import schemas
from coroboree.store.store import Store

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def bench():
    """scripts/bench_status.py as a module (scripts/ is not a package)."""
    spec = importlib.util.spec_from_file_location(
        "bench_status", REPO / "scripts" / "bench_status.py"
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules["bench_status"] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    yield module
    del sys.modules["bench_status"]


def test_every_block_gets_its_sweep_and_analysis(bench, tmp_path, monkeypatch):
    monkeypatch.setattr(bench, "PAIRS", bench.PAIRS[:10])  # Γ blocks of 10 pairs
    built = bench.build(tmp_path, 25)
    store = Store(tmp_path)
    assert len(built.pairs) == len({s.key for s in built.pairs}) == 25
    assert [r.params["gamma"] for r in built.sweeps] == [5.0, 10.0, 15.0]
    for rec, first in zip(built.sweeps, (0, 10, 20), strict=True):
        pairs = built.pairs[first : first + 10]
        assert list(rec.ingredients["inputs"].values()) == [s.key for s in pairs]
        rows = store.read_table(rec, "pairs")
        stored = [store.read_table(store.record(s.kind, s.key), "pair") for s in pairs]
        assert rows.to_pylist() == [r for t in stored for r in t.to_pylist()]
        assert set(rows.column("gamma").to_pylist()) == {rec.params["gamma"]}
        assert rec.done["info"]["config"] == bench.CONFIG.name
    for spec, rec in zip(built.analyses, built.sweeps, strict=True):
        assert spec == analysis_jobs.analysis_spec(rec)
        assert store.status(spec) == "done"
    # the teacher's stand-in free-run key is the same in each of its pairs
    teachers = {s.params["teacher_id"]: s.inputs["teacher"] for s in built.pairs}
    assert all(s.inputs["teacher"] == teachers[s.params["teacher_id"]] for s in built.pairs)
    assert {r["kind"]: r["done"] for r in store.summary()} == {
        schemas.PAIR.name: 25,
        schemas.PAIR_SWEEP.name: 3,
        schemas.ANALYSIS.name: 3,
    }


def test_json_holds_every_call_and_mode(bench, tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert bench.main(["--jobs", "12", "--store", str(tmp_path / "s"), "--json", str(out)]) == 0
    result = json.loads(out.read_text(encoding="utf-8"))
    assert (result["n"], result["sweep_jobs"], result["analysis_jobs"]) == (12, 1, 1)
    assert result["jobs"] == 14
    assert set(result["write_s"]) == {"pairs", "sweeps", "analyses", "total"}
    got = {(c["call"], c["mode"]) for c in result["calls"]}
    cold_warm = {"state record, cold", "state record, warm"}
    verify = {"verify, 1st call", "verify, 2nd call"}
    folding = {"state record, folding"}
    want = {(c, m) for c in ("summary", "status") for m in cold_warm | verify | folding}
    want |= {(c, m) for c in ("sql", "gc", "report") for m in cold_warm}
    assert got == want and len(result["calls"]) == len(want)
    assert all(c["seconds"] >= 0 for c in result["calls"])
    start = result["batch_stat"]
    assert start["available"] == (sys.platform == "linux") and start["start_s"] > 0
    assert "report   state record, warm" in capsys.readouterr().out
    # a kept store is reused: nothing new is written the second time
    before = sorted(p.name for p in (tmp_path / "s" / "jobs" / schemas.PAIR.name).rglob("*"))
    assert result["pairs_written"] == 12
    again = tmp_path / "again.json"
    assert bench.main(["--jobs", "12", "--store", str(tmp_path / "s"), "--json", str(again)]) == 0
    assert json.loads(again.read_text(encoding="utf-8"))["pairs_written"] == 0
    after = sorted(p.name for p in (tmp_path / "s" / "jobs" / schemas.PAIR.name).rglob("*"))
    assert before == after
