"""Every stage of a config, as ``coro status``, ``coro dag`` and ``coro gc CONFIG`` see it: the
pipeline's own (``plan.stages``) and, for a config with ``[pair_fit]``, its pair-fit job."""

from __future__ import annotations

from coroboree.config import ExperimentConfig
from coroboree.pipeline import plan
from coroboree.pipeline.calibration import pair_fit
from coroboree.store.store import Store


def config_stages(cfg: ExperimentConfig, store: Store) -> list[plan.Stage]:
    """``plan.stages`` with the pair-fit stage after the calibration (when the config fits)."""
    out = plan.stages(cfg, store)
    fit = pair_fit.fit_stage(cfg, store)
    if fit is None:
        return out
    after = next((i + 1 for i, s in enumerate(out) if s.name == "calibrate"), 0)
    return [*out[:after], fit, *out[after:]]
