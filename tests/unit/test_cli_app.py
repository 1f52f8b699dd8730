"""The app's registration: every command listed once, in the order ``coro --help`` keeps."""

from __future__ import annotations

import typer
from coroboree.cli.app import LISTING
from coroboree.cli.main import app


def test_the_listing_names_every_command_once_in_help_order():
    group = typer.main.get_command(app)
    assert len(LISTING) == len(set(LISTING))
    assert list(group.commands) == LISTING
    assert list(group.list_commands(None)) == LISTING


def test_bench_is_a_sub_app_with_its_benchmarks():
    bench = typer.main.get_command(app).commands["bench"]
    assert list(bench.commands) == ["physics", "bodies", "pairs", "evolve", "generation", "gaits"]
    assert bench.commands["bodies"].hidden


def test_the_listing_follows_the_pipeline():
    order = [LISTING.index(c) for c in ("init", "run", "evolve", "record-free", "pairs")]
    assert order == sorted(order) and order[0] == 0
    assert LISTING.index("pairs") < LISTING.index("analyze") < LISTING.index("report")
