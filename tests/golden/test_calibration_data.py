"""The calibration reads the study's free-run tables and nothing of its learning outcomes."""

from __future__ import annotations

import tomllib

import pytest

from coroboree import api
from coroboree.config import (
    CalibrationConfig,
    ExperimentConfig,
    RobotsConfig,
    RunnerConfig,
)
from coroboree.store.store import Store
from coroboree.study.legacy import CALIBRATION_STEMS, load_study_free_runs

pytestmark = pytest.mark.golden


def test_the_study_free_run_measures(legacy_dir):
    s = load_study_free_runs(legacy_dir)
    assert s.draggers == ("quad_17", "hex_04", "hex_07", "hex_09", "hex_11")
    assert len(s.robot_ids) == 36 and len(s.d_free_target) == 36 * 35
    assert s.free_period_s["hex_00"] == pytest.approx(0.51)  # cf. BODIES.md


def test_the_calibration_reads_only_the_free_run_tables(legacy_dir, tmp_path, files_read):
    cfg = ExperimentConfig(
        robots=RobotsConfig(legacy_path=str(legacy_dir)),
        calibration=CalibrationConfig(
            population=2, generations=2, seconds=10.0, hex={"kp": [9.0, 13.0]}
        ),
        runner=RunnerConfig(backend="sequential", workers=1),
        bodies={"quad": {"kp": 9.5, "sensor": {"debounce": 3}}, "hex": {"kp": 20.0}},
    )
    written = tmp_path / "cal.toml"
    res = api.run_calibrate(cfg, Store(tmp_path / "store"), morphology="hex", write=written)
    ((key, best),) = res.best
    assert best is not None and best["morphology"] == "hex" and best["evaluations"] == 3
    # the file keeps the config's quadruped (not calibrated here) and holds the new hexapod
    bodies = tomllib.loads(written.read_text())["bodies"]
    assert bodies["quad"] == {"kp": 9.5, "sensor": {"debounce": 3}}
    assert 9.0 <= bodies["hex"]["kp"] <= 13.0
    assert "quad: not calibrated here" in written.read_text()
    published = {p.name for p in files_read if p.parent.name == "paper4_data"}
    assert published == {f"singlet_adaptthresh4_{s}.txt" for s in CALIBRATION_STEMS}
    for forbidden in ("sync", "learn", "feedback"):
        assert not any(forbidden in name for name in published)


def test_the_study_robot_set_is_its_31(legacy_dir, tmp_path):
    cfg = ExperimentConfig(robots=RobotsConfig(legacy_path=str(legacy_dir)))
    robots = api.robot_set(cfg, Store(tmp_path), "study")
    ids = {r.robot_id for r in robots}
    assert len(ids) == 31
    assert not ids & {"quad_17", "hex_04", "hex_07", "hex_09", "hex_11"}


def test_teachers_on_other_bodies_give_the_pairs_their_signals(legacy_dir, tmp_path):
    """The ablation: teacher signals from one body set, learners on another."""
    from coroboree.config import ProtocolConfig
    from coroboree.pipeline import plan

    cfg = ExperimentConfig(
        robots=RobotsConfig(legacy_path=str(legacy_dir)),
        protocol=ProtocolConfig(seconds=10.0),
        teacher_bodies_from="other.toml",
        teacher_bodies={"hex": {"kp": 9.0, "sensor": {"debounce": 3}}},
        runner=RunnerConfig(backend="sequential", workers=1),
    )
    st = Store(tmp_path)
    res = api.record_free(cfg, st, "quad_01,hex_03")
    # the hexapod on two body sets, the quadruped (no teacher override) once
    assert res.teachers is not res.free and res.report.ran == 3
    t_hex, l_hex = res.teachers.keys["hex_03"], res.free.keys["hex_03"]
    assert t_hex != l_hex and res.teachers.keys["quad_01"] == res.free.keys["quad_01"]
    (to_quad,) = [
        p
        for p in plan.pair_specs(cfg, res.teachers, 10.0, res.free)
        if p.label == "hex_03->quad_01"
    ]
    assert to_quad.spec.inputs == {"teacher": t_hex, "learner": res.free.keys["quad_01"]}
    teacher_rec = st.record("record-free", t_hex)
    assert (
        teacher_rec.params["body"]["kp"] == 9.0
        and teacher_rec.params["body"]["sensor"]["debounce"] == 3
    )


def test_thinning_probabilities_fit_the_study_median_mean_input(legacy_dir, tmp_path):
    import numpy as np

    from coroboree.config import ProtocolConfig
    from coroboree.pipeline import plan
    from coroboree.pipeline.legacy_import import study_robot_ids, study_teacher_inputs
    from coroboree.pipeline.social.freerun import FreeRuns

    st = Store(tmp_path)
    api.import_legacy(legacy_dir, st)
    cfg = ExperimentConfig(
        robots=RobotsConfig(legacy_path=str(legacy_dir)),
        protocol=ProtocolConfig(teacher_signal="thinned"),
    )
    robots = api.robot_set(cfg, st, "study")
    loud = {r.robot_id: {"mean_input": 20.0 + i, "dragger": False} for i, r in enumerate(robots)}
    keep = plan.teacher_thinning(cfg, st, FreeRuns(tuple(robots), {}, loud))
    published, kept = study_teacher_inputs(st), study_robot_ids(st)
    for morph in ("quad", "hex"):
        ours = np.median([v["mean_input"] for k, v in loud.items() if k.startswith(morph)])
        theirs = np.median([published[r] for r in kept if r.startswith(morph)])
        assert keep[morph] == pytest.approx(theirs / ours) and 0 < keep[morph] < 1
    quiet = {k: {"mean_input": 0.6, "dragger": False} for k in loud}
    assert plan.teacher_thinning(cfg, st, FreeRuns(tuple(robots), {}, quiet)) == {
        "quad": 1.0,
        "hex": 1.0,
    }
    assert plan.teacher_thinning(ExperimentConfig(), st, FreeRuns(tuple(robots), {}, loud)) is None
