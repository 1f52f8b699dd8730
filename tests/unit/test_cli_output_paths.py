"""Every output path of every command is checked before any work: a folder that does not
exist, a file where a folder should be, or a folder where a file should be is one error line
naming the option and the path, exit 1, and nothing is stored."""

from __future__ import annotations

import inspect
import typing
from pathlib import Path
from typing import Annotated

import pytest
from coroboree.cli.main import app
from typer.testing import CliRunner

from tests.unit.test_cli_store_check import registered_callbacks

# (command, parameter) → the arguments that reach the command, the option (None: the
# positional argument comes last) and whether it names a file or a folder.
OUTPUTS: dict[tuple[str, str], tuple[list[str], str | None, str]] = {
    ("sim", "plot"): (["sim", "quad_01", "--seconds", "1"], "--plot", "file"),
    ("sim", "video"): (["sim", "quad_01", "--seconds", "1"], "--video", "file"),
    ("learn", "plot"): (["learn", "quad_01", "hex_03"], "--plot", "file"),
    ("listen", "plot"): (["listen", "x.wav"], "--plot", "file"),
    ("sonify", "out"): (["sonify", "quad_01"], "--out", "file"),
    ("calibrate", "write"): (["calibrate", "study"], "--write", "file"),
    ("fit-pairs", "write"): (["fit-pairs", "study-7ms-pairs"], "--write", "file"),
    ("run", "out"): (["run", "quick"], "--out", "folder"),
    ("report", "out"): (["report"], "--out", "folder"),
    ("init", "folder"): (["init"], None, "folder"),
}
#: Path parameters a command reads, not writes.
INPUTS = {
    "config",
    "wav",
    "teacher_wav",
    "seed_wav",
    "teachers_wav",
    "store",
    "path",
}  # path: import-legacy's data folder


def path_parameters() -> set[tuple[str, str]]:
    """(command, parameter) of every parameter typed Path (or Path | None) of every command."""
    found = set()
    for where, callback in registered_callbacks():
        for p in inspect.signature(callback).parameters.values():
            if typing.get_origin(p.annotation) is not Annotated:
                continue
            base = typing.get_args(p.annotation)[0]
            if base is Path or Path in typing.get_args(base):
                found.add((where, p.name))
    return found


def test_the_table_covers_every_output_parameter():
    writes = {(w, n) for w, n in path_parameters() if n not in INPUTS}
    assert writes == set(OUTPUTS)


def bad_paths(tmp_path: Path, kind: str) -> list[tuple[Path, str]]:
    """Paths a command cannot write, with a word of the error each gives."""
    afile = tmp_path / "afile"
    afile.write_text("kept\n")
    if kind == "file":
        return [
            (tmp_path / "missing" / "x.out", "does not exist"),
            (afile / "x.out", "is a file"),
            (tmp_path, "is a folder"),
        ]
    return [(afile, "is a file, not a folder"), (afile / "below", "is a file, not a folder")]


@pytest.mark.parametrize("where", sorted(OUTPUTS))
def test_a_bad_output_path_is_one_line_before_any_work(tmp_path, where):
    args, option, kind = OUTPUTS[where]
    store = tmp_path / "store"
    for path, words in bad_paths(tmp_path, kind):
        given = [option, str(path)] if option else [str(path)]
        r = CliRunner().invoke(app, [*args, *given, "--store", str(store)])
        assert r.exit_code == 1, (where, path, r.output)
        lines = r.output.strip().splitlines()
        assert len(lines) == 1, (where, r.output)
        assert lines[0].startswith(f"coro: error: {option or 'FOLDER'} {path}: "), lines[0]
        assert words in lines[0], lines[0]
        assert not store.exists(), "the check comes before any work"
    assert (tmp_path / "afile").read_text() == "kept\n"
