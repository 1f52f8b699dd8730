"""The main job end to end on a tiny config: every stage, every figure, every job done.

About a minute on 2 cores: ``.venv/bin/pytest -m slow``.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tests.conftest import TINY_EVOLUTION, coro
from tests.unit.test_report import check_report

pytestmark = pytest.mark.slow

TINY = (
    """
name = "tiny"
seed = 3

[robots]
source = "evolved"
legacy_path = "no-such-folder"
"""
    + TINY_EVOLUTION
    + """
[protocol]
seconds = 20.0
gammas = [5.0, 10.0]

[runner]
backend = "loky"
workers = 2
"""
)

PER_SWEEP = ("fig2", "fig2-unsorted", "fig3", "fig4", "fig5", "fig6a", "pair0")


@pytest.fixture(scope="module")
def ran(tmp_path_factory) -> tuple[Path, Path, Path, str]:
    root = tmp_path_factory.mktemp("e2e")
    config = root / "tiny.toml"
    config.write_text(TINY)
    store, out = root / "store", root / "report"
    r = coro("run", str(config), "--store", str(store), "--out", str(out), timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    return config, store, out, r.stdout


def test_the_report_has_every_figure_of_the_paper_for_each_sweep(ran):
    _, _, out, stdout = ran
    html = check_report(out / "index.html")
    sweeps = sorted({m for m in re.findall(r'id="(pair-sweep-g[0-9.]+-[0-9a-f]{8})"', html)})
    assert len(sweeps) == 2, sweeps  # one per Γ
    for sweep in sweeps:
        for fig in PER_SWEEP:
            assert (out / f"{sweep}-{fig}.png").is_file(), (sweep, fig)
    assert (out / "gamma-fig6b.png").is_file()
    assert "not drawn" not in html and "figure failed" not in html
    assert "The pairs whose time series are stored" in html
    assert html.count("sync success") >= 2 and "Mann–Whitney" in html
    assert "traces Γ=5" in stdout and "traces Γ=10" in stdout


def test_every_job_of_the_config_is_done(ran):
    config, store, _, _ = ran
    r = coro("status", str(config), "--store", str(store))
    assert r.returncode == 0, r.stderr
    rows = [line.split() for line in r.stdout.splitlines()[2:] if line.strip()]
    stages = {" ".join(row[:-5]): [int(v) for v in row[-5:]] for row in rows}
    for name in ("evolve", "select", "filter-evolve", "record-free", "pairs Γ=10"):
        assert name in stages, (name, sorted(stages))
    for name in ("pair-traces Γ=5", "analysis Γ=5", "pair-traces Γ=10", "analysis Γ=10"):
        assert name in stages, (name, sorted(stages))
    for name, (jobs, done, missing, failed, corrupt) in stages.items():
        assert jobs == done and jobs > 0 and missing == failed == corrupt == 0, (name, stages[name])
    assert not (store / "failed").exists() or not any((store / "failed").rglob("*.json"))
    assert not any((store / "tmp").iterdir())
