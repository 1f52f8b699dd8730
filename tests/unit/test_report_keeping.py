"""Issue 24's statistics (``method.keeping``) and the report's section "Beyond the paper:
keeping what was learned", on synthetic sweeps: the paper's rule and a variant over the same
pairs (the same sync stage), the study's stand-in beside them."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from coroboree.api import build_report
from coroboree.method import keeping as kp
from coroboree.method.statistics.decomposition import sample_masks
from coroboree.store.store import Store
from tests.unit.test_inference import synthetic_sweep
from tests.unit.test_report import check_report
from tests.unit.test_report_inference import _write


def _variant(paper: pd.DataFrame, shift: float, seed: int) -> pd.DataFrame:
    """The same pairs and sync stage, another learned stage: learned = sync + shift + noise."""
    rng = np.random.default_rng(seed)
    out = paper.copy()
    ran = out["learn_stability"].notna()
    out.loc[ran, "learn_stability"] = (
        out.loc[ran, "sync_stability"] + shift + rng.normal(0, 0.05, int(ran.sum()))
    )
    return out


def test_the_share_not_worse_counts_ties_and_has_a_robot_level_interval():
    pairs = synthetic_sweep(10, seed=3, mu=0.0)
    k = kp.keeping(pairs, draws=400)
    paired = pairs[sample_masks(pairs)["paired"]]
    expected = float((paired["learn_stability"] >= paired["sync_stability"]).mean())
    assert k.not_worse == pytest.approx(expected)
    assert k.paired == len(paired)
    assert k.not_worse_low <= k.not_worse <= k.not_worse_high
    # a learned gait that is the synchronised one: every paired pair is a tie, share 1
    same = pairs.assign(
        learn_stability=pairs["sync_stability"].where(pairs["learn_stability"].notna())
    )
    assert kp.keeping(same, draws=50).not_worse == 1.0


def test_the_learned_period_follows_whom():
    pairs = synthetic_sweep(10, seed=4)
    rng = np.random.default_rng(0)
    own = {r: rng.uniform(0.4, 1.2) for r in pairs["learner"].unique()}
    pairs["free_period"] = pairs["learner"].map(own)
    pairs["learn_period"] = pairs["learner"].map(own) * rng.uniform(0.98, 1.02, len(pairs))
    k = kp.keeping(pairs, draws=50)
    assert k.rho_own > 0.9 and abs(k.rho_teacher) < 0.3


def _links(gap: float, seed: int) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for chain in range(60):
        origin = f"r{chain % 12}"
        null = rng.uniform(0.2, 0.6)
        rows.append(
            {
                "chain": chain,
                "link": 3,
                "origin": origin,
                "status": "learned",
                "d_origin": rng.uniform(0.2, 0.6) + gap,
                "d_free_origin": null,
            }
        )
    return pd.DataFrame(rows)


def test_the_chain_gap_and_its_interval_over_original_robots():
    survives = kp.chain_gap(_links(-0.2, 1), draws=300)
    assert survives.gap == pytest.approx(survives.median_d_origin - survives.median_d_null)
    assert survives.gap < -0.1 and survives.high < 0
    chance = kp.chain_gap(_links(0.0, 2), draws=300)
    assert chance.low < 0 < chance.high
    assert kp.chain_gap(_links(0.0, 2), link=4).gap is None


@pytest.fixture(scope="module")
def keep_report(tmp_path_factory) -> dict:
    root = tmp_path_factory.mktemp("report-keeping")
    store = Store(root / "store")
    study = synthetic_sweep(8, seed=41, mu=-0.1)
    paper = synthetic_sweep(8, seed=42, mu=-0.1)
    floor = _variant(paper, 0.1, seed=43)
    recs = {
        "study": _write(store, "legacy-pairs", study, {"gamma": 10.0, "sweep": 99}),
        "paper": _write(store, "pair-sweep", paper, {"gamma": 10.0, "protocol": {}}, "study"),
        "floor": _write(
            store,
            "pair-sweep",
            floor,
            {"gamma": 10.0, "protocol": {"learned_stage": "floor"}},
            "keep-ab",
        ),
    }
    index = build_report(store, root / "out")
    return {"html": check_report(index), "recs": recs, "pairs": {"paper": paper, "floor": floor}}


def test_the_report_compares_the_variants_over_the_same_pairs(keep_report):
    html = keep_report["html"]
    section = html[html.index('id="keeping"') :]
    assert "keeping-variants.png" in section
    table = section[section.index("<table") : section.index("</table>")]
    assert table.index("<b>paper</b>") < table.index("<b>floor</b>")
    for name in ("paper", "floor"):
        k = kp.keeping(keep_report["pairs"][name])
        assert f"{100 * k.not_worse:.1f} % [{100 * k.not_worse_low:.1f}, " in table
    # the floor's learned gaits are more stable than its synchronised ones: its paired goal
    row = table[table.index("<b>floor</b>") :]
    assert "<td>yes / " in row


def test_a_variant_is_not_a_replication(keep_report):
    html = keep_report["html"]
    verdict = html[html.index('id="verdict"') : html.index('id="keeping"')]
    floor = keep_report["recs"]["floor"].key[:8]
    assert floor not in html[: html.index("</div>", html.index('class="headline"'))]
    assert "learned stage floor" not in verdict.split("</table>")[0]
    assert "ours: keep-ab, learned stage floor" in html  # its own series elsewhere
