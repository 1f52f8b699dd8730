"""Sound: rhythms from sound files, steps as sound (``coro listen``, ``coro sonify``), and what
``coro pairs --teachers-wav`` prints."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from coroboree.cli.app import ConfigOpt, ImpulseOpt, Options, check_output_file, command
from coroboree.cli.output import echo, free_tables, report_failures


@command("listen")
def listen(
    opts: Options,
    wav: Annotated[Path, typer.Argument(help="A sound file (WAV).", metavar="FILE.wav")],
    plot: Annotated[
        Path | None,
        typer.Option("--plot", help="Write the waveform, onsets and impulse train to this PNG."),
    ] = None,
    config: ConfigOpt = None,
    impulse: ImpulseOpt = None,
) -> None:
    """A sound's onsets (librosa) as a teacher signal on the 15 ms frames: its period and stability, stored as a sound job."""
    from coroboree import api

    check_output_file("--plot", plot)
    cfg, st = opts.config(config) if config is not None else (None, opts.open_store())
    h = api.listen(cfg, st, wav, impulse)
    heard(h)
    if plot is not None:
        from coroboree.report.sound.plot import plot_heard

        plot_heard(h, plot)
        echo(f"plot: {plot}")


@command("sonify")
def sonify(
    opts: Options,
    ref: Annotated[
        str,
        typer.Argument(
            help="A robot id (its free run) or a pair job's key (at least 6 characters).",
            metavar="ROBOT|PAIR-KEY",
        ),
    ],
    out: Annotated[Path, typer.Option("--out", help="The WAV to write (44.1 kHz, stereo).")],
    stage: Annotated[
        str,
        typer.Option(
            "--stage", help="For a pair: the learner's free, sync or learned stage (right channel)."
        ),
    ] = "free",
    config: ConfigOpt = None,
) -> None:
    """Step events as sound: a short hit per step, one pitch per foot; a pair's teacher on the left, its learner on the right."""
    from coroboree import api

    check_output_file("--out", out)
    cfg, st = opts.config(config)
    sonified(api.sonify(cfg, st, ref, out, stage))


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


def sonified(res: Any) -> None:
    """A WAV written by ``coro sonify``."""
    echo(f"{res.path}: {res.seconds:.1f} s, 44.1 kHz stereo")
    echo(f"  left   {res.left}: {res.left_events} step events")
    echo(f"  right  {res.right}: {res.right_events} step events")


def sound_pairs(store: Any, res: Any) -> bool:
    """What ``coro pairs --teachers-wav`` did, and per Γ and sound its outcomes; False when a
    job failed."""
    free_tables(res.free)
    ok = not report_failures(res.free.report, "free run")
    echo(f"sounds: {', '.join(f'{h.teacher_id} ({h.spec.key[:12]})' for h in res.sounds)}")
    echo(f"learners: {len(res.learners)} (every robot of the set: foot-draggers only learn)")
    variants = {s.learned_stage for s in res.sweeps}
    for s in res.sweeps:
        rep = s.report
        ok &= not report_failures(rep, "pair")
        state = f"sound sweep {s.sweep_key[:12]}" if s.sweep_key else "sound sweep incomplete"
        at = f"Γ={s.gamma:g}" + ("" if variants == {"paper"} else f" {s.learned_stage}")
        echo(
            f"{at}: {rep.total} pairs, {rep.already_done} already done, {rep.ran} run, "
            f"{len(rep.failed)} failed; {state}"
        )
        if s.outcomes is not None:
            outcome_table(s.outcomes)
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
