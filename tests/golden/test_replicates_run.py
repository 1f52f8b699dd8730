"""``[protocol] replicates``: a sweep run twice shares its free runs, its replicate 0 is the
unreplicated sweep (same keys, nothing new to run), its replicate 1 has pairs of its own; the
analysis and the report give the replicates' seed spread and test–retest table."""

from __future__ import annotations

import json
from pathlib import Path

from coroboree import api
from coroboree.config import load_config
from coroboree.pipeline.social.sweeps import store_sweeps
from coroboree.store import schemas
from coroboree.store.store import Store
from tests.conftest import REPO

ROBOTS = ["quad_01", "quad_05", "hex_03"]


def subset(folder: Path, legacy: Path, replicates: int) -> Path:
    """configs/study.toml on three of its robots, 10 s stages, Γ = 10, ``replicates`` times."""
    path = folder / f"replicates{replicates}.toml"
    path.write_text(
        f"extends = {json.dumps(str(REPO / 'configs' / 'study.toml'))}\n"
        'name = "replicated"\n'
        f"[robots]\nids = {json.dumps(ROBOTS)}\nlegacy_path = {json.dumps(str(legacy))}\n"
        f"[protocol]\nseconds = 10.0\ngammas = [10.0]\nreplicates = {replicates}\n"
        '[runner]\nbackend = "loky"\nworkers = 2\n',
        encoding="utf-8",
    )
    return path


def test_two_replicates_share_free_runs_and_the_first_is_the_unreplicated_sweep(
    legacy_dir, tmp_path
):
    store = Store(tmp_path / "store")
    cfg = load_config(subset(tmp_path, legacy_dir, 2))
    api.import_legacy(legacy_dir, store)
    result = api.run_pairs(cfg, store)
    assert result.ok
    assert [s.replicate for s in result.sweeps] == [0, 1]
    assert len({s.sweep_key for s in result.sweeps}) == 2
    assert len(list(store.iter_records(schemas.RECORD_FREE.name))) == len(ROBOTS)
    n = len(result.free.stepping) * (len(result.free.stepping) - 1)
    pair_keys = [rec.key for rec in store.iter_records(schemas.PAIR.name)]
    assert len(pair_keys) == 2 * n  # each replicate its own pairs
    once = api.run_pairs(load_config(subset(tmp_path, legacy_dir, 1)), store)
    assert once.sweeps[0].sweep_key == result.sweeps[0].sweep_key
    assert once.sweeps[0].report.ran == 0  # replicate 0 is the sweep run once

    found, _ = store_sweeps(store)
    ours = [s for s in found if not s.legacy]
    assert sorted(s.replicate for s in ours) == [0, 1]
    assert ours[0].bodies["timestep"] == {"quad": 0.0075, "hex": 0.0075}
    stats = [r for r in api.analyze(store) if r.kind == schemas.PAIR_SWEEP.name]
    first = next(r for r in stats if r.replicate == 0)
    assert first.replicates is not None and first.replicates["replicates"] == 2
    assert first.replicates["keys"] == [s.sweep_key for s in result.sweeps]
    assert next(r for r in stats if r.replicate == 1).replicates is None
    index = api.build_report(store, tmp_path / "report")
    html = Path(index).read_text(encoding="utf-8")
    assert 'id="replicates"' in html and "2 replicates" in html
