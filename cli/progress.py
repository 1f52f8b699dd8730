"""Progress on the terminal: tqdm bars for job batches and evolution runs, stage lines.

Bars are drawn only when stderr is a terminal (tqdm's ``disable=None``);
stage lines always go to stdout.
"""

from __future__ import annotations

from typing import Any

import typer


class TqdmProgress:
    """The CLI's :class:`coroboree.pipeline.jobs.Progress`."""

    def __init__(self, bars: bool = True) -> None:
        self.bars = bars
        self._jobs: dict[str, Any] = {}
        self._evals: dict[str, Any] = {}

    def _bar(self, **kw: Any) -> Any:
        from tqdm import tqdm

        return tqdm(dynamic_ncols=True, disable=None if self.bars else True, **kw)

    def begin(self, desc: str, total: int, done: int) -> None:
        self._jobs[desc] = self._bar(total=total, initial=done, desc=desc, unit="job")

    def advance(self, desc: str, failed: int) -> None:
        bar = self._jobs.get(desc)
        if bar is not None:
            if failed:
                bar.set_postfix_str(f"{failed} failed")
            bar.update(1)

    def end(self, desc: str) -> None:
        bar = self._jobs.pop(desc, None)
        if bar is not None:
            bar.close()
        for bar in self._evals.values():
            bar.close()
        self._evals.clear()

    def evaluations(self, label: str, done: int, total: int, best: tuple[float, ...]) -> None:
        bar = self._evals.get(label)
        if bar is None:
            bar = self._evals[label] = self._bar(total=total, desc=label, unit="eval")
        bar.total = total
        bar.n = done
        bar.set_postfix_str("best " + " ".join(f"{b:.3g}" for b in best), refresh=False)
        bar.refresh()

    def note(self, line: str) -> None:
        typer.echo(line)
