"""The study's robots and sound: their free runs sonified and listened to again, and a robot of
the study learning from the shipped 120 bpm loop (on the calibrated bodies of configs/study.toml)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from coroboree import api
from coroboree.config import RunnerConfig, load_config
from coroboree.pipeline import plan
from coroboree.pipeline.robotsets import find_robot
from coroboree.pipeline.social.freerun import load_free
from coroboree.store import schemas
from coroboree.store.store import Store
from tests.conftest import REPO

pytestmark = pytest.mark.golden


@pytest.fixture(scope="module")
def cfg(legacy_dir):
    base = load_config(REPO / "configs" / "study.toml")
    return dataclasses.replace(
        base,
        robots=dataclasses.replace(base.robots, legacy_path=str(legacy_dir)),
        runner=RunnerConfig(backend="sequential", workers=1),
    )


@pytest.mark.parametrize("robot", ["quad_01", "hex_03"])
def test_sonify_listen_round_trip_on_the_study_robots(tmp_path, cfg, robot):
    st = Store(tmp_path / "store")
    wav = tmp_path / f"{robot}.wav"
    res = api.sonify(cfg, st, robot, wav)  # imports the study's robots into the empty store
    (rec,) = [r for r in st.iter_records(schemas.RECORD_FREE.name) if r.params["robot_id"] == robot]
    steps = np.flatnonzero(load_free(st, rec).events.any(axis=1))
    assert res.left_events > 300
    heard = api.listen(cfg, st, wav)
    found = np.flatnonzero(heard.tables["signal"]["onsets"].to_numpy())
    assert np.abs(steps[:, None] - found[None, :]).min(axis=1).max() <= 1
    assert np.abs(found[:, None] - steps[None, :]).min(axis=1).max() <= 1


def test_a_study_robot_learns_from_the_120_bpm_loop(tmp_path, cfg):
    st = Store(tmp_path / "store")
    out = api.learn_from_sound(cfg, st, REPO / "examples" / "loop-120bpm.wav", "quad_01", 10.0)
    row = out.row
    assert row["teacher"] == "loop-120bpm" and row["teacher_morphology"] == "sound"
    assert row["mean_input"] == pytest.approx(1.5, rel=0.05)
    (pair,) = st.iter_records(schemas.PAIR.name)
    assert pair.params["teacher_source"] == "sound"
    assert pair.params["stage_seed"] is not None  # the study's per-pair stage seeds
    assert st.status(plan.free_specs(cfg, [find_robot(st, "quad_01")])["quad_01"]) == ("done")
    # the learner entrains to the beat in the sync stage (0.48 s: the authors' convention)
    assert abs(row["sync_period"] - 0.5) <= 0.03


def test_sound_pairs_run_every_learned_stage_variant(tmp_path, cfg):
    """``coro pairs --teachers-wav … --learned-stage paper,afo``: one sound sweep per variant,
    each over the same pairs with its own learned stage (before, only the first ran)."""
    folder = tmp_path / "sounds"
    folder.mkdir()
    (folder / "loop.wav").write_bytes((REPO / "examples" / "loop-120bpm.wav").read_bytes())
    short = dataclasses.replace(cfg.protocol, seconds=10.0, gammas=(10.0,))
    two = dataclasses.replace(cfg, protocol=short)
    two = api.with_learned_stages(two, ["paper", "afo"])
    st = Store(tmp_path / "store")
    res = api.run_sound_pairs(two, st, folder, source="quad_01,hex_03")
    assert res.ok
    assert [s.learned_stage for s in res.sweeps] == ["paper", "afo"]
    assert len({s.sweep_key for s in res.sweeps}) == 2
    stages = {
        rec.params["protocol"].get("learned_stage", "paper")
        for rec in st.iter_records(schemas.SOUND_SWEEP.name)
    }
    assert stages == {"paper", "afo"}
    pairs = [
        rec.params["protocol"].get("learned_stage", "paper") for rec in st.iter_records("pair")
    ]
    assert sorted(pairs) == ["afo", "afo", "paper", "paper"]  # 2 learners × 1 sound × 2 variants
