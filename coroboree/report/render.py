"""Drawing the report's figures: a failed or empty figure becomes a note, not a crash."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import matplotlib.pyplot as plt

from coroboree.report import figures
from coroboree.report.template import figure_html, skipped_html


class Renderer:
    """Draws figures into ``out_dir``; a figure that fails becomes a note, not a crash."""

    def __init__(self, out_dir: Path) -> None:
        self.out_dir = out_dir
        self.failures: list[str] = []

    def __call__(self, name: str, title: str, caption: str, draw: Callable[[Path], None]) -> str:
        """Draw ``draw(path)`` into ``name``.png; the figure's HTML, or a note why it is missing."""
        path = self.out_dir / f"{name}.png"
        try:
            draw(path)
        except figures.Skipped as exc:
            plt.close("all")
            path.unlink(missing_ok=True)
            return skipped_html(title, str(exc))
        except Exception as exc:  # robust by design: one bad figure must not stop the report
            plt.close("all")
            path.unlink(missing_ok=True)
            self.failures.append(f"{name}: {type(exc).__name__}: {exc}")
            return skipped_html(title, f"drawing failed ({type(exc).__name__}: {exc})")
        return figure_html(path.name, title, caption)
