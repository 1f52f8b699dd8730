"""examples/replication.ipynb runs top to bottom (nbclient) on a fresh store holding the
study's published data, and shows the verdict and the paired figure.

About half a minute: ``.venv/bin/pytest -m slow tests/slow/test_notebook.py``.
"""

from __future__ import annotations

import re

import pytest

from coroboree import api
from coroboree.method.statistics import decomposition as dm
from coroboree.store.store import Store
from tests.conftest import REPO

pytestmark = pytest.mark.slow

NOTEBOOK = REPO / "examples" / "replication.ipynb"


def _text(cell) -> str:
    """A code cell's printed and displayed text."""
    parts = []
    for out in cell.get("outputs", []):
        if out.get("output_type") == "stream":
            parts.append(out.get("text", ""))
        elif "data" in out:
            parts.append(out["data"].get("text/plain", ""))
    return "".join(parts)


def test_the_replication_notebook_runs(legacy_dir, tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    store_root = tmp_path / "store"
    monkeypatch.setenv("CORO_STORE", str(store_root))
    monkeypatch.setenv("CORO_SHARED", str(legacy_dir.parent))
    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    )
    client.execute()  # raises CellExecutionError, naming the cell, on any failure
    code = [c for c in nb.cells if c.cell_type == "code"]
    text = "\n".join(_text(c) for c in code)
    assert "the report's verdict holds the same 16 statistics" in text
    assert "none over the study's robots" in text  # a fresh store holds only the study's sweep
    assert any("image/png" in out.get("data", {}) for c in code for out in c.outputs)
    # the printed share is the decomposition's, recomputed here from the store it wrote
    store = Store(store_root)
    (pairs,) = [df for rec, df in api.pair_sweeps(store) if rec.kind == "legacy-pairs"]
    paired = dm.decomposition(pairs)["paired"]
    found = re.search(r"paired n = (\d+); share improving = ([0-9.]+) \[", text)
    assert found, text[-2000:]
    assert int(found.group(1)) == paired["n"]
    assert float(found.group(2)) == pytest.approx(paired["share_improving"], abs=5e-5)
    assert "[a] The paper's 43.5 %" in text  # the notes on what the paper prints
