"""Where the study's data live: the data root holding ``legacy/`` (its genotypes and pair
tables) and ``reference/`` (the authors' golden numbers).

The root is ``$CORO_SHARED`` when set, else the ``shared`` folder beside the project's
checkout (``<checkout>/../shared``, where an editable install from a clone finds it). Configs
that do not name ``robots.legacy_path`` read ``<root>/legacy``, so a command finds the data
from any working directory.
"""

from __future__ import annotations

import os
from pathlib import Path

DATA_ENV = "CORO_SHARED"

# The project's checkout when the package runs from one (an editable install): the folder
# holding pyproject.toml above coroboree/.
_CHECKOUT = Path(__file__).resolve().parents[2]


def data_root() -> Path:
    """The study's data root: ``$CORO_SHARED``, else ``<checkout>/../shared``."""
    env = os.environ.get(DATA_ENV)
    if env:
        return Path(env).expanduser()
    return _CHECKOUT.parent / "shared"


def legacy_folder() -> Path:
    """The study's published data folder under the data root."""
    return data_root() / "legacy"


def missing_data_hint(folder: Path) -> str:
    """One clause saying where the study's data were looked for and how to point at them."""
    return (
        f"the study's data folder {folder} does not exist: set ${DATA_ENV} to the folder "
        "holding legacy/, give robots.legacy_path in the config, or run 'coro import-legacy PATH'"
    )
