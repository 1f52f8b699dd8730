"""The pipeline: content-addressed jobs, which jobs a config implies, and how each is computed.

- ``jobs``: the one job runner (skip done jobs; workers on loky, Dask, Ray or
  in this process; failures recorded) and the ordered runner for the
  evaluations inside an evolution job;
- ``plan``: which job specs a config implies, stage by stage — the one source
  for ``coro run``, ``coro status`` and ``coro dag``;
- one module per job family with its specs and compute functions:
  ``legacy_import``, ``evolution``, ``freerun``, ``pairs``.

A compute function takes ``(spec, store)`` and returns its tables; it reads
its settings, seeds and body parameters from the spec and its inputs from the
store, so a job's result is a function of its key.
"""
