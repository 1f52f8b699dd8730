"""Job keys: what a job computes (:class:`JobSpec`) and the sha256 that names it.

A key is the sha256 of the canonical JSON of a job's ingredients: its kind, parameters, the
keys of its input jobs, the kind's code version and the store's schema version. Equal
ingredients give equal keys on every machine; a bumped version gives new keys.
"""

from __future__ import annotations

import functools
import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from coroboree.seeds import key_seed
from coroboree.store.schemas import JobKind

SCHEMA_VERSION = 1


def canonical_json(value: Any) -> str:
    """JSON with sorted keys and no whitespace: the form that is hashed."""
    return json.dumps(
        value, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False
    )


@dataclass(frozen=True)
class JobSpec:
    """What a job computes: its kind, parameters and the keys of its input jobs.

    ``version`` is the code version of this job kind: bump it when the
    computation changes so old results are not reused. params must be plain
    JSON (numbers, strings, lists, dicts).
    """

    kind: str
    params: Mapping[str, Any]
    inputs: Mapping[str, str] = field(default_factory=dict)
    version: int = 1

    def ingredients(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "params": dict(self.params),
            "inputs": dict(self.inputs),
            "code_version": self.version,
            "schema_version": SCHEMA_VERSION,
        }

    @functools.cached_property
    def key(self) -> str:
        """sha256 of the canonical JSON of the ingredients; computed once per spec (a spec's
        params and inputs are not changed after it is made), as status checks of many jobs
        ask for it several times each."""
        return hashlib.sha256(canonical_json(self.ingredients()).encode()).hexdigest()

    def seed(self, salt: str = "") -> int:
        """A 63-bit seed derived from the key (and an optional salt)."""
        return key_seed(self.key, salt)


def job_spec(
    kind: JobKind, params: Mapping[str, Any], inputs: Mapping[str, str] | None = None
) -> JobSpec:
    """The spec of a job of a registered kind (its name and code version from the registry)."""
    return JobSpec(kind.name, params, dict(inputs or {}), version=kind.version)
