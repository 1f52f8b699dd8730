"""Write docs/commands.md, the command reference, from the ``coro`` Typer app.

    .venv/bin/python scripts/cli_reference.py           # (re)write docs/commands.md
    .venv/bin/python scripts/cli_reference.py --check   # exit 1 when docs/commands.md is stale

The page is plain Markdown built from the command tree that Typer hands to its click core
(``typer.main.get_command``): every command and sub-command, walked recursively, with its
help text, usage, arguments and options (type, default, required). Help text is taken as
written in the code, never as Rich renders it, so the page does not depend on the terminal.
``tests/unit/test_docs.py`` regenerates it in memory and fails when the file differs.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "commands.md"
REGENERATE = ".venv/bin/python scripts/cli_reference.py"

HEADER = f"""# Command reference

Generated from the `coro` command tree by `scripts/cli_reference.py`: do not edit by hand.
`tests/unit/test_docs.py` fails when this page differs from the commands; rewrite it with
`{REGENERATE}`.

Every command takes `--store DIR` (default `./store`, or `$CORO_STORE`, or the config's
`store` key) and `--debug` (a traceback on error). Errors are one line on stderr: bad input
(a missing file, an unknown robot, a store that is a file or, for a command that reads
results, one that does not exist) exits 1; usage errors (an unknown option, a missing
argument, an option value that is not a number, not finite or out of its range) exit 2.
`coro COMMAND --help` prints the same text in the terminal.
"""

TYPE_NAMES = {"path": "PATH", "str": "TEXT", "int": "INTEGER", "float": "FLOAT"}


def app_command() -> Any:
    """The click-level command tree of ``coroboree.cli.main``'s app."""
    import typer
    from coroboree.cli.main import app

    return typer.main.get_command(app)


def escape(text: str) -> str:
    """Text safe in Markdown: no HTML tags, no emphasis markers."""
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace("*", r"\*")


def paragraphs(help_text: str | None) -> list[str]:
    """A docstring's paragraphs, each joined onto one line (its wrapping is the code's)."""
    if not help_text:
        return []
    # The app escapes Rich markup in help ("\\[bodies]" prints as "[bodies]"): undo it here.
    text = re.sub(r"\\\[", "[", help_text.replace("\b", "").strip())
    blocks = re.split(r"\n\s*\n", text)
    return [" ".join(line.strip() for line in block.splitlines()) for block in blocks]


def type_name(param: Any, ctx: Any) -> str:
    """An option's or argument's value type in click's upper-case style (PATH, TEXT, ...)."""
    if hasattr(param, "type"):  # a plain click parameter
        return str(param.type.name).upper()
    shown = param.display_type(ctx).strip("<>")
    inner = re.fullmatch(r"list\[(\w+)\]", shown)
    shown = (inner.group(1) if inner else shown).lower()
    return TYPE_NAMES.get(shown, shown.upper())


def default_text(param: Any) -> str | None:
    """The default worth printing, or None (no default, a plain flag, show_default off)."""
    default = param.default
    if param.show_default is False or default is None or default == "" or default == ():
        return None
    if getattr(param, "is_flag", False):
        if not param.secondary_opts:
            return None
        names = param.opts if default else param.secondary_opts
        return names[0].lstrip("-")
    if isinstance(default, list | tuple):
        return ", ".join(str(v) for v in default)
    return str(default)


def param_line(param: Any, ctx: Any) -> str:
    """One bullet: the parameter's spelling, its help, default and whether it is required."""
    if param.param_type_name == "argument":
        spelled = f"`{param.metavar or param.name.upper()}`"
        if param.nargs == -1:
            spelled += " …"
    else:
        names = " / ".join(
            [", ".join(param.opts)]
            + ([", ".join(param.secondary_opts)] if param.secondary_opts else [])
        )
        spelled = f"`{names}`" if param.is_flag else f"`{names} {type_name(param, ctx)}`"
    notes = []
    if param.required:
        notes.append("required")
    default = default_text(param)
    if default is not None:
        notes.append(f"default: `{default}`")
    if param.multiple:
        notes.append("may be repeated")
    text = " ".join(paragraphs(param.help))
    tail = f" ({'; '.join(notes)})" if notes else ""
    return f"- {spelled} — {escape(text)}{tail}".rstrip(" —")


def usage(cmd: Any, path: str) -> str:
    """The command's usage line, with its arguments in upper case."""
    pieces = [path, "[OPTIONS]"]
    for p in cmd.params:
        if p.param_type_name != "argument":
            continue
        name = p.metavar or p.name.upper()
        name = name if p.required else f"[{name}]"
        pieces.append(name + ("..." if p.nargs == -1 else ""))
    if hasattr(cmd, "commands"):
        pieces.append("[COMMAND]" if getattr(cmd, "invoke_without_command", False) else "COMMAND")
    return " ".join(pieces)


def visible(cmd: Any) -> list[tuple[str, Any]]:
    """A group's sub-commands in the order the app lists them, hidden ones left out."""
    return [(name, sub) for name, sub in cmd.commands.items() if not getattr(sub, "hidden", False)]


def section(cmd: Any, path: str, ctx: Any, level: int) -> list[str]:
    """The Markdown of one command and, recursively, of its sub-commands."""
    here = cmd.context_class(cmd, info_name=path.split()[-1], parent=ctx)
    lines = [f"{'#' * level} `{path}`", ""]
    lines += [line for text in paragraphs(cmd.help) for line in (escape(text), "")]
    lines += ["```", usage(cmd, path), "```", ""]
    for kind, title in (("argument", "Arguments"), ("option", "Options")):
        params = [
            p for p in cmd.params if p.param_type_name == kind and not getattr(p, "hidden", False)
        ]
        if params:
            lines += [f"**{title}**", ""] + [param_line(p, here) for p in params] + [""]
    if hasattr(cmd, "commands"):
        for name, sub in visible(cmd):
            lines += section(sub, f"{path} {name}", here, level + 1)
    return lines


def first_sentence(cmd: Any) -> str:
    """The first sentence of a command's help, for the index table."""
    text = (paragraphs(cmd.help) or [""])[0]
    sentence = re.split(r"(?<=\.)\s+(?=[A-Z])", text, maxsplit=1)[0]
    return escape(sentence.rstrip(".")).replace("|", r"\|")


def anchor(path: str) -> str:
    """MkDocs' heading id of ``## `coro a b` ``."""
    return "-".join(path.split())


def render(root: Any | None = None) -> str:
    """docs/commands.md's text for the command tree ``root`` (the ``coro`` app by default)."""
    root = root if root is not None else app_command()
    ctx = root.context_class(root, info_name="coro")
    lines = [HEADER, "| command | what it does |", "| --- | --- |"]
    body: list[str] = []
    for name, cmd in visible(root):
        todo = [(f"coro {name}", cmd)]
        while todo:
            path, sub = todo.pop(0)
            lines.append(f"| [`{path}`](#{anchor(path)}) | {first_sentence(sub)} |")
            if hasattr(sub, "commands"):
                todo = [(f"{path} {n}", s) for n, s in visible(sub)] + todo
        body += section(cmd, f"coro {name}", ctx, 2)
    return "\n".join(lines + [""] + body).rstrip() + "\n"


def main(argv: list[str] | None = None) -> int:
    """Write the page, or with --check say whether it is current (exit 1 when stale)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only compare, write nothing")
    args = parser.parse_args(argv)
    text = render()
    if args.check:
        if PAGE.exists() and PAGE.read_text(encoding="utf-8") == text:
            return 0
        print(f"{PAGE.relative_to(ROOT)} is stale: run {REGENERATE}", file=sys.stderr)
        return 1
    PAGE.parent.mkdir(parents=True, exist_ok=True)
    PAGE.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
