"""`coro report` on the study's published data: the figures exist and the table shows its numbers."""

from __future__ import annotations

import pytest

from coroboree.api import build_report, import_legacy
from coroboree.store.store import Store
from tests.unit.test_report import check_report

pytestmark = pytest.mark.golden


def test_report_on_the_published_sweep(legacy_dir, tmp_path):
    store = Store(tmp_path / "store")
    import_legacy(legacy_dir, store)
    index = build_report(store, tmp_path / "out")
    html = check_report(index)
    names = {p.name for p in index.parent.glob("*.png")}
    for fig in ("fig2", "fig2-unsorted", "fig4", "fig5"):
        assert any(n.startswith("legacy-pairs-g10-") and n.endswith(f"-{fig}.png") for n in names)
    # the study's data, recomputed with the correct denominators …
    for text in ("46.5 % (432/930)", "16.8 % (156/930)", "23.7 % (156/658)", "0.664", "0.760"):
        assert text in html, text
    for text in ("0.0935", "0.1604", "0.0870", "0.1760", "0.0018"):
        assert text in html, text
    # … beside what the paper prints, with the explanation
    for text in ("43.5 % of pairs (§4)", "15.7 % total (§4)", "432/992", "156/992"):
        assert text in html, text
    assert "hex_04, hex_07, hex_09, hex_11, quad_17" in html  # the five foot-draggers left out
    assert "study's published data hold no time series" in html  # no Fig. 3 / 6A, and why
