"""Sounds as teachers and steps as sound: click tracks made here, onsets on the 15 ms frames,
periods by the gaits' estimator, the loop/cut rule, sonify → listen, sound pairs and sweeps."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from coroboree import api
from coroboree.config import load_config
from coroboree.errors import CoroError
from coroboree.method import sound as audio
from coroboree.pipeline.sound import jobs as sound
from coroboree.robot.control.params import FRAME_SECONDS
from coroboree.store import schemas
from coroboree.store.store import Store
from tests.conftest import (
    REPO,
    assert_one_line_error,
    assert_usage_error,
    coro,
    random_genotypes,
    snapshot,
)

SHORT_CONFIG = "[protocol]\nseconds = 10.0\ngammas = [10.0]\n[runner]\nbackend = 'sequential'\n"


def write_click(path: Path, bpm: float, seconds: float, **kw) -> np.ndarray:
    """A click track written as a 16-bit WAV; its click times (s)."""
    y, times = audio.click_track(bpm, seconds, **kw)
    audio.write_wav(path, y)
    return times


@pytest.fixture(scope="module")
def robots(tmp_path_factory) -> tuple[Path, Path]:
    """Two genotype files of random robots that step (a quadruped and a hexapod)."""
    folder = tmp_path_factory.mktemp("robots")
    out = []
    for morph, seed in (("quad", 2), ("hex", 3)):
        cb, f = random_genotypes(morph, seed)
        path = folder / f"{morph}_r{seed}.json"
        path.write_text(json.dumps({"morphology": morph, "cpg_body": cb, "filter": f}))
        out.append(path)
    return tuple(out)


@pytest.fixture
def short_cfg(tmp_path):
    path = tmp_path / "short.toml"
    path.write_text(SHORT_CONFIG)
    return load_config(path)


# --- listening ------------------------------------------------------------------------------


@pytest.mark.parametrize("bpm", [100.0, 120.0, 150.0])
@pytest.mark.parametrize(
    "drop,jitter_s", [(0.0, 0.0), (0.1, 0.0), (0.0, 0.01), (0.15, 0.01)], ids=str
)
def test_click_track_period_within_one_frame(tmp_path, bpm, drop, jitter_s):
    path = tmp_path / "click.wav"
    write_click(path, bpm, 60.0, drop=drop, jitter_s=jitter_s, seed=3)
    heard = sound.listen_file(path, sound.ListenSettings())
    s = heard.summary
    assert s["length_rule"] == "exact" and s["n_frames"] == 4000
    assert abs(s["period_s"] - 60.0 / bpm) <= FRAME_SECONDS, s
    assert s["stability"] > 0.4
    # the teacher's period as a pair job reads it (pipeline.teachers): the same estimator
    assert audio.sound_period(heard.z_raw) * FRAME_SECONDS == pytest.approx(s["period_s"])


def test_120_bpm_is_half_a_second(tmp_path):
    path = tmp_path / "click120.wav"
    write_click(path, 120.0, 60.0)
    s = sound.listen_file(path, sound.ListenSettings()).summary
    assert abs(s["period_s"] - 0.5) <= FRAME_SECONDS
    assert s["mean_input"] == pytest.approx(50.0 * 120 / 4000)


def test_onsets_land_on_their_frames(tmp_path):
    path = tmp_path / "click.wav"
    times = write_click(path, 150.0, 20.0, jitter_s=0.01, seed=5)
    heard = sound.listen_file(path, sound.ListenSettings(n_frames=1333))
    found = heard.onset_times
    assert len(found) == len(times)
    assert np.max(np.abs(found - times)) < 0.5 * FRAME_SECONDS  # the first click at 0 s too
    frames = np.flatnonzero(heard.tables["signal"]["onsets"].to_numpy())
    expected = np.rint(times / FRAME_SECONDS).astype(int)
    assert len(frames) == len(expected) and np.abs(frames - expected).max() <= 1
    assert set(heard.z_raw) <= {0.0, audio.IMPULSE}


def test_length_rule_loops_short_and_cuts_long(tmp_path):
    short, long = tmp_path / "short.wav", tmp_path / "long.wav"
    write_click(short, 120.0, 4.0)  # two bars: a seamless loop
    write_click(long, 120.0, 70.0)
    looped = sound.listen_file(short, sound.ListenSettings())
    cut = sound.listen_file(long, sound.ListenSettings())
    assert looped.summary["length_rule"] == "loop" and looped.summary["n_onsets"] == 8
    assert cut.summary["length_rule"] == "cut" and cut.summary["n_onsets"] == 140
    assert looped.summary["impulses"] == cut.summary["impulses"] == 120
    a, b = np.flatnonzero(looped.z_raw), np.flatnonzero(cut.z_raw)
    assert np.abs(a - b).max() <= 1  # the loop does not drift
    assert looped.summary["period_s"] == pytest.approx(0.495)


def test_onset_counts_loop_from_times():
    counts = audio.onset_counts(np.array([0.0, 0.2]), 0.6, 100)  # 1.5 s in frames of 15 ms
    assert np.flatnonzero(counts).tolist() == [0, 13, 40, 53, 80, 93]  # 0, 0.2, 0.6 … 1.4 s
    assert audio.onset_counts(np.array([0.0, 2.0]), 3.0, 100).sum() == 1  # cut at 1.5 s
    assert audio.length_rule(1.5, 100) == "exact"


def test_sound_key_is_the_content_and_the_settings(tmp_path):
    a, b = tmp_path / "a.wav", tmp_path / "b.wav"
    write_click(a, 120.0, 4.0)
    b.write_bytes(a.read_bytes())
    ka = sound.listen_file(a, sound.ListenSettings()).spec.key
    assert sound.listen_file(b, sound.ListenSettings()).spec.key == ka  # the name is not in it
    assert sound.listen_file(a, sound.ListenSettings(impulse=100.0)).spec.key != ka
    assert sound.listen_file(a, sound.ListenSettings(n_frames=2000)).spec.key != ka


# --- sonify → listen --------------------------------------------------------------------------


def test_sonify_listen_round_trip_recovers_step_times(tmp_path, short_cfg, robots):
    st = Store(tmp_path / "store")
    for robot in robots:
        out = tmp_path / f"{robot.stem}.wav"
        res = api.sonify(short_cfg, st, str(robot), out)
        assert res.left_events == res.right_events > 30
        steps = None
        for rec in st.iter_records(schemas.RECORD_FREE.name):
            if rec.params["robot_id"] == robot.stem:
                events = np.array(st.read_table(rec, "trace")["events"].to_pylist())
                steps = np.flatnonzero(events.any(axis=1))
        assert steps is not None
        heard = api.listen(short_cfg, st, out)
        assert heard.summary["sample_rate"] == audio.OUT_RATE and heard.summary["channels"] == 2
        found = np.flatnonzero(heard.tables["signal"]["onsets"].to_numpy())
        # every step time within one frame of an onset and every onset within one of a step
        assert np.abs(steps[:, None] - found[None, :]).min(axis=1).max() <= 1
        assert np.abs(found[:, None] - steps[None, :]).min(axis=1).max() <= 1
        assert len(found) >= 0.9 * len(steps)


def test_sonified_events_are_heard_at_their_frames():
    rng = np.random.default_rng(4)
    events = rng.random((1000, 6)) < 0.04  # six feet, many steps one frame apart
    y = audio.sonify_events(events)
    found, _ = audio.detect_onsets(audio.Sound(y, audio.OUT_RATE, 1), audio.OnsetSettings())
    frames = np.rint(found / FRAME_SECONDS).astype(int)
    steps = np.flatnonzero(events.any(axis=1))
    assert np.abs(steps[:, None] - frames[None, :]).min(axis=1).max() <= 1
    assert np.abs(frames[:, None] - steps[None, :]).min(axis=1).max() <= 1


# --- sound teachers -----------------------------------------------------------------------------


def test_learn_from_a_wav_stores_a_sound_pair(tmp_path, robots):
    from coroboree.method.social import ProtocolParams
    from coroboree.pipeline.social.pairs import compute_trace, pair_spec, trace_spec

    cfg = tmp_path / "short.toml"
    cfg.write_text(SHORT_CONFIG)
    wav = tmp_path / "beat.wav"
    write_click(wav, 120.0, 4.0)
    st = tmp_path / "store"
    r = coro(
        "learn", "--teacher-wav", str(wav), str(robots[1]), "--config", str(cfg), "--store", str(st)
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f"beat -> {robots[1].stem}")
    store = Store(st)
    (rec,) = store.iter_records(schemas.PAIR.name)
    (snd,) = store.iter_records(schemas.SOUND.name)
    assert (
        rec.params["teacher_source"] == "sound" and rec.ingredients["inputs"]["teacher"] == snd.key
    )
    row = store.read_table(rec, "pair").to_pylist()[0]
    assert row["teacher"] == "beat" and row["teacher_morphology"] == "sound"
    assert row["mean_input"] == pytest.approx(1.5, rel=0.05)
    assert compute_trace(trace_spec(rec.key), store)["trace"].num_rows == 667  # the rerun agrees
    # an ordinary pair's key has no teacher source (keys of robot pairs are unchanged)
    plain = pair_spec("a", "k1", "b", "k2", ProtocolParams(), "paper")
    assert "teacher_source" not in plain.params


def test_sound_sweep_report_and_sonified_pair(tmp_path, short_cfg, robots):
    from coroboree.api import build_report

    folder = tmp_path / "wavs"
    folder.mkdir()
    write_click(folder / "b120.wav", 120.0, 4.0)
    write_click(folder / "b100.wav", 100.0, 4.8)
    st = Store(tmp_path / "store")
    source = f"{robots[0]},{robots[1]}"
    res = api.run_sound_pairs(short_cfg, st, folder, source=source)
    assert res.ok and len(res.learners) == 2
    (sw,) = res.sweeps
    rec = st.record(schemas.SOUND_SWEEP.name, sw.sweep_key)
    pairs, sounds = sound.load_sound_sweep(st, rec)
    assert len(pairs) == 4 and sorted(sounds["teacher"]) == ["b100", "b120"]
    out = sound.sound_outcomes(pairs, sounds)
    assert out["learners"].tolist() == [2, 2]
    assert (out["sync_success"] <= out["learners"]).all()
    assert (out["learn_success"] <= out["feedback_ran"]).all()
    assert not list(st.iter_records(schemas.PAIR_SWEEP.name))  # not a robot sweep
    again = api.run_sound_pairs(short_cfg, st, folder, source=source)
    assert again.sweeps[0].report.ran == 0 and again.sweeps[0].sweep_key == sw.sweep_key
    index = build_report(st, tmp_path / "report")
    html = index.read_text()
    assert "learning from sound" in html and "b120" in html
    assert (tmp_path / "report" / f"sound-{sw.sweep_key[:8]}.png").stat().st_size > 0
    # a pair key: the teacher (the sound) left, the learner's sync stage right
    pair_key = next(k for n, k in rec.ingredients["inputs"].items() if n.startswith("pair"))
    wav = tmp_path / "pair.wav"
    son = api.sonify(short_cfg, st, pair_key[:10], wav, "sync")
    import soundfile as sf

    data, sr = sf.read(wav)
    assert sr == audio.OUT_RATE and data.shape[1] == 2
    assert son.left_events == {"b100": 17, "b120": 20}[son.left.split(" ")[0]]  # beats in 10 s


# --- the shipped examples -----------------------------------------------------------------------


def test_examples_are_the_generated_loops(tmp_path):
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_loops", REPO / "examples" / "make_loops.py")
    make_loops = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_loops)
    for path in make_loops.main(tmp_path):
        shipped = REPO / "examples" / path.name
        assert shipped.read_bytes() == path.read_bytes()
        assert shipped.stat().st_size < 300_000
        bpm = make_loops.LOOPS[path.name]
        s = sound.listen_file(shipped, sound.ListenSettings()).summary
        assert s["length_rule"] == "loop"
        assert abs(s["period_s"] - 60.0 / bpm) <= FRAME_SECONDS


# --- errors users can cause ---------------------------------------------------------------------


@pytest.fixture
def store_dir(tmp_path) -> Path:
    st = tmp_path / "store"
    wav = tmp_path / "ok.wav"
    write_click(wav, 120.0, 4.0)
    assert coro("listen", str(wav), "--store", str(st)).returncode == 0
    return st


def test_errors_are_one_line_and_store_nothing(tmp_path, store_dir, robots):
    bad = tmp_path / "bad.wav"
    bad.write_bytes(b"RIFF not really a wave file")
    silent = tmp_path / "silent.wav"
    audio.write_wav(silent, np.zeros(44100))
    empty = tmp_path / "empty"
    empty.mkdir()
    cfg = tmp_path / "short.toml"
    cfg.write_text(SHORT_CONFIG)
    s = ["--store", str(store_dir)]
    before = snapshot(store_dir)
    cases = [
        (("listen", str(tmp_path / "missing.wav")), "cannot read"),
        (("listen", str(bad)), "cannot read"),
        (("listen", str(silent)), "no onsets found"),
        (("listen", str(tmp_path)), "is a folder"),
        (("pairs", str(cfg), "--teachers-wav", str(empty)), "no .wav files"),
        (("pairs", str(cfg), "--teachers-wav", str(tmp_path / "nope")), "is not a folder"),
        (("sonify", "nobody", "--out", str(tmp_path / "x.wav")), "unknown robot 'nobody'"),
        (("sonify", "abcdef", "--out", str(tmp_path / "x.wav")), "no pair job with a key starting"),
        (("sonify", str(robots[0]), "--out", str(tmp_path / "x.wav"), "--stage", "x"), "--stage"),
        (("sonify", str(robots[0]), "--out", str(tmp_path / "x.wav"), "--stage", "sync"), "alone"),
        (("learn", "--teacher-wav", str(bad), str(robots[0])), "cannot read"),
    ]
    for args, needle in cases:
        assert_one_line_error(coro(*args, *s), needle)
    # a missing or extra argument is a usage error (exit 2), as Typer's own
    assert_usage_error(
        coro("learn", "--teacher-wav", str(silent), "a", "b", *s), "give only the LEARNER"
    )
    assert_usage_error(coro("learn", "quad_01", *s), "Missing argument 'LEARNER'")
    bad_impulse = coro("listen", str(silent), "--impulse", "0", *s)
    assert_usage_error(bad_impulse, "'--impulse': expected a number > 0, got '0'")
    assert snapshot(store_dir) == before
    assert not (tmp_path / "x.wav").exists()


def test_listen_settings_refuse_nonsense():
    with pytest.raises(CoroError, match="positive"):
        sound.ListenSettings(impulse=-1.0)


def test_a_failing_learn_pair_leaves_its_failed_record(tmp_path, short_cfg, robots, monkeypatch):
    """`coro learn` runs its pair job through the job runner: a failure is recorded."""
    from coroboree.pipeline.social import pairs

    def broken(spec, store):
        raise RuntimeError("the simulation broke")

    monkeypatch.setattr(pairs, "simulate_pair", broken)
    st = Store(tmp_path / "store")
    with pytest.raises(CoroError, match="the simulation broke"):
        api.learn_pair(short_cfg, st, str(robots[0]), str(robots[1]), 10.0)
    failed = st.failures(schemas.PAIR.name)
    assert len(failed) == 1 and "the simulation broke" in failed[0]["error"]
    assert not list(st.iter_records(schemas.PAIR.name))
