"""`coro report`: one HTML page for every pair sweep in the store, figures beside it.

The study's published sweeps (``legacy-pairs``) and ours (``pair-sweep``) go
through one code path: each gets a section with the paper's Figs. 2, 4 and 5
(and 3 and 6A where a stored trace of one of its pairs exists) and the finding decomposed
with robot-level intervals; then the Γ dependence (Fig. 6B, with interval bands) and, per
Γ, the statistics beside what the paper prints. The replication section holds the verdict
(the study's data against ours, interval by interval) and the headline says in a sentence per
sweep what its data support.

The report runs no job: ``api.build_report`` gathers the sweeps with their analysis jobs
(``pipeline.sweeps``) and hands them to :func:`render_report`, which reads the stored traces
and the culture jobs and draws.
"""

from __future__ import annotations

import datetime as _dt
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from coroboree.report.culture.chains import chain_sets
from coroboree.report.culture.section import culture_section
from coroboree.report.render import QUIET, Notes, Renderer
from coroboree.report.sound.section import sound_section
from coroboree.report.sweeps.keeping import keeping_section
from coroboree.report.sweeps.replicates import replicates_section, summaries
from coroboree.report.sweeps.replication_section import replication_section
from coroboree.report.sweeps.section import sweep_section
from coroboree.report.sweeps.stats_tables import gamma_section, statistics_section
from coroboree.report.sweeps.teaching import teaching_section
from coroboree.report.sweeps.verdict import headline
from coroboree.report.template import esc, page
from coroboree.store import schemas
from coroboree.store.store import Store
from coroboree.store.sweep import Sweep
from coroboree.study.paper import PAPER_GAMMA

__all__ = ["PAPER_GAMMA", "ReportInputs", "Sweep", "render_report"]

SWEEP_KINDS = tuple(k.name for k in schemas.SWEEP_KINDS)


@dataclass
class ReportInputs:
    """What the report draws besides what it reads from the store: every pair sweep (any
    order; the report orders them), notes on the sweeps left out, and the sound sweeps
    (``pipeline.sound.StoredSoundSweep``) with their notes; per sweep of ours over the
    study's robots (by key) the step-event properties of its teachers' free runs
    (``pipeline.social.teaching.teacher_signals``)."""

    sweeps: list[Sweep]
    notes: list[str] = field(default_factory=list)
    sound_sweeps: Sequence[Any] = ()
    sound_notes: list[str] = field(default_factory=list)
    teacher_signals: dict[str, Any] = field(default_factory=dict)


def report_order(sweeps: list[Sweep]) -> list[Sweep]:
    """The study's sweeps first, then ours; each by config, Γ and key."""
    order = {k: i for i, k in enumerate(SWEEP_KINDS)}
    return sorted(sweeps, key=lambda s: (order.get(s.rec.kind, 99), s.config, s.gamma, s.rec.key))


def render_report(
    store: Store, out_dir: Path, inputs: ReportInputs, progress: Notes = QUIET
) -> Path:
    """Write index.html and its PNG figures into ``out_dir``; returns the path of index.html.
    ``progress`` hears a line per part of the report (each sweep) and per figure drawn."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    every, load_notes = report_order(inputs.sweeps), list(inputs.notes)
    # a sweep run in replicates: its first everywhere, all of them in the replicates section
    sweeps = [s for s in every if s.replicate == 0]
    replicated = summaries(every)
    traces = {
        str(rec.ingredients.get("inputs", {}).get("pair", "")): rec
        for rec in store.iter_records(schemas.PAIR_TRACE_KIND.name)
    }
    render = Renderer(out_dir, progress)
    render.say(f"{len(sweeps)} pair sweep(s) gathered; the statistics tables")
    toc: list[tuple[str, str]] = [("statistics", "Statistics: the paper, the study's data, ours")]
    body = [statistics_section(sweeps)]
    if any(s.study_robots and not s.legacy and s.learned_stage == "paper" for s in sweeps):
        toc.append(("replication", "Replication: our sweeps over the study's robots"))
        render.section("replication: our sweeps against the study's")
        body.append(replication_section(sweeps, render, replicated))
    if replicated:
        toc.append(("replicates", "Replicates: the seeds' share of the variation"))
        body.append(replicates_section(every, replicated))
    render.section("what makes a good teacher")
    teachers_html = teaching_section(sweeps, inputs.teacher_signals, render)
    if teachers_html:
        toc.append(("teachers", "What makes a good teacher"))
        body.append(teachers_html)
    toc.append(("gamma", "Fig. 6B: dependence on Γ"))
    render.section("dependence on Γ")
    body.append(gamma_section(sweeps, render))
    for i, s in enumerate(sweeps, 1):
        toc.append((s.anchor, s.label[0].upper() + s.label[1:]))
        render.section(f"sweep {i}/{len(sweeps)}: {s.label} ({s.rec.kind} {s.rec.key[:8]})")
        body.append(sweep_section(store, s, traces, render))
    render.section("beyond the paper: chains and societies")
    culture_html = culture_section(store, render, load_notes)
    if culture_html:
        toc.append(("culture", "Beyond the paper: chains and societies"))
        body.append(culture_html)
    render.section("beyond the paper: keeping what was learned")
    keeping_html = keeping_section(sweeps, chain_sets(store, []), render)
    if keeping_html:
        toc.append(("keeping", "Beyond the paper: keeping what was learned"))
        body.append(keeping_html)
    load_notes += inputs.sound_notes
    render.section("beyond the paper: learning from sound")
    sound_html = sound_section(
        inputs.sound_sweeps, render, bool(inputs.sound_sweeps or inputs.sound_notes)
    )
    if sound_html:
        toc.append(("sound", "Beyond the paper: learning from sound"))
        body.append(sound_html)

    notes = load_notes + [f"figure failed: {f}" for f in render.failures]
    meta = (
        f"Store <code>{esc(store.root)}</code> · {len(sweeps)} pair sweep(s) · generated "
        f"{esc(_dt.datetime.now().isoformat(timespec='seconds'))} · reproduces Szorkovszky, "
        "Veenstra &amp; Glette (2023), §3.7 and §4"
    )
    if notes:
        meta += "".join(f'<div class="skipped">{esc(n)}</div>' for n in notes)
    html = page(
        "Social learning of robot gaits: pair-sweep report",
        meta,
        toc,
        "".join(body),
        lead=headline(sweeps),
    )
    index = out_dir / "index.html"
    render.say(f"writing {index} ({render.drawn} figure(s) drawn, {render.skipped} not drawn)")
    tmp = out_dir / f".index.html.{os.getpid()}"
    tmp.write_text(html, encoding="utf-8")
    os.replace(tmp, index)
    return index
