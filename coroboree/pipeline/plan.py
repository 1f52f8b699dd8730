"""Which jobs a config implies, stage by stage: the one source for run, status and dag.

Later stages can only be planned once their inputs are done (the robots
selected by evolution, the free runs that say which robots step), so each
function plans as far as the store lets it be known and says why it stops.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from coroboree import schemas
from coroboree.errors import CoroError
from coroboree.pipeline import evolution as evo
from coroboree.pipeline.freerun import FreeRuns, FreeRunSettings, free_runs, free_spec
from coroboree.pipeline.pairs import pair_spec, sweep_spec
from coroboree.robots import Robot, robot_from_genes, robots_in_store
from coroboree.social import ProtocolParams
from coroboree.store import JobSpec, Store


@dataclass(frozen=True)
class EvolutionPlan:
    """The evolution jobs of a config; later stages only where their inputs are done."""

    evolve: tuple[JobSpec, ...]
    reevaluate: tuple[JobSpec, ...]
    select: tuple[JobSpec, ...]
    filters: tuple[JobSpec, ...]
    robots: JobSpec | None
    excluded: tuple[str, ...]  # selected robots without a free gait (no filter evolved)


def evolution_plan(cfg: Any, store: Store) -> EvolutionPlan:
    """evolve → reevaluate → select for every morphology and run; filters once selected."""
    evolve = [
        evo.evolve_spec(cfg, m, r) for m in evo.MORPHS for r in range(1, cfg.evolution.runs + 1)
    ]
    reeval = [evo.reevaluate_spec(cfg, e) for e in evolve]
    select = [evo.select_spec(cfg, r) for r in reeval]
    filters, excluded, all_selected = [], [], True
    for s in select:
        rec = store.record(s.kind, s.key)
        if rec is None:
            all_selected = False
            continue
        for row in store.read_table(rec, "selected").to_pylist():
            if row["free_period_s"] > 0:
                filters.append(evo.filter_spec(cfg, s, row))
            else:
                excluded.append(row["robot_id"])
    robots = None
    if all_selected:
        robots = evo.robots_spec(
            [s.key for s in select], {f.params["robot_id"]: f.key for f in filters}
        )
    return EvolutionPlan(
        tuple(evolve), tuple(reeval), tuple(select), tuple(filters), robots, tuple(excluded)
    )


def evolved_robots(cfg: Any, store: Store) -> list[Robot] | None:
    """This config's evolved robot set, or None while its robots job is not done."""
    plan = evolution_plan(cfg, store)
    rec = store.record(plan.robots.kind, plan.robots.key) if plan.robots is not None else None
    if rec is None:
        return None
    rows = store.read_table(rec, "robots").to_pylist()
    return [
        robot_from_genes(r["robot_id"], r["morphology"], r["cpg_body"], r["filter"], "evolved")
        for r in rows
    ]


def free_settings(cfg: Any) -> FreeRunSettings:
    return FreeRunSettings(seconds=cfg.protocol.seconds, drive=cfg.protocol.drive)


def free_specs(cfg: Any, robots: list[Robot]) -> dict[str, JobSpec]:
    """The record-free job of every robot (by id), on the config's bodies."""
    settings = free_settings(cfg)
    return {r.robot_id: free_spec(r, settings, cfg.body(r.morphology)) for r in robots}


def protocol_for(cfg: Any, gamma: float) -> ProtocolParams:
    """The protocol constants of a config at one Γ."""
    p = cfg.protocol
    try:
        return ProtocolParams(
            n_frames=p.n_frames, gamma=gamma, homeostasis=p.homeostasis, drive=p.drive
        )
    except ValueError as exc:
        raise CoroError(str(exc)) from None


@dataclass(frozen=True)
class PairJobSpec:
    """A planned pair job and its label (``teacher->learner``)."""

    spec: JobSpec
    label: str


def pair_specs(cfg: Any, free: FreeRuns, gamma: float) -> list[PairJobSpec]:
    """Every teacher × learner pair of the robots that step (teacher ≠ learner), in order."""
    protocol = protocol_for(cfg, gamma)
    kept = free.kept
    out = []
    for t in kept:
        for learner in kept:
            if t.robot_id == learner.robot_id:
                continue
            spec = pair_spec(
                t.robot_id,
                free.keys[t.robot_id],
                learner.robot_id,
                free.keys[learner.robot_id],
                protocol,
                cfg.protocol.d_window,
            )
            out.append(PairJobSpec(spec, f"{t.robot_id}->{learner.robot_id}"))
    return out


def sweep_for(cfg: Any, gamma: float, pairs: list[PairJobSpec]) -> JobSpec:
    """The sweep job of one Γ's pair jobs."""
    settings = {
        "protocol": pairs[0].spec.params["protocol"],
        "d_window": cfg.protocol.d_window,
    }
    return sweep_spec(gamma, [p.spec.key for p in pairs], settings)


@dataclass(frozen=True)
class Stage:
    """One stage of a config's pipeline: the jobs known so far, and why more are not."""

    name: str
    specs: tuple[JobSpec, ...]
    note: str = ""


def stages(cfg: Any, store: Store) -> list[Stage]:
    """Every stage of the config's pipeline with the jobs the store lets be known."""
    out: list[Stage] = []
    robots: list[Robot] | None
    if cfg.robots.source == "evolved":
        plan = evolution_plan(cfg, store)
        known = "" if plan.robots is not None else "known once every run is selected"
        out += [
            Stage("evolve", plan.evolve),
            Stage("reevaluate", plan.reevaluate),
            Stage("select", plan.select),
            Stage("filter-evolve", plan.filters, known),
            Stage("robots", (plan.robots,) if plan.robots else (), known),
        ]
        robots = evolved_robots(cfg, store)
    else:
        robots = robots_in_store(store, (schemas.LEGACY_ROBOTS.name,)) or None
        imported = tuple(rec_spec(r) for r in store.iter_records(schemas.LEGACY_ROBOTS.name))
        note = "" if imported else "not imported yet (coro import-legacy)"
        out.append(Stage("import-legacy", imported, note))
    if robots is None:
        for name in ("record-free", "pairs", "pair-sweep"):
            out.append(Stage(name, (), "known once the robots are"))
        return out
    specs = free_specs(cfg, robots)
    out.append(Stage("record-free", tuple(specs.values())))
    free = free_runs(store, robots, specs)
    if not free.complete:
        out.append(Stage("pairs", (), "known once every free run is done"))
        return out
    for gamma in cfg.protocol.gammas:
        pairs = pair_specs(cfg, free, gamma)
        out.append(Stage(f"pairs Γ={gamma:g}", tuple(p.spec for p in pairs)))
        if pairs:
            out.append(Stage(f"pair-sweep Γ={gamma:g}", (sweep_for(cfg, gamma, pairs),)))
    return out


def rec_spec(rec: Any) -> JobSpec:
    """The spec of a done job, rebuilt from its stored ingredients."""
    ing = rec.ingredients
    return JobSpec(ing["kind"], ing["params"], ing["inputs"], version=ing["code_version"])
