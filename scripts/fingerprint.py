"""Fingerprint a store's done jobs, or compare two fingerprints (a regression check for refactors).

    python scripts/fingerprint.py record STORE OUT.json
    python scripts/fingerprint.py compare EXPECTED.json ACTUAL.json

A fingerprint lists every done job of the store (kind, key) with the sha256,
size and row count of each of its Parquet tables, hashed from the files
themselves (not copied from ``done.json``). ``compare`` prints, per job kind,
how many jobs and tables agree, names every difference, and exits 1 if there
is any: the same commands must give the same keys and the same bytes.
"""

from __future__ import annotations

import hashlib
import json
import sys
from collections import Counter
from pathlib import Path


def fingerprint(root: Path) -> dict[str, dict[str, dict[str, object]]]:
    """{kind/key: {table: {sha256, bytes}}} of every job folder that has a done.json."""
    out: dict[str, dict[str, dict[str, object]]] = {}
    for done in sorted((root / "jobs").glob("*/*/*/done.json")):
        job = done.parent
        kind = job.parent.parent.name
        tables = {}
        for table in sorted(job.glob("*.parquet")):
            data = table.read_bytes()
            tables[table.stem] = {"sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data)}
        out[f"{kind}/{job.name}"] = tables
    return out


def compare(expected: dict, actual: dict) -> list[str]:
    """The differences between two fingerprints, one line each."""
    problems = []
    for job in sorted(set(expected) | set(actual)):
        if job not in actual:
            problems.append(f"missing job {job}")
        elif job not in expected:
            problems.append(f"extra job {job}")
        else:
            for table in sorted(set(expected[job]) | set(actual[job])):
                a, b = expected[job].get(table), actual[job].get(table)
                if a != b:
                    problems.append(f"table {table} of {job} differs: {a} != {b}")
    return problems


def main(argv: list[str]) -> int:
    if len(argv) == 3 and argv[0] == "record":
        fp = fingerprint(Path(argv[1]))
        Path(argv[2]).write_text(json.dumps(fp, indent=1, sort_keys=True) + "\n")
        kinds = Counter(job.split("/")[0] for job in fp)
        tables = sum(len(t) for t in fp.values())
        print(
            f"{len(fp)} jobs, {tables} tables: "
            + ", ".join(f"{k} {n}" for k, n in sorted(kinds.items()))
        )
        return 0
    if len(argv) == 3 and argv[0] == "compare":
        expected = json.loads(Path(argv[1]).read_text())
        actual = json.loads(Path(argv[2]).read_text())
        problems = compare(expected, actual)
        kinds = sorted(
            {job.split("/")[0] for job in expected} | {job.split("/")[0] for job in actual}
        )
        for kind in kinds:
            jobs = [j for j in expected if j.startswith(kind + "/")]
            same = [j for j in jobs if actual.get(j) == expected[j]]
            n_tables = sum(len(expected[j]) for j in jobs)
            same_tables = sum(len(expected[j]) for j in same)
            print(
                f"{kind:16s} jobs {len(same):4d}/{len(jobs):<4d} identical, tables {same_tables:4d}/{n_tables:<4d}"
            )
        for line in problems:
            print("DIFFERS: " + line)
        print("bit-identical" if not problems else f"{len(problems)} difference(s)")
        return 1 if problems else 0
    print(__doc__.strip(), file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
