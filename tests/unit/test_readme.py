"""The README cannot drift: every command line its code blocks show runs (on cheap settings),
its Commands list names real commands and options, its Configs list states the configs' values.

About 35 s on one core (measured 35 s, 57 s with the machine's other core busy), most of it the
main job on a tiny config that extends configs/quick.toml.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import pytest
import typer
from coroboree.cli.main import app

from coroboree.config import load_config
from coroboree.config.loading import packaged_configs
from tests.conftest import TINY_EVOLUTION

REPO = Path(__file__).resolve().parents[2]
README = REPO / "README.md"

# The set-up and test steps of the README: the environment this test already runs in, so they
# are not run again. The test below asserts that these are exactly the README's non-coro steps.
SKIPPED = {
    "python3 -m venv .venv": "makes the virtual environment this test runs in",
    ".venv/bin/pip install -q -e .": "installs the package (editable) that this test imports",
    ".venv/bin/pip install -q -e '.[test]'": "installs pytest and the test extras running this",
    ".venv/bin/pytest -n 2": "the test suite, of which this test is part",
}

# Cheap settings per config the README runs: a config that `extends` the named file and shrinks
# only the cost (one evolution run of a small population over few generations, short episodes,
# one Γ, one process). The settings are those of tests/slow/test_end_to_end.py's tiny config,
# which keep at least two robots that step.
CHEAP = {
    "quick": TINY_EVOLUTION
    + """
[protocol]
seconds = 10.0
gammas = [10.0]

[runner]
backend = "sequential"
workers = 1
""",
}

BUILT_IN = set(packaged_configs())  # configs a command may name instead of giving a path

GRAPHVIZ = (
    "needs Graphviz's `dot`, which pip cannot install: `apt-get install graphviz`, "
    "`brew install graphviz` or `conda install -c conda-forge graphviz`"
)

SHELL_BLOCKS = {"", "sh", "bash", "shell", "console"}  # fenced blocks holding command lines


def code_blocks(text: str) -> list[list[str]]:
    """The command blocks of a Markdown text: fenced (``` with no language or a shell one) and
    indented (4 spaces, after a blank line), each as its lines without the indent."""
    blocks: list[list[str]] = []
    fence: list[str] | None = None
    fence_is_shell = False
    indented: list[str] | None = None
    previous_blank = True
    for line in text.splitlines():
        if fence is not None:
            if line.strip().startswith("```"):
                if fence_is_shell:
                    blocks.append(fence)
                fence = None
            else:
                fence.append(line)
            continue
        if line.strip().startswith("```"):
            fence, fence_is_shell = [], line.strip()[3:].strip() in SHELL_BLOCKS
            continue
        if line.startswith("    ") and (previous_blank or indented is not None):
            if indented is None:
                indented = []
                blocks.append(indented)
            indented.append(line[4:])
        elif line.strip() or indented is None:
            indented = None
        previous_blank = not line.strip()
    return blocks


def command_steps(path: Path) -> list[str]:
    """Every step of every command line in a Markdown file's code blocks: lines split at
    ``&&``, comments dropped."""
    steps = []
    for block in code_blocks(path.read_text(encoding="utf-8")):
        for line in block:
            line = re.sub(r"(^|\s)#.*$", "", line).strip()
            steps += [step.strip() for step in line.split(" && ") if step.strip()]
    return steps


def is_coro(step: str) -> bool:
    return shlex.split(step)[0] in ("coro", ".venv/bin/coro")


README_STEPS = command_steps(README)
CORO_STEPS = [s for s in README_STEPS if is_coro(s)]
DOT_STEPS = sorted(  # the same line on two pages runs once
    {
        s
        for page in ("getting-started.md", "usage.md")
        for s in command_steps(REPO / "docs" / page)
        if is_coro(s) and "| dot" in s
    }
)


def test_every_readme_step_is_run_or_skipped_for_a_stated_reason():
    other = [s for s in README_STEPS if not is_coro(s)]
    assert sorted(set(other)) == sorted(SKIPPED), (
        "a README step is neither a coro command nor a known set-up step: run it here, or add "
        f"it to SKIPPED with its reason: {sorted(set(other) ^ set(SKIPPED))}"
    )
    assert CORO_STEPS, "the README shows the main job"


def test_the_skipped_steps_are_the_environment_this_test_runs_in():
    import coroboree

    assert sys.prefix != sys.base_prefix, "the tests run in a virtual environment"
    assert Path(coroboree.__file__).resolve().is_relative_to(REPO), "an editable install"
    assert importlib.util.find_spec("xdist") is not None, "`pytest -n 2` needs pytest-xdist"


def cheap_config(name: str, folder: Path) -> Path:
    """A config in ``folder`` extending configs/NAME.toml with :data:`CHEAP` settings."""
    assert name in CHEAP, f"the README runs configs/{name}.toml: give this test cheap settings"
    path = folder / f"cheap-{name}.toml"
    base = json.dumps(str(REPO / "configs" / f"{name}.toml"))  # a JSON string is a TOML string
    path.write_text(f"extends = {base}\n{CHEAP[name]}", encoding="utf-8")
    return path


def coro_argv(step: str, folder: Path) -> list[str]:
    """The step's coro command as an argv: the venv's console script, each config (a
    configs/NAME.toml path or a built-in config's name) swapped for its cheap config, a store in
    ``folder``."""
    coro = Path(sys.executable).with_name("coro")
    assert coro.is_file(), f"the console script {coro} is installed"
    argv = [str(coro)]
    for arg in shlex.split(step)[1:]:
        named = re.fullmatch(r"(?:configs/)?([\w.-]+?)(?:\.toml)?", arg)
        if named and (arg.startswith("configs/") or named[1] in BUILT_IN):
            arg = str(cheap_config(named[1], folder))
        argv.append(arg)
    if "--store" not in argv:
        argv += ["--store", str(folder / "store")]
    return argv


def run_step(step: str, folder: Path) -> subprocess.CompletedProcess:
    """Run one step in ``folder`` with no study data (an empty $CORO_SHARED); a pipe after the
    coro command runs in the shell on its output, when its program is installed."""
    command, _, pipe = step.partition(" | ")
    env = {k: v for k, v in os.environ.items() if k != "CORO_STORE"}
    env["CORO_SHARED"] = str(folder / "no-study-data")
    r = subprocess.run(
        coro_argv(command, folder), cwd=folder, env=env, capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0, (step, r.stderr[-3000:])
    if pipe:
        program = shlex.split(pipe)[0]
        if program == "dot":  # what goes into Graphviz is a DOT graph (// lines are comments)
            graph = "\n".join(ln for ln in r.stdout.splitlines() if not ln.startswith("//"))
            assert re.match(r"\s*(strict\s+)?digraph\b", graph), graph[:500]
            assert graph.rstrip().endswith("}"), graph[-500:]
        if shutil.which(program) is None:
            pytest.skip(f"`{step}` ran up to the pipe; the rest {GRAPHVIZ}")
        r = subprocess.run(
            pipe, shell=True, cwd=folder, input=r.stdout, capture_output=True, text=True
        )
        assert r.returncode == 0, (step, r.stderr[-3000:])
    return r


@pytest.mark.parametrize("step", CORO_STEPS)
def test_readme_command_runs(step, tmp_path, monkeypatch):
    r = run_step(step, tmp_path)
    if shlex.split(step)[1] == "run":  # "it ends by printing the report's path"
        report = tmp_path / r.stdout.strip().splitlines()[-1].split()[-1]
        assert report.is_file() and report.name == "index.html", r.stdout[-2000:]
        for fig in ("fig2", "fig3", "fig4", "fig5", "fig6a"):  # "Figs. 2–6 for its sweeps"
            assert list(report.parent.glob(f"pair-sweep-*-{fig}.png")), fig
        monkeypatch.setenv("CORO_SHARED", str(tmp_path / "no-study-data"))
        assert_run_is_the_graph(tmp_path)


def assert_run_is_the_graph(folder: Path) -> None:
    """After ``coro run`` on a fresh store, ``coro status`` of its config shows every job of
    the run done, and the store holds exactly the jobs it lists."""
    from coroboree import api
    from coroboree.config import load_config
    from coroboree.pipeline.stages import config_stages
    from coroboree.store import schemas
    from coroboree.store.store import Store

    cfg, store = load_config(folder / "cheap-quick.toml"), Store(folder / "store")
    rows = [row for row in api.pipeline_status(cfg, store) if not row["branch"]]
    assert all(row["done"] == row["jobs"] for row in rows), rows
    assert {"evolve", "select", "filter-evolve", "record-free", "pairs Γ=10"} <= {
        row["stage"] for row in rows
    }
    listed = {s.key for st in config_stages(cfg, store) if not st.branch for s in st.specs}
    stored = {rec.key for kind in schemas.KINDS for rec in store.iter_records(kind)}
    assert stored == listed


@pytest.mark.parametrize("step", DOT_STEPS)
def test_docs_graphviz_lines_run_where_graphviz_is_installed(step, tmp_path):
    if "> " in step:  # the picture the line writes
        out = tmp_path / shlex.split(step.rpartition("> ")[2])[0]
        out.unlink(missing_ok=True)
    run_step(step, tmp_path)
    if "> " in step:
        assert out.is_file() and out.stat().st_size > 0


def section(title: str) -> list[str]:
    """The lines of the README's ``## title`` section."""
    lines = README.read_text(encoding="utf-8").splitlines()
    start = lines.index(f"## {title}") + 1
    end = next((i for i in range(start, len(lines)) if lines[i].startswith("## ")), len(lines))
    return lines[start:end]


def bullets(title: str) -> list[str]:
    """The ``- `` items of a README section, each with its indented continuation lines."""
    items: list[str] = []
    for line in section(title):
        if line.startswith("- "):
            items.append(line)
        elif items and line.startswith("  ") and line.strip():
            items[-1] += " " + line.strip()
        elif not line.strip() and items:
            items.append("")  # a blank line ends the item
    return [item for item in items if item]


def command_bullets() -> list[tuple[str, str]]:
    """(synopsis, whole bullet) of each ``- `coro X …` — …`` of the Commands section."""
    out = []
    for line in bullets("Commands"):
        m = re.match(r"- `(coro [^`]+)`", line)
        if m:
            out.append((m[1], line))
    return out


ROOT = typer.main.get_command(app)


def resolve(synopsis: str) -> tuple[str, Any, list[str]]:
    """The command a synopsis names (a ``bench`` sub-command too) and the tokens after it."""
    tokens = re.findall(r'\[|\]|"[^"]*"|[^\s\[\]]+', synopsis)
    assert tokens[0] == "coro" and tokens[1] in ROOT.commands, f"no command: {synopsis}"
    name, cmd, rest = tokens[1], ROOT.commands[tokens[1]], tokens[2:]
    if rest and rest[0] in getattr(cmd, "commands", {}):  # a group (Typer vendors Click)
        name, cmd, rest = f"{name} {rest[0]}", cmd.commands[rest[0]], rest[1:]
    return name, cmd, rest


def options(cmd: Any) -> dict[str, Any]:
    """A Click command's options by every name (``--dry-run`` and ``--delete`` alike)."""
    return {
        opt: p
        for p in cmd.params
        if p.param_type_name == "option"
        for opt in (*p.opts, *p.secondary_opts)
    }


@pytest.mark.parametrize("synopsis,bullet", command_bullets())
def test_commands_list_names_real_commands_and_options(synopsis, bullet):
    name, cmd, rest = resolve(synopsis)
    opts = options(cmd)
    arguments = [p for p in cmd.params if p.param_type_name == "argument"]
    shown: list[bool] = []  # per positional shown: is it in brackets (optional)?
    depth, i = 0, 0
    while i < len(rest):
        token = rest[i]
        if token in "[]":
            depth += 1 if token == "[" else -1
        elif token.startswith("--"):
            assert token in opts, f"coro {name} has no option {token}"
            takes_value = i + 1 < len(rest) and rest[i + 1] not in "[]" and rest[i + 1][0] != "-"
            assert takes_value == (not opts[token].is_flag), f"coro {name} {token}: value or not"
            i += takes_value
        else:
            shown.append(depth > 0)
        i += 1
    assert len(shown) <= len(arguments), f"coro {name} takes {len(arguments)} arguments"
    required = sum(a.required for a in arguments)
    assert len(shown) >= required, f"coro {name}: every required argument is shown"
    for optional, argument in zip(shown, arguments, strict=False):  # the first ones shown
        assert not optional or not argument.required, f"coro {name} {argument.name} is required"
    for flag in re.findall(r"`(--[\w-]+)", bullet.partition(" — ")[2]):
        assert flag in opts, f"coro {name} has no option {flag}"


def test_commands_list_covers_every_command():
    listed = {resolve(synopsis)[0].split()[0] for synopsis, _ in command_bullets()}
    assert listed == set(ROOT.commands), sorted(listed ^ set(ROOT.commands))


def all_commands() -> dict[str, Any]:
    out = {}
    for name, cmd in ROOT.commands.items():
        out[name] = cmd
        for sub, sub_cmd in getattr(cmd, "commands", {}).items():
            out[f"{name} {sub}"] = sub_cmd
    return out


def test_every_command_takes_store_and_debug_and_usage_errors_exit_2():
    from typer.testing import CliRunner

    text = "\n".join(section("Commands"))
    assert "Every command takes `--store DIR`" in text and "`--debug`" in text
    lacking = [
        n for n, c in all_commands().items() if not {"--store", "--debug"} <= set(options(c))
    ]
    assert not lacking, lacking
    assert "usage errors (an unknown option, a bad option value) exit 2" in text
    runner = CliRunner()
    assert runner.invoke(app, ["run"]).exit_code == 2  # its CONFIG missing
    assert runner.invoke(app, ["sim", "quad_01", "--bogus"]).exit_code == 2
    assert runner.invoke(app, ["learn", "quad_01", "hex_03", "--gamma", "abc"]).exit_code == 2


def config_bullets() -> list[tuple[str, str]]:
    """(config name, its text) of each ``- `configs/NAME.toml` — …`` of the Configs section; a
    bullet naming several configs (`` `configs/A.toml`, `configs/B.toml` — a; b``) gives each
    its own ``;`` part when there is one per config, else the whole text."""
    out = []
    for line in bullets("Configs"):
        m = re.match(r"- ((?:`configs/[\w.-]+\.toml`(?:, )?)+) — (.*)", line)
        if m:
            names = re.findall(r"`configs/([\w.-]+)\.toml`", m[1])
            parts = m[2].split("; ")
            parts = parts if len(parts) == len(names) else [m[2]] * len(names)
            out += list(zip(names, parts, strict=True))
    return out


def test_configs_list_covers_every_shipped_config():
    listed = [name for name, _ in config_bullets()]
    shipped = sorted(p.stem for p in (REPO / "configs").glob("*.toml"))
    assert sorted(listed) == shipped, sorted(set(listed) ^ set(shipped))


WORDS = {"one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6}


def learning_gammas(name: str) -> tuple[float, ...]:
    """The Γ a config learns at: its chain's or society's when the file sets one, else its
    sweep's (``protocol.gammas``)."""
    path = REPO / "configs" / f"{name}.toml"
    own = tomllib.loads(path.read_text(encoding="utf-8"))
    cfg = load_config(path)
    if "chain" in own:
        return (cfg.chain.gamma,)
    if "society" in own:
        return (cfg.society.gamma,)
    return tuple(cfg.protocol.gammas)


@pytest.mark.parametrize("name,text", config_bullets())
def test_configs_list_states_the_configs_values(name, text):
    assert (REPO / "configs" / f"{name}.toml").is_file(), name
    cfg = load_config(REPO / "configs" / f"{name}.toml")
    gammas = learning_gammas(name)
    stated = re.search(r"Γ = (\d[\d., and]*)", text)
    if stated:
        values = [float(v) for v in re.findall(r"\d+(?:\.\d+)?", stated[1])]
        assert values == list(gammas), (name, values, gammas)
    counted = re.search(r"\b(\w+) Γ\b", text)
    if counted and counted[1] in WORDS:
        assert WORDS[counted[1]] == len(gammas), (name, counted[0], gammas)
    scale = re.search(r"(\d+) runs × (\d+) × (\d+) generations", text)
    if scale:
        ev = cfg.evolution
        assert [int(v) for v in scale.groups()] == [ev.runs, ev.population, ev.generations]
    chains = re.search(r"(\d+) chains of (\d+) links", text)
    if chains:
        assert [int(v) for v in chains.groups()] == [cfg.chain.chains, cfg.chain.length]
    rounds = re.search(r"(\d+) rounds on a (\w+) graph", text)
    if rounds:
        assert (int(rounds[1]), rounds[2]) == (cfg.society.rounds, cfg.society.topology)


def test_files_extras_and_ci_command_the_readme_names_exist():
    text = README.read_text(encoding="utf-8")
    files = set(re.findall(r"`((?:\.ci|scripts|configs|tests)/[\w./-]*\w)`", text))
    assert files, "the README names files of the repository"
    missing = sorted(f for f in files if not (REPO / f).exists())
    assert not missing, missing
    project = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    extras = set(re.findall(r"\.\[(\w+)\]", text))
    assert extras and extras <= set(project["optional-dependencies"]), extras
    if "`.ci/run`" in text:  # "this is what CI runs, in `.ci/run`"
        ci = (REPO / ".ci" / "run").read_text(encoding="utf-8").splitlines()
        tests = [line for block in code_blocks(text) for line in block if "/pytest" in line]
        assert tests and all(line in ci for line in tests), tests
