"""Drawing the report's figures: a failed or empty figure becomes a note, not a crash."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Protocol

import matplotlib.pyplot as plt

from coroboree.report import figures
from coroboree.report.template import figure_html, skipped_html


class Notes(Protocol):
    """Where the report says what it is doing, one line at a time (the pipeline's
    ``Progress`` is one; the report needs only its ``note``)."""

    def note(self, line: str) -> None:
        """A line about what the report is doing now."""


class Quiet:
    """:class:`Notes` that say nothing."""

    def note(self, line: str) -> None:
        pass


QUIET = Quiet()


class Renderer:
    """Draws figures into ``out_dir``; a figure that fails becomes a note, not a crash.

    Before each figure it tells ``progress`` which one it draws; ``drawn`` and ``skipped``
    count the figures written and those left out (failed or with nothing to show)."""

    def __init__(self, out_dir: Path, progress: Notes = QUIET) -> None:
        self.out_dir = out_dir
        self.progress = progress
        self.failures: list[str] = []
        self.drawn = 0
        self.skipped = 0
        self._section = ""

    def section(self, line: str) -> None:
        """Name the part of the report the next figures belong to; said before its first
        figure (a part that draws none is not mentioned)."""
        self._section = line

    def say(self, line: str) -> None:
        """Tell ``progress`` what the report does now."""
        self.progress.note(f"report: {line}")

    def __call__(self, name: str, title: str, caption: str, draw: Callable[[Path], None]) -> str:
        """Draw ``draw(path)`` into ``name``.png; the figure's HTML, or a note why it is missing."""
        path = self.out_dir / f"{name}.png"
        if self._section:
            self.say(self._section)
            self._section = ""
        self.progress.note(f"  {title} ({path.name})")
        try:
            draw(path)
        except figures.Skipped as exc:
            plt.close("all")
            path.unlink(missing_ok=True)
            self.skipped += 1
            return skipped_html(title, str(exc))
        except Exception as exc:  # robust by design: one bad figure must not stop the report
            plt.close("all")
            path.unlink(missing_ok=True)
            self.failures.append(f"{name}: {type(exc).__name__}: {exc}")
            self.skipped += 1
            return skipped_html(title, f"drawing failed ({type(exc).__name__}: {exc})")
        self.drawn += 1
        return figure_html(path.name, title, caption)
