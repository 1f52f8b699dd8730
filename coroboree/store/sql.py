"""SQL over the store (DuckDB): one view per table of the registered job kinds.

Every view reads only the Parquet files of done jobs, listed through
``Store.iter_records`` (so ``tmp/``, ``failed/`` and ``quarantine/`` are never
seen), and every row carries the job it came from as ``job_kind`` and
``job_key``. A view of a kind without done jobs is empty but has the
registered columns, so a query never fails for want of data.

View names: ``<kind>_<table>`` with ``-`` as ``_`` (e.g. ``filter_evolve_chosen``),
except the friendly names of :data:`FRIENDLY`. Two (kind, table) pairs with the
same name are one view (``robots``: the study's and the evolved robots), so
they must share a schema. The view ``jobs`` lists every done job with its
parameters, inputs and info as JSON text.

A table whose size differs from its done-record, or that the done-record does
not list, is left out of its view (and named in ``left_out``); a full sha256
check of every table is left to ``coro status`` and the job readers.
"""

from __future__ import annotations

import contextlib
import json
from dataclasses import dataclass, field

import duckdb
import pyarrow as pa

from coroboree.errors import CoroError
from coroboree.store import schemas
from coroboree.store.store import JobRecord, Store

#: Friendly view names of (job kind, table); every other table is ``<kind>_<table>``.
FRIENDLY: dict[tuple[str, str], str] = {
    ("legacy-robots", "robots"): "robots",
    ("robots", "robots"): "robots",
    ("legacy-pairs", "pairs"): "legacy_pairs",
    ("pair-sweep", "pairs"): "sweeps",
    ("pair", "pair"): "pair_rows",
    ("pair-trace", "trace"): "pair_traces",
    ("record-free", "summary"): "free_runs",
    ("record-free", "trace"): "free_traces",
    ("evolve", "population"): "populations",
    ("evolve", "logbook"): "logbooks",
    ("select", "selected"): "selected",
    ("calibrate", "candidates"): "calibration_candidates",
    ("calibrate", "logbook"): "calibration_logbooks",
    ("calibrate", "best"): "calibration_best",
    ("pair-fit", "candidates"): "pair_fit_candidates",
    ("pair-fit", "best"): "pair_fit_best",
    ("study-free-runs", "robots"): "study_free_runs",
    ("study-free-runs", "free_target"): "study_free_target",
    ("analysis", "statistics"): "sweep_statistics",
    ("analysis", "robots"): "robot_statistics",
    ("analysis", "decomposition"): "sweep_decomposition",
    ("analysis", "bootstrap"): "sweep_bootstrap",
    ("analysis", "intervals"): "sweep_intervals",
    ("analysis", "mixed_model"): "sweep_mixed_model",
}

JOBS_VIEW = "jobs"
JOBS = pa.schema(
    [
        pa.field("job_kind", pa.string(), nullable=False),
        pa.field("job_key", pa.string(), nullable=False),
        pa.field("code_version", pa.int64()),
        pa.field("params", pa.string()),  # JSON
        pa.field("inputs", pa.string()),  # JSON: input name → job key
        pa.field("info", pa.string()),  # JSON: what the writer noted (config, label, ...)
    ]
)
JOBS_DOC = "every done job: its kind, key, code version; params, inputs and info as JSON text"
JOB_COLUMNS = [pa.field("job_kind", pa.string()), pa.field("job_key", pa.string())]


@dataclass(frozen=True)
class View:
    """One SQL view: its name, the (job kind, table) pairs it reads, their schema."""

    name: str
    sources: tuple[tuple[str, str], ...]
    schema: pa.Schema
    doc: str


@dataclass(frozen=True)
class ViewInfo:
    """What ``coro sql --schema`` lists about one view."""

    name: str
    columns: list[str]
    types: list[str]
    jobs: int
    rows: int
    doc: str

    def to_dict(self) -> dict[str, object]:
        """The view as ``coro sql --schema --json`` lists it (columns as name and type)."""
        return {
            "view": self.name,
            "jobs": self.jobs,
            "rows": self.rows,
            "holds": self.doc,
            "columns": [
                {"name": c, "type": t} for c, t in zip(self.columns, self.types, strict=True)
            ],
        }


@dataclass
class Found:
    """The done jobs' table files per view, and the tables left out (with why)."""

    files: dict[str, list[tuple[str, str, str]]] = field(default_factory=dict)  # path, kind, key
    rows: dict[str, int] = field(default_factory=dict)
    jobs: list[dict[str, object]] = field(default_factory=list)
    left_out: list[str] = field(default_factory=list)


def view_name(kind: str, table: str) -> str:
    """The view of ``table`` of jobs of ``kind``."""
    return FRIENDLY.get((kind, table)) or f"{kind}_{table}".replace("-", "_")


def views() -> list[View]:
    """Every table view of the registry, by name (``jobs`` is extra, see :data:`JOBS`)."""
    groups: dict[str, list[tuple[schemas.JobKind, str]]] = {}
    for kind in schemas.KINDS.values():
        for table in kind.tables:
            groups.setdefault(view_name(kind.name, table), []).append((kind, table))
    out = []
    for name, members in sorted(groups.items()):
        schema = members[0][0].tables[members[0][1]]
        for kind, table in members:
            if not kind.tables[table].equals(schema):
                raise ValueError(f"view {name}: {kind.name}.{table} has another schema")
        doc = "; ".join(f"{kind.name}.{table}: {kind.doc}" for kind, table in members)
        out.append(View(name, tuple((k.name, t) for k, t in members), schema, doc))
    return out


def _table_problem(rec: JobRecord, table: str) -> str | None:
    """Why table ``table`` of a done job cannot be read cheaply (None when it can).

    Checks presence and size against the done-record, not the sha256.
    """
    meta = rec.done["tables"].get(table)
    path = rec.path / f"{table}.parquet"
    if meta is None:
        return f"job {rec.path} has no table {table!r} in its done-record"
    try:
        size = path.stat().st_size
    except OSError:
        return f"missing table {path}"
    if size != meta["bytes"]:
        return f"table {path} is {size} bytes, its done-record says {meta['bytes']}"
    return None


def find(store: Store) -> Found:
    """The table files of every done job of the registered kinds, per view."""
    found = Found()
    for kind in schemas.KINDS.values():
        for rec in store.iter_records(kind.name):
            found.jobs.append(
                {
                    "job_kind": kind.name,
                    "job_key": rec.key,
                    "code_version": rec.ingredients.get("code_version"),
                    "params": json.dumps(rec.ingredients.get("params"), sort_keys=True),
                    "inputs": json.dumps(rec.ingredients.get("inputs"), sort_keys=True),
                    "info": json.dumps(rec.done.get("info", {}), sort_keys=True),
                }
            )
            for table in kind.tables:
                if table not in rec.done["tables"]:
                    continue  # an optional table this job does not have (pair: learned_signal)
                problem = _table_problem(rec, table)
                if problem is not None:
                    found.left_out.append(problem)
                    continue
                name = view_name(kind.name, table)
                path = str(rec.path / f"{table}.parquet")
                found.files.setdefault(name, []).append((path, kind.name, rec.key))
                found.rows[name] = found.rows.get(name, 0) + rec.done["tables"][table]["rows"]
    return found


def _literal(text: str) -> str:
    return "'" + text.replace("'", "''") + "'"


def _empty(schema: pa.Schema) -> pa.Table:
    """An empty table with the job columns and ``schema``."""
    return pa.schema(JOB_COLUMNS + list(schema)).empty_table()


def _load(con: duckdb.DuckDBPyConnection, name: str, table: pa.Table) -> None:
    """Copy ``table`` into the connection as ``_coro.<name>`` (out of SHOW TABLES' sight)."""
    con.register("_coro_load", table)
    con.execute(f'CREATE TABLE _coro."{name}" AS SELECT * FROM _coro_load')
    con.unregister("_coro_load")


def _build(con: duckdb.DuckDBPyConnection, found: Found) -> None:
    """Create the ``jobs`` view and every table view of ``found`` on ``con``."""
    con.execute("CREATE SCHEMA _coro")
    sources = [row for files in found.files.values() for row in files]
    columns = ("path", "job_kind", "job_key")
    by_column = {c: [row[i] for row in sources] for i, c in enumerate(columns)}
    _load(con, "files", pa.table(by_column, schema=pa.schema([(c, pa.string()) for c in columns])))
    _load(con, "jobs", pa.Table.from_pylist(found.jobs, schema=JOBS))
    con.execute(f"CREATE VIEW {JOBS_VIEW} AS SELECT * FROM _coro.jobs")
    for view in views():
        files = found.files.get(view.name)
        if not files:
            _load(con, f"empty_{view.name}", _empty(view.schema))
            con.execute(f'CREATE VIEW "{view.name}" AS SELECT * FROM _coro."empty_{view.name}"')
            continue
        paths = ", ".join(_literal(p) for p, _, _ in files)
        con.execute(
            f'CREATE VIEW "{view.name}" AS SELECT f.job_kind, f.job_key, t.* EXCLUDE (filename) '
            f"FROM read_parquet([{paths}], filename = true) AS t "
            "JOIN _coro.files AS f ON f.path = t.filename"
        )


def _open(store: Store, left_out: list[str] | None) -> tuple[duckdb.DuckDBPyConnection, Found]:
    found = find(store)
    if left_out is not None:
        left_out.extend(found.left_out)
    con = duckdb.connect()
    # inside Jupyter DuckDB wants ipywidgets for this setting; its default is kept there
    with contextlib.suppress(duckdb.Error):
        con.execute("SET enable_progress_bar = false")
    _build(con, found)
    return con, found


def connect(store: Store, left_out: list[str] | None = None) -> duckdb.DuckDBPyConnection:
    """An in-memory DuckDB connection with every view of the store.

    Tables left out (see the module doc) are appended to ``left_out`` when given.
    """
    return _open(store, left_out)[0]


def _one_line(exc: Exception) -> str:
    """DuckDB's message up to its ``LINE n:`` excerpt, on one line."""
    lines = []
    for line in str(exc).splitlines():
        if line.startswith("LINE "):
            break
        if line.strip():
            lines.append(line.strip())
    return " ".join(lines) or type(exc).__name__


def run(con: duckdb.DuckDBPyConnection, sql: str) -> pa.Table:
    """The result of ``sql`` on ``con`` (an empty table for a statement without rows)."""
    try:
        rel = con.sql(sql)
        return pa.table({}) if rel is None else rel.to_arrow_table()
    except duckdb.Error as exc:
        raise CoroError(f"SQL: {_one_line(exc)}") from None


def query(store: Store, sql: str, left_out: list[str] | None = None) -> pa.Table:
    """Run ``sql`` over the views of ``store`` (``.to_pandas()`` gives a DataFrame)."""
    return run(connect(store, left_out), sql)


def schema(store: Store, left_out: list[str] | None = None) -> list[ViewInfo]:
    """Every view: its columns and DuckDB types, its done jobs and rows, what it holds."""
    con, found = _open(store, left_out)
    n = len(found.jobs)
    infos = [_info(con, JOBS_VIEW, n, n, JOBS_DOC)]
    for view in views():
        jobs = len(found.files.get(view.name, []))
        infos.append(_info(con, view.name, jobs, found.rows.get(view.name, 0), view.doc))
    return infos


def _info(con: duckdb.DuckDBPyConnection, name: str, jobs: int, rows: int, doc: str) -> ViewInfo:
    described = con.execute(f'DESCRIBE "{name}"').fetchall()
    return ViewInfo(
        name=name,
        columns=[str(r[0]) for r in described],
        types=[str(r[1]) for r in described],
        jobs=jobs,
        rows=rows,
        doc=doc,
    )
