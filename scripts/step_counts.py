"""How often a foot's touchdown counts as a step, and how high the foot swung in between.

Usage (from the repository root; about a minute on one core):

    .venv/bin/python scripts/step_counts.py --store STORE [--out docs/figures/timestep]

STORE holds the study's robots (``coro import-legacy``). Each of the study's 36 robots walks its
free run (the record-free job's parameters and seed) on the 5 ms bodies of
``configs/experimental/study-5ms.toml`` and on the 15 ms bodies of ``configs/experimental/study-fast.toml``. Per
robot: the mean input, the counted steps per foot per CPG period (the median over feet) and,
per foot, the highest point its lowest point reached between two consecutive step events (the
swing height, m; read by replaying the run's joint targets on the same body, which reproduces
a free run exactly because nothing it senses feeds back). Free-run data only: no pair outcome is read.
Writes ``steps.json`` and ``steps.png`` to ``--out``; docs/timestep.md reads them.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from coroboree.config.loading import load_config
from coroboree.method.gaits import summarise
from coroboree.pipeline.robotsets import study_robots
from coroboree.pipeline.social.freerun import FreeRunSettings, free_episode, free_spec, job_body
from coroboree.robot.bodies.base import READINGS
from coroboree.robot.robot import assemble
from coroboree.store.store import Store
from coroboree.study.data import legacy_folder
from coroboree.study.legacy import load_study_free_runs

CONFIGS = {
    "5 ms": "configs/experimental/study-5ms.toml",
    "15 ms": "configs/experimental/study-fast.toml",
}


def swing_heights(robot, body_params, traj) -> list[float]:
    """Per foot, the highest lowest-point (m) between consecutive step events of ``traj``."""
    _, body = assemble(robot, body_params)
    body.reset()
    m = body.n_limbs
    obs = np.zeros(body.obs_size)
    heights = np.zeros((traj.n_frames, m))
    for t, a in enumerate(traj.actions):
        body.read(obs)
        heights[t] = obs[READINGS + m :]
        body.set_targets(a)
        body.advance()
    body.read(obs)
    if not np.allclose(obs[4:6], (traj.x[-1], traj.y[-1]), atol=0.05):
        raise RuntimeError(f"{robot.robot_id}: the replay left the free run's path")
    out = []
    for f in range(m):
        ev = np.flatnonzero(traj.events[:, f])
        out += [float(heights[a:b, f].max()) for a, b in zip(ev[:-1], ev[1:], strict=True)]
    return out


def measure(store: Store, legacy: Path) -> dict:
    robots = study_robots(store, legacy, kept_only=False)
    study = load_study_free_runs(legacy)
    rows: dict[str, dict] = {
        r.robot_id: {
            "morphology": r.morphology,
            "study_mean_input": float(study.mean_input[r.robot_id]),
            "study_dragger": bool(r.robot_id in study.draggers),
        }
        for r in robots
    }
    for label, path in CONFIGS.items():
        cfg = load_config(path)
        for r in robots:
            spec = free_spec(r, FreeRunSettings(), cfg.body(r.morphology))
            robot, traj = free_episode(dict(spec.params), spec.seed("cpg"))
            body_params = job_body(dict(spec.params))
            s = summarise(robot, traj, robot.spec().filter.decay)
            heights = swing_heights(robot, body_params, traj)
            rows[r.robot_id][label] = {
                "mean_input": s.mean_input,
                "steps_per_period": float(np.median(s.steps_per_period)),
                "swing_m": float(np.median(heights)) if heights else None,
                "swing_p10_m": float(np.quantile(heights, 0.1)) if heights else None,
            }
    return rows


def plot(rows: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.3))
    for morph, colour in (("quad", "tab:blue"), ("hex", "tab:orange")):
        rs = [r for r in rows.values() if r["morphology"] == morph]
        a.scatter(
            [r["5 ms"]["steps_per_period"] for r in rs],
            [r["15 ms"]["steps_per_period"] for r in rs],
            color=colour,
            label={"quad": "quadrupeds", "hex": "hexapods"}[morph],
        )
    top = max(max(r[k]["steps_per_period"] for k in CONFIGS) for r in rows.values()) * 1.05
    a.plot([0, top], [0, top], color="grey", lw=0.8)
    a.set(
        xlabel="5 ms bodies: counted steps per foot per period",
        ylabel="15 ms bodies",
        title="A. Steps counted per CPG period (free runs)",
    )
    a.legend()
    hexes = sorted((r for r in rows.items() if r[1]["morphology"] == "hex"), key=lambda kv: kv[0])
    names = [k for k, _ in hexes]
    x = np.arange(len(names))
    for dx, label, colour in ((-0.2, "5 ms", "tab:green"), (0.2, "15 ms", "tab:purple")):
        ys = [1000 * (r[label]["swing_m"] or 0.0) for _, r in hexes]
        b.bar(x + dx, ys, width=0.4, color=colour, label=f"{label} bodies")
    cap = 100.0
    for dx, label in ((-0.2, "5 ms"), (0.2, "15 ms")):
        for i, (_, r) in enumerate(hexes):
            h = 1000 * (r[label]["swing_m"] or 0.0)
            if h > cap:
                b.annotate(f"{h:.0f}", (i + dx, cap), ha="center", va="bottom", fontsize=7)
    b.set_ylim(0, cap * 1.08)
    b.set_xticks(x, [n.replace("hex_", "") for n in names])
    for tick, (_, r) in zip(b.get_xticklabels(), hexes, strict=True):
        if r["study_dragger"]:
            tick.set_color("red")
    b.set(
        xlabel="hexapod (red: the study's draggers)",
        ylabel="median swing height between steps, mm",
        title="B. How high a foot swings between counted steps",
    )
    b.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(out / "steps.png", dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", type=Path, required=True)
    ap.add_argument("--legacy", type=Path, default=None, help="the study's data folder")
    ap.add_argument("--out", type=Path, default=Path("docs/figures/timestep"))
    args = ap.parse_args()
    legacy = args.legacy or legacy_folder()
    rows = measure(Store(args.store), legacy)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "steps.json").write_text(json.dumps(rows, indent=1, sort_keys=True) + "\n")
    plot(rows, args.out)


if __name__ == "__main__":
    main()
