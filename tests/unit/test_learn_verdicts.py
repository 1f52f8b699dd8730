"""``coro learn``'s verdict lines: the study's sync and learned success by the analysis rule."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from coroboree.cli.commands.robot import verdict_lines

from coroboree.method.statistics.analysis import success


def _row(rng: np.random.Generator) -> dict[str, float]:
    row = {}
    for stage in ("sync", "learn"):
        free, target = rng.uniform(0, 1, 2)
        if rng.uniform() < 0.15:  # the feedback stage did not run
            free = target = math.nan
        row[f"d_{stage}_free"], row[f"d_{stage}_target"] = float(free), float(target)
    return row


def test_the_verdicts_agree_with_the_analysis_rule():
    rng = np.random.default_rng(7)
    seen = set()
    for _ in range(300):
        row = _row(rng)
        lines = verdict_lines(row)
        assert [line.split()[0] for line in lines] == ["sync", "learned"]
        for stage, line in zip(("sync", "learn"), lines, strict=True):
            ok, _, ran = success(pd.DataFrame([row]), stage)
            said = line.split("success", 1)[1].split()[0]
            assert said == ("yes" if ok else "no"), (row, line)
            if ran:
                free, target = row[f"d_{stage}_free"], row[f"d_{stage}_target"]
                assert f"{free:.4f} {'>' if ok else '≤'} " in line and f"{target:.4f}" in line
            else:
                assert "did not run" in line
            seen.add((stage, bool(ok), bool(ran)))
    assert len(seen) == 6  # each stage: success, no success, did not run


def test_a_close_free_gait_is_no_learned_success():
    """quad_01 → hex_03 on the calibrated bodies: d(x_L, x_F) 0.0116 < d(x_L, z_T) 0.394."""
    row = {"d_sync_free": 0.0016, "d_sync_target": 0.4362}
    row |= {"d_learn_free": 0.0116, "d_learn_target": 0.3943}
    lines = verdict_lines(row)
    assert lines[1].split()[:3] == ["learned", "success", "no"]
    assert "d(x_L, x_F) 0.0116 ≤ d(x_L, z_T) 0.3943" in lines[1]
