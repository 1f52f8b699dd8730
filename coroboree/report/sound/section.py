"""The report's "Learning from sound": every sound sweep in the store (``coro pairs
--teachers-wav``), per sound how many learners synchronise and learn, and a figure."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from coroboree.report.sound.plot import plot_sound_outcomes
from coroboree.report.template import esc, stats_table_html

Render = Callable[[str, str, str, Callable[[Path], None]], str]

INTRO = (
    "<p>Sounds as teachers (beyond the paper): each WAV's onsets (librosa) become an impulse "
    "train on the 15 ms frames, 50 per onset unless the sweep says otherwise (the z<sub>raw</sub> "
    "rule: one onset counts as one foot's step event), looped when the file is shorter than a "
    "stage and cut when longer; every learner of the robot set hears every sound through the "
    "protocol's four stages. The robot sweeps' analysis keeps only robots that teach, so these "
    "pairs are gathered apart (<code>sound-sweep</code> jobs). Synchronised: "
    "d(x<sub>S</sub>, x<sub>F</sub>) &gt; d(x<sub>S</sub>, z<sub>T</sub>); learned: "
    "d(x<sub>L</sub>, x<sub>F</sub>) &gt; d(x<sub>L</sub>, z<sub>T</sub>), counted over all "
    "learners; sync/sound: the median of each learner's sync-stage period over the sound's "
    "period.</p>"
)


def outcome_table_html(outcomes) -> str:
    """Per sound: period, mean input, learners, feedback ran, synchronised, learned, medians."""
    heads = (
        "sound",
        "period (s)",
        "mean input",
        "learners",
        "feedback ran",
        "synchronised",
        "learned",
        "sync/sound period (median)",
        "median sync stability",
        "median learned stability",
    )
    rows = []
    for r in outcomes.itertuples():
        cells = [
            esc(r.teacher),
            f"{r.period_s:.3f}",
            f"{r.mean_input:.2f}",
            str(r.learners),
            str(r.feedback_ran),
            f"{r.sync_success} ({100 * r.sync_success / max(1, r.learners):.0f} %)",
            f"{r.learn_success} ({100 * r.learn_success / max(1, r.learners):.0f} %)",
            f"{r.median_sync_ratio:.2f}",
            f"{r.median_sync_stability:.3f}",
            f"{r.median_learn_stability:.3f}",
        ]
        rows.append(cells)
    return stats_table_html(heads, rows)


def sound_section(sweeps: Sequence[Any], render: Render, stored: bool | None = None) -> str:
    """The HTML of the sound sweeps (``pipeline.sound.StoredSoundSweep``: record, pairs, sounds,
    outcomes, config, robots; in the order given); '' when the store has none (``stored``:
    whether it has any, readable or not; default: whether ``sweeps`` has one)."""
    if not (bool(sweeps) if stored is None else stored):
        return ""
    parts = ['<h2 id="sound">Beyond the paper: learning from sound</h2>', INTRO]
    for sw in sweeps:
        rec, pairs, sounds, outcomes = sw.rec, sw.pairs, sw.sounds, sw.outcomes
        config, robots = sw.config, sw.robots
        gamma = rec.params["gamma"]
        impulses = ", ".join(sorted({f"{v:g}" for v in sounds["impulse"]}))
        parts.append(
            f"<h3>{esc(config or 'sound sweep')}, robots {esc(robots)}, Γ = {gamma:g} s⁻¹ "
            f"<code>{esc(rec.key[:8])}</code></h3>"
            f'<p class="foot">{len(pairs)} pairs; impulse per onset {esc(impulses)}; '
            f"learners {pairs['learner'].nunique()}.</p>"
        )
        parts.append(outcome_table_html(outcomes))
        parts.append(
            render(
                f"sound-{rec.key[:8]}",
                f"Learning from sound: {config}, Γ = {gamma:g}",
                "<b>A</b>: per sound, the learners whose feedback stage ran (delays found), that "
                "synchronised and that learned (line: all learners). <b>B</b>: each learner's "
                "sync-stage period over the sound's period, log<sub>2</sub> axis (brown "
                "quadrupeds, blue hexapods); dotted lines at 1/2, 1 and 2.",
                lambda p, o=outcomes, df=pairs: plot_sound_outcomes(o, df, p),
            )
        )
    return "".join(parts)
