"""The held-out agreement of a sweep with the study's (``method.agreement``)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from coroboree.method.statistics.agreement import agreement, agreement_lines, side_measures

ROBOTS = [f"quad_{i:02d}" for i in range(6)] + [f"hex_{i:02d}" for i in range(6)]


def sweep(seed: int, dragger: str | None = None) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for t in ROBOTS:
        for lr in ROBOTS:
            if t == lr:
                continue
            ran = rng.uniform() < 0.7
            sync = rng.uniform(0.2, 0.9)
            rows.append(
                {
                    "teacher": t,
                    "learner": lr,
                    "gamma": 10.0,
                    "mean_input": 0.2 if t == dragger else rng.uniform(2, 9),
                    "sync_stability": sync,
                    "learn_stability": sync - 0.05 + rng.normal(0, 0.05) if ran else np.nan,
                    "mean_feedback": rng.uniform(1, 5) if ran else 0.0,
                    "d_sync_free": rng.uniform(0, 1),
                    "d_sync_target": rng.uniform(0, 1),
                    "d_learn_free": rng.uniform(0, 1) if ran else np.nan,
                    "d_learn_target": rng.uniform(0, 1) if ran else np.nan,
                }
            )
    return pd.DataFrame(rows)


def test_a_sweep_agrees_perfectly_with_itself():
    s = sweep(1, dragger="hex_05")
    a = agreement(s, s)
    assert a["ours"] == a["study"] and a["ours"]["draggers"] == ["hex_05"]
    for key in ("sync_stability", "learn_stability", "d_learn_free", "teacher_learned_stability"):
        rho, n = a[f"spearman_{key}"]
        assert rho == pytest.approx(1.0) and n > 0
    assert a["spearman_teacher_learned_stability"][1] == 11  # the dragger is out on both sides


def test_the_study_walkers_a_sweep_lacks_are_named():
    # a robot that drags in our free runs teaches and learns in none of our pairs
    s = sweep(3, dragger="hex_05")
    ours = s[(s["teacher"] != "hex_02") & (s["learner"] != "hex_02")]
    a = agreement(ours, s)
    assert a["study_walkers_missing"] == ["hex_02"]
    assert any(
        line.startswith("study walkers not in our sweep") and line.endswith("hex_02")
        for line in agreement_lines(a)
    )
    full = agreement(s, s)
    assert full["study_walkers_missing"] == []
    assert not any(line.startswith("study walkers") for line in agreement_lines(full))


def test_side_measures_follow_their_definitions():
    s = sweep(2)
    m = side_measures(s)
    ran = s[s["learn_stability"].notna()]
    assert m["paired_learned_minus_sync"] == pytest.approx(
        (ran["learn_stability"] - ran["sync_stability"]).mean()
    )
    never = s[s["learn_stability"].isna()]
    assert m["median_sync_stability_no_feedback"] == pytest.approx(never["sync_stability"].median())
    assert m["n_robots"] == 12


def test_unrelated_sweeps_do_not_correlate_and_the_table_shows_it():
    a = agreement(sweep(3), sweep(4))
    rho, n = a["spearman_sync_stability"]
    assert abs(rho) < 0.2 and n == 132
    text = "\n".join(agreement_lines(a))
    assert "Spearman per pair: sync stability" in text and "(n = 132)" in text


def test_cli_against_study(tmp_path):
    from coroboree.cli.main import app
    from typer.testing import CliRunner

    from coroboree.store import schemas
    from coroboree.store.store import JobSpec, Store
    from tests.unit.test_report import ROBOTS as FOUR
    from tests.unit.test_report import _rows, write_sweep

    store = Store(tmp_path / "store")
    (tmp_path / "store").mkdir()
    r = CliRunner().invoke(app, ["analyze", "--against-study", "--store", str(store.root)])
    assert r.exit_code == 1 and "the study's published sweeps are not in the store" in r.output
    published = _rows(10.0, FOUR, 1)
    table = schemas.table_from_rows(published, schemas.PAIRS)
    store.write_job(JobSpec("legacy-pairs", {"gamma": 10.0}), {"pairs": table})
    write_sweep(store, _rows(10.0, FOUR, 2))
    r = CliRunner().invoke(app, ["analyze", "--against-study", "--store", str(store.root)])
    assert r.exit_code == 0, r.output
    assert "against the study, Γ = 10 s⁻¹" in r.output and "Spearman per pair" in r.output
    line = next(ln for ln in r.output.splitlines() if ln.strip().startswith("sync success"))
    ours_df, study_df = pd.DataFrame(_rows(10.0, FOUR, 2)), pd.DataFrame(published)
    expect = [f"{100 * side_measures(d)['sync_success']:.1f}" for d in (ours_df, study_df)]
    assert line.split()[2:] == [expect[0], "%", expect[1], "%"]
    r = CliRunner().invoke(
        app, ["analyze", "--against-study", "--json", "--store", str(store.root)]
    )
    (found,) = __import__("json").loads(r.output)
    assert found["gamma"] == 10.0 and found["study"]["n_robots"] == len(FOUR)
    r = CliRunner().invoke(
        app, ["analyze", "--against-study", "--split", "test", "--store", str(store.root)]
    )
    assert r.exit_code == 1 and "is not one of the study's robots" in r.output


def test_cli_against_study_on_one_split(tmp_path):
    """``--split``: both sides filtered to the same learners (even or odd index)."""
    import json

    from coroboree.cli.main import app
    from typer.testing import CliRunner

    from coroboree.store import schemas
    from coroboree.store.store import JobSpec, Store
    from tests.unit.test_report import _rows, write_sweep

    robots = {"quad_00": "quad", "quad_01": "quad", "hex_00": "hex", "hex_01": "hex"}
    store = Store(tmp_path / "store")
    published = _rows(10.0, robots, 1)
    table = schemas.table_from_rows(published, schemas.PAIRS)
    store.write_job(JobSpec("legacy-pairs", {"gamma": 10.0}), {"pairs": table})
    write_sweep(store, _rows(10.0, robots, 2))
    ours_df, study_df = pd.DataFrame(_rows(10.0, robots, 2)), pd.DataFrame(published)
    for split, learners in (("train", {"quad_00", "hex_00"}), ("test", {"quad_01", "hex_01"})):
        args = ["analyze", "--against-study", "--json", "--split", split]
        r = CliRunner().invoke(app, [*args, "--store", str(store.root)])
        assert r.exit_code == 0, r.output
        (found,) = json.loads(r.output)
        for side, df in (("ours", ours_df), ("study", study_df)):
            expect = side_measures(df[df["learner"].isin(learners)])
            assert found[side]["sync_success"] == pytest.approx(expect["sync_success"])
            assert found[side]["median_stability_sync"] == pytest.approx(
                expect["median_stability_sync"]
            )
    r = CliRunner().invoke(
        app, ["analyze", "--against-study", "--split", "odd", "--store", str(store.root)]
    )
    assert r.exit_code == 1 and "--split must be all, train or test" in r.output
