"""The culture family's jobs: transmission chains and robot societies as content-addressed jobs.

Every learning is an ordinary pair job run with ``keep_learned`` (its learned
gait stored as table ``learned_signal``), whose teacher input is either a
record-free job (a free gait) or the pair job of the previous learning
(``teacher_source = "learned"``). So link k's key depends on link k−1's key,
and a killed chain resumes at its first missing link.

A ``chain`` job gathers one chain's links (inputs: the origin's record-free
job and the link pair jobs) into the per-link measures; a ``society-round`` job
is the society's state after round r (inputs: the previous round's job and this
round's pair jobs; round 0: the members' record-free jobs).

The family's rooms in ``pipeline/``: ``culture_learning`` (what one learning is),
``culture_chains`` (the chain job and ``run_chains``), ``culture_society`` (the round job
and ``run_society``); this module re-exports their names. The science is
``coroboree.method.culture``, the api ``coroboree.api.culture``, the report section
``coroboree.report.culture.section``.
"""

from coroboree.pipeline.culture.chains import (
    ChainRun,
    chain_settings,
    chain_spec,
    compute_chain,
    run_chains,
)
from coroboree.pipeline.culture.learning import (
    filter_decay,
    free_signal,
    learning_spec,
    pair_success,
)
from coroboree.pipeline.culture.society import (
    SocietyRun,
    compute_round,
    read_state,
    round_learnings,
    round_spec,
    run_society,
    society_settings,
)

__all__ = [
    "ChainRun",
    "SocietyRun",
    "chain_settings",
    "chain_spec",
    "compute_chain",
    "compute_round",
    "filter_decay",
    "free_signal",
    "learning_spec",
    "pair_success",
    "read_state",
    "round_learnings",
    "round_spec",
    "run_chains",
    "run_society",
    "society_settings",
]
