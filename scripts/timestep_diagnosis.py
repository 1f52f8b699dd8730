"""Why learners entrain less at 15 ms: the sync stage on the two calibrated bodies at both time steps.

Usage (from the repository root; about 10 minutes on 2 cores):

    .venv/bin/python scripts/timestep_diagnosis.py --store STORE [--out docs/figures/timestep]

Every learner of the study's 31 hears the same teacher signals (the 31 teachers' free runs on
the 5 ms bodies) in five conditions: the 5 ms bodies at 5 ms and at 15 ms (the body held fixed,
only MuJoCo's time step changed), the 15 ms bodies at 15 ms and at 5 ms, and the kinematic
stand-in (no physics, no tilt). Per pair the sync stage's stability, success (the analysis
rule: d(x_S, x_F) > d(x_S, z_T), against the learner's free run in the same condition) and the
tilt the CPG feeds back; the controller's seeds are the same in every condition. With STORE
holding both Γ = 10 sweeps (``coro pairs configs/experimental/study-5ms.toml`` and
``configs/experimental/study-fast.toml``), the sweeps' per-learner numbers are tabulated too.
Writes ``diagnosis.json`` and the figures to ``--out``; docs/timestep.md reads them.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import time
from pathlib import Path

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from coroboree.config.loading import load_config as _load_config
from coroboree.method.social import PairRun, StageRun, pair_measures, teacher_input
from coroboree.method.statistics import analysis
from coroboree.pipeline import plan
from coroboree.pipeline.robotsets import study_robots
from coroboree.pipeline.social.sweeps import read_sweeps
from coroboree.robot.bodies.standin import StandInBody
from coroboree.robot.control.controller import Controller
from coroboree.robot.robot import Robot, assemble
from coroboree.robot.sim.episode import Trajectory, run_episode
from coroboree.store.store import Store

FIVE, FIFTEEN = "configs/experimental/study-5ms.toml", "configs/experimental/study-fast.toml"
#: the teacher signals: the teachers' free runs on these bodies (at their own time step)
SOURCES = {"5 ms teachers": (FIVE, 0.005), "15 ms teachers": (FIFTEEN, 0.015)}
#: condition → (the learner's bodies, MuJoCo time step in s or None: the stand-in, teachers)
CONDITIONS = {
    "5 ms body @ 5 ms": (FIVE, 0.005, "5 ms teachers"),
    "5 ms body @ 15 ms": (FIVE, 0.015, "5 ms teachers"),
    "15 ms body @ 15 ms": (FIFTEEN, 0.015, "5 ms teachers"),
    "15 ms body @ 5 ms": (FIFTEEN, 0.005, "5 ms teachers"),
    "stand-in": (FIVE, None, "5 ms teachers"),
    "15 ms body @ 15 ms, 15 ms teachers": (FIFTEEN, 0.015, "15 ms teachers"),
    "5 ms body @ 5 ms, 15 ms teachers": (FIVE, 0.005, "15 ms teachers"),
    "stand-in, 15 ms teachers": (FIVE, None, "15 ms teachers"),
}
TRACE_LEARNER = "quad_16"


@functools.cache
def load_config(path: str):
    """A config read once per process (every episode asks for its bodies and protocol)."""
    return _load_config(path)


def body_of(config: str, timestep: float | None, robot: Robot):
    """(controller, body) of ``robot`` in a condition."""
    cfg = load_config(config)
    if timestep is None:
        return Controller(robot.spec()), StandInBody(robot.spec())
    params = dataclasses.replace(cfg.body(robot.morphology), timestep=timestep)
    return assemble(robot, params)


def episode(ctl, body, robot: Robot, seed: int, inputs=None) -> Trajectory:
    """One 60 s stage at the protocol's drive and ramp (free run without ``inputs``)."""
    proto = plan.protocol_for(load_config("configs/experimental/study-5ms.toml"), 10.0)
    return run_episode(
        ctl,
        body,
        proto.n_frames,
        seed=seed,
        drive=proto.drive,
        direction=robot.spec().layout.default_direction,
        ramp_frames=proto.ramp_frames,
        inputs=inputs,
        label=robot.robot_id,
    )


def free_seed(robot: Robot) -> int:
    """The learner's free-run seed on the 5 ms bodies (used in every condition)."""
    cfg = load_config("configs/experimental/study-5ms.toml")
    return plan.free_specs(cfg, [robot])[robot.robot_id].seed("cpg")


def learner_rows(
    condition: str, learner: Robot, teachers: list[Robot], signals: dict[str, np.ndarray]
) -> list[dict]:
    """The sync stage of ``learner`` under every teacher's signal in one condition."""
    config, timestep, _ = CONDITIONS[condition]
    cfg = load_config("configs/experimental/study-5ms.toml")
    proto = plan.protocol_for(cfg, 10.0)
    ctl, body = body_of(config, timestep, learner)
    seed = free_seed(learner)
    decay = learner.spec().filter.decay
    try:
        free = episode(ctl, body, learner, seed)
    except Exception as exc:  # an unstable body in a condition: recorded, not fatal
        return [{"condition": condition, "learner": learner.robot_id, "error": str(exc)}]
    rows = []
    for teacher in teachers:
        if teacher.robot_id == learner.robot_id:
            continue
        z_raw, t_period = signals[teacher.robot_id]
        z_t = teacher_input(z_raw, decay)
        stage = plan.stage_seed(cfg, teacher, learner, ("", ""))
        try:
            sync = episode(ctl, body, learner, seed if stage is None else stage, inputs=z_t)
        except Exception as exc:
            rows.append({"condition": condition, "learner": learner.robot_id, "error": str(exc)})
            continue
        run = PairRun(z_t, StageRun(free), StageRun(sync), 0, None, None, None)
        row, _ = pair_measures(run, t_period, decay, cfg.protocol.d_window, 10.0, proto.period)
        start = len(sync.height) // 2
        rows.append(
            {
                "condition": condition,
                "learner": learner.robot_id,
                "teacher": teacher.robot_id,
                "learner_morphology": learner.morphology,
                "sync_stability": row["sync_stability"],
                "free_stability": row["free_stability"],
                "sync_success": bool(analysis.row_success(row, "sync")),
                "d_sync_target": row["d_sync_target"],
                "d_sync_free": row["d_sync_free"],
                "d_free_target": row["d_free_target"],
                "side_tilt_std": float(np.std(sync.side_tilt[start:])),
                "front_tilt_std": float(np.std(sync.front_tilt[start:])),
                "steps_per_s": float(
                    sync.events[start:].sum() / (len(sync.height) - start) / 0.015
                ),
                "filter_out_sum": float(np.abs(sync.filter_out).sum()),
            }
        )
    return rows


def teacher_signals(teachers: list[Robot], source: str) -> dict[str, tuple[np.ndarray, int]]:
    """Each teacher's z_raw and free period (frames) from its free run on a source's bodies."""
    from coroboree.method import metrics

    config, timestep = SOURCES[source]
    out = {}
    for t in teachers:
        ctl, body = body_of(config, timestep, t)
        traj = episode(ctl, body, t, free_seed(t))
        start = metrics.analysis_start(traj.n_frames)
        convention = load_config("configs/experimental/study-5ms.toml").protocol.period
        per = metrics.periodicity(traj.motor.T, start=start, convention=convention).period
        out[t.robot_id] = (traj.impulses(50.0), per)
    return out


def sweep_learners(store: Store) -> pd.DataFrame:
    """Per learner, the Γ = 10 sweeps' sync success and median sync stability by config."""
    frames = []
    for rec, table in read_sweeps(store)[0]:
        if not len(table) or float(table["gamma"].iloc[0]) != 10.0:
            continue
        config = rec.done.get("info", {}).get("config")
        label = "the study's published sweep" if rec.kind == "legacy-pairs" else f"config {config}"
        kept = analysis.kept_pairs(table)
        ok = [analysis.row_success(r, "sync") for r in kept.to_dict("records")]
        kept = kept.assign(sync_ok=[bool(v) for v in ok], source=label)
        frames.append(kept[["source", "learner", "teacher", "sync_ok", "sync_stability"]])
    if not frames:
        return pd.DataFrame()
    allp = pd.concat(frames)
    return allp.groupby(["source", "learner"]).agg(
        sync_success=("sync_ok", "mean"),
        median_sync_stability=("sync_stability", "median"),
        lost_rhythm=("sync_stability", lambda s: int((s < 0.05).sum())),
    )


def same_as_sweep(store: Store, rows: pd.DataFrame) -> dict[str, float] | None:
    """How many pairs of the 5 ms sweep (config study) this script's '5 ms body @ 5 ms' run
    reproduces exactly (sync stability and success): a check that it runs what the sweep ran."""
    for rec, table in read_sweeps(store)[0]:
        info = rec.done.get("info", {})
        if rec.kind != "pair-sweep" or info.get("config") != "study" or not len(table):
            continue
        if float(table["gamma"].iloc[0]) != 10.0:
            continue
        ok = [analysis.row_success(r, "sync") for r in table.to_dict("records")]
        theirs = table.assign(ok=[bool(v) for v in ok]).set_index(["learner", "teacher"])
        mine = (
            rows.set_index(["learner", "teacher"])
            .reindex(theirs.index)
            .dropna(subset=["sync_stability"])
        )
        both = theirs.loc[mine.index]
        return {
            "pairs": len(mine),
            "same_stability": float((both["sync_stability"] == mine["sync_stability"]).mean()),
            "same_success": float((both["ok"] == mine["sync_success"]).mean()),
        }
    return None


def trace_figure(teachers: list[Robot], signals, learner: Robot, out: Path) -> None:
    """quad_16's sync stage under three teachers, first 20 s: the teacher's input, the filter's
    output to the CPG, the CPG's activity and the front tilt, on both calibrated bodies and on
    the stand-in."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cfg = load_config("configs/experimental/study-5ms.toml")
    conds = ["5 ms body @ 5 ms", "15 ms body @ 15 ms", "stand-in"]
    colors = dict(zip(conds, ("#1f77b4", "#d62728", "#2ca02c"), strict=True))
    fig, axes = plt.subplots(4, len(teachers), figsize=(4.4 * len(teachers), 9), squeeze=False)
    hi = int(20 / 0.015)
    t = np.arange(hi) * 0.015
    for col, teacher in enumerate(teachers):
        z_raw, _ = signals[teacher.robot_id]
        z_t = teacher_input(z_raw, learner.spec().filter.decay)
        axes[0, col].set_title(f"{teacher.robot_id} teaches {learner.robot_id}", fontsize=10)
        axes[0, col].plot(t, z_t[:hi], color="black", lw=0.7)
        for k, cond in enumerate(conds):
            config, dt, _ = CONDITIONS[cond]
            ctl, body = body_of(config, dt, learner)
            stage = plan.stage_seed(cfg, teacher, learner, ("", ""))
            tr = episode(ctl, body, learner, stage, inputs=z_t)
            if k == 0:  # the filter sees only z_T: the same in every condition
                axes[1, col].plot(t, tr.filter_out[:hi].mean(axis=1), color="black", lw=0.7)
            activity = (tr.motor.real + tr.motor.imag).sum(axis=1)
            axes[2, col].plot(t, activity[:hi], color=colors[cond], lw=0.7, label=cond)
            axes[3, col].plot(t, tr.front_tilt[:hi], color=colors[cond], lw=0.7, label=cond)
        axes[0, col].set_ylabel("teacher's input z_T")
        axes[1, col].set_ylabel("filter → CPG (limb mean)")
        axes[2, col].set_ylabel("CPG activity Σ relu(A)+relu(B)")
        axes[3, col].set_ylabel("front tilt (axis z)")
        axes[3, col].set_xlabel("time in the sync stage, s")
    fig.legend(*axes[2, 0].get_legend_handles_labels(), loc="lower center", ncol=3, fontsize=9)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(out / "quad16_traces.png", dpi=110)
    plt.close(fig)


def summary_figure(df: pd.DataFrame, out: Path) -> None:
    """Per learner: sync success and median sync stability in each condition."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = df[df["error"].isna()] if "error" in df else df
    per = ok.groupby(["condition", "learner"]).agg(
        success=("sync_success", "mean"), stability=("sync_stability", "median")
    )
    base = "5 ms body @ 5 ms"
    pairs = [
        (base, "5 ms body @ 15 ms", "the time step only"),
        (base, "15 ms body @ 5 ms", "the body's parameters only"),
        (base, "5 ms body @ 5 ms, 15 ms teachers", "the teachers' signals only"),
        (base, "15 ms body @ 15 ms, 15 ms teachers", "all three"),
    ]
    fig, axes = plt.subplots(2, 4, figsize=(16, 8.5))
    for col, (a, b, what) in enumerate(pairs):
        for row, measure in enumerate(("success", "stability")):
            ax = axes[row, col]
            x, y = per.loc[a][measure], per.loc[b][measure]
            common = x.index.intersection(y.index)
            for lid in common:
                c = "#1f77b4" if lid.startswith("quad") else "#ff7f0e"
                ax.plot(x[lid], y[lid], "o", color=c, ms=5)
                if abs(x[lid] - y[lid]) > 0.25:
                    ax.annotate(lid, (x[lid], y[lid]), fontsize=7)
            ax.plot([0, 1], [0, 1], color="grey", lw=0.8)
            ax.set_xlim(-0.03, 1.03)
            ax.set_ylim(-0.03, 1.03)
            ax.set_xlabel(a)
            ax.set_ylabel(b)
            word = "sync success" if measure == "success" else "median sync stability"
            ax.set_title(f"{word}; changed: {what}", fontsize=9)
    handles = [
        plt.Line2D([], [], ls="", marker="o", color="#1f77b4", label="quadruped learner"),
        plt.Line2D([], [], ls="", marker="o", color="#ff7f0e", label="hexapod learner"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=9)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(out / "per_learner.png", dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", required=True, help="a store with the study's robots imported")
    ap.add_argument("--out", default="docs/figures/timestep")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument(
        "--reuse", action="store_true", help="read --out's pairs.parquet instead of simulating"
    )
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    store = Store(args.store)
    cfg = load_config("configs/experimental/study-5ms.toml")
    robots = study_robots(store, cfg.robots.legacy_folder(), kept_only=True)
    t0 = time.perf_counter()
    signals = {src: teacher_signals(robots, src) for src in SOURCES}
    if args.reuse:
        df = pd.read_parquet(out / "pairs.parquet")
    else:
        tasks = [(c, r) for c in CONDITIONS for r in robots]
        chunks = Parallel(n_jobs=args.jobs)(
            delayed(learner_rows)(c, r, robots, signals[CONDITIONS[c][2]]) for c, r in tasks
        )
        df = pd.DataFrame([row for rows in chunks for row in rows])
        if "error" not in df:
            df["error"] = None
        df.to_parquet(out / "pairs.parquet")
    ok = df[df["error"].isna()]
    summary = {}
    for cond, g in ok.groupby("condition"):
        summary[cond] = {
            "pairs": int(len(g)),
            "sync_success": float(g["sync_success"].mean()),
            "sync_success_quad": float(g[g.learner_morphology == "quad"]["sync_success"].mean()),
            "sync_success_hex": float(g[g.learner_morphology == "hex"]["sync_success"].mean()),
            "median_sync_stability": float(g["sync_stability"].median()),
            "lost_rhythm": int((g["sync_stability"] < 0.05).sum()),
            "median_front_tilt_std": float(g["front_tilt_std"].median()),
            "median_side_tilt_std": float(g["side_tilt_std"].median()),
            "median_steps_per_s": float(g["steps_per_s"].median()),
        }
    errors = df[df["error"].notna()]
    five = ok[ok["condition"].map(lambda c: CONDITIONS[c][2] == "5 ms teachers")]
    filt = five.pivot_table(
        index=["learner", "teacher"], columns="condition", values="filter_out_sum"
    )
    inputs = {
        src: {t: float(np.mean(z)) for t, (z, _) in sig.items()} for src, sig in signals.items()
    }
    result = {
        "conditions": summary,
        "teacher_mean_impulses": inputs,
        "errors": errors[["condition", "learner", "error"]].to_dict("records"),
        "filter_output_identical": bool(np.allclose(filt.max(axis=1), filt.min(axis=1), rtol=0)),
        "seconds": time.perf_counter() - t0,
    }
    result["same_as_5ms_sweep"] = same_as_sweep(store, ok[ok["condition"] == "5 ms body @ 5 ms"])
    sweeps = sweep_learners(store)
    if len(sweeps):
        sweeps.reset_index().to_csv(out / "sweep_learners.csv", index=False)
    summary_figure(df, out)
    by_id = {r.robot_id: r for r in robots}
    trace_figure(
        [by_id[t] for t in ("quad_00", "quad_02", "hex_03")],
        signals["5 ms teachers"],
        by_id[TRACE_LEARNER],
        out,
    )
    (out / "diagnosis.json").write_text(json.dumps(result, indent=2))
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
