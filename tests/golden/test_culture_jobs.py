"""Chains and societies on the study's robots: kill -9 and resume, broken links, pure rounds."""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from coroboree import api
from coroboree.config import RunnerConfig, load_config
from coroboree.method import culture
from coroboree.pipeline.culture import jobs as culture_jobs
from coroboree.pipeline.social import pairs as pair_jobs
from coroboree.pipeline.social.pairs import recorded_spec
from coroboree.store import schemas
from coroboree.store.store import Store
from tests.conftest import REPO, coro, done_count, done_tables, wait_for_done

pytestmark = pytest.mark.golden

ROBOTS = "quad_01,quad_05,quad_09,hex_03,hex_06,hex_10,hex_14"
CONFIG = """
name = "tiny-culture"
[robots]
source = "legacy"
legacy_path = "{legacy}"
[protocol]
seconds = 20.0
gammas = [10.0]
[chain]
chains = 6
length = 3
seed = 2
[society]
size = 0
rounds = 3
topology = "random"
degree = 2
[runner]
backend = "loky"
workers = 2
"""


@pytest.fixture(scope="module")
def config(legacy_dir, tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("culture") / "tiny.toml"
    path.write_text(CONFIG.format(legacy=legacy_dir))
    return path


def test_a_chain_resumes_after_kill_9_with_identical_links(config, tmp_path):
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    args = ["chain", str(config), "--robots", ROBOTS]
    r = coro(*args, "--store", str(whole))
    assert r.returncode == 0, r.stderr[-2000:]
    assert done_count(whole, "chain") == 6
    proc = subprocess.Popen(
        [sys.executable, "-m", "coroboree.cli", *args, "--store", str(killed)],
        cwd=REPO,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    wait_for_done(killed, "pair", 4, proc)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert (
        done_count(killed, "pair") > 0 and done_count(killed, "chain") < 6
    )  # killed in the middle
    r = coro(*args, "--store", str(killed))
    assert r.returncode == 0, r.stderr[-2000:]
    for kind in ("pair", "chain"):
        assert done_tables(killed, kind) == done_tables(whole, kind), (
            kind
        )  # nothing lost or doubled


def test_a_link_without_a_learned_gait_ends_its_chain(config, tmp_path, monkeypatch):
    """The feedback stage of every learner hex_10 is made not to run: its links are broken,
    recorded as such, and its chains have no later links."""
    real = pair_jobs.simulate_pair

    def no_feedback_for_hex_10(spec, store):
        row, traces = real(spec, store)
        if spec.params["learner_id"] == "hex_10":
            traces.pop("learned_gait", None)
        return row, traces

    monkeypatch.setattr(pair_jobs, "simulate_pair", no_feedback_for_hex_10)
    cfg = load_config(config)
    cfg = dataclasses.replace(cfg, runner=RunnerConfig(backend="sequential", workers=1))
    store = Store(tmp_path / "store")
    res = api.run_chains(cfg, store, chains=12, length=3, source=ROBOTS)
    broken = 0
    for plan, key in zip(res.chains, res.keys, strict=True):
        links = store.read_table(store.record("chain", key), "links").to_pandas()
        status = links["status"].tolist()
        assert status[:-1] == ["learned"] * (len(status) - 1)  # only the last can be broken
        assert len(status) == 3 or status[-1] == "broken"  # a chain ends early only there
        assert links["learner"].tolist() == list(plan.learners[: len(status)])
        if "hex_10" in plan.learners:
            k = plan.learners.index("hex_10") + 1
            assert len(status) <= k  # never a link after hex_10's
            if len(status) == k:
                assert status[-1] == "broken" and links["d_origin"].isna().iloc[-1]
                broken += 1
        first = links.iloc[0]
        if first["status"] == "learned":  # link 1's teacher is the origin itself
            assert first["d_origin"] == pytest.approx(first["d_teacher"], rel=1e-12)
    assert broken > 0 and res.broken >= broken


def test_a_society_round_is_a_function_of_the_previous_round_and_the_seed(config, tmp_path):
    cfg = load_config(config)
    cfg = dataclasses.replace(cfg, runner=RunnerConfig(backend="loky", workers=2))
    store = Store(tmp_path / "store")
    res = api.run_society(cfg, store, source=ROBOTS)
    assert len(res.rounds) == 4 and len(res.members) == 7
    graph = culture.neighbours(7, "random", 2, cfg.society.seed)
    for r in range(1, 4):
        rec = store.record(schemas.SOCIETY_ROUND.name, res.rounds[r])
        prev = store.record(schemas.SOCIETY_ROUND.name, res.rounds[r - 1])
        assert rec.ingredients["inputs"]["previous"] == prev.key
        # recomputed from its inputs alone, the round gives the same tables
        again = culture_jobs.compute_round(recorded_spec(rec), store)
        for name, table in again.items():
            assert table.equals(store.read_table(rec, name)), (r, name)
        state = store.read_table(rec, "state").to_pandas()
        teachers = culture.choose_teachers(graph, cfg.society.seed, r)
        assert state["learned_from"].tolist() == [res.members[t] for t in teachers]
        before = culture_jobs.read_state(store, prev)
        for i, row in state.iterrows():
            if not row["success"]:
                assert row["gait_key"] == before[i].gait_key
            else:
                t = teachers[i]
                assert row["origin"] == before[t].origin and row["hops"] == before[t].hops + 1
    # a second run is all done: the same rounds, nothing recomputed
    again = api.run_society(cfg, store, source=ROBOTS)
    assert again.rounds == res.rounds and all(r.ran == 0 for r in again.reports)
