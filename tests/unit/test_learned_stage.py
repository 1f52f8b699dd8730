"""The learned-stage variants (issue 24): their dynamics on synthetic step trains, the compiled
kernel equal to the readable callback for each, and the paper's rule and keys untouched."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coroboree.config import load_config
from coroboree.errors import ConfigError
from coroboree.method import metrics
from coroboree.method.social import Delays, LIFFeedback, ProtocolParams, input_period
from coroboree.pipeline import plan
from coroboree.robot.control import learned_stage as ls
from coroboree.robot.control.lif import lif_frame

N = 1200
DELAYS = Delays(((3,), (5, 12)), (0.5, 0.4), (1, 1))
DECAY = 1.3


def _events(period: int = 9) -> np.ndarray:
    t = np.arange(N)
    return np.stack([t % period == 0, t % (period + 2) == 4], axis=1)


def _teacher(period: int = 40) -> np.ndarray:
    z = np.zeros(N)
    z[::period] = 100.0
    return metrics.lowpass(z, metrics.frame_decay(DECAY))


def _selfsync(variant: str, e_mean: float = 8.0, weights=(1.2, 0.9)) -> LIFFeedback:
    params = ProtocolParams(n_frames=N, learned_stage=variant)
    extra = {}
    if variant in ls.REMEMBERS:
        extra["target"] = ls.rehearsal_target(_teacher(), 40, N)
    if variant == "afo":
        extra["omega"] = 2 * math.pi / 40
    return LIFFeedback(DELAYS, np.array(weights), DECAY, params, teacher_mean=e_mean, **extra)


def _learning(variant: str) -> LIFFeedback:
    params = ProtocolParams(n_frames=N, learned_stage=variant)
    omega = 2 * math.pi / 50 if variant == "afo" else None
    return LIFFeedback(DELAYS, np.zeros(2), DECAY, params, teacher=_teacher(), omega=omega)


def _run(fb: LIFFeedback, events: np.ndarray, kernel: bool) -> np.ndarray:
    out = np.zeros((N, 2))
    if not kernel:
        for t in range(N):
            out[t] = fb(t, events[t])
        return out
    a, c, u = fb.arrays(), fb.constants(), np.zeros(2)
    for t in range(N):
        lif_frame(t, N, events[t], a, c, u)
        out[t] = u
    return out


@pytest.mark.parametrize("variant", ls.LEARNED_STAGES)
@pytest.mark.parametrize("stage", ["learning", "selfsync"])
def test_the_kernel_equals_the_callback_for_every_variant(variant, stage):
    make = _learning if stage == "learning" else _selfsync
    a, b = make(variant), make(variant)
    ua, ub = _run(a, _events(), False), _run(b, _events(), True)
    assert np.array_equal(ua, ub)
    for name in ("zsub", "S", "w", "state"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.array_equal(a.threshold, b.threshold, equal_nan=True)
    assert np.array_equal(a.weights, b.weights, equal_nan=True)
    assert a.zsub.any()


def test_the_paper_variant_is_the_paper_rule_unchanged():
    """Every array of the paper's variant equals a run whose params never name a variant."""
    a = _selfsync("paper")
    b = LIFFeedback(
        DELAYS, np.array([1.2, 0.9]), DECAY, ProtocolParams(n_frames=N), teacher_mean=8.0
    )
    assert np.array_equal(_run(a, _events(), True), _run(b, _events(), True))
    assert np.array_equal(a.threshold, b.threshold, equal_nan=True)


def test_the_floor_keeps_the_threshold_from_collapsing():
    """A teacher whose mean input the neuron cannot reach drives the paper's threshold to 0 and
    below (the neuron fires at every step it sees); the floor holds it at 0.5."""
    paper, floor = _selfsync("paper", e_mean=200.0), _selfsync("floor", e_mean=200.0)
    for fb in (paper, floor):
        _run(fb, _events(), True)
    assert np.nanmin(paper.threshold) < 0.05
    assert np.nanmin(floor.threshold) == ls.THRESHOLD_FLOOR
    assert floor.b == ls.THRESHOLD_FLOOR
    # above the floor the two agree: the first frames of homeostasis are the same
    first = np.flatnonzero(~np.isnan(paper.threshold))[:20]
    assert np.array_equal(paper.threshold[first], floor.threshold[first])


def test_slow_homeostasis_moves_the_threshold_a_tenth_as_fast():
    paper, slow = _selfsync("paper", e_mean=200.0), _selfsync("slow", e_mean=200.0)
    for fb in (paper, slow):
        _run(fb, _events(), True)
    first = np.flatnonzero(~np.isnan(paper.threshold))[0]
    step_paper = paper.threshold[first] - 1.0
    step_slow = slow.threshold[first] - 1.0
    assert step_paper < 0 and step_slow == pytest.approx(ls.SLOW_FACTOR * step_paper, rel=1e-9)
    assert slow.b > paper.b


def test_the_rehearsal_target_is_the_remembered_period():
    z = _teacher(40)
    target = ls.rehearsal_target(z, 40, 500)
    # a strictly periodic input is remembered exactly, in phase with its own frames
    assert np.allclose(target[200:280], z[200:280])
    assert len(target) == 500 and np.array_equal(target[:40], target[40:80])
    # the period the learner measures in what it heard
    assert input_period(z) == 40
    # no period: the mean
    assert np.all(ls.rehearsal_target(z, 0, 10) == np.mean(z))


def test_rehearsal_keeps_the_weights_learning_in_self_sync():
    paper, rehearse = _selfsync("paper"), _selfsync("rehearse")
    for fb in (paper, rehearse):
        _run(fb, _events(), True)
    assert np.isnan(paper.weights).all() and np.array_equal(paper.w, [1.2, 0.9])
    assert not np.isnan(rehearse.weights[-2]).any() and not np.array_equal(rehearse.w, [1.2, 0.9])
    # the filter still hears z_L, never the target
    u = _run(_selfsync("rehearse"), _events(), False)
    assert not np.allclose(u[200:, 0], rehearse.teacher[200:])


def test_replay_feeds_the_filter_the_memory_open_loop():
    fb = _selfsync("replay")
    u = _run(fb, _events(), False)
    memory = ls.rehearsal_target(_teacher(), 40, N)
    assert np.array_equal(u[:, 0], memory) and np.array_equal(u[:, 1], memory * (1 - fb.gamma_dt))
    assert np.isnan(fb.threshold).all() and np.array_equal(fb.w, [1.2, 0.9])  # nothing adapts
    assert fb.zsub.any()  # the neuron still runs: its z_L is the pair's feedback


def test_the_oscillator_learns_the_teachers_frequency_and_keeps_it():
    """Weight learning: an input with period 40 frames pulls the oscillator from 50 frames to
    40; self-sync with no onsets in its own feedback keeps that frequency exactly."""
    fb = _learning("afo")
    _run(fb, np.zeros((N, 2), dtype=bool), True)  # no steps: only the oscillator fires
    assert 2 * math.pi / fb.omega == pytest.approx(40.0, rel=0.02)
    assert fb.zsub.any()  # its impulses reach z_L
    # self-sync, a constant drive (no onset): the frequency stays where it was learned
    st = np.array([0.0, 1.0, 0.0, 0.0, fb.omega, 0.0])
    cycles = sum(
        ls.afo_step(st, 5.0, 8.0, ls.AFO_PHASE_GAIN, ls.AFO_FREQUENCY_GAIN) for _ in range(400)
    )
    assert st[4] == fb.omega and cycles == pytest.approx(400 * fb.omega / (2 * math.pi), abs=1)


def test_an_unknown_variant_is_refused():
    with pytest.raises(ValueError, match="learned_stage must be one of"):
        ProtocolParams(learned_stage="forever")


@pytest.mark.parametrize(
    "variant,extra,message",
    [
        ("replay", {}, "needs its memory"),
        ("paper", {"target": np.ones(N)}, "remembered target"),
        ("afo", {}, "starting frequency"),
    ],
)
def test_a_variant_gets_what_it_carries_into_self_sync(variant, extra, message):
    params = ProtocolParams(n_frames=N, learned_stage=variant)
    with pytest.raises(ValueError, match=message):
        LIFFeedback(DELAYS, np.ones(2), DECAY, params, teacher_mean=1.0, **extra)


def test_only_a_variant_other_than_the_papers_enters_the_key():
    paper = ProtocolParams().key_params()
    assert "learned_stage" not in paper and ProtocolParams(**paper) == ProtocolParams()
    floor = ProtocolParams(learned_stage="floor").key_params()
    assert floor["learned_stage"] == "floor"
    assert ProtocolParams(**floor).learned_stage == "floor"


def test_a_config_lists_its_variants(tmp_path):
    path = tmp_path / "ab.toml"
    path.write_text('name = "ab"\n[protocol]\nlearned_stages = ["paper", "floor"]\n')
    cfg = load_config(path)
    assert cfg.protocol.learned_stages == ("paper", "floor")
    assert plan.protocol_for(cfg, 10.0).learned_stage == "paper"
    assert plan.protocol_for(cfg, 10.0, "floor").learned_stage == "floor"
    assert plan.sweep_label(cfg, 10.0, "floor") == "Γ=10 floor"
    for bad, message in (
        ('["paper", "never"]', "expected each of"),
        ('["floor", "floor"]', "twice"),
        ("[]", "at least one"),
    ):
        path.write_text(f'name = "ab"\n[protocol]\nlearned_stages = {bad}\n')
        with pytest.raises(ConfigError, match=f"protocol.learned_stages: .*{message}"):
            load_config(path)
