"""Shared fixtures: where ../shared lives, and small builders for tests."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]


# The smallest evolution that still selects at least two robots that step (quick.toml's seed):
# the tiny configs of the end-to-end test and the README test.
TINY_EVOLUTION = """
[evolution]
runs = 1
population = 12
generations = 4
partitions = 2
evaluations = 1
final_evaluations = 2
stage_seconds = 3.0

[filter_evolution]
population = 10
generations = 2
partitions = 3
seconds = 8.0
"""


def pytest_configure(config) -> None:
    """Before xdist starts its workers (``pytest -n 2``), compile librosa's numba kernels once
    in the controlling process, so that they are cached on disk when the workers start: two
    workers compiling the same cached librosa gufunc at once on a fresh virtual environment left
    a cache entry that made every later load segfault (seen in a CI rehearsal, test_sound.py).
    The store's batch stat kernel is compiled here too, for the same reason."""
    if hasattr(config, "workerinput"):  # a worker: the controller has warmed the cache
        return
    from coroboree.store import batch_stat

    batch_stat.available()
    from coroboree.method.sound import OnsetSettings, Sound, detect_onsets

    settings = OnsetSettings()
    clicks = np.zeros(2 * settings.sr)
    clicks[:: settings.sr // 4] = 1.0
    detect_onsets(Sound(clicks, settings.sr, 1), settings)


def shared_dir() -> Path:
    """The study's data root the commands use: $CORO_SHARED, else ../shared beside the
    repository (coroboree.study.data)."""
    from coroboree.study.data import data_root

    return data_root()


@pytest.fixture
def files_read(monkeypatch) -> list[Path]:
    """Every path read through ``Path.read_text`` or ``Path.read_bytes`` while the test runs, in
    order (what the calibration stages read of the study's data)."""
    read: list[Path] = []
    real_text, real_bytes = Path.read_text, Path.read_bytes

    def read_text(self, *a, **k):
        read.append(self)
        return real_text(self, *a, **k)

    def read_bytes(self, *a, **k):
        read.append(self)
        return real_bytes(self, *a, **k)

    monkeypatch.setattr(Path, "read_text", read_text)
    monkeypatch.setattr(Path, "read_bytes", read_bytes)
    return read


@pytest.fixture(scope="session")
def reference_dir() -> Path:
    path = shared_dir() / "reference"
    if not (path / "manifest.json").exists():
        pytest.skip(f"golden data not found at {path} (set CORO_SHARED to the shared folder)")
    return path


@pytest.fixture(scope="session")
def manifest(reference_dir: Path) -> dict:
    return json.loads((reference_dir / "manifest.json").read_text())


@pytest.fixture(scope="session")
def legacy_dir() -> Path:
    path = shared_dir() / "legacy"
    if not (path / "paper4_data").is_dir():
        pytest.skip(f"the study's published data not found at {path} (set CORO_SHARED)")
    return path


def random_genotypes(morphology: str, seed: int) -> tuple[list[int], list[int]]:
    """A random CPG+body and filter genotype with genes in 1..10."""
    from coroboree.robot.morphology import get_morphology

    layout = get_morphology(morphology)
    rng = np.random.default_rng(seed)
    cpg_body = rng.integers(1, 11, layout.genotype_length).tolist()
    filt = rng.integers(1, 11, layout.filter_genes).tolist()
    return cpg_body, filt


def coro(*args: str, timeout: float = 600):
    """Run the ``coro`` command in a subprocess; returns the CompletedProcess."""
    import subprocess
    import sys

    return subprocess.run(
        [sys.executable, "-m", "coroboree.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def imported_legacy(legacy: Path, store: Path) -> str:
    """``coro import-legacy LEGACY --store STORE``, asserted to succeed; returns its stdout."""
    r = coro("import-legacy", str(legacy), "--store", str(store))
    assert r.returncode == 0, r.stderr
    return r.stdout


def snapshot(root: Path) -> dict[str, str]:
    """sha256 of every file under ``root`` (to check that a command changed nothing)."""
    import hashlib

    if not root.exists():
        return {}
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def assert_one_line_error(r, *needles: str) -> None:
    """Exit code 1, exactly one line on stderr holding every needle, no traceback."""
    assert r.returncode == 1, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]


def assert_usage_error(r, *needles: str) -> None:
    """Exit code 2 (a usage error), exactly one line on stderr holding every needle."""
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("coro: usage error: ") and "Traceback" not in r.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]


def done_count(store: Path, kind: str) -> int:
    """How many jobs of ``kind`` are done in the store at ``store`` (a done-record each)."""
    return sum(1 for _ in (store / "jobs" / kind).glob("*/*/done.json"))


def wait_for_done(
    store: Path, kind: str, n: int, proc: Any, timeout: float = 300, poll: float = 0.2
) -> None:
    """Wait until ``n`` jobs of ``kind`` are done in ``store``, ``proc`` (a Popen) has ended,
    or ``timeout`` seconds have passed; the caller checks which."""
    import time

    deadline = time.time() + timeout
    while done_count(store, kind) < n and time.time() < deadline and proc.poll() is None:
        time.sleep(poll)


def done_tables(store: Path, kind: str) -> dict[str, bytes]:
    """Every table of every done job of ``kind``: "key/table.parquet" → its bytes."""
    out = {}
    for done in (store / "jobs" / kind).glob("*/*/done.json"):
        for table in done.parent.glob("*.parquet"):
            out[f"{done.parent.name}/{table.name}"] = table.read_bytes()
    return out


def sweep_equals_loky(legacy: Path, tmp_path: Path, robots: str, *backend: str) -> int:
    """Run one short sweep of ``robots`` on loky and with the CLI options ``backend`` into two
    stores under ``tmp_path``, assert that their pair tables are byte-identical, and return
    how many pairs the sweep has."""
    config = short_sweep_config(tmp_path / "check.toml", legacy, "backend-check")
    args = ["pairs", str(config), "--robots", robots]
    for store, options in (("loky", ()), ("other", backend)):
        r = coro(*args, "--store", str(tmp_path / store), *options)
        assert r.returncode == 0, r.stderr[-2000:]
    expected = done_tables(tmp_path / "loky", "pair")
    assert done_tables(tmp_path / "other", "pair") == expected
    return len(expected)


def short_sweep_config(path: Path, legacy: Path, name: str, seconds: float = 20.0) -> Path:
    """Write a config at ``path``: the study's robots from ``legacy``, a ``seconds`` protocol
    at Γ = 10 on 2 loky workers (backends are compared on it)."""
    path.write_text(
        f'name = "{name}"\n[robots]\nsource = "legacy"\nlegacy_path = "{legacy}"\n'
        f"[protocol]\nseconds = {seconds}\ngammas = [10.0]\n"
        '[runner]\nbackend = "loky"\nworkers = 2\n'
    )
    return path
