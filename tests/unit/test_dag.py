"""``coro dag`` draws the whole graph before anything runs: on a fresh store every stage but
the first of each chain has its edges, and the branch a run does not need is drawn apart."""

from __future__ import annotations

from coroboree.cli.main import app
from typer.testing import CliRunner

from coroboree import api
from coroboree.config import load_config
from coroboree.store.store import Store


def test_every_stage_of_a_fresh_quick_config_has_its_edges(tmp_path):
    rows = api.pipeline_dag(load_config("quick"), Store(tmp_path / "store"))
    names = [r["stage"] for r in rows]
    sources = {r["stage"]: set(r["inputs"]) for r in rows}
    assert not sources["evolve"] and not sources["import-legacy"]  # where the chains start
    for name in names:
        if name not in ("evolve", "import-legacy"):
            assert sources[name] and sources[name] <= set(names), (name, sources[name])
    # one chain from the evolution to the sweep
    chain = ["evolve", "reevaluate", "select", "filter-evolve", "robots", "record-free", "pairs"]
    for src, dst in zip(chain, chain[1:], strict=False):
        assert src in sources[dst], (src, dst)
    assert "pairs" in sources["pair-sweep"]


def test_dot_draws_the_calibration_branch_as_a_cluster(tmp_path):
    out = CliRunner().invoke(app, ["dag", "study", "--dot", "--store", str(tmp_path / "s")])
    assert out.exit_code == 0, out.output
    assert 'subgraph "cluster_calibration"' in out.output
    assert '"import-legacy" -> "calibrate";' in out.output
    assert '"import-legacy" -> "record-free";' in out.output


def test_status_puts_the_branch_under_a_line_of_its_own(tmp_path):
    out = CliRunner().invoke(app, ["status", "study", "--store", str(tmp_path / "s")])
    assert out.exit_code == 0, out.output
    lines = out.output.splitlines()
    at = next(i for i, line in enumerate(lines) if line.startswith("branch calibration"))
    assert lines[at + 1].startswith("calibrate")
    assert all(not line.startswith("calibrate") for line in lines[:at])
