"""pyproject.toml names every package of the tree, so that a non-editable install has them all."""

from __future__ import annotations

import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def tree_packages() -> set[str]:
    """Every folder with an ``__init__.py`` under coroboree/ and cli/ (installed as coroboree.cli),
    and the shipped configs, as dotted package names."""
    found = {"coroboree.configs"}
    for prefix, root in (("coroboree", REPO / "coroboree"), ("coroboree.cli", REPO / "cli")):
        for init in root.rglob("__init__.py"):
            parts = init.parent.relative_to(root).parts
            found.add(".".join([prefix, *parts]))
    return found


def test_pyproject_lists_every_package_of_the_tree():
    listed = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    assert len(listed) == len(set(listed))
    assert set(listed) == tree_packages()
