"""The docs cannot go stale: the command reference matches the app, links and nav resolve."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DOCS = REPO / "docs"


def _generator():
    """scripts/cli_reference.py as a module (scripts/ is not a package)."""
    spec = importlib.util.spec_from_file_location(
        "cli_reference", REPO / "scripts" / "cli_reference.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_command_reference_is_current():
    gen = _generator()
    page = DOCS / "commands.md"
    assert page.exists(), f"docs/commands.md is missing: run {gen.REGENERATE}"
    assert page.read_text(encoding="utf-8") == gen.render(), (
        f"docs/commands.md differs from the coro commands: run {gen.REGENERATE}"
    )


def test_reference_lists_every_command_and_option():
    gen = _generator()
    root = gen.app_command()
    text = gen.render(root)
    for name, cmd in root.commands.items():
        assert f"## `coro {name}`" in text
        for param in cmd.params:
            if param.param_type_name == "option" and not param.hidden:
                assert f"`{param.opts[0]}" in text, (name, param.opts)


def test_generator_walks_sub_apps():
    typer = pytest.importorskip("typer")
    gen = _generator()
    app = typer.Typer(name="demo")
    sub = typer.Typer(help="Timers.", invoke_without_command=True)

    @sub.callback()
    def bench(seconds: float = typer.Option(60.0, "--seconds", help="Episode length, s.")):
        """Measure speed."""

    @sub.command("pairs")
    def pairs(n: int = typer.Option(12, "--pairs", help="How many <pairs> to time.")):
        """Time pair jobs; project the sweep."""

    @app.command("run")
    def run(config: str = typer.Argument(..., help="A config.")):
        """Run it all."""

    app.add_typer(sub, name="bench")
    text = gen.render(typer.main.get_command(app))
    assert "## `coro bench`" in text and "### `coro bench pairs`" in text
    assert "[`coro bench pairs`](#coro-bench-pairs)" in text
    assert "- `--seconds FLOAT` — Episode length, s. (default: `60.0`)" in text
    assert "How many &lt;pairs&gt; to time." in text  # no HTML leaks into the page
    assert "coro run [OPTIONS] CONFIG" in text and "- `CONFIG` — A config. (required)" in text


def _readme_links() -> list[str]:
    text = (REPO / "README.md").read_text(encoding="utf-8")
    return re.findall(r"\]\(([^)#]+\.md)(?:#[^)]*)?\)", text)


def test_readme_is_short_and_its_doc_links_exist():
    lines = (REPO / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 200
    links = _readme_links()
    assert links, "the README links into docs/"
    missing = [link for link in links if not (REPO / link).exists()]
    assert not missing, missing


def test_readme_keeps_the_set_up_and_test_commands():
    text = (REPO / "README.md").read_text(encoding="utf-8")
    assert (
        "python3 -m venv .venv && .venv/bin/pip install -q -e . && "
        ".venv/bin/coro run configs/quick.toml"
    ) in text
    assert (
        "python3 -m venv .venv && .venv/bin/pip install -q -e '.[test]' && .venv/bin/pytest -n 2"
    ) in text


def test_nav_lists_every_page():
    nav = (REPO / "mkdocs.yml").read_text(encoding="utf-8")
    listed = set(re.findall(r":\s*([\w./-]+\.md)\s*$", nav, flags=re.M))
    pages = {p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md")}
    assert pages == listed, (sorted(pages - listed), sorted(listed - pages))
