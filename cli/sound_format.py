"""Printing for the sound commands (``coro listen``, ``coro sonify``, ``coro pairs --teachers-wav``)."""

from __future__ import annotations

from typing import Any

from coroboree.cli.format import echo, free_tables, report_failures


def heard(h: Any) -> None:
    """A sound file listened to (``pipeline.sound.Heard``): its onsets, signal and period."""
    s = h.summary
    period = s["period_s"]
    tempo = f"{60.0 / period:.1f} per minute" if period > 0 else "–"
    echo(f"{h.path}  (sound job {h.spec.key[:12]}, teacher id {h.teacher_id!r})")
    echo(f"  sha256             {s['sha256'][:16]}…")
    echo(f"  duration           {s['duration_s']:.3f} s, {s['sample_rate']} Hz, {s['channels']} ch")
    echo(f"  onsets             {s['n_onsets']} in the file")
    echo(
        f"  teacher signal     {s['n_frames']} frames of 15 ms ({s['length_rule']}), "
        f"{s['impulses']} impulses of {s['impulse']:g}"
    )
    echo(f"  mean input         {s['mean_input']:.4f}")
    echo(f"  period             {period:.3f} s ({tempo})" if period > 0 else "  period  –")
    echo(f"  highest peak at    {s['peak_period_s']:.3f} s")
    echo(f"  stability          {s['stability']:.4f}")


def sound_pairs(store: Any, res: Any) -> bool:
    """What ``coro pairs --teachers-wav`` did, and per Γ and sound its outcomes; False when a
    job failed."""
    from coroboree.pipeline.sound import load_sound_sweep, sound_outcomes
    from coroboree.store import schemas

    free_tables(res.free)
    ok = not report_failures(res.free.report, "free run")
    echo(f"sounds: {', '.join(f'{h.teacher_id} ({h.spec.key[:12]})' for h in res.sounds)}")
    echo(f"learners: {len(res.learners)} (every robot of the set: foot-draggers only learn)")
    for s in res.sweeps:
        rep = s.report
        ok &= not report_failures(rep, "pair")
        state = f"sound sweep {s.sweep_key[:12]}" if s.sweep_key else "sound sweep incomplete"
        echo(
            f"Γ={s.gamma:g}: {rep.total} pairs, {rep.already_done} already done, {rep.ran} run, "
            f"{len(rep.failed)} failed; {state}"
        )
        if s.sweep_key is None:
            continue
        pairs, sounds = load_sound_sweep(store, store.record(schemas.SOUND_SWEEP.name, s.sweep_key))
        outcome_table(sound_outcomes(pairs, sounds))
    return ok


def outcome_table(df: Any) -> None:
    """Per sound: learners, feedback ran, synchronised, learned (``sound_outcomes``)."""
    echo(
        "  sound              period  input  learners  feedback  synchronised  learned  "
        "sync/sound  stab sync  stab learned"
    )
    for r in df.itertuples():
        echo(
            f"  {r.teacher:<18s} {r.period_s:5.3f}s {r.mean_input:6.2f} {r.learners:>9d} "
            f"{r.feedback_ran:>9d} {r.sync_success:>13d} {r.learn_success:>8d} "
            f"{r.median_sync_ratio:>11.2f} {r.median_sync_stability:>10.3f} "
            f"{r.median_learn_stability:>13.3f}"
        )


def sonified(res: Any) -> None:
    """A WAV written by ``coro sonify``."""
    echo(f"{res.path}: {res.seconds:.1f} s, 44.1 kHz stereo")
    echo(f"  left   {res.left}: {res.left_events} step events")
    echo(f"  right  {res.right}: {res.right_events} step events")
