"""Terminal tables and lines: everything ``coro`` prints about a result."""

from __future__ import annotations

import json
import math
from typing import Any

import typer


def echo(line: str = "") -> None:
    typer.echo(line)


def free_tables(res: Any) -> None:
    """The free runs of an ``api.FreeRunsResult``: the teachers', and the learners' when they
    run on other bodies."""
    if res.teachers is not res.free:
        echo("teachers (their free runs give the teacher signals):")
        free_table(res.teachers)
        echo("learners (on their own bodies):")
    free_table(res.free)


def free_table(free: Any) -> None:
    """The free runs of a robot set (a ``pipeline.freerun.FreeRuns``)."""
    echo(
        f"{'robot':10s} {'body':5s} {'input':>7s} {'period s':>9s} {'stab':>6s} {'forward m':>10s}  steps/period per foot"
    )
    for r in free.robots:
        s = free.summaries.get(r.robot_id)
        if s is None:
            echo(f"{r.robot_id:10s} {r.morphology:5s}  (failed)")
            continue
        flag = "  foot-dragger" if s["dragger"] else ""
        steps = " ".join(f"{v:.2f}" for v in s["steps_per_period"])
        echo(
            f"{r.robot_id:10s} {r.morphology:5s} {s['mean_input']:7.2f} {s['period_s']:9.3f} "
            f"{s['stability']:6.3f} {s['forward_m']:10.2f}  {steps}{flag}"
        )
    echo(
        f"{len(free.kept)} of {len(free.robots)} robots step (mean input > 0.5); {len(free.draggers)} foot-dragger(s) left out"
    )


def report_failures(report: Any, what: str) -> bool:
    """Print a run report's corrupt, failed and skipped jobs to stderr; True if any failed."""
    for path in report.corrupt:
        typer.echo(
            f"coro: {what} job {path} was corrupt (checksum or done-record); moved to quarantine and redone",
            err=True,
        )
    for label, key, err in report.failed:
        typer.echo(f"coro: {what} {label} ({key[:12]}) failed: {err}", err=True)
    for label, key, err in report.skipped_failed:
        typer.echo(
            f"coro: {what} {label} ({key[:12]}) failed earlier and was not retried (use --resume): {err}",
            err=True,
        )
    return not report.ok


def stage_line(r: Any) -> str:
    return f"{r.desc}: {r.total} job(s), {r.already_done} already done, {r.ran} run"


def stats_table(results: list[Any]) -> None:
    """``coro analyze``: every sweep's statistics beside what the paper prints."""
    from coroboree.report.labels import STAT_LABELS, fmt_stat
    from coroboree.study.paper import DENOMINATOR_NOTE, PAPER_PRINTED, WITHIN_LABEL_NOTE

    marks = {"sync_success": "*", "learn_success": "*"}
    marks |= {"within_learner_std_learned": "**", "within_teacher_std_learned": "**"}
    for r in results:
        s = r.stats
        made = f", config {r.config}" if r.config else ""
        echo(f"\n{r.kind}  Γ = {s['gamma']:g} s⁻¹  (job {r.key[:12]}{made}; robots: {r.robots})")
        paper_col = "paper prints" if r.study_robots else "(paper: other robots)"
        echo(f"  {'measure':58s} {'value':>18s}   {paper_col}")
        for key, label in STAT_LABELS.items():
            if key == "gamma":
                continue
            printed = PAPER_PRINTED.get(key)
            paper = printed[1] if printed and s["gamma"] == 10.0 and r.study_robots else ""
            name = label + (" " + marks[key] if key in marks else "")
            echo(f"  {name:58s} {fmt_stat(key, s):>18s}   {paper}")
    echo(f"\n * {DENOMINATOR_NOTE}\n ** {WITHIN_LABEL_NOTE}")


def sim_summary(res: Any, drive: float) -> None:
    s, r = res.summary, res.robot
    echo(f"{s.robot_id} ({r.morphology}), {s.seconds:g} s, drive {drive:g}")
    echo(f"  distance     {s.forward_m:+.3f} m forward, {s.sideways_m:+.3f} m sideways")
    echo(f"  speed        {s.speed_m_s:.3f} m/s")
    echo(f"  mean height  {s.mean_height:.3f} (of standing height)")
    echo(
        f"  period       {s.period_s:.3f} s (fundamental {s.fundamental_s:.3f} s), stability {s.stability:.3f}"
    )
    echo(
        f"  mean input   {s.mean_input:.3f}"
        + ("  (foot-dragger: <= 0.5)" if s.mean_input <= 0.5 else "")
    )
    echo(
        "  steps/period "
        + " ".join(f"{v:.2f}" for v in s.steps_per_period)
        + "  (per foot, body order)"
    )


def bench_bodies(results: list[Any], as_json: bool) -> None:
    if as_json:
        echo(
            json.dumps(
                [{**r.__dict__, "ratio": r.ratio, "profile": dict(r.profile)} for r in results],
                indent=1,
            )
        )
        return
    compare = any(r.physics == "candidate" for r in results)
    echo(
        f"{'robot':10s} {'body':5s}"
        + (f" {'physics':<9s}" if compare else "")
        + f" {'physics fps':>12s} {'closed loop fps':>16s} {'ratio':>6s} {'python loop fps':>16s}"
    )
    ref: dict[str, Any] = {}
    for r in results:
        speedup = ""
        if r.physics == "reference":
            ref[r.robot_id] = r
        elif r.robot_id in ref:
            base = ref[r.robot_id]
            speedup = (
                f"  ×{r.physics_fps / base.physics_fps:.2f} physics, "
                f"×{r.closed_loop_fps / base.closed_loop_fps:.2f} closed loop"
            )
        echo(
            f"{r.robot_id:10s} {r.morphology:5s}"
            + (f" {r.physics:<9s}" if compare else "")
            + f" {r.physics_fps:12.0f} {r.closed_loop_fps:16.0f} "
            f"{r.ratio:6.3f} {r.python_loop_fps:16.0f}{speedup}"
        )
    for r in results:
        if r.profile:
            shares = ", ".join(f"{k} {v:.0%}" for k, v in r.profile)
            label = f"{r.robot_id} {r.physics}" if compare else r.robot_id
            echo(
                f"{label}: {r.step_us:.1f} µs per physics step ({r.steps_per_frame} per frame); "
                f"MuJoCo's timers, share of mj_step: {shares}"
            )
    echo("(one process; physics = recorded joint targets replayed; ratio = closed loop / physics)")


def bench_pairs(r: Any, n_frames: int, as_json: bool) -> None:
    if as_json:
        echo(
            json.dumps(
                {
                    **r.__dict__,
                    "frames_per_second": r.frames_per_second,
                    "projected_sweep_seconds": r.projected_sweep_seconds,
                },
                indent=1,
            )
        )
        return
    echo(
        f"{r.pairs} pairs x 3 stages x {n_frames} frames in {r.seconds:.1f} s on one core: "
        f"{r.frames_per_second:.0f} frames/s, {r.seconds / r.pairs:.2f} s per pair"
    )
    echo(
        f"projected: {r.sweep_pairs} pairs on {r.workers} workers in {r.projected_sweep_seconds / 60:.1f} min "
        "(the learner's free stage is its stored free run)"
    )


def selected_table(rows: list[dict[str, Any]]) -> None:
    echo(
        f"{'robot':14s} {'body':5s} {'run':>3s} {'obj':>3s} {'z':>3s} {'free period s':>14s}  F1..F4"
    )
    for r in rows:
        fs = " ".join(f"{v:7.3f}" for v in r["objectives"])
        note = "" if r["free_period_s"] > 0 else "  (no gait: no filter evolved)"
        echo(
            f"{r['robot_id']:14s} {r['morphology']:5s} {r['run']:3d} {r['objective']:3d} {r['z']:3d} {r['free_period_s']:14.3f}  {fs}{note}"
        )


def store_summary(root: Any, rows: list[dict[str, Any]]) -> None:
    echo(f"store {root}")
    echo(f"{'kind':16s} {'done':>6s} {'corrupt':>8s} {'failed':>7s}")
    for row in rows:
        echo(f"{row['kind']:16s} {row['done']:6d} {row['corrupt']:8d} {row['failed']:7d}")


def pipeline_status(name: str, root: Any, rows: list[dict[str, Any]]) -> None:
    echo(f"{name} in store {root}")
    echo(f"{'stage':18s} {'jobs':>5s} {'done':>5s} {'missing':>8s} {'failed':>7s} {'corrupt':>8s}")
    for row in rows:
        echo(
            f"{row['stage']:18s} {row['jobs']:5d} {row['done']:5d} {row['missing']:8d} {row['failed']:7d} "
            f"{row['corrupt']:8d}  {row['note']}"
        )


def explanation(entries: list[dict[str, Any]]) -> None:
    for entry in entries:
        echo(f"{entry['kind']} {entry['key']}: {entry['status']}")
        if entry.get("path"):
            echo(f"  folder: {entry['path']}")
        if entry.get("error"):
            echo("  error: " + entry["error"].strip().replace("\n", "\n  "))
        echo("  key ingredients:")
        echo(
            "    "
            + json.dumps(entry.get("ingredients"), indent=2, sort_keys=True).replace("\n", "\n    ")
        )
        for name, meta in (entry.get("tables") or {}).items():
            echo(
                f"  table {name}: {meta['rows']} rows, {meta['bytes']} bytes, sha256 {meta['sha256'][:16]}"
            )


def learn_row(row: dict[str, Any], gamma: float) -> None:
    echo(f"{row['teacher']} -> {row['learner']}  Γ={gamma:g}  status: {row['status']}")
    for k in (
        "mean_input",
        "free_period",
        "sync_period",
        "learn_period",
        "sync_stability",
        "learn_stability",
        "d_sync_free",
        "d_sync_target",
        "d_learn_free",
        "d_learn_target",
        "d_feedback_target",
        "mean_feedback",
    ):
        v = row.get(k)
        echo(f"  {k:18s} {'–' if v is None else f'{v:.4f}'}")
    if row.get("weights") is not None:
        echo("  weights            " + " ".join(f"{w:.3f}" for w in row["weights"]))
        echo("  thresholds         " + " ".join(str(t) for t in row["thresholds"]))


def sweep_line(r: Any) -> str:
    """One line per sweep for ``coro run``."""
    from coroboree.report.labels import fmt_stat

    s = r.stats
    return (
        f"{r.kind} Γ={s['gamma']:g}: {s['n_robots']} robots, {s['n_pairs']} pairs, sync success "
        f"{fmt_stat('sync_success', s)}, learned success {fmt_stat('learn_success', s)} "
        f"({fmt_stat('learn_success_ran', s)} of pairs that ran)"
    )


def dag(name: str, rows: list[dict[str, Any]], dot: bool) -> None:
    """``coro dag``: the stages, their jobs and input edges (text, or Graphviz with ``dot``)."""
    if dot:
        echo(f'digraph "{name}" {{')
        echo("  rankdir=LR; node [shape=box];")
        for row in rows:
            label = f"{row['stage']}\\n{row['done']}/{row['jobs']} done"
            echo(f'  "{row["stage"]}" [label="{label}"];')
            for src, n in row["inputs"].items():
                echo(f'  "{src}" -> "{row["stage"]}" [label="{n}"];')
        echo("}")
        return
    echo(f"{name}: stages, jobs (done/all), job kind, inputs (edges from each stage)")
    for row in rows:
        kinds = ",".join(row["kinds"]) or "-"
        inputs = ", ".join(f"{src} ×{n}" for src, n in row["inputs"].items()) or "-"
        note = f"  ({row['note']})" if row["note"] else ""
        echo(
            f"  {row['stage']:18s} {row['done']:5d}/{row['jobs']:<5d} {kinds:14s} ← {inputs}{note}"
        )


def calibration_targets(t: dict[str, Any]) -> None:
    """The target measures of one morphology's calibration (``calibration.evaluate``)."""
    echo(
        f"  mean input: Spearman {t['input_spearman']:+.2f}, median {t['input_median_ours']:.2f} "
        f"vs the study's {t['input_median_study']:.2f} (ratio {t['input_median_ratio']:.2f})"
    )
    periods = f"{t['periods_within']} of {t['walkers']}"
    if "periods_within_all" in t:
        periods += f" (of all 18: {t['periods_within_all']})"
    echo(
        f"  draggers: {t['draggers_found']} of the study's {t['draggers_study']}, {t['draggers_extra']} extra; "
        f"free periods within 2 frames: {periods}; walking: {t['walking']} of {t['walkers']}"
    )
    if "forward_median" in t:
        echo(
            f"  forward travel in the free run: median {t['forward_median']:.2f} m, "
            f"{t['forward_positive']} of {t['walkers']} forward"
        )
    if "shape_spearman" in t:
        echo(
            f"  d(x_F, z_T) per teacher: Spearman {t['shape_spearman']:+.2f}, median "
            f"{t['shape_median_ours']:.3f} vs {t['shape_median_study']:.3f}; heights: Spearman {t['height_spearman']:+.2f}"
        )


def calibration(res: Any) -> None:
    """``coro calibrate``: per job the loss, the target measures and the body it found."""
    for key, best in res.best:
        if best is None:
            continue
        echo(
            f"{best['morphology']}: loss {best['loss']:.3f} after {best['evaluations']} evaluations (calibrate {key[:12]})"
        )
        calibration_targets(json.loads(best["targets"]))
        echo("  terms: " + ", ".join(f"{k} {v:.3f}" for k, v in json.loads(best["terms"]).items()))
    if res.written is not None:
        echo(f"calibrated bodies: {res.written}")


def calibration_check(name: str, evaluations: dict[str, Any]) -> None:
    """``coro calibrate --check``: the targets on the config's bodies, from its free runs."""
    echo(f"{name}: the calibration's targets on the record-free runs of the study's 36 robots")
    for morph, ev in evaluations.items():
        echo(f"{morph}: loss {ev.loss:.3f}")
        calibration_targets(ev.targets)


# --- coro sql -----------------------------------------------------------------------------

SQL_CELL_WIDTH = 64  # a job key fits; longer cells (lists, JSON) end in "…"


def _plain(value: Any) -> Any:
    """A query value as JSON-ready Python: NaN/inf as None, Decimal as float, dates as text."""
    import datetime
    import decimal
    import math

    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, decimal.Decimal):
        return float(value)
    if isinstance(value, datetime.date | datetime.time | datetime.timedelta):
        return str(value)
    if isinstance(value, bytes):
        return value.hex()
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def _cell(value: Any) -> str:
    """A query value for the aligned table: NULL, %.6g floats, compact lists."""
    value = _plain(value)
    if value is None:
        return "NULL"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        text = "[" + ", ".join(_cell(v) for v in value) + "]"
    elif isinstance(value, dict):
        text = "{" + ", ".join(f"{k}: {_cell(v)}" for k, v in value.items()) + "}"
    else:
        text = str(value).replace("\n", " ")
    return text if len(text) <= SQL_CELL_WIDTH else text[: SQL_CELL_WIDTH - 1] + "…"


def _csv_cell(value: Any) -> Any:
    value = _plain(value)
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | dict):
        return json.dumps(value)
    return value


def sql_result(table: Any, style: str = "table") -> None:
    """``coro sql``: a query's rows (a pyarrow Table) as an aligned table, CSV or JSON records."""
    import pyarrow as pa

    names = table.column_names
    rows = table.to_pylist()
    if style == "json":
        records = [json.dumps(_plain(r), ensure_ascii=False) for r in rows]
        echo("[\n" + ",\n".join(records) + "\n]" if records else "[]")
        return
    if style == "csv":
        import csv
        import io

        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(names)
        writer.writerows([_csv_cell(r[n]) for n in names] for r in rows)
        typer.echo(buf.getvalue(), nl=False)
        return
    numeric = [
        pa.types.is_integer(t) or pa.types.is_floating(t) or pa.types.is_decimal(t)
        for t in table.schema.types
    ]
    cells = [[_cell(r[n]) for n in names] for r in rows]
    widths = [max([len(n), *(len(c[i]) for c in cells)]) for i, n in enumerate(names)]

    def line(values: list[str]) -> str:
        parts = [
            v.rjust(w) if num else v.ljust(w)
            for v, w, num in zip(values, widths, numeric, strict=True)
        ]
        return "  ".join(parts).rstrip()

    if names:
        echo(line(list(names)))
        echo("  ".join("-" * w for w in widths))
        for c in cells:
            echo(line(c))
    echo(f"({len(rows)} row{'' if len(rows) == 1 else 's'})")


def sql_schema(infos: list[Any], as_json: bool = False) -> None:
    """``coro sql --schema``: every view, its jobs and rows, what it holds and its columns."""
    import textwrap

    if as_json:
        out = [
            {
                "view": v.name,
                "jobs": v.jobs,
                "rows": v.rows,
                "holds": v.doc,
                "columns": [
                    {"name": c, "type": t} for c, t in zip(v.columns, v.types, strict=True)
                ],
            }
            for v in infos
        ]
        echo(json.dumps(out, indent=1, ensure_ascii=False))
        return
    for v in infos:
        echo(f"{v.name}  ({v.jobs} job(s), {v.rows} row(s))  {v.doc}")
        columns = ", ".join(f"{c} {t}" for c, t in zip(v.columns, v.types, strict=True))
        echo(textwrap.fill(columns, 100, initial_indent="    ", subsequent_indent="    "))


def sql_left_out(notes: list[str]) -> None:
    """Tables ``coro sql`` left out of its views (to stderr)."""
    for note in notes:
        typer.echo(f"coro: sql: left out: {note}", err=True)


def _size(n: int) -> str:
    """Bytes in words: 512 B, 3.2 MiB."""
    if n < 1024:
        return f"{n} B"
    value, unit = n / 1024, "KiB"
    for bigger in ("MiB", "GiB"):
        if value < 1024:
            break
        value, unit = value / 1024, bigger
    return f"{value:.1f} {unit}"


def gc_plan(plan: Any, freed: int | None, paths: bool) -> None:
    """``coro gc``: per category what is (or would be) freed; every path with ``paths``."""
    from coroboree.store.gc import CATEGORIES, QUARANTINE

    n = len(plan.items)
    if freed is None:
        echo(
            f"store {plan.root}: {n} item(s), {_size(plan.total_bytes)} would be freed "
            "(dry run; --delete frees them)"
        )
    else:
        echo(f"store {plan.root}: {n} item(s) deleted, {_size(freed)} freed")
    for category, items in plan.by_category().items():
        if category == QUARANTINE and not plan.include_quarantine:
            echo(f"  {category:12s} not looked at (--quarantine)")
            continue
        size = _size(sum(i.bytes for i in items))
        echo(f"  {category:12s} {len(items):5d} item(s) {size:>11s}  {CATEGORIES[category]}")
        for item in items if paths else []:
            echo(f"    {item.path}  {_size(item.bytes)}")
    if plan.kept:
        echo(f"  kept: {len(plan.kept)} item(s) of jobs the given configs name")
        for item in plan.kept if paths else []:
            echo(f"    {item.path}  ({item.category})")
    echo("done jobs and failed records are never removed by gc")


def society_rounds(store: Any, res: Any) -> None:
    """Per round of a society: adoptions, diversity and the largest lineage."""
    from coroboree.store import schemas

    echo(f"society of {len(res.members)} robots, {len(res.rounds) - 1} rounds")
    echo("round  learned  adopted  period clusters  mean d    largest lineage")
    for key in res.rounds:
        rec = store.record(schemas.SOCIETY_ROUND.name, key)
        row = store.read_table(rec, "summary").to_pylist()[0]
        echo(
            f"{row['round']:>5}  {row['successes']:>7}  {row['adopted']:>7}  "
            f"{row['period_clusters']:>15}  {row['mean_pairwise_d']:.4f}  "
            f"{row['largest_origin']} ({row['largest_size']})"
        )
    echo(f"last round: job {res.rounds[-1][:12]}")


def bench_evolve(res: Any, json_out: bool) -> None:
    """Locomotion evaluations/s per body and the projected hours of whole evolutions."""
    rows = [
        {
            "morphology": b.morphology,
            "individuals": b.individuals,
            "frames_per_individual": b.frames_per_individual,
            "individuals_per_s_one_worker": b.rate_one,
            "individuals_per_s_all_workers": b.rate_all,
            "workers": b.workers,
            "parallel_efficiency": b.efficiency,
            "frames_per_s_one_worker": b.frames_per_s_one,
            "scored_worst": b.failed,
            "physics": b.physics,
        }
        for b in res.benches
    ]
    if json_out:
        data = {"bodies": rows, "frames": res.frames, "hours": res.hours}
        if res.candidate_hours:
            data["candidate_hours"] = res.candidate_hours
        echo(json.dumps(data, indent=1))
        return
    compare = res.candidate_hours is not None
    echo(
        "body "
        + (" physics  " if compare else "")
        + " individuals  frames each  1 worker ind/s  all workers ind/s  efficiency  frames/s"
    )
    base: dict[str, dict[str, Any]] = {}
    for r in rows:
        speedup = ""
        if r["physics"] == "reference":
            base[r["morphology"]] = r
        else:
            b = base[r["morphology"]]
            speedup = (
                f"  ×{r['individuals_per_s_one_worker'] / b['individuals_per_s_one_worker']:.2f} "
                f"(1 worker), ×{r['individuals_per_s_all_workers'] / b['individuals_per_s_all_workers']:.2f} (all)"
            )
        echo(
            f"{r['morphology']:<5}"
            + (f" {r['physics']:<9}" if compare else "")
            + f" {r['individuals']:>11}  {r['frames_per_individual']:>11}  "
            f"{r['individuals_per_s_one_worker']:>14.2f}  "
            f"{r['individuals_per_s_all_workers']:>12.2f} ({r['workers']})  "
            f"{r['parallel_efficiency']:>10.2f}  {r['frames_per_s_one_worker']:>8.0f}{speedup}"
        )
    sides = [("", res.hours)] + ([("candidate ", res.candidate_hours)] if compare else [])
    for label, side in sides:
        for name, hours in side.items():
            total = sum(res.frames[name].values())
            parts = ", ".join(f"{k} {v / 1e6:.1f}M" for k, v in res.frames[name].items())
            proj = ", ".join(f"{n} workers {h:.2f} h" for n, h in hours.items())
            echo(f"{label}{name}: {total / 1e6:.1f}M frames ({parts}); projected {proj}")
    echo("(projection: each body's one-worker rate × workers × its local parallel efficiency)")


def _equivalence(c: Any) -> dict[str, Any]:
    def plain(v: Any) -> Any:
        return None if isinstance(v, float) and not math.isfinite(v) else v

    return {
        "equivalent": c.passed,
        "measures": [
            {
                "measure": m.name,
                "morphology": m.morphology,
                "robots": m.n,
                "spearman": plain(m.spearman),
                "median_reference": plain(m.median_reference),
                "median_candidate": plain(m.median_candidate),
                "median_change": plain(m.median_change),
                "passed": m.passed,
            }
            for m in c.measures
        ],
        "falls_reference": list(c.falls_reference),
        "falls_candidate": list(c.falls_candidate),
        "failed_reference": list(c.failed_reference),
        "failed_candidate": list(c.failed_candidate),
        "pairs": [
            {
                "count": k.name,
                "reference": k.reference,
                "candidate": k.candidate,
                "passed": k.passed,
            }
            for k in c.counts
        ],
    }


def bench_gaits(res: Any, json_out: bool) -> None:
    """The gait-equivalence check, candidate and null side by side, then the verdict."""
    from coroboree.method import equivalence as eq

    c, null = res.check, res.null
    if json_out:
        data = {
            "physics": res.physics,
            "replicates": c.replicates,
            "robots": len(c.robots),
            "pair_robots": list(res.pair_robots),
            "gamma": res.gamma,
            "pairs_per_sweep": [s["n_pairs"] for s in res.reference.sweeps],
            "within_noise": c.within_noise(null),
            "candidate": _equivalence(c),
            "null": _equivalence(null),
        }
        echo(json.dumps(data, indent=1))
        return
    settings = "; ".join(
        f"{m}: " + ", ".join(f"{k}={v}" for k, v in o.items()) for m, o in res.physics.items() if o
    )
    echo(f"candidate physics: {settings or '(none: the reference itself)'}")
    echo(
        f"free runs of {len(c.robots)} robots × {c.replicates} replicates, robot means compared "
        f"per morphology (pass: Spearman ≥ {eq.SPEARMAN_MIN}, medians within "
        f"{eq.MEDIAN_TOLERANCE:.0%}); null: a second set of reference replicates"
    )
    echo(
        f"{'measure':<22} {'body':<4}  {'ref median':>10}  {'new median':>10} {'change':>7} "
        f"{'Spearman':>8}        {'null change':>11} {'Spearman':>8}"
    )
    for m, n in zip(c.measures, null.measures, strict=True):
        echo(
            f"{eq.FREE_MEASURES[m.name]:<22} {m.morphology:<4}  {m.median_reference:>10.4g}  "
            f"{m.median_candidate:>10.4g} {m.median_change:>+7.1%} {m.spearman:>8.3f} "
            f"{_verdict(m, n):<6} {n.median_change:>+11.1%} {n.spearman:>8.3f} "
            f"{'ok' if n.passed else 'FAIL'}"
        )
    for what, ref, new, fresh, null_fresh in (
        ("fell", c.falls_reference, c.falls_candidate, c.new_falls, null.new_falls),
        ("unstable", c.failed_reference, c.failed_candidate, c.new_failures, null.new_failures),
    ):
        echo(
            f"{what:<22} ref {len(ref)}, new {len(new)}"
            + (f" (new: {', '.join(fresh)}) FAIL" if fresh else " ok")
            + f"; null: {len(null_fresh)} new"
        )
    n_pairs = [s["n_pairs"] for s in res.reference.sweeps]
    echo(
        f"pair sweeps Γ={res.gamma:g} of {', '.join(res.pair_robots)} ({'/'.join(map(str, n_pairs))}"
        f" pairs; mean per sweep, pass: within ±{eq.PAIR_TOLERANCE})"
    )
    for k, n in zip(c.counts, null.counts, strict=True):
        echo(
            f"{eq.PAIR_COUNTS[k.name]:<22} ref {k.reference:>5.1f}, new {k.candidate:>5.1f}  "
            f"{_verdict(k, n):<6} null {n.candidate:>5.1f} {'ok' if n.passed else 'FAIL'}"
        )
    if c.passed:
        echo("equivalent: the candidate keeps the gaits")
    elif c.within_noise(null):
        echo("equivalent within noise: what fails the thresholds fails them in the null too")
    else:
        echo("NOT equivalent")


def _verdict(check: Any, null: Any) -> str:
    """ok (thresholds met), noise (failed, but no worse than the null) or FAIL."""
    if check.passed:
        return "ok"
    return "noise" if check.within(null) else "FAIL"


def bench_generations(results: list[Any], config: str, json_out: bool) -> None:
    """Seconds per whole generation, per body, and the frames/s they make."""
    if json_out:
        echo(
            json.dumps([{**r.__dict__, "frames_per_s": r.frames_per_s} for r in results], indent=1)
        )
        return
    for r in results:
        gens = ", ".join(f"{s:.1f}" for s in r.seconds)
        echo(
            f"{config} {r.morphology}: {r.population} individuals × {r.frames_per_individual} frames "
            f"per generation on {r.workers} workers: {gens} s per generation "
            f"(the initial population first); {r.frames_per_s:.0f} frames/s"
        )
