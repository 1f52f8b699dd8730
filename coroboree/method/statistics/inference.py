"""Inference on one pair sweep with robots as the unit of replication (issue 22): the entry.

The parts, each in its own module, all on a sweep's pair table (the study's published one or
ours, one Γ) and its kept pairs (``analysis.kept_pairs``: foot-draggers out, teacher ≠ learner):

- ``decomposition``: the paper's test as it is, the selection effect behind it and the paired
  comparison on the same pairs; also what the parts share (the samples, :data:`LEVEL`,
  :data:`MIN_ROBOTS`, :class:`InferenceError`);
- ``crossed_bootstrap``: percentile intervals of METHOD §7's headline statistics from a
  crossed teacher × learner ("pigeonhole") bootstrap;
- ``crossed_model``: the paired difference under crossed random intercepts for teacher and
  learner (REML), with the variance shares of teacher, learner and residual.

This module gathers them: :func:`inference_summary` (all of it as JSON-able values),
:func:`summary_lines` (as text), and :func:`summary_rows` / :func:`summary_from_rows` (as the
rows of the analysis job's tables, ``schemas.SWEEP_DECOMPOSITION`` and the three beside it, and
back). The shared names are importable from here too.

Units: stabilities are the study's autocorrelation stability (dimensionless, 0–1) and their
differences are learned − sync in the same units; success rates and shares are fractions of
pairs (0–1); within-learner and within-teacher spreads are standard deviations of the gait
distance d(·, ·) in its own units; times are seconds.
"""

from __future__ import annotations

import math
from dataclasses import asdict, fields
from typing import Any

import numpy as np
import pandas as pd

from coroboree.method.statistics.crossed_bootstrap import (
    BOOTSTRAP_KEYS,
    BOOTSTRAP_STATISTICS,
    DEFAULT_DRAWS,
    BootstrapResult,
    Interval,
    crossed_bootstrap,
)
from coroboree.method.statistics.crossed_model import MixedModelResult, crossed_model
from coroboree.method.statistics.decomposition import (
    LEVEL,
    MIN_ROBOTS,
    PAPER_TEST,
    REQUIRED_COLUMNS,
    InferenceError,
    decomposition,
)
from coroboree.store.schemas import DECOMPOSITION_SECTIONS
from coroboree.study.paper import FOOT_DRAGGER_INPUT

__all__ = [
    "BOOTSTRAP_KEYS",
    "BOOTSTRAP_STATISTICS",
    "DEFAULT_DRAWS",
    "LEVEL",
    "MIN_ROBOTS",
    "REQUIRED_COLUMNS",
    "BootstrapResult",
    "InferenceError",
    "Interval",
    "MixedModelResult",
    "crossed_bootstrap",
    "crossed_model",
    "decomposition",
    "inference_summary",
    "summary_from_rows",
    "summary_lines",
    "summary_rows",
]

#: The analysis job's tables of the inference, in the order of :func:`summary_rows`.
TABLES = ("decomposition", "bootstrap", "intervals", "mixed_model")
_BOOTSTRAP_COLUMNS = ("draws", "seed", "level", "n_teachers", "n_learners", "n_pairs", "reason")


def _plain(value: Any) -> Any:
    """JSON-able: numpy scalars to Python, non-finite floats to None, containers recursed."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def inference_summary(
    pairs: pd.DataFrame,
    seed: int = 0,
    draws: int = DEFAULT_DRAWS,
    threshold: float = FOOT_DRAGGER_INPUT,
) -> dict[str, Any]:
    """:func:`decomposition`, :func:`crossed_bootstrap` and :func:`crossed_model` of one
    sweep as plain JSON-able values (dicts, lists, str, int, float, bool, None); ``reason``
    is None here (it is set only where a stored sweep had none, see :func:`summary_rows`)."""
    boot = crossed_bootstrap(pairs, draws=draws, seed=seed, threshold=threshold)
    return _plain(
        {
            "reason": None,
            "decomposition": decomposition(pairs, threshold),
            "bootstrap": {
                "draws": boot.draws,
                "seed": boot.seed,
                "level": boot.level,
                "n_teachers": boot.n_teachers,
                "n_learners": boot.n_learners,
                "n_pairs": boot.n_pairs,
                "seconds": boot.seconds,
                "reason": boot.reason,
                "statistics": {k: asdict(v) for k, v in boot.intervals.items()},
            },
            "mixed_model": asdict(crossed_model(pairs, threshold=threshold)),
        }
    )


def not_computed(reason: str) -> dict[str, Any]:
    """The summary of a sweep that has no inference (its table is not one sweep)."""
    return {"reason": reason, "decomposition": None, "bootstrap": None, "mixed_model": None}


def summary_rows(result: dict[str, Any]) -> dict[str, list[dict[str, Any]]]:
    """:func:`inference_summary`'s result as rows of the analysis job's tables (by table name,
    columns as ``schemas.SWEEP_DECOMPOSITION``, ``SWEEP_BOOTSTRAP``, ``SWEEP_INTERVALS``,
    ``SWEEP_MIXED_MODEL`` without the sweep's kind and key): one row each, the intervals one
    per statistic. Wall times are left out (a stored table must not change between runs), and
    the paper's test is not named in a row (it is :data:`PAPER_TEST`). A
    :func:`not_computed` result is a decomposition row with only its reason."""
    if result.get("reason"):
        return {"decomposition": [{"reason": result["reason"]}]} | {t: [] for t in TABLES[1:]}
    dec, boot = result["decomposition"], result["bootstrap"]
    row: dict[str, Any] = {"gamma": dec["gamma"], "n_pairs": dec["n_pairs"], "reason": None}
    for section, prefix in DECOMPOSITION_SECTIONS.items():
        row |= {f"{prefix}_{k}": v for k, v in dec[section].items() if k != "test"}
    intervals = [
        {
            "statistic": key,
            "label": label,
            "estimate": boot["statistics"][key]["estimate"],
            "low": boot["statistics"][key]["low"],
            "high": boot["statistics"][key]["high"],
            "draws_valid": boot["statistics"][key]["valid"],
            "level": boot["level"],
            "reason": boot["statistics"][key]["reason"],
        }
        for key, label, _ in BOOTSTRAP_STATISTICS
    ]
    return {
        "decomposition": [row],
        "bootstrap": [{k: boot[k] for k in _BOOTSTRAP_COLUMNS}],
        "intervals": intervals,
        "mixed_model": [{k: v for k, v in result["mixed_model"].items() if k != "seconds"}],
    }


def summary_from_rows(rows: dict[str, list[dict[str, Any]]]) -> dict[str, Any]:
    """The inverse of :func:`summary_rows`, from the tables' rows (extra columns such as the
    sweep's kind and key are ignored): :func:`inference_summary`'s shape, with the wall times
    (``seconds``) None since the tables do not keep them."""
    (row,) = rows["decomposition"]
    if row.get("reason"):
        return not_computed(row["reason"])
    dec: dict[str, Any] = {"gamma": row["gamma"], "n_pairs": row["n_pairs"]}
    for section, prefix in DECOMPOSITION_SECTIONS.items():
        cut = len(prefix) + 1
        part = {k[cut:]: v for k, v in row.items() if k.startswith(prefix + "_")}
        dec[section] = {"test": PAPER_TEST, **part} if section == "paper_test" else part
    (boot_row,) = rows["bootstrap"]
    boot = {k: boot_row[k] for k in _BOOTSTRAP_COLUMNS if k != "reason"}
    boot |= {"seconds": None, "reason": boot_row["reason"]}
    boot["statistics"] = {
        iv["statistic"]: {
            "estimate": iv["estimate"],
            "low": iv["low"],
            "high": iv["high"],
            "valid": iv["draws_valid"],
            "reason": iv["reason"],
        }
        for iv in rows["intervals"]
    }
    (mixed_row,) = rows["mixed_model"]
    mixed = {f.name: mixed_row.get(f.name) for f in fields(MixedModelResult)}
    mixed["warnings"] = list(mixed["warnings"] or [])
    return {"reason": None, "decomposition": dec, "bootstrap": boot, "mixed_model": mixed}


def _num(v: float | None, digits: int = 3, signed: bool = False) -> str:
    if v is None:
        return "–"
    return f"{v:+.{digits}f}" if signed else f"{v:.{digits}f}"


def _pct(v: float | None) -> str:
    return "–" if v is None else f"{100 * v:.1f} %"


def _p(v: float | None) -> str:
    return "–" if v is None else f"{v:.2g}" if v < 0.001 else f"{v:.4f}"


def summary_lines(result: dict[str, Any]) -> list[str]:
    """:func:`inference_summary`'s result (or :func:`summary_from_rows`') as lines of text for
    the terminal; a sweep without inference gets one line with the reason."""
    if result.get("reason"):
        return [f"the finding decomposed, with intervals: not computed ({result['reason']})"]
    dec, boot, mixed = result["decomposition"], result["bootstrap"], result["mixed_model"]
    paper, sel, paired = dec["paper_test"], dec["selection"], dec["paired"]
    gamma = "–" if dec["gamma"] is None else f"{dec['gamma']:g}"
    lines = [f"Γ = {gamma}: the finding decomposed ({dec['n_pairs']} kept pairs)"]
    lines.append(
        f"  the paper's test ({paper['test']}): median sync {_num(paper['median_sync'])} "
        f"(n = {paper['n_sync']}) vs learned {_num(paper['median_learned'])} "
        f"(n = {paper['n_learned']}), p = {_p(paper['p'])}"
        + (f"  [{paper['reason']}]" if paper["reason"] else "")
    )
    lines.append(
        f"  selection: median sync stability {_num(sel['median_sync_ran'])} where feedback "
        f"ran (n = {sel['n_ran']}), {_num(sel['median_sync_never_ran'])} where it never ran "
        f"(n = {sel['n_never_ran']}); {sel['n_ran_without_feedback']} ran with zero feedback"
        + (f"  [{sel['reason']}]" if sel["reason"] else "")
    )
    lines.append(
        f"  paired, same pairs with feedback (n = {paired['n']}): median sync "
        f"{_num(paired['median_sync'])}, learned {_num(paired['median_learned'])}; learned − "
        f"sync median {_num(paired['median_difference'], signed=True)}, mean "
        f"{_num(paired['mean_difference'], signed=True)}; {_pct(paired['share_improving'])} "
        f"improve; Wilcoxon p = {_p(paired['wilcoxon_p'])}"
        + (f"  [{paired['reason']}]" if paired["reason"] else "")
    )
    pct = int(round(100 * boot["level"]))
    lines.append(
        f"robots as the unit of replication: crossed bootstrap over {boot['n_teachers']} "
        f"teachers × {boot['n_learners']} learners, {boot['draws']} draws, seed {boot['seed']}"
        + ("" if boot["seconds"] is None else f" ({boot['seconds']:.2f} s)")
        + (f"  [{boot['reason']}]" if boot["reason"] else "")
    )
    lines.append(f"  {'statistic':54s} {'value':>9s}   {pct} % interval")
    for key, label, kind in BOOTSTRAP_STATISTICS:
        iv = boot["statistics"][key]
        fmt = {"rate": _pct, "difference": lambda v: _num(v, signed=True)}.get(kind, _num)
        band = "–" if iv["low"] is None else f"[{fmt(iv['low'])}, {fmt(iv['high'])}]"
        if iv["low"] is not None and iv["valid"] < boot["draws"]:
            band += f"  ({iv['valid']} of {boot['draws']} draws defined)"
        elif iv["reason"] and not boot["reason"]:
            band += f"  [{iv['reason']}]"
        lines.append(f"  {label:54s} {fmt(iv['estimate']):>9s}   {band}")
    if mixed["fixed_effect"] is None:
        lines.append(f"crossed random effects, learned − sync: –  [{mixed['reason']}]")
    else:
        lines.append(
            f"crossed random effects (REML), learned − sync: "
            f"{_num(mixed['fixed_effect'], signed=True)} [{_num(mixed['low'], signed=True)}, "
            f"{_num(mixed['high'], signed=True)}] (n = {mixed['n']}); variance shares: teacher "
            f"{_pct(mixed['share_teacher'])}, learner {_pct(mixed['share_learner'])}, "
            f"residual {_pct(mixed['share_residual'])}"
            + ("" if mixed["converged"] else "  [did not converge]")
        )
    return lines
