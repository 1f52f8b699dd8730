"""The two seed derivations of the project, both from sha256 (no time, no process identity).

- :func:`derive_seed` — a seed in 0 … 2³¹−2 from a base seed and labelled parts
  (evolution: one per evaluation, per run, per selected robot);
- :func:`key_seed` — a 63-bit seed from a job key and a salt (a job's own
  randomness, e.g. a free run's CPG seed).
"""

from __future__ import annotations

import hashlib
import json

SEED_MODULUS = 2**31 - 1  # seeds stay below 2³¹ − 1 (the controller also uses seed + 1)


def derive_seed(base_seed: int, *parts: int | str) -> int:
    """A seed in 0 … 2³¹−2 from ``base_seed`` and ``parts`` (sha256 of their canonical JSON)."""
    blob = json.dumps([int(base_seed), *parts], separators=(",", ":")).encode()
    return int.from_bytes(hashlib.sha256(blob).digest()[:8], "big") % SEED_MODULUS


def key_seed(key: str, salt: str = "") -> int:
    """A 63-bit seed from a job key and an optional salt."""
    digest = hashlib.sha256(f"{key}:{salt}".encode()).digest()
    return int.from_bytes(digest[:8], "big") >> 1
