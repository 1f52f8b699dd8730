"""Checkpoints load safely: a pickle that names a command does not run it, a truncated or
foreign one is a one-line error, and real checkpoints reference only allowlisted names and
still resume bit for bit."""

from __future__ import annotations

import hashlib
import importlib
import io
import os
import pickle
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from pymoo.algorithms.soo.nonconvex.cmaes import SimpleCMAES

from coroboree.config import EvolutionConfig, FilterEvolutionConfig
from coroboree.errors import CheckpointError, CoroError
from coroboree.method.evolution import checkpoint
from coroboree.method.evolution.driver import (
    CHECKPOINT_FORMAT,
    EvolutionRun,
    read_checkpoint,
)
from coroboree.method.evolution.operators import (
    filter_algorithm,
    generation_termination,
    locomotion_algorithm,
)
from coroboree.method.evolution.problems import BatchProblem, genes_of
from coroboree.seeds import derive_seed
from tests.conftest import TINY_EVOLUTION, assert_one_line_error, coro, snapshot

# --- toy problems: cheap, deterministic stand-ins for physics ------------------------------


@dataclass(frozen=True)
class Genes:
    genes: tuple[int, ...]
    seed: int
    n_obj: int


def genes_objectives(task: Genes) -> np.ndarray:
    g = np.asarray(task.genes, dtype=np.float64)
    noise = np.random.default_rng(task.seed).random(4) * 0.01
    f = np.array([g[:4].sum(), -np.abs(g[4:8] - 5).sum(), (g % 3).sum(), -g.sum()]) + noise
    return f[: task.n_obj]


class Integers(BatchProblem):
    task_fn = staticmethod(genes_objectives)

    def __init__(self, n_obj: int) -> None:
        super().__init__(12, n_obj, base_seed=3)

    def tasks(self, X, generation):
        seeds = [derive_seed(self.base_seed, generation, i) for i in range(len(X))]
        return [Genes(genes_of(x), s, self.n_obj) for x, s in zip(X, seeds, strict=True)]


@dataclass(frozen=True)
class Point:
    x: tuple[float, ...]


def bowl(p: Point) -> np.ndarray:
    return np.array([-sum((v - 0.3) ** 2 for v in p.x)])


class Bowl(BatchProblem):
    """As the calibration's problem: the unit cube, float genes, one objective."""

    task_fn = staticmethod(bowl)

    def __init__(self) -> None:
        super().__init__(4, 1, base_seed=1, bounds=(0.0, 1.0), vtype=float)

    def tasks(self, X, generation):
        return [Point(tuple(float(v) for v in x)) for x in X]


GENERATIONS = 6


def new_run(kind: str) -> EvolutionRun:
    """A run as the pipeline makes it: locomotion and filter NSGA-III, the calibration's CMA-ES."""
    term = generation_termination(GENERATIONS)
    if kind == "locomotion":
        alg = locomotion_algorithm(EvolutionConfig(population=12, partitions=2))
        return EvolutionRun(Integers(4), alg, term, 7)
    if kind == "filter":
        fcfg = FilterEvolutionConfig(population=10, partitions=3)
        return EvolutionRun(Integers(3), filter_algorithm(fcfg), term, 7)
    # as coroboree.pipeline.calibration.jobs._cmaes_run; two offspring (one parent) add a range
    opts = {"popsize": 2 if kind == "calibration-2" else 6, "verbose": -9}
    alg = SimpleCMAES(sigma=0.2, opts=opts, x0=np.full(4, 0.5))
    return EvolutionRun(Bowl(), alg, term, 7)


def new_problem(kind: str) -> BatchProblem:
    if kind.startswith("calibration"):
        return Bowl()
    return Integers(4 if kind == "locomotion" else 3)


KINDS = ("locomotion", "filter", "calibration", "calibration-2")


@pytest.fixture(scope="module")
def runs() -> dict[str, tuple[EvolutionRun, dict[int, bytes]]]:
    """Per kind: an uninterrupted run and the checkpoint after every generation, pickled with
    the write-time check switched off (so that the test below can list every new name)."""
    out = {}
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(checkpoint, "refusal", lambda found: None)
        for kind in KINDS:
            saved: dict[int, bytes] = {}
            run = new_run(kind)
            run.on_generation = lambda g, data, X, F, saved=saved: saved.__setitem__(g, data)
            run.run()
            out[kind] = (run, saved)
    return out


# --- the allowlist is what real checkpoints hold ------------------------------------------


def test_fresh_checkpoints_reference_only_allowlisted_names(runs):
    """A pymoo, cma or NumPy upgrade that adds a class to a checkpoint fails here, naming it."""
    used: set[checkpoint.Global] = set()
    for kind, (_run, saved) in runs.items():
        for gen, data in saved.items():
            found = checkpoint.scan(data)
            new = sorted(str(g) for g in found.globals - checkpoint.ALLOWED)
            assert not new, (
                f"a {kind} checkpoint (generation {gen}) references {new}, which the allowlist "
                "in coroboree/method/evolution/checkpoint.py lacks: check that they are safe "
                "to load, then add them"
            )
            assert checkpoint.refusal(found) is None, (kind, gen, checkpoint.refusal(found))
            used |= found.globals
            persistent = found.persistent - {checkpoint.PROBLEM_ID}
            used |= {checkpoint.Global(pid[1], pid[2]) for pid in persistent}
    # exactly: no name is allowed that no checkpoint holds
    unused = (checkpoint.ALLOWED | checkpoint.PERSISTENT) - used
    assert not unused, f"allowlisted but in no checkpoint: {sorted(map(str, unused))}"
    for g in checkpoint.ALLOWED | checkpoint.PERSISTENT:  # every name resolves
        assert getattr(importlib.import_module(g.module), g.name) is not None


@pytest.mark.parametrize("kind", KINDS)
def test_a_checkpoint_file_resumes_bit_for_bit(runs, kind, tmp_path):
    full, saved = runs[kind]
    path = tmp_path / "state.pkl"
    path.write_bytes(saved[3])
    resumed = EvolutionRun.from_checkpoint(path, new_problem(kind)).run()
    assert resumed.generations == full.generation == GENERATIONS
    np.testing.assert_array_equal(resumed.X, full.result().X)
    np.testing.assert_array_equal(resumed.objectives, full.result().objectives)
    assert read_checkpoint(path).generation == 3


# --- planted pickles ----------------------------------------------------------------------


class Command:
    """An object whose unpickling runs ``touch <marker>`` through os.system."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def planted(marker: Path) -> bytes:
    return pickle.dumps({"format": CHECKPOINT_FORMAT, "x": Command(marker)})


class _PersistentPickler(pickle.Pickler):
    """Writes os.system as a ``("global", "os", "system")`` persistent id, as our pickler
    writes pymoo's decorated functions."""

    def persistent_id(self, obj):
        return ("global", "os", "system") if obj is os.system else None


def planted_persistent(marker: Path) -> bytes:
    buf = io.BytesIO()
    _PersistentPickler(buf, protocol=pickle.HIGHEST_PROTOCOL).dump(
        {"format": CHECKPOINT_FORMAT, "x": Command(marker)}
    )
    return buf.getvalue()


class _OldUnpickler(pickle.Unpickler):
    """The persistent_load that the driver had: any module and attribute."""

    def persistent_load(self, pid):
        return getattr(importlib.import_module(pid[1]), pid[2])


def test_the_planted_pickles_would_run_their_command_with_plain_pickle(tmp_path):
    """The attack is real: without the allowlist both pickles run ``touch``."""
    plain, persistent = tmp_path / "plain", tmp_path / "persistent"
    pickle.loads(planted(plain))
    _OldUnpickler(io.BytesIO(planted_persistent(persistent))).load()
    assert plain.exists() and persistent.exists()


@pytest.mark.parametrize(
    ("make", "name"),
    [(planted, f"{os.system.__module__}.system"), (planted_persistent, "os.system")],
    ids=["global", "persistent-id"],
)
@pytest.mark.parametrize("layer", ["scan", "find_class"])
def test_a_checkpoint_that_names_os_system_does_not_run_it(
    tmp_path, monkeypatch, make, name, layer
):
    if layer == "find_class":  # the unpickler alone refuses it too
        monkeypatch.setattr(checkpoint, "refusal", lambda found: None)
    marker = tmp_path / "marker"
    path = tmp_path / "state.pkl"
    path.write_bytes(make(marker))
    before = path.read_bytes()
    for load in (
        lambda: EvolutionRun.from_checkpoint(path, Integers(4)),
        lambda: read_checkpoint(path),
        lambda: read_checkpoint(before),
    ):
        with pytest.raises(CheckpointError) as info:
            load()
        assert not marker.exists()
        message = str(info.value)
        assert "\n" not in message and f"refused: it names {name}" in message
    assert isinstance(info.value, CoroError)
    assert str(path) in str(pytest.raises(CheckpointError, read_checkpoint, path).value)
    assert path.read_bytes() == before


def test_getattr_and_the_generator_rebuilders_are_guarded(tmp_path):
    """The allowlisted callables that look up or call what they are given refuse anything but
    what a checkpoint gives them."""

    from pymoo.core.callback import Callback

    marker = tmp_path / "marker"

    class Lookup:  # a step towards a function's globals: only RandomState.randn is looked up
        def __reduce__(self):
            return (getattr, (Callback, "__init__"))

    class Rebuild:  # NumPy's rebuilder calls the constructor it is given
        def __reduce__(self):
            np_pickle = importlib.import_module("numpy.random._pickle")
            return (getattr(np_pickle, "__generator_ctor"), (f"touch {marker}", os.system))

    for obj, needle in ((Lookup(), "getattr"), (Rebuild(), "random generator")):
        data = pickle.dumps({"format": CHECKPOINT_FORMAT, "x": obj})
        with pytest.raises(CheckpointError, match="refused"):
            read_checkpoint(data)
        with pytest.MonkeyPatch.context() as mp:  # and at load time, past the scan
            mp.setattr(checkpoint, "refusal", lambda found: None)
            mp.setattr(checkpoint, "ALLOWED", checkpoint.ALLOWED | checkpoint.scan(data).globals)
            with pytest.raises(CheckpointError, match=needle):
                read_checkpoint(data)
        assert not marker.exists()


def test_a_state_that_would_be_refused_is_not_written():
    """The write-time check: a run whose state holds a new name fails at its first checkpoint."""
    with pytest.raises(CheckpointError, match=r"cannot be checkpointed safely: it names .*getcwd"):
        checkpoint.dumps({"format": CHECKPOINT_FORMAT, "f": os.getcwd}, None)


# --- damaged and foreign files -----------------------------------------------------------


def damaged(data: bytes) -> dict[str, bytes]:
    return {
        "empty": b"",
        "one byte short": data[:-1],
        "half": data[: len(data) // 2],
        "a few bytes": data[:7],
        "not a pickle": b'{"format": "coroboree-evolution/1"}\n',
        "another format": pickle.dumps({"format": "other"}),
        "not a dict": pickle.dumps([1, 2, 3]),
    }


@pytest.mark.parametrize("case", list(damaged(b"x" * 10)))
def test_a_truncated_or_foreign_checkpoint_is_one_clear_line(runs, tmp_path, case):
    """The chosen behaviour: a one-line CheckpointError naming the file and what to do; the
    file stays as it was (no fall-back to an earlier generation, which is not kept)."""
    data = damaged(runs["locomotion"][1][2])[case]
    path = tmp_path / "checkpoints" / "state.pkl"
    path.parent.mkdir()
    path.write_bytes(data)
    with pytest.raises(CheckpointError) as info:
        EvolutionRun.from_checkpoint(path, Integers(4))
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"checkpoint {path} ")
    assert "rerun without --resume" in message and "left as it is" in message
    assert path.read_bytes() == data and os.listdir(path.parent) == ["state.pkl"]


def test_an_unreadable_checkpoint_is_one_clear_line(tmp_path):
    folder = tmp_path / "state.pkl"
    folder.mkdir()  # a folder where the file should be
    with pytest.raises(CheckpointError, match="cannot be read"):
        read_checkpoint(folder)


# --- end to end: coro evolve --resume over a planted state.pkl ------------------------------


def test_coro_evolve_resume_refuses_a_planted_checkpoint(tmp_path):
    from coroboree.config import load_config
    from coroboree.pipeline import plan
    from coroboree.store.store import Store

    config = tmp_path / "tiny.toml"
    config.write_text('name = "tiny"\nseed = 5\n' + TINY_EVOLUTION + "[runner]\nworkers = 1\n")
    root = tmp_path / "store"
    st = Store(root)
    marker = tmp_path / "marker"
    specs = plan.evolution_plan(load_config(config), st).evolve
    for spec in specs:
        st.write_checkpoint(spec.kind, spec.key, "state.pkl", planted(marker))
    before = snapshot(root)
    r = coro("evolve", str(config), "--store", str(root), "--resume")
    assert_one_line_error(r, "CheckpointError", "state.pkl", "refused", "system")
    assert not marker.exists()
    after = snapshot(root)
    assert {k: after.get(k) for k in before} == before  # nothing stored was changed or lost
    assert not (root / "jobs").exists()
    digest = hashlib.sha256(planted(marker)).hexdigest()
    assert [v for k, v in after.items() if k.endswith("state.pkl")] == [digest] * len(specs)
