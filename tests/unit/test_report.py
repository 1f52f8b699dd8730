"""`coro report` on a small synthetic store: links resolve, PNGs are real pictures, numbers are right."""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pandas as pd
import pytest

from coroboree.api import build_report
from coroboree.method.statistics import analysis
from coroboree.pipeline.social.pairs import pair_trace_table
from coroboree.report import figures
from coroboree.report.labels import fmt_stat
from coroboree.store import schemas
from coroboree.store.store import JobSpec, Store

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
ROBOTS = {"q1": "quad", "q2": "quad", "h1": "hex", "h2": "hex"}


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.srcs: list[str] = []
        self.hrefs: list[str] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(a["id"])
        if tag == "img" and a.get("src"):
            self.srcs.append(a["src"])
        if tag == "a" and a.get("href"):
            self.hrefs.append(a["href"])


def check_report(index: Path) -> str:
    """Every link resolves, every PNG is a valid non-blank picture; returns the page."""
    html = index.read_text(encoding="utf-8")
    links = _Links()
    links.feed(html)
    assert links.srcs, "the report shows no figure"
    for ref in links.srcs + links.hrefs:
        if ref.startswith("#"):
            assert ref[1:] in links.ids, f"dangling anchor {ref}"
        else:
            assert "://" not in ref and not ref.startswith("/"), f"not a relative link: {ref}"
            assert (index.parent / ref).is_file(), f"missing file {ref}"
    for png in sorted(index.parent.glob("*.png")):
        assert png.read_bytes()[:8] == PNG_SIGNATURE, png.name
        pixels = mpimg.imread(png)
        assert pixels.ndim == 3 and pixels.shape[0] > 100 and pixels.shape[1] > 100
        assert float(pixels[..., :3].std()) > 0.02, f"{png.name} looks blank"
    assert "drawing failed" not in html
    return html


def _rows(gamma: float, robots: dict[str, str], seed: int, feedback: bool = True) -> list[dict]:
    rng = np.random.default_rng(seed)
    period = {r: 0.3 + 0.1 * i for i, r in enumerate(robots)}
    rows = []
    for t in robots:
        for learner in robots:
            if t == learner:
                continue
            learned = feedback and not (t == "h1" and learner == "q2")  # one pair: no delays
            row = {
                "teacher": t,
                "learner": learner,
                "teacher_morphology": robots[t],
                "learner_morphology": robots[learner],
                "gamma": gamma,
                "status": "learned" if learned else "no_delays",
                "mean_input": 12.0 + rng.random(),
                "free_period": period[learner],
                "sync_period": period[t] * rng.choice([1.0, 2.0]),
                "free_stability": 0.95 + 0.04 * rng.random(),
                "sync_stability": rng.random(),
                "d_sync_free": 10 ** rng.uniform(-3.5, 0),
                "d_sync_target": 10 ** rng.uniform(-2.5, 0),
                "free_speed": 0.3 + 0.1 * rng.random(),
                "free_turning": 0.01 * rng.standard_normal(),
            }
            if learned:
                row.update(
                    {
                        "mean_feedback": 5.0 * rng.random(),
                        "learn_period": period[learner] * rng.choice([0.5, 1.0]),
                        "learn_stability": rng.random(),
                        "d_learn_free": 10 ** rng.uniform(-3, 0),
                        "d_learn_target": 10 ** rng.uniform(-2, 0),
                        "learn_speed": 0.2 + 0.2 * rng.random(),
                        "learn_turning": 0.02 * rng.standard_normal(),
                    }
                )
            rows.append(row)
    rows[1]["d_sync_target"] = None  # a null among the measures
    rows[2]["d_sync_free"] = 0.0  # an exact zero on a log axis
    return rows


def _traces(n: int = 4000) -> dict[str, np.ndarray]:
    t = np.arange(n) * 0.015
    rng = np.random.default_rng(3)
    wave = lambda p: 10 + 8 * np.sin(2 * np.pi * t / p) + rng.standard_normal(n)  # noqa: E731
    return {
        "z_teacher": wave(0.3),
        "x_free": wave(0.4),
        "x_sync": wave(0.3),
        "x_learned": wave(0.35),
        "z_learned": wave(0.33),
        "weights": rng.random((n, 4)),
        "threshold": np.linspace(1.0, 0.9, n),
        "speed_free": 0.3 + 0.02 * rng.standard_normal(n),
        "speed_learned": 0.25 + 0.02 * rng.standard_normal(n),
        "turning_free": 0.05 * rng.standard_normal(n),
        "turning_learned": 0.05 * rng.standard_normal(n),
    }


def write_sweep(store: Store, rows: list[dict], trace_pair: tuple[str, str] | None = None) -> None:
    """A pair-sweep job as `coro pairs` writes it: one pair job per row, the sweep gathering them."""
    keys = []
    for row in rows:
        spec = JobSpec(
            "pair",
            {"teacher_id": row["teacher"], "learner_id": row["learner"], "gamma": row["gamma"]},
        )
        store.write_job(spec, {"pair": schemas.table_from_rows([row], schemas.PAIRS)})
        keys.append(spec.key)
        if trace_pair == (row["teacher"], row["learner"]):
            trace = JobSpec("pair-trace", {"pair": spec.key}, inputs={"pair": spec.key})
            store.write_job(trace, {"trace": pair_trace_table(_traces())})
    sweep = JobSpec(
        "pair-sweep",
        {"gamma": rows[0]["gamma"]},
        inputs={f"pair{i:05d}": k for i, k in enumerate(keys)},
    )
    store.write_job(sweep, {"pairs": schemas.table_from_rows(rows, schemas.PAIRS)})


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory) -> tuple[Store, dict[float, list[dict]], Path]:
    root = tmp_path_factory.mktemp("report")
    store = Store(root / "store")
    rows = {10.0: _rows(10.0, ROBOTS, 1), 20.0: _rows(20.0, ROBOTS, 2)}
    write_sweep(store, rows[10.0], trace_pair=("q1", "h2"))
    write_sweep(store, rows[20.0])
    index = build_report(store, root / "out")
    return store, rows, index


def test_report_links_and_pictures(synthetic):
    _, _, index = synthetic
    assert index.name == "index.html" and index.is_file()
    html = check_report(index)
    names = {p.name for p in index.parent.glob("*.png")}
    for fig in ("fig2", "fig2-unsorted", "fig4", "fig5"):
        assert sum(n.endswith(f"-{fig}.png") for n in names) == 2, fig  # both Γ
    assert sum(n.endswith("-fig6a.png") for n in names) == 1  # only the traced sweep
    assert sum(n.endswith("-fig3.png") for n in names) == 1
    assert "gamma-fig6b.png" in names  # two Γ of one kind
    assert "q1 → h2" in html
    assert "free runs at several drives" in html  # Fig. 3A's missing drive curve is said, not faked


def test_statistics_table_shows_the_computed_numbers(synthetic):
    _, rows, index = synthetic
    html = index.read_text(encoding="utf-8")
    for gamma, rs in rows.items():
        s = analysis.sweep_statistics(
            pd.DataFrame(schemas.table_from_rows(rs, schemas.PAIRS).to_pandas())
        )
        assert s["n_pairs"] == 12 and s["feedback_ran"] == 11
        for key in analysis.STAT_KEYS:
            if s[key] is not None:
                assert fmt_stat(key, s) in html, (gamma, key, fmt_stat(key, s))
        assert f"{100 * s['sync_success']:.1f} % ({s['sync_success_count']}/12)" in html
        assert f"({s['learn_success_count']}/11)" in html
    # these robots are not the study's: what the paper prints is not beside them
    assert "43.5 % of pairs (§4)" not in html and "other robots" in html
    assert "432/992" in html  # the denominator note
    assert "within-teacher 0.176" in html  # and the within-label note


def test_robot_order_and_matrix_orientation():
    rows = _rows(10.0, ROBOTS, 1)
    df = schemas.table_from_rows(rows, schemas.PAIRS).to_pandas()
    order = figures.robot_order(df)
    assert [figures.morphologies(df)[r] for r in order] == ["quad", "quad", "hex", "hex"]
    mean_sync = df.groupby("learner")["d_sync_free"].mean()
    for group in (order[:2], order[2:]):
        assert list(mean_sync[group]) == sorted(mean_sync[group])
    assert figures.robot_order(df, grouped=False) == list(ROBOTS)
    m = figures.pair_matrix(df, "d_learn_free", order)
    assert np.isnan(np.diag(m)).all()
    i, j = order.index("h1"), order.index("q2")
    assert np.isnan(m[i, j])  # the pair without delays: blank
    r = df[(df.teacher == "q1") & (df.learner == "h2")].iloc[0]
    assert m[order.index("q1"), order.index("h2")] == r["d_learn_free"]  # rows = teachers


def test_period_ratio_uses_the_teachers_own_free_period():
    df = schemas.table_from_rows(_rows(10.0, ROBOTS, 1), schemas.PAIRS).to_pandas()
    ratios = figures.period_ratios(df)
    own = df.groupby("learner")["free_period"].first()
    expect = (df["sync_period"] / df["teacher"].map(own)).to_numpy()
    np.testing.assert_allclose(np.sort(ratios["sync"]), np.sort(expect))
    assert len(ratios["learned"]) == 11


def test_report_survives_thin_and_broken_sweeps(tmp_path):
    store = Store(tmp_path / "store")
    three = {"q1": "quad", "h1": "hex", "h2": "hex"}
    write_sweep(store, _rows(10.0, three, 5))  # 3 robots
    write_sweep(store, _rows(15.0, ROBOTS, 6, feedback=False))  # no feedback ran anywhere
    bare = [
        {
            k: r[k]
            for k in (
                "teacher",
                "learner",
                "teacher_morphology",
                "learner_morphology",
                "gamma",
                "status",
            )
        }
        for r in _rows(5.0, ROBOTS, 7)
    ]
    write_sweep(store, bare)  # every measure null
    html = check_report(build_report(store, tmp_path / "out"))
    assert "not drawn" in html
    assert "the feedback stage never ran" in html or "never ran" in html
    assert html.count("<h2") >= 5  # statistics, Γ, three sweeps


def test_empty_store_gives_a_page_that_says_so(tmp_path):
    index = build_report(Store(tmp_path / "empty"), tmp_path / "out")
    html = index.read_text(encoding="utf-8")
    assert "No pair sweeps in the store" in html
    assert not re.search(r"<img ", html)
