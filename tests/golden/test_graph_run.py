"""``coro run`` executes the graph ``coro status`` lists: after a run on a fresh store, every
stage of the run is done, the jobs the store holds are exactly the jobs status lists, and the
calibration branch (``[calibration]``, run by ``coro calibrate``) is shown but not run."""

from __future__ import annotations

import json
from pathlib import Path

from coroboree import api
from coroboree.config import load_config
from coroboree.pipeline.stages import config_stages
from coroboree.store import schemas
from coroboree.store.store import Store
from tests.conftest import REPO

ROBOTS = ["quad_01", "quad_05", "hex_03"]


def study_subset(folder: Path, legacy: Path) -> Path:
    """configs/study.toml (with its [calibration]) on three of its robots, 10 s stages, Γ = 10."""
    path = folder / "subset.toml"
    path.write_text(
        f"extends = {json.dumps(str(REPO / 'configs' / 'study.toml'))}\n"
        'name = "subset"\n'
        f"[robots]\nids = {json.dumps(ROBOTS)}\nlegacy_path = {json.dumps(str(legacy))}\n"
        "[protocol]\nseconds = 10.0\ngammas = [10.0]\n"
        '[runner]\nbackend = "loky"\nworkers = 2\n',
        encoding="utf-8",
    )
    return path


def stored_keys(store: Store) -> set[str]:
    """Every done job of the store, by key."""
    return {rec.key for kind in schemas.KINDS for rec in store.iter_records(kind)}


def test_run_executes_exactly_the_graph_that_status_lists(legacy_dir, tmp_path):
    cfg = load_config(study_subset(tmp_path, legacy_dir))
    store = Store(tmp_path / "store")
    result = api.run_pipeline(cfg, store, report_dir=tmp_path / "report")
    assert result.ok
    rows = api.pipeline_status(cfg, store)
    run_rows = [r for r in rows if not r["branch"]]
    assert all(r["done"] == r["jobs"] and not r["missing"] for r in run_rows), rows
    names = [r["stage"] for r in run_rows]
    for stage in ("import-legacy", "record-free", "pairs Γ=10", "pair-sweep Γ=10", "analysis Γ=10"):
        assert stage in names, names
    branch = [r for r in rows if r["branch"]]
    assert [r["stage"] for r in branch] == ["calibrate"] and branch[0]["branch"] == "calibration"
    assert not list(store.iter_records(schemas.CALIBRATE.name)), "the branch is not run"
    listed = {s.key for st in config_stages(cfg, store) if not st.branch for s in st.specs}
    assert stored_keys(store) == listed
    assert result.graph.ran == listed  # every one of them ran in this run
    stages = config_stages(cfg, store)
    where = {s.key: st.name for st in stages for s in st.specs}
    for st in stages:  # the edges coro dag draws before any job is known cover the jobs' inputs
        sources = {where.get(k, "?") for s in st.specs for k in s.inputs.values()} - {st.name}
        assert sources <= set(st.after), (st.name, sources, st.after)
    robots = {r.robot_id for r in result.free.free.robots}
    assert robots == set(ROBOTS)  # the config's ids, not the study's 31
    pairs = next(r for r in rows if r["stage"] == "pairs Γ=10")
    assert pairs["jobs"] == len(result.free.stepping) * (len(result.free.stepping) - 1)
    again = api.run_pipeline(cfg, store, report_dir=tmp_path / "report")  # nothing left to do
    assert not again.graph.ran
    assert [r.already_done for r in again.reports()] == [r.total for r in again.reports()]
