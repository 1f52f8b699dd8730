"""The HTML report (coro report): the sweeps gathered and analysed here, then drawn."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from coroboree.api.store import existing_store
from coroboree.pipeline.jobs import SILENT, Progress
from coroboree.pipeline.social.sweeps import pair_keys_by_sweep, store_sweeps
from coroboree.pipeline.social.teaching import teacher_signals
from coroboree.pipeline.sound.jobs import stored_sound_sweeps
from coroboree.report.build import ReportInputs, render_report
from coroboree.store.store import Store
from coroboree.store.sweep import Sweep


def _report_sweep(sw: Sweep, pair_keys: dict[tuple[str, str], str]) -> Sweep:
    """A gathered sweep as the report draws it: its pair keys, and a note where it has no
    statistics (it still gets figures)."""
    notes = []
    if sw.stats is None:
        notes.append(
            f"statistics not computed: {sw.stats_error or 'the analysis job is unreadable'}"
        )
    return dataclasses.replace(sw, pair_keys=pair_keys, notes=notes)


def report_inputs(store: Store, progress: Progress = SILENT) -> ReportInputs:
    """Every pair sweep with its analysis job run (one corrupt table costs only its section),
    the pair keys of ours, and the sound sweeps."""
    progress.note("report: gathering the store's pair sweeps (analysing those not yet analysed)")
    found, notes = store_sweeps(store, skip_unreadable=True, progress=progress)
    keys = pair_keys_by_sweep(store, found)
    sweeps = [_report_sweep(sw, keys.get(sw.rec.key, {})) for sw in found]
    progress.note("report: gathering the teachers' free-run signals")
    signals = {
        sw.rec.key: teacher_signals(store, sw)
        for sw in sweeps
        if not sw.legacy and sw.replicate == 0 and sw.study_robots
    }
    progress.note("report: gathering the store's sound sweeps")
    sounds, sound_notes = stored_sound_sweeps(store)
    return ReportInputs(sweeps, notes, sounds, sound_notes, signals)


def build_report(
    store: Store, out_dir: Path, progress: Progress = SILENT, must_exist: bool = False
) -> Path:
    """``coro report``: index.html and its figures in ``out_dir`` for every sweep in the store
    (their analysis jobs run where missing); returns the path of index.html. ``progress``
    hears what it gathers and each figure it draws. ``must_exist``: a store folder that does
    not exist is an error (the CLI's check), not an empty report."""
    if must_exist:
        existing_store(store)
    return render_report(store, Path(out_dir), report_inputs(store, progress), progress)
