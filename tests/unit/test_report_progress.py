"""`coro report` says what it does: it gathers, then names each sweep and each figure it draws;
and Fig. 6B's legends sit outside its axes."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest
from coroboree.cli.main import app
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.transforms import Bbox
from typer.testing import CliRunner

from coroboree.api import build_report
from coroboree.report import style
from coroboree.report.figures import gamma as figures_gamma
from coroboree.store.store import Store
from tests.unit.test_report import ROBOTS, _rows, write_sweep

FIGURE_LINE = re.compile(r"^  .+ \((?P<png>[^()]+\.png)\)$")


class Recorder:
    """A progress (the pipeline's protocol) that keeps every call."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, tuple[Any, ...]]] = []

    def begin(self, desc: str, total: int, done: int) -> None:
        self.calls.append(("begin", (desc, total, done)))

    def advance(self, desc: str, failed: int) -> None:
        self.calls.append(("advance", (desc, failed)))

    def end(self, desc: str) -> None:
        self.calls.append(("end", (desc,)))

    def evaluations(self, label: str, done: int, total: int, best: tuple[float, ...]) -> None:
        self.calls.append(("evaluations", (label, done, total, best)))

    def note(self, line: str) -> None:
        self.calls.append(("note", (line,)))

    @property
    def lines(self) -> list[str]:
        return [args[0] for name, args in self.calls if name == "note"]


@pytest.fixture(scope="module")
def two_gamma_store(tmp_path_factory) -> Store:
    store = Store(tmp_path_factory.mktemp("progress") / "store")
    write_sweep(store, _rows(10.0, ROBOTS, 1), trace_pair=("q1", "h2"))
    write_sweep(store, _rows(20.0, ROBOTS, 2))
    return store


@pytest.fixture(scope="module")
def reported(two_gamma_store, tmp_path_factory) -> tuple[Recorder, Path]:
    progress = Recorder()
    index = build_report(two_gamma_store, tmp_path_factory.mktemp("out"), progress)
    return progress, index


def test_progress_names_every_figure_it_draws(reported):
    progress, index = reported
    lines = progress.lines
    named = [m["png"] for line in lines if (m := FIGURE_LINE.match(line))]
    written = sorted(p.name for p in index.parent.glob("*.png"))
    assert written, "the report drew nothing"
    assert set(written) <= set(named), "a figure was drawn without a line naming it"
    assert len(named) == len(set(named)), "a figure was announced twice"
    assert "gamma-fig6b.png" in named
    drawn = re.search(r"(\d+) figure\(s\) drawn, (\d+) not drawn", lines[-1])
    assert lines[-1].startswith("report: writing ") and str(index) in lines[-1]
    assert drawn and int(drawn[1]) == len(written)
    assert int(drawn[1]) + int(drawn[2]) == len(named)


def test_progress_names_each_sweep_before_its_figures(two_gamma_store, reported):
    progress, _ = reported
    lines = progress.lines
    assert lines[0].startswith("report: gathering"), "gathering is said first"
    first_figure = next(i for i, line in enumerate(lines) if FIGURE_LINE.match(line))
    assert any("gathering" in line for line in lines[:first_figure])
    sweeps = sorted(
        (r for r in two_gamma_store.iter_records("pair-sweep")), key=lambda r: r.params["gamma"]
    )
    heads = [i for i, line in enumerate(lines) if re.match(r"report: sweep \d+/2: ", line)]
    assert len(heads) == len(sweeps) == 2
    for n, (head, rec) in enumerate(zip(heads, sweeps, strict=True), 1):
        anchor = f"{rec.kind}-g{rec.params['gamma']:g}-{rec.key[:8]}"
        assert lines[head].startswith(f"report: sweep {n}/2: ")
        assert rec.key[:8] in lines[head] and f"Γ = {rec.params['gamma']:g}" in lines[head]
        following = lines[head + 1 : heads[n] if n < len(heads) else len(lines)]
        pngs = [m["png"] for line in following if (m := FIGURE_LINE.match(line))]
        for fig in ("fig2", "fig4", "fig5", "fig2-unsorted"):
            assert f"{anchor}-{fig}.png" in pngs, (lines[head], fig)
        assert all(p.startswith(anchor) for p in pngs), "another part's figure under this sweep"
    assert not any("chains and societies" in line for line in lines), "a part with no figure"


def test_gathering_bars_are_closed(reported):
    progress, _ = reported
    begun = [args[0] for name, args in progress.calls if name == "begin"]
    ended = [args[0] for name, args in progress.calls if name == "end"]
    assert sorted(begun) == sorted(ended)


def test_cli_report_prints_its_progress(two_gamma_store, tmp_path):
    out = tmp_path / "out"
    result = CliRunner().invoke(
        app, ["report", "--store", str(two_gamma_store.root), "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    assert "report: gathering" in result.output
    assert re.search(r"^report: sweep 1/2: .*Γ = 10", result.output, re.M)
    assert re.search(r"^  Fig\. 6B .*\(gamma-fig6b\.png\)$", result.output, re.M)
    last = f"report: {out / 'index.html'} (from store {two_gamma_store.root})"
    assert result.output.rstrip().endswith(last)


# --- Fig. 6B: legends outside the axes ------------------------------------------------------


def _stats(success: float, ran: float, stability: float) -> dict[str, float]:
    return {
        "learn_success": success,
        "learn_success_ran": ran,
        "median_stability_learned": stability,
    }


def _series(kinds: int) -> dict[str, list[tuple[float, dict[str, float]]]]:
    """``kinds`` kinds of sweep over three Γ, with curves that fill their axes."""
    return {
        f"kind {k} of sweep, a long label": [
            (g, _stats(0.2 + 0.1 * k + 0.02 * g, 0.5 + 0.01 * g, 0.6 + 0.01 * k * g))
            for g in (5.0, 10.0, 20.0)
        ]
        for k in range(kinds)
    }


@pytest.mark.parametrize("kinds", [1, 3])
def test_gamma_legends_are_outside_the_axes(kinds, tmp_path, monkeypatch):
    saved: list[Any] = []

    def keep(fig, path) -> None:
        style.save(fig, path)  # laid out and written as the report does
        saved.append(fig)

    monkeypatch.setattr(figures_gamma, "save", keep)
    png = tmp_path / "fig6b.png"
    figures_gamma.plot_gamma(_series(kinds), png)
    assert png.is_file() and len(saved) == 1
    fig = saved[0]
    renderer = FigureCanvasAgg(fig).get_renderer()  # pyplot's canvas went with close()
    to_fig = fig.transFigure.inverted()
    whole = Bbox.from_extents(0, 0, 1, 1)
    for ax in fig.axes:
        legend = ax.get_legend()
        assert legend is not None and len(legend.get_texts()) == (
            2 * kinds if ax is fig.axes[0] else kinds
        )
        box = legend.get_window_extent(renderer).transformed(to_fig)
        axes_box = ax.get_window_extent(renderer).transformed(to_fig)
        xaxis_box = ax.xaxis.get_tightbbox(renderer).transformed(to_fig)
        assert not box.overlaps(axes_box), "the legend lies over the curves"
        assert not box.overlaps(xaxis_box), "the legend lies over the Γ axis"
        assert whole.contains(box.x0, box.y0) and whole.contains(box.x1, box.y1), "clipped"
