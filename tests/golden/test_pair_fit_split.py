"""Issue 21's declared second stage reads the study's training split and nothing of its test split.

Two proofs: the files the fit opens (every ``Path.read_text`` and ``read_bytes`` recorded), and
a fit on a copy of the study's folder in which every value of a test-split learner is replaced
by noise: its candidates, losses and measures are those of the fit on the real folder.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from coroboree import api
from coroboree.config import load_config
from coroboree.store.store import Store
from coroboree.study.legacy import CALIBRATION_STEMS, load_robots, load_sweeps
from coroboree.study.pair_split import PAIR_FIT_STEMS, learner_split, load_pair_split

pytestmark = pytest.mark.golden

REPO = Path(__file__).resolve().parents[2]


def _scrambled_copy(legacy: Path, dest: Path, split: str, seed: int) -> Path:
    """A copy of the study's folder with every value of the ``split`` learners in the Γ = 10
    pair files replaced by a random number (−1 for about a fifth of them)."""
    shutil.copytree(legacy, dest)
    rng = np.random.default_rng(seed)
    sub = dest / "paper4_data"
    ids = [
        line.split(",")[0]
        for line in (sub / "singlet_adaptthresh4_indlist.txt").read_text().splitlines()
        if line.strip()
    ]
    assert len(ids) == 36
    robots, _ = load_robots(dest)
    by_file = {Path(r.source).name: r.robot_id for r in robots}
    order = [by_file[Path(i.strip()).name] for i in ids]
    for stem in PAIR_FIT_STEMS[1:]:
        path = sub / f"singlet_adaptthresh4_{stem}.txt"
        lines = [t for t in path.read_text().splitlines() if t.strip()]
        out = []
        for n, text in enumerate(lines):
            first = 0 if n < 36 else 18  # lines 36..71 hold the second morphology's learners
            values = text.split(",")
            for c in range(len(values)):
                if learner_split(order[first + c]) == split:
                    values[c] = "-1" if rng.random() < 0.2 else f"{rng.uniform(0, 5):.4f}"
            out.append(",".join(values))
        path.write_text("\n".join(out) + "\n")
    return dest


def test_the_training_split_is_the_even_learners_cells(legacy_dir):
    split = load_pair_split(legacy_dir, "train")
    t = split.table
    assert set(t["learner"]) == {f"{m}_{i:02d}" for m in ("quad", "hex") for i in range(0, 18, 2)}
    assert len(t) == 36 * 18 - 18 and not (t["teacher"] == t["learner"]).any()
    assert set(split.files) == {f"paper4_data/singlet_adaptthresh4_{s}.txt" for s in PAIR_FIT_STEMS}
    # the same cells as the full importer's Γ = 10 sweep
    robots, _ = load_robots(legacy_dir)
    (sweep,) = [s for s in load_sweeps(legacy_dir, robots) if s.gamma == 10.0]
    index = {r: i for i, r in enumerate(sweep.robot_ids)}
    for row in t.sample(50, random_state=0).itertuples():
        full = sweep.matrices["sync_stability"][index[row.teacher]][index[row.learner]]
        assert (pd.isna(row.sync_stability) and full is None) or row.sync_stability == full


def test_noise_in_the_test_split_leaves_the_training_split_unchanged(legacy_dir, tmp_path):
    train = load_pair_split(legacy_dir, "train").table
    noisy = _scrambled_copy(legacy_dir, tmp_path / "test-noise", "test", seed=1)
    pd.testing.assert_frame_equal(load_pair_split(noisy, "train").table, train)
    # the check can fail: noise in the training split changes it
    other = _scrambled_copy(legacy_dir, tmp_path / "train-noise", "train", seed=1)
    assert not load_pair_split(other, "train").table.equals(train)


def _tiny_fit(tmp_path: Path, legacy: Path, name: str):
    cfg_path = tmp_path / f"{name}.toml"
    cfg_path.write_text(
        f'extends = "{REPO / "configs" / "experimental" / "study-7ms-pairs.toml"}"\n'
        f'bodies_from = "{name}-fitted.toml"\n'
        f'[robots]\nlegacy_path = "{legacy}"\n'
        "[protocol]\nseconds = 10.0\n"
        '[runner]\nbackend = "sequential"\nworkers = 1\n'
        f'[pair_fit]\nstart = "{REPO / "configs" / "bodies" / "calibrated-7ms.toml"}"\n'
        'robots = "quad_00,quad_01,quad_02,hex_00,hex_01"\npopulation = 2\ngenerations = 1\n'
    )
    cfg = load_config(cfg_path, bodies_optional=True)
    store = Store(tmp_path / f"{name}-store")
    return api.run_pair_fit(cfg, store, cfg_path), cfg, store


def _status_shows_the_fit(cfg, store) -> None:
    """``coro status CONFIG`` shows the fit as a stage after the calibration's (status keys the
    import of the study's data by its files' digests, so it hashes every file: it runs after
    the reads of the fit are taken)."""
    rows = {r["stage"]: r for r in api.pipeline_status(cfg, store)}
    assert (rows["pair-fit"]["jobs"], rows["pair-fit"]["done"]) == (1, 1)
    assert list(rows).index("pair-fit") == list(rows).index("calibrate") + 1


def test_the_fit_reads_no_test_split_value(legacy_dir, tmp_path, files_read):
    (real, written), cfg, store = _tiny_fit(tmp_path, legacy_dir, "real")
    published = {p.name for p in files_read if p.parent.name == "paper4_data"}
    _status_shows_the_fit(cfg, store)
    allowed = {f"singlet_adaptthresh4_{s}.txt" for s in (*CALIBRATION_STEMS, *PAIR_FIT_STEMS)}
    assert (
        published <= allowed
        and {f"singlet_adaptthresh4_{s}.txt" for s in PAIR_FIT_STEMS} <= published
    )
    for forbidden in (
        "adaptthresh3",
        "adaptthresh5",
        "adaptthresh6",
        "learn_height",
        "feedback_target",
    ):
        assert not any(forbidden in name for name in published)

    noisy = _scrambled_copy(legacy_dir, tmp_path / "legacy-noise", "test", seed=2)
    (again, _), _, _ = _tiny_fit(tmp_path, noisy, "noisy")
    assert again.key != real.key  # other file digests: the fit ran again from nothing
    columns = ["generation", "index", "x", "overrides", "loss", "terms", "targets"]
    pd.testing.assert_frame_equal(again.candidates[columns], real.candidates[columns])
    assert len(real.candidates) == 3 and written.exists()
    assert "the test split was not read" in written.read_text()
