"""The paired difference under crossed random effects for teacher and learner (issue 22).

d = learned − sync stability of each paired pair (``decomposition``'s paired sample) is fitted
as μ + a_teacher + b_learner + ε with independent normal teacher and learner intercepts and
residual, by REML (statsmodels' ``MixedLM``, one group holding every pair, the two robots as
variance components). μ is the paired difference with robots as the unit of replication; the
variance shares say how much of the spread between pairs goes with the teacher, the learner
and neither (the study's "the learner matters more than the teacher", tested).
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd
from scipy.stats import norm

from coroboree.method.statistics.decomposition import (
    LEVEL,
    MIN_ROBOTS,
    kept_sweep,
    numeric_column,
    sample_masks,
)
from coroboree.study.paper import FOOT_DRAGGER_INPUT


@dataclass(frozen=True)
class MixedModelResult:
    """The paired difference d = learned − sync (stability units) as μ + a_teacher +
    b_learner + ε with crossed random intercepts, fitted by REML.

    ``fixed_effect``: μ, with its standard error and Wald interval at ``level``; ``var_*``:
    the variance components (stability²) and ``share_*`` their fractions of the total.
    ``reason`` says why a field is None (too few robots or pairs, a failed fit)."""

    n: int
    n_teachers: int
    n_learners: int
    fixed_effect: float | None
    se: float | None
    low: float | None
    high: float | None
    level: float
    var_teacher: float | None
    var_learner: float | None
    var_residual: float | None
    share_teacher: float | None
    share_learner: float | None
    share_residual: float | None
    converged: bool | None
    method: str
    seconds: float
    warnings: tuple[str, ...] = ()
    reason: str | None = None


MIXED_METHOD = (
    "statsmodels MixedLM, REML: one constant group, variance components for teacher and "
    "learner (crossed random intercepts), Wald interval of the intercept"
)


def fit_crossed(
    values: np.ndarray, teachers: np.ndarray, learners: np.ndarray, level: float = LEVEL
) -> MixedModelResult:
    """Fit y = μ + a_teacher + b_learner + ε (crossed random intercepts, REML) to one value
    per observation; ``teachers`` and ``learners`` label each observation's levels.
    statsmodels is imported here, not with the module (it takes about a second)."""
    y = np.asarray(values, dtype=float)
    ok = np.isfinite(y)
    data = pd.DataFrame(
        {
            "y": y[ok],
            "teacher": np.asarray(teachers)[ok].astype(str),
            "learner": np.asarray(learners)[ok].astype(str),
        }
    )
    n_t, n_l, n = data["teacher"].nunique(), data["learner"].nunique(), len(data)
    empty = dict.fromkeys(
        (
            "fixed_effect",
            "se",
            "low",
            "high",
            "var_teacher",
            "var_learner",
            "var_residual",
            "share_teacher",
            "share_learner",
            "share_residual",
            "converged",
        )
    )

    def failed(why: str, seconds: float = 0.0, caught: tuple[str, ...] = ()) -> MixedModelResult:
        return MixedModelResult(
            n,
            n_t,
            n_l,
            **empty,
            level=level,
            method=MIXED_METHOD,
            seconds=seconds,
            warnings=caught,
            reason=why,
        )

    if min(n_t, n_l) < MIN_ROBOTS:
        return failed(
            f"too few robots for the mixed model: {n_t} teacher(s) and {n_l} learner(s), "
            f"it needs at least {MIN_ROBOTS} of each"
        )
    if n <= n_t + n_l:
        return failed(f"too few pairs for the mixed model: {n} for {n_t} + {n_l} robots")
    if not np.any(data["y"].to_numpy() != data["y"].iloc[0]):
        return failed("every value is the same: no variance to split")
    import statsmodels.api as sm

    data["group"] = 1
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            model = sm.MixedLM.from_formula(
                "y ~ 1",
                data=data,
                groups="group",
                re_formula="0",
                vc_formula={"teacher": "0 + C(teacher)", "learner": "0 + C(learner)"},
            )
            fit = model.fit(reml=True)
        except (np.linalg.LinAlgError, ValueError) as err:
            return failed(f"the mixed model did not fit: {err}", time.perf_counter() - start)
    seconds = time.perf_counter() - start
    notes = tuple(sorted({f"{w.category.__name__}: {w.message}" for w in caught}))
    components = dict(zip(model.exog_vc.names, np.asarray(fit.vcomp, dtype=float), strict=True))
    var_t, var_l, var_e = components["teacher"], components["learner"], float(fit.scale)
    mu, se = float(fit.fe_params.iloc[0]), float(fit.bse_fe.iloc[0])
    if not all(math.isfinite(v) for v in (mu, se, var_t, var_l, var_e)):
        return failed("the mixed model's estimates are not finite", seconds, notes)
    z = float(norm.ppf(0.5 + level / 2))
    total = var_t + var_l + var_e
    return MixedModelResult(
        n=n,
        n_teachers=n_t,
        n_learners=n_l,
        fixed_effect=mu,
        se=se,
        low=mu - z * se,
        high=mu + z * se,
        level=level,
        var_teacher=var_t,
        var_learner=var_l,
        var_residual=var_e,
        share_teacher=var_t / total if total > 0 else None,
        share_learner=var_l / total if total > 0 else None,
        share_residual=var_e / total if total > 0 else None,
        converged=bool(fit.converged),
        method=MIXED_METHOD,
        seconds=seconds,
        warnings=notes,
    )


def crossed_model(
    pairs: pd.DataFrame, level: float = LEVEL, threshold: float = FOOT_DRAGGER_INPUT
) -> MixedModelResult:
    """:func:`fit_crossed` on a sweep's paired differences (learned − sync stability of the
    kept pairs with feedback and both stabilities)."""
    kept = kept_sweep(pairs, threshold)
    both = sample_masks(kept)["paired"]
    diff = (numeric_column(kept, "learn_stability") - numeric_column(kept, "sync_stability"))[both]
    result = fit_crossed(
        diff.to_numpy(dtype=float),
        kept.loc[both, "teacher"].to_numpy(),
        kept.loc[both, "learner"].to_numpy(),
        level,
    )
    if result.n == 0:
        return MixedModelResult(
            **{**asdict(result), "reason": "no pair with feedback (mean > 0) and both stabilities"}
        )
    return result
