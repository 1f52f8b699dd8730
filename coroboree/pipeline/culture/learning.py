"""What every learning of a chain or a society is: a pair job that keeps its learned gait.

Its teacher input is a record-free job (a free gait), the pair job of an earlier learning
(``teacher_source = "learned"``) or a sound job, so a learning's key depends on its teacher's.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coroboree.method import metrics
from coroboree.method.social import ProtocolParams
from coroboree.method.statistics import analysis
from coroboree.pipeline.social.freerun import job_robot, load_free
from coroboree.pipeline.social.pairs import pair_spec
from coroboree.pipeline.social.teachers import FREE
from coroboree.store.store import JobRecord, JobSpec, Store


def learning_spec(
    teacher_id: str,
    teacher_source: str,
    teacher_key: str,
    learner_id: str,
    learner_key: str,
    protocol: ProtocolParams,
    d_window: str,
    stage_seed: int | None,
) -> JobSpec:
    """The pair job of one learning: its learned gait is kept, so it can teach in turn."""
    label = teacher_id if teacher_source == FREE else f"{teacher_id} (learned)"
    return pair_spec(
        label,
        teacher_key,
        learner_id,
        learner_key,
        protocol,
        d_window,
        stage_seed=stage_seed,
        teacher_source=teacher_source,
        keep_learned=True,
    )


def pair_success(row: dict[str, Any]) -> bool:
    """The study's success of the learned stage, d(x_L, x_F) > d(x_L, z_T) (False without one)."""
    return analysis.row_success(row, "learn") is True


def filter_decay(rec: JobRecord) -> float:
    """The filter decay γ (1/s) of a record-free job's robot (0 without a filter)."""
    spec = job_robot(rec.params).spec()
    return spec.filter.decay if spec.filter is not None else 0.0


def free_signal(store: Store, rec: JobRecord) -> tuple[np.ndarray, dict[str, Any]]:
    """x_F of a record-free job (its step train low-passed with its robot's filter decay, one
    value per 15 ms frame) and the job's summary row."""
    free = load_free(store, rec)
    return metrics.lowpass(free.z_raw, metrics.frame_decay(filter_decay(rec))), free.summary
