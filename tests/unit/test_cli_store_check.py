"""The one store check of the CLI wrapper, every numeric option through the one parser, help
shown as written: each over every registered command, so a new command cannot miss them."""

from __future__ import annotations

import inspect
import re
import typing
from pathlib import Path
from typing import Annotated

import pytest
import typer
from coroboree.cli.main import app
from typer.testing import CliRunner

# Arguments that get each command past its own argument parsing to where it opens its store
# (no command does work before that), and how it uses the store (cli/app.py STORE_USES).
COMMANDS: dict[str, tuple[list[str], str]] = {
    "import-legacy": (["import-legacy"], "writes"),
    "analyze": (["analyze"], "reads"),
    "sim": (["sim", "quad_01", "--seconds", "1"], "writes"),
    "bench": (["bench", "--seconds", "1"], "writes"),
    "bench physics": (["bench", "physics", "--seconds", "1"], "writes"),
    "bench bodies": (["bench", "bodies", "--seconds", "1"], "writes"),
    "bench pairs": (["bench", "pairs"], "writes"),
    "bench evolve": (["bench", "evolve"], "writes"),
    "bench generation": (["bench", "generation"], "writes"),
    "bench gaits": (["bench", "gaits"], "writes"),
    "record-free": (["record-free", "quick"], "writes"),
    "pairs": (["pairs", "quick"], "writes"),
    "learn": (["learn", "quad_01", "hex_03"], "writes"),
    "chain": (["chain", "chain"], "writes"),
    "society": (["society", "society"], "writes"),
    "listen": (["listen", "x.wav"], "writes"),
    "sonify": (["sonify", "quad_01", "--out", "x.wav"], "writes"),
    "evolve": (["evolve", "quick"], "writes"),
    "select": (["select", "quick"], "writes"),
    "filter-evolve": (["filter-evolve", "quick"], "writes"),
    "calibrate": (["calibrate", "study"], "writes"),
    "fit-pairs": (["fit-pairs", "study-7ms-pairs"], "writes"),
    "run": (["run", "quick"], "writes"),
    "status": (["status"], "reads"),
    "status CONFIG": (["status", "quick"], "reports"),
    "dag": (["dag", "quick"], "reports"),
    "report": (["report"], "reads"),
    "why": (["why", "abc"], "reads"),
    "sql": (["sql", "SELECT 1"], "reads"),
    "gc": (["gc"], "reads"),
}
NO_STORE = {"init": "writes config files into a folder; it never opens a store"}


def command_names() -> set[str]:
    """Every command and sub-command the app registers, as 'name' or 'group name'."""
    return {path for path, _ in all_commands() if path}


def invoke(*args: str, env: dict[str, str] | None = None):
    return CliRunner().invoke(app, list(args), env=env)


def test_the_table_covers_every_command():
    covered = {n.split(" CONFIG")[0] for n in COMMANDS} | set(NO_STORE)
    assert covered == command_names()


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_a_store_that_is_a_file_is_one_error_line(tmp_path, name):
    afile = tmp_path / "afile"
    afile.write_text("not a store\n")
    args, _ = COMMANDS[name]
    for store in (afile, afile / "below"):
        r = invoke(*args, "--store", str(store))
        assert r.exit_code == 1, (name, r.output)
        lines = r.output.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("coro: error: the store "), r.output
        assert "a file, not a folder" in lines[0]
    assert afile.read_text() == "not a store\n"


@pytest.mark.parametrize("name", sorted(n for n, (_, use) in COMMANDS.items() if use != "writes"))
def test_a_missing_store_is_named_and_not_created(tmp_path, name):
    args, use = COMMANDS[name]
    missing = tmp_path / "nope"
    r = invoke(*args, "--store", str(missing))
    if use == "reads":  # nothing to report on: an error, exit 1
        assert r.exit_code == 1, r.output
        assert r.output.strip() == (
            f"coro: error: the store {missing} does not exist: nothing has run there "
            "(give --store DIR or set $CORO_STORE)"
        )
    else:  # a plan against the store: shown, with the word that nothing is done
        assert r.exit_code == 0, r.output
        assert f"in store {missing} (does not exist yet: nothing is done)" in r.output
    assert not missing.exists()


@pytest.mark.parametrize("args", [["status"], ["analyze"], ["gc"], ["sql", "SELECT 1 AS one"]])
def test_commands_that_report_on_a_store_name_it(tmp_path, args):
    store = tmp_path / "st"
    store.mkdir()
    r = invoke(*args, "--store", str(store))
    assert str(store) in r.output, r.output


# --- numbers -------------------------------------------------------------------------------


def all_commands():
    """(path, click command) for the app and every command and sub-command under it."""
    out = []

    def walk(prefix, cmd):
        out.append((prefix, cmd))
        for name, sub in getattr(cmd, "commands", {}).items():
            walk(f"{prefix} {name}".strip(), sub)

    walk("", typer.main.get_command(app))
    return out


def registered_callbacks():
    """(name, callback) of every command and group callback registered on the Typer apps."""
    out = []

    def walk(prefix, tapp):
        if tapp.registered_callback is not None and prefix:
            out.append((prefix, tapp.registered_callback.callback))
        for info in tapp.registered_commands:
            out.append((f"{prefix} {info.name}".strip(), info.callback))
        for group in tapp.registered_groups:
            walk(f"{prefix} {group.name}".strip(), group.typer_instance)

    walk("", app)
    return out


def test_every_numeric_option_goes_through_the_one_parser():
    from coroboree.cli.app import _number_type

    parsed, raw = [], []
    for where, callback in registered_callbacks():
        for p in inspect.signature(callback).parameters.values():
            if typing.get_origin(p.annotation) is not Annotated:
                continue
            base, *meta = typing.get_args(p.annotation)
            parser = next((getattr(m, "parser", None) for m in meta if hasattr(m, "parser")), None)
            if getattr(parser, "rule", None) is not None:
                parsed.append((where, p.name))
            elif _number_type(base) is not None:
                raw.append((where, p.name))
    assert raw == []  # Click's own int/float parsing would word the same mistake differently
    names = {n for _, n in parsed}
    assert {"gamma", "seconds", "drive", "seed", "workers", "pairs", "chains"} <= names
    assert ("pairs", "gamma") in parsed  # the comma-separated list, item by item


# --- help as written ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["learn", "--help"], ["[bodies]", "[protocol]"]),
        (["sim", "--help"], ["[bodies]", "[protocol]"]),
        (["sonify", "--help"], ["[bodies]", "[protocol]"]),
        (["bench", "physics", "--help"], ["[quad.|hex.]field=value"]),
    ],
)
def test_help_texts_keep_their_brackets(args, words):
    r = invoke(*args, env={"COLUMNS": "400"})
    assert r.exit_code == 0
    text = re.sub(r"\s+", " ", r.output)
    for word in words:
        assert word in text, text


def test_no_help_text_loses_a_bracketed_word():
    """Every "[word]" written in a command's or an option's help is printed by --help."""
    checked = 0
    for where, cmd in all_commands():
        texts = [cmd.help or ""] + [getattr(p, "help", None) or "" for p in cmd.params]
        written = [re.sub(r"\\\[", "[", t) for t in texts]
        brackets = [w for t in written for w in re.findall(r"\[[a-z][^\]\s]*\]", t)]
        if not brackets:
            continue
        shown = re.sub(r"\s+", " ", invoke(*where.split(), "--help", env={"COLUMNS": "400"}).output)
        for word in brackets:
            assert word in shown, (where, word)
            checked += 1
    assert checked >= 4


# --- the study's data from anywhere ------------------------------------------------------------


def test_the_data_root_follows_coro_shared(tmp_path, monkeypatch):
    from coroboree.config import ExperimentConfig

    monkeypatch.setenv("CORO_SHARED", str(tmp_path / "data"))
    assert ExperimentConfig().robots.legacy_folder() == tmp_path / "data" / "legacy"


def test_config_paths_are_read_from_the_config_files_folder(tmp_path, monkeypatch):
    from coroboree.config import load_config

    (tmp_path / "base").mkdir()
    (tmp_path / "base" / "base.toml").write_text('[robots]\nlegacy_path = "../data/legacy"\n')
    (tmp_path / "exp").mkdir()
    (tmp_path / "exp" / "exp.toml").write_text('extends = "../base/base.toml"\nstore = "st"\n')
    monkeypatch.chdir(tmp_path / "exp")
    cfg = load_config(tmp_path / "exp" / "exp.toml")
    monkeypatch.chdir("/")
    assert load_config(tmp_path / "exp" / "exp.toml") == cfg  # the same from anywhere
    assert Path(cfg.robots.legacy_path) == (tmp_path / "data" / "legacy").resolve()
    assert Path(cfg.store) == (tmp_path / "exp" / "st").resolve()


def test_the_shipped_configs_name_no_folder_of_their_own():
    from coroboree.config import load_config, packaged_configs

    for name in ("quick", "study", "paper", "chain", "society"):
        cfg = load_config(packaged_configs()[name])
        assert cfg.robots.legacy_path == ""  # the data root's legacy/


def test_no_robots_names_the_folder_it_tried(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = invoke("sim", "quad_01", "--store", "st", env={"CORO_SHARED": str(tmp_path / "nowhere")})
    assert r.exit_code == 1
    line = r.output.strip()
    assert line.startswith("coro: error: unknown robot 'quad_01' in the store st: ")
    assert f"{tmp_path / 'nowhere' / 'legacy'} does not exist" in line and "$CORO_SHARED" in line


@pytest.mark.golden
def test_the_study_robots_are_found_from_another_folder_after_init(tmp_path, monkeypatch):
    from tests.conftest import shared_dir

    if not (shared_dir() / "legacy" / "paper4_data").is_dir():
        pytest.skip("the study's data are not here")
    r = invoke("init", str(tmp_path / "cfgs"))
    assert r.exit_code == 0 and "(found)" in r.output, r.output
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    args = ["--config", str(tmp_path / "cfgs" / "study.toml"), "--seconds", "1"]
    r = invoke("sim", "quad_01", *args, "--store", "st")
    assert r.exit_code == 0, r.output
    assert r.output.startswith("quad_01 (quad), 1.0")
    r = invoke("sim", "quad_1", *args, "--store", "st")
    assert r.output.strip().endswith("(did you mean 'quad_01'?)")
    r = invoke("sim", "quad_99", *args, "--store", "st")  # a number no robot has: the range
    assert r.output.strip().endswith("(the store's quad robots are quad_00 … quad_17)")
