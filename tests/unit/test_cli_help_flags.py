"""A flag takes no value, and every command's help says so: no ``<bool>`` placeholder after a
flag (a reader would write ``--delete true``), while options that take a value keep theirs."""

from __future__ import annotations

import pytest
from coroboree.cli.main import app
from typer.testing import CliRunner

from tests.unit.test_cli_store_check import registered_callbacks

COMMANDS = sorted({name for name, _ in registered_callbacks()})


@pytest.mark.parametrize("where", ["", *COMMANDS])
def test_no_flag_shows_a_value_placeholder(where):
    result = CliRunner().invoke(app, [*where.split(), "--help"], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    assert "<bool>" not in result.output, result.output


def test_options_that_take_a_value_still_show_it():
    result = CliRunner().invoke(app, ["pairs", "--help"], env={"COLUMNS": "200"})
    assert "G,..." in result.output and "N" in result.output
    gc = CliRunner().invoke(app, ["gc", "--help"], env={"COLUMNS": "200"})
    line = next(x for x in gc.output.splitlines() if "--dry-run" in x)
    assert "--delete" in line and "<" not in line
