"""The ``coro`` entry point: every family's commands registered on the app (``cli/app.py``).

Importing a module of ``cli/commands/`` registers its commands; :data:`LISTING` is the order
``coro --help`` lists them in.
"""

import sys

from coroboree.cli.app import LISTING, app
from coroboree.cli.commands import (  # noqa: F401  (imported to register their commands)
    bench,
    calibrate,
    culture,
    evolution,
    pairs,
    pipeline,
    robot,
    sound,
    store,
    study,
)

# Pipeline order: set up and run the whole graph, then its stages in the order they run, then
# one robot or pair, culture and sound, the bodies, and the store.
LISTING[:] = [
    "init",
    "run",
    "status",
    "dag",
    "evolve",
    "select",
    "filter-evolve",
    "import-legacy",
    "record-free",
    "pairs",
    "analyze",
    "report",
    "sim",
    "learn",
    "chain",
    "society",
    "listen",
    "sonify",
    "calibrate",
    "fit-pairs",
    "bench",
    "why",
    "sql",
    "gc",
]

__all__ = ["app", "main"]


def main() -> None:
    """Entry point of the ``coro`` script."""
    try:
        app(prog_name="coro")
    except SystemExit as exc:
        sys.exit(exc.code)
