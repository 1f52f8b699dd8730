"""The report's inference (issue 22): the decomposition, intervals and mixed-model line in each
sweep's section, the paired figure, Fig. 6B's bands, the replication verdict and the headline;
and sweeps whose inference could not be computed."""

from __future__ import annotations

import copy
import re

import matplotlib
import numpy as np
import pandas as pd
import pytest

from coroboree.api import build_report
from coroboree.method.statistics import decomposition as dm
from coroboree.pipeline import analysis as analysis_jobs
from coroboree.report.figures import gamma as figures_gamma
from coroboree.report.figures import paired as figures_paired
from coroboree.report.style import figure
from coroboree.report.sweeps import verdict
from coroboree.report.sweeps.inference_tables import fmt, fmt_interval
from coroboree.report.template import esc
from coroboree.store import schemas
from coroboree.store.store import JobRecord, JobSpec, Store
from tests.unit.test_inference import synthetic_sweep
from tests.unit.test_report import check_report

matplotlib.use("Agg")


def _write(
    store: Store, kind: str, pairs: pd.DataFrame, params: dict, config: str = ""
) -> JobRecord:
    """A sweep job of ``kind`` holding ``pairs`` (the report and the analysis read only its
    table); ``config`` is noted as the config that made it."""
    frame = pairs.assign(status="learned")
    rows = frame.astype(object).where(frame.notna(), None).to_dict("records")
    table = schemas.table_from_rows(rows, schemas.PAIRS)
    info = {"config": config} if config else {}
    return store.write_job(JobSpec(kind, params), {"pairs": table}, info=info)


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> dict:
    """A store with a stand-in for the study's published sweep (8 robots, Γ = 10), a sweep of
    ours over the same robots at Γ = 10 and 20, one whose table holds a pair twice (no
    inference) and one of 4 robots (no intervals); and its report."""
    root = tmp_path_factory.mktemp("report-inference")
    store = Store(root / "store")
    study = synthetic_sweep(8, seed=31, mu=-0.12)
    ours10 = synthetic_sweep(8, seed=32, mu=0.02)
    ours20 = synthetic_sweep(8, seed=33, mu=0.05).assign(gamma=20.0)
    others = synthetic_sweep(6, seed=34).assign(gamma=15.0)
    others["teacher"] = "x" + others["teacher"]
    others["learner"] = "x" + others["learner"]
    twice = pd.concat([others, others.iloc[:1]], ignore_index=True)
    few = synthetic_sweep(4, seed=35).assign(gamma=5.0)
    recs = {
        "study": _write(store, "legacy-pairs", study, {"gamma": 10.0, "sweep": 99}),
        "ours10": _write(store, "pair-sweep", ours10, {"gamma": 10.0}, "synthetic"),
        "ours20": _write(store, "pair-sweep", ours20, {"gamma": 20.0}, "synthetic"),
        "twice": _write(store, "pair-sweep", twice, {"gamma": 15.0}, "doubled"),
        "few": _write(store, "pair-sweep", few, {"gamma": 5.0}, "few"),
    }
    index = build_report(store, root / "out")
    pairs = {k: store.read_table(r, "pairs").to_pandas() for k, r in recs.items()}
    summaries = {k: analysis_jobs.inference_summary(store, r) for k, r in recs.items()}
    return {
        "store": store,
        "index": index,
        "html": check_report(index),
        "recs": recs,
        "pairs": pairs,
        "inference": summaries,
    }


def _section(html: str, rec: JobRecord, gamma: float) -> str:
    """The HTML of one sweep's section (from its heading to the next)."""
    anchor = f'id="{rec.kind}-g{gamma:g}-{rec.key[:8]}"'
    start = html.index(anchor)
    end = html.find("<h2 ", start)
    return html[start : end if end > 0 else len(html)]


@pytest.mark.parametrize(("which", "gamma"), [("study", 10.0), ("ours10", 10.0), ("ours20", 20.0)])
def test_each_sweep_section_carries_its_decomposition_and_intervals(report, which, gamma):
    rec, pairs, inf = report["recs"][which], report["pairs"][which], report["inference"][which]
    part = _section(report["html"], rec, gamma)
    dec = dm.decomposition(pairs)
    paper, sel, paired = dec["paper_test"], dec["selection"], dec["paired"]
    assert "The paper&#x27;s test, as published" in part or "The paper's test, as published" in part
    assert f"feedback ran (n = {sel['n_ran']})" in part
    assert f"feedback never ran (n = {sel['n_never_ran']})" in part
    assert f"{sel['median_sync_never_ran']:.3f}" in part
    assert f"({paired['n_improving']}/{paired['n']})" in part
    assert f"{100 * paired['share_improving']:.1f} %" in part
    assert f"{paper['p']:.4f}" in part or f"{paper['p']:.2g}" in part
    # every interval of the stored inference, formatted
    for key, iv in inf["bootstrap"]["statistics"].items():
        assert fmt_interval(key, iv["low"], iv["high"]) in part, key
    mixed = inf["mixed_model"]
    assert f"μ = <b>{fmt('paired_mean_difference', mixed['fixed_effect'])}</b>" in part
    assert f"learner <b>{100 * mixed['share_learner']:.0f} %</b>" in part
    # the paired figure, right after Fig. 4 (beside Fig. 4B)
    fig4 = part.index(f"{rec.kind}-g{gamma:g}-{rec.key[:8]}-fig4.png")
    paired_png = part.index(f"{rec.kind}-g{gamma:g}-{rec.key[:8]}-paired.png")
    assert fig4 < paired_png < part.index("-fig5.png")
    assert (report["index"].parent / f"{rec.kind}-g{gamma:g}-{rec.key[:8]}-paired.png").is_file()


def test_paired_points_are_the_decompositions_paired_pairs(report):
    pairs = report["pairs"]["study"]
    points = figures_paired.paired_points(pairs)
    paired = dm.decomposition(pairs)["paired"]
    assert len(points) == paired["n"]
    assert float((points["learned"] > points["sync"]).mean()) == paired["share_improving"]
    assert set(points["morph_pair"]) == set(figures_paired.MORPH_PAIRS)
    row = points.iloc[0]
    src = pairs[(pairs.teacher == row.teacher) & (pairs.learner == row.learner)].iloc[0]
    assert row["morph_pair"] == f"{src.teacher_morphology}→{src.learner_morphology}"
    assert (row["sync"], row["learned"]) == (src.sync_stability, src.learn_stability)


def test_a_sweep_without_inference_shows_why_and_the_rest(report):
    html = report["html"]
    part = _section(html, report["recs"]["twice"], 15.0)
    reason = report["inference"]["twice"]["reason"]
    assert reason and "listed more than once" in reason
    assert "Inference not computed: " + esc(reason) in part
    assert "-fig4.png" in part  # the paper's figures are still drawn
    assert "Paired — sync against learned stability" in part  # the figure's place says why
    assert "listed more than once" in part[part.index("Paired — sync") :]
    few = _section(html, report["recs"]["few"], 5.0)
    assert "No intervals: too few robots to resample" in few
    assert "The paper" in few and "Crossed random effects" in few


def test_the_verdict_table_compares_the_study_and_ours(report):
    html = report["html"]
    table = html[html.index('id="verdict"') : html.index("distribution by distribution")]
    study, ours = report["inference"]["study"], report["inference"]["ours10"]
    rows = verdict.verdict_rows(study, [ours])
    assert [r["key"] for r in rows][:13] == list(study["bootstrap"]["statistics"])
    cells = re.findall(r"<tr>(.*?)</tr>", table)
    body = [c for c in cells if "<td" in c]
    assert len(body) == len(rows)
    for r, row_html in zip(rows, body, strict=True):
        o, s = r["ours"][0], r["study"]
        assert o["study_in_ours"] == verdict.within(s["estimate"], o["low"], o["high"])
        yes_no = re.findall(r'class="(yes|no)"', row_html)
        expect = [o["study_in_ours"], o["ours_in_study"]]
        assert yes_no == ["yes" if v else "no" for v in expect if v is not None], r["key"]
        if s["low"] is not None:
            assert fmt_interval(r["key"], s["low"], s["high"]) in row_html
    # the paper's printed values and their footnotes sit beside the numbers
    assert "43.5 % of pairs (§4)" in table and 'href="#note-a"' in table
    assert "0.176 (§4)" in table and 'href="#note-b"' in table
    assert 'id="note-a"' in html and 'id="note-b"' in html
    # a value outside the other's interval reads "no"
    moved = copy.deepcopy(ours)
    iv = moved["bootstrap"]["statistics"]["share_improving"]
    iv["low"], iv["high"] = 2.0, 3.0
    row = next(r for r in verdict.verdict_rows(study, [moved]) if r["key"] == "share_improving")
    assert row["ours"][0]["study_in_ours"] is False


def test_the_headline_says_what_each_sweep_supports(report):
    html = report["html"]
    lead = html[html.index('class="headline"') : html.index("<nav>")]
    study = report["inference"]["study"]
    assert esc(verdict.support_sentence("The study's data, Γ = 10 s⁻¹", study)) in lead
    assert "Ours (config synthetic, job " in lead and 'href="#verdict"' in lead

    def with_paired(low: float, high: float) -> str:
        inf = copy.deepcopy(study)
        iv = inf["bootstrap"]["statistics"]["paired_mean_difference"]
        iv["estimate"], iv["low"], iv["high"] = (low + high) / 2, low, high
        return verdict.support_sentence("X", inf)

    assert "less stable than the synchronised gaits" in with_paired(-0.2, -0.1)
    assert "more stable than the synchronised gaits" in with_paired(0.1, 0.2)
    assert "not distinguishable" in with_paired(-0.1, 0.1)
    assert "[−0.200, −0.100]" in with_paired(-0.2, -0.1)
    assert "no robot-level inference (why)" in verdict.support_sentence("X", {"reason": "why"})


def test_fig6b_gets_the_sweeps_bands(report):
    html = report["html"]
    assert (report["index"].parent / "gamma-fig6b.png").is_file()
    assert "shaded between neighbouring Γ" in html and "a whisker on a Γ" in html
    fig, ax = figure(1, 1)
    bands = [{"learn_success": (0.1, 0.3)}, None, {"learn_success": (0.2, 0.4)}]
    assert figures_gamma._band(ax, [5.0, 10.0, 15.0], bands, "learn_success", "g", 100)
    (shaded,) = ax.collections[:1]
    ys = np.concatenate([p.vertices[:, 1] for p in shaded.get_paths()])
    assert ys.min() == pytest.approx(10) and ys.max() == pytest.approx(40)
    # two lone Γ (their neighbour has no interval) become error bars
    assert any(c.__class__.__name__ == "LineCollection" for c in ax.collections)
    assert not figures_gamma._band(ax, [5.0, 10.0], [None, None], "learn_success", "g")
