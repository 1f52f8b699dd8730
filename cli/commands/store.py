"""The store itself: ``coro sql`` (queries over the done jobs), ``coro gc``, ``coro why``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer
from coroboree.cli.app import JsonOpt, Options, command
from coroboree.cli.output import echo


@command("why", store="reads")
def why(
    opts: Options, key: Annotated[str, typer.Argument(help="A job key or its first characters.")]
) -> None:
    """Print a job's key ingredients (kind, parameters, input keys, versions) and its state."""
    from coroboree import api

    st = opts.open_store()
    echo(f"store {st.root}")
    explanation(api.explain(st, key))


@command("sql", store="reads")
def sql(
    opts: Options,
    query: Annotated[
        str | None,
        typer.Argument(
            help='DuckDB SQL over the store\'s views, e.g. "SELECT gamma, count(*) FROM sweeps GROUP BY gamma".',
            show_default=False,
            metavar="QUERY",
        ),
    ] = None,
    schema: Annotated[
        bool, typer.Option("--schema", help="List the views, their columns and jobs instead.")
    ] = False,
    csv_out: Annotated[bool, typer.Option("--csv", help="Print CSV instead of a table.")] = False,
    json_out: JsonOpt = False,
) -> None:
    """SQL over the done jobs: one view per table kind (pair_rows, sweeps, free_runs, ...), every row with its job_key."""
    from coroboree import api
    from coroboree.errors import CoroError

    if csv_out and json_out:
        raise CoroError("--csv and --json exclude each other")
    if schema == (query is not None):
        raise CoroError("give a QUERY or --schema")
    if schema and csv_out:
        raise CoroError("--schema prints a table or --json, not --csv")
    st = opts.open_store()
    left_out: list[str] = []
    if schema:
        infos = api.sql_schema(st, left_out)
        sql_left_out(left_out)
        if not json_out:
            echo(f"store {st.root}")
        sql_schema(infos, json_out)
        return
    table = api.sql_query(st, query, left_out)
    sql_left_out(left_out)
    sql_result(table, "json" if json_out else "csv" if csv_out else "table", st.root)


@command("gc", store="reads")
def gc(
    opts: Options,
    configs: Annotated[
        list[Path] | None,
        typer.Argument(help="Experiment TOMLs whose jobs' checkpoints and copies are kept too."),
    ] = None,
    dry_run: Annotated[
        bool,
        typer.Option("--dry-run/--delete", help="Only say what would be freed (the default)."),
    ] = True,
    quarantine: Annotated[
        bool, typer.Option("--quarantine", help="Also free the corrupt folders in quarantine/.")
    ] = False,
    paths: Annotated[bool, typer.Option("--paths", help="List every path.")] = False,
) -> None:
    """Free what the store no longer needs; done jobs and failed records are never removed.

    Frees staging folders in tmp/ and stray temp files of writers that are gone (on this host: their pid is not alive; of another host: nothing changed for 24 h, as its pid cannot be checked from here; hosts that share a name must share process ids), checkpoints of evolution and calibration runs whose job is done, and with --quarantine the quarantined folders.
    """
    from coroboree import api

    cfgs = [opts.config(c)[0] for c in configs or []]
    st = opts.open_store(cfgs[0] if cfgs else None)
    plan, freed = api.collect_garbage(st, cfgs, quarantine, delete=not dry_run)
    gc_plan(plan, freed, paths)


# --- coro why -----------------------------------------------------------------------------------


def explanation(entries: list[dict[str, Any]]) -> None:
    """``coro why``: per matching job its state, folder, error, key ingredients and tables."""
    for entry in entries:
        echo(f"{entry['kind']} {entry['key']}: {entry['status']}")
        if entry.get("path"):
            echo(f"  folder: {entry['path']}")
        if entry.get("error"):
            echo("  error: " + entry["error"].strip().replace("\n", "\n  "))
        echo("  key ingredients:")
        echo(
            "    "
            + json.dumps(entry.get("ingredients"), indent=2, sort_keys=True).replace("\n", "\n    ")
        )
        for name, meta in (entry.get("tables") or {}).items():
            echo(
                f"  table {name}: {meta['rows']} rows, {meta['bytes']} bytes, sha256 {meta['sha256'][:16]}"
            )


# --- coro sql -----------------------------------------------------------------------------------

SQL_CELL_WIDTH = 64  # a job key fits; longer cells (lists, JSON) end in "…"


def _plain(value: Any) -> Any:
    """A query value as JSON-ready Python: NaN/inf as None, Decimal as float, dates as text."""
    import datetime
    import decimal
    import math

    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, decimal.Decimal):
        return float(value)
    if isinstance(value, datetime.date | datetime.time | datetime.timedelta):
        return str(value)
    if isinstance(value, bytes):
        return value.hex()
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def _cell(value: Any) -> str:
    """A query value for the aligned table: NULL, %.6g floats, compact lists."""
    value = _plain(value)
    if value is None:
        return "NULL"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        text = "[" + ", ".join(_cell(v) for v in value) + "]"
    elif isinstance(value, dict):
        text = "{" + ", ".join(f"{k}: {_cell(v)}" for k, v in value.items()) + "}"
    else:
        text = str(value).replace("\n", " ")
    return text if len(text) <= SQL_CELL_WIDTH else text[: SQL_CELL_WIDTH - 1] + "…"


def _csv_cell(value: Any) -> Any:
    value = _plain(value)
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | dict):
        return json.dumps(value)
    return value


def sql_result(table: Any, style: str = "table", root: Any = None) -> None:
    """``coro sql``: a query's rows (a pyarrow Table) as an aligned table (its last line naming
    the store ``root``), CSV or JSON records."""
    import pyarrow as pa

    names = table.column_names
    rows = table.to_pylist()
    if style == "json":
        records = [json.dumps(_plain(r), ensure_ascii=False) for r in rows]
        echo("[\n" + ",\n".join(records) + "\n]" if records else "[]")
        return
    if style == "csv":
        import csv
        import io

        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(names)
        writer.writerows([_csv_cell(r[n]) for n in names] for r in rows)
        typer.echo(buf.getvalue(), nl=False)
        return
    numeric = [
        pa.types.is_integer(t) or pa.types.is_floating(t) or pa.types.is_decimal(t)
        for t in table.schema.types
    ]
    cells = [[_cell(r[n]) for n in names] for r in rows]
    widths = [max([len(n), *(len(c[i]) for c in cells)]) for i, n in enumerate(names)]

    def line(values: list[str]) -> str:
        parts = [
            v.rjust(w) if num else v.ljust(w)
            for v, w, num in zip(values, widths, numeric, strict=True)
        ]
        return "  ".join(parts).rstrip()

    if names:
        echo(line(list(names)))
        echo("  ".join("-" * w for w in widths))
        for c in cells:
            echo(line(c))
    where = f" from store {root}" if root is not None else ""
    echo(f"({len(rows)} row{'' if len(rows) == 1 else 's'}{where})")


def sql_schema(infos: list[Any], as_json: bool = False) -> None:
    """``coro sql --schema``: every view, its jobs and rows, what it holds and its columns."""
    import textwrap

    if as_json:
        echo(json.dumps([v.to_dict() for v in infos], indent=1, ensure_ascii=False))
        return
    for v in infos:
        echo(f"{v.name}  ({v.jobs} job(s), {v.rows} row(s))  {v.doc}")
        columns = ", ".join(f"{c} {t}" for c, t in zip(v.columns, v.types, strict=True))
        echo(textwrap.fill(columns, 100, initial_indent="    ", subsequent_indent="    "))


def sql_left_out(notes: list[str]) -> None:
    """Tables ``coro sql`` left out of its views (to stderr)."""
    for note in notes:
        typer.echo(f"coro: sql: left out: {note}", err=True)


# --- coro gc ------------------------------------------------------------------------------------


def _size(n: int) -> str:
    """Bytes in words: 512 B, 3.2 MiB."""
    if n < 1024:
        return f"{n} B"
    value, unit = n / 1024, "KiB"
    for bigger in ("MiB", "GiB"):
        if value < 1024:
            break
        value, unit = value / 1024, bigger
    return f"{value:.1f} {unit}"


def gc_plan(plan: Any, freed: int | None, paths: bool) -> None:
    """``coro gc``: per category what is (or would be) freed; every path with ``paths``."""
    from coroboree.store.gc import CATEGORIES, QUARANTINE

    n = len(plan.items)
    if freed is None:
        echo(
            f"store {plan.root}: {n} item(s), {_size(plan.total_bytes)} would be freed "
            "(dry run; --delete frees them)"
        )
    else:
        echo(f"store {plan.root}: {n} item(s) deleted, {_size(freed)} freed")
    for category, items in plan.by_category().items():
        if category == QUARANTINE and not plan.include_quarantine:
            echo(f"  {category:12s} not looked at (--quarantine)")
            continue
        size = _size(sum(i.bytes for i in items))
        echo(f"  {category:12s} {len(items):5d} item(s) {size:>11s}  {CATEGORIES[category]}")
        for item in items if paths else []:
            echo(f"    {item.path}  {_size(item.bytes)}")
    if plan.kept:
        echo(f"  kept: {len(plan.kept)} item(s) of jobs the given configs name")
        for item in plan.kept if paths else []:
            echo(f"    {item.path}  ({item.category})")
    echo("done jobs and failed records are never removed by gc")
