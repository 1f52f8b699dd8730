"""``coroboree.api`` resolves its names on first use: every name it lists is found where it
says, every ``api.NAME`` the CLI and the scripts call is listed, and importing the package
imports no family (so a command pays only for the families it calls)."""

from __future__ import annotations

import importlib
import re
import subprocess
import sys
from pathlib import Path

import pytest

from coroboree import api

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", sorted(api._HOMES))
def test_every_listed_name_is_in_its_module(name):
    home = api._HOMES[name]
    module = importlib.import_module(home if "." in home else f"coroboree.api.{home}")
    assert getattr(api, name) is getattr(module, name)


def test_every_name_the_cli_and_scripts_call_is_listed():
    called = set()
    for folder in ("cli", "scripts", "examples"):
        for path in (REPO / folder).rglob("*.py"):
            called |= set(re.findall(r"\bapi\.([A-Za-z_]\w*)", path.read_text(encoding="utf-8")))
    called -= {"_HOMES"} | {p.stem for p in (REPO / "coroboree" / "api").glob("*.py")}
    assert called and called <= set(api._HOMES), sorted(called - set(api._HOMES))


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'run_everything'"):
        api.run_everything  # noqa: B018


def test_importing_the_package_imports_no_family():
    code = (
        "import sys, coroboree.api as a; "
        "print(sorted(m for m in sys.modules if m.startswith('coroboree.api.')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
