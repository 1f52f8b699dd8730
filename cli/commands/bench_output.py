"""What the benchmarks print (``coro bench``): tables of rates (frames/s, individuals/s),
projected hours, the gait-equivalence verdict, and their JSON."""

from __future__ import annotations

import json
from typing import Any

from coroboree.cli.output import echo


def bench_bodies(results: list[Any], as_json: bool) -> None:
    if as_json:
        echo(json.dumps([r.to_dict() for r in results], indent=1))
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
        echo(json.dumps(r.to_dict(), indent=1))
        return
    echo(
        f"{r.pairs} pairs x 3 stages x {n_frames} frames in {r.seconds:.1f} s on one core: "
        f"{r.frames_per_second:.0f} frames/s, {r.seconds / r.pairs:.2f} s per pair"
    )
    echo(
        f"projected: {r.sweep_pairs} pairs on {r.workers} workers in {r.projected_sweep_seconds / 60:.1f} min "
        "(the learner's free stage is its stored free run)"
    )


def bench_evolve(res: Any, json_out: bool) -> None:
    """Locomotion evaluations/s per body and the projected hours of whole evolutions."""
    rows = [b.to_dict() for b in res.benches]
    if json_out:
        echo(json.dumps(res.to_dict(), indent=1))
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


def bench_gaits(res: Any, json_out: bool) -> None:
    """The gait-equivalence check, candidate and null side by side, then the verdict."""
    from coroboree.method import equivalence as eq

    c, null = res.check, res.null
    if json_out:
        echo(json.dumps(res.to_dict(), indent=1))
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
        echo(json.dumps([r.to_dict() for r in results], indent=1))
        return
    for r in results:
        gens = ", ".join(f"{s:.1f}" for s in r.seconds)
        echo(
            f"{config} {r.morphology}: {r.population} individuals × {r.frames_per_individual} frames "
            f"per generation on {r.workers} workers: {gens} s per generation "
            f"(the initial population first); {r.frames_per_s:.0f} frames/s"
        )
