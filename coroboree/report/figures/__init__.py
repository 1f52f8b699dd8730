"""The sweep report's figures (paper Figs. 2–6), each drawn from one pair table.

Every function takes a pair table (``schemas.PAIRS`` columns, as a DataFrame;
absent columns read as missing), writes one PNG and returns nothing. When the
table holds nothing to draw it raises :class:`Skipped` with the reason, which
the report prints in the figure's place. Panels without data show a note.

One module per figure; this one gathers their names:

- ``figures_table``: :class:`Skipped` and :func:`column` (the pair table as floats);
- ``figures_matrix``: Fig. 2, the teacher × learner matrices;
- ``figures_periods``: Fig. 4, period ratios and stability;
- ``figures_transmission``: Fig. 5, cultural transmission;
- ``figures_traced``: Figs. 3 and 6A, one traced pair;
- ``figures_gamma``: Fig. 6B, the Γ sweep (with the sweeps' interval bands);
- ``figures_paired``: the paired figure, sync against learned stability on the same pairs.
"""

from __future__ import annotations

from coroboree.report.figures.gamma import plot_gamma
from coroboree.report.figures.matrix import morphologies, pair_matrix, plot_matrices, robot_order
from coroboree.report.figures.periods import (
    PERIOD_RATIO_RANGE,
    period_ratios,
    plot_period_ratios,
    plot_periods_and_stability,
    plot_stability,
    stability_groups,
    teacher_free_periods,
)
from coroboree.report.figures.table import Skipped, column
from coroboree.report.figures.traced import plot_autocorr_example, plot_switching
from coroboree.report.figures.transmission import SCATTER_FLOOR, plot_transmission

__all__ = [
    "PERIOD_RATIO_RANGE",
    "SCATTER_FLOOR",
    "Skipped",
    "column",
    "morphologies",
    "pair_matrix",
    "period_ratios",
    "plot_autocorr_example",
    "plot_gamma",
    "plot_matrices",
    "plot_period_ratios",
    "plot_periods_and_stability",
    "plot_stability",
    "plot_switching",
    "plot_transmission",
    "robot_order",
    "stability_groups",
    "teacher_free_periods",
]
