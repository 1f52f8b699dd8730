"""Staging a job: its key.json, tables and done.json written into a fresh folder of ``tmp/``,
which ``Store.write_job`` then moves into place with one ``os.replace``."""

from __future__ import annotations

import json
import os
import socket
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from coroboree.store.files import file_signature, sha256_file, temp_name, write_json
from coroboree.store.keys import JobSpec


def new_stage(stage_root: Path, key: str) -> Path:
    """A new, empty staging folder for job ``key`` under ``stage_root`` (``<root>/tmp``)."""
    stage_root.mkdir(parents=True, exist_ok=True)
    stage = stage_root / temp_name(key)
    stage.mkdir()
    return stage


def write_stage(
    stage: Path, spec: JobSpec, tables: Mapping[str, pa.Table], info: Mapping[str, Any] | None
) -> dict[str, Any]:
    """Write the job's files into ``stage``; returns its state-record entry (the files keep
    inode and timestamps when the folder is moved). done.json is written last."""
    (stage / "key.json").write_text(json.dumps(spec.ingredients(), sort_keys=True, indent=1) + "\n")
    metas, states = {}, {}
    for name, table in tables.items():
        path = stage / f"{name}.parquet"
        pq.write_table(table, path)
        sig = file_signature(path)
        metas[name] = {"sha256": sha256_file(path), "bytes": sig[0], "rows": table.num_rows}
        states[name] = [*sig, metas[name]["sha256"]]
    done = {
        "key": spec.key,
        "kind": spec.kind,
        "tables": metas,
        "info": dict(info or {}),
        "host": socket.gethostname(),
        "pid": os.getpid(),
    }
    write_json(stage / "done.json", done)
    return {
        "key": spec.key,
        "done": file_signature(stage / "done.json"),
        "ingredients": file_signature(stage / "key.json"),
        "tables": states,
    }
