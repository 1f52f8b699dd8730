"""Pure functions on arrays: filters, autocorrelations, d(X, Y), periods, delays (METHOD §6–7).

Times are in frames (Δt = 0.015 s) unless a name says otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks, lfilter

from coroboree.robot.control.params import FRAME_SECONDS, NEURON_DT, SUBSTEPS

PAPER_WINDOW_SECONDS = 40.0
MIN_PERIOD_SECONDS = 0.1


def lowpass(x: np.ndarray, f: float) -> np.ndarray:
    """Exponential low-pass filter y[t] = Σ_{k≤t} f·e^(−f(t−k))·x[k].

    f is the decay per sample (for a frame-rate series from a filter decay γ,
    f = γ·dt·2 = γ·0.3). Computed as y[t] = e^(−f)·y[t−1] + f·x[t].
    """
    x = np.asarray(x, dtype=np.float64)
    return lfilter([f], [1.0, -math.exp(-f)], x)


def frame_decay(gamma: float) -> float:
    """Per-frame decay f = γ·dt·substeps of a filter with decay γ (per CPG time unit)."""
    return gamma * NEURON_DT * SUBSTEPS


def analysis_start(n_frames: int) -> int:
    """First frame of the analysed part of a stage: the last 40 s of a stage of at
    least 60 s (the paper), otherwise its second half."""
    window = int(round(PAPER_WINDOW_SECONDS / FRAME_SECONDS))
    if n_frames * FRAME_SECONDS >= 60.0 - 1e-9:
        return n_frames - window
    return n_frames // 2


def zscore(x: np.ndarray) -> np.ndarray:
    """(x − mean)/std; a series with zero spread becomes all zeros."""
    x = np.asarray(x, dtype=np.float64)
    sd = x.std()
    if not np.isfinite(sd) or sd == 0.0:
        return np.zeros_like(x)
    return (x - x.mean()) / sd


def norm_autocorr(x: np.ndarray, max_lag: int) -> np.ndarray:
    """Normalised autocorrelation R[τ], τ = 0 … max_lag, of a z-scored series.

    R[τ] = Σ_t z[t]·z[t+τ] / len(z): the full correlation divided by length,
    so R[0] = 1 unless the series is constant (then R = 0).
    """
    z = zscore(x)
    n = len(z)
    out = np.zeros(max_lag + 1)
    for lag in range(min(max_lag, n - 1) + 1):
        out[lag] = np.dot(z[lag:], z[: n - lag]) / n
    return out


@dataclass(frozen=True)
class DWindow:
    """How d(X, Y) is measured.

    start_seconds_from_end: analyse the last this many seconds (None: use
    start_fraction); start_fraction: analyse from this fraction of the series
    on; lag_factor: lags up to lag_factor × the teacher period (frames);
    include_zero: whether lag 0 is one of the averaged lags.
    """

    name: str
    start_seconds_from_end: float | None
    start_fraction: float
    lag_factor: float
    include_zero: bool

    def start_index(self, n: int) -> int:
        if self.start_seconds_from_end is not None:
            return max(0, n - int(round(self.start_seconds_from_end / FRAME_SECONDS)))
        return int(round(self.start_fraction * n))


PAPER_WINDOW = DWindow("paper", PAPER_WINDOW_SECONDS, 0.0, 1.0, True)
PUBLISHED_WINDOW = DWindow("published", None, 0.5, 2.0, False)
D_WINDOWS = {w.name: w for w in (PAPER_WINDOW, PUBLISHED_WINDOW)}


def d_lags(x: np.ndarray, y: np.ndarray, start: int, max_lag: int, include_zero: bool) -> float:
    """Eq. 12 on explicit indices: mean of (R_XX(τ) − R_YY(τ))² over τ ≤ max_lag.

    Both series are taken from index ``start`` on; τ runs from 0 (or 1 when
    ``include_zero`` is False) to ``max_lag``.
    """
    if max_lag < 1:
        raise ValueError(f"d(X, Y) needs a lag window of at least 1 frame, got {max_lag}")
    rx = norm_autocorr(np.asarray(x)[start:], max_lag)
    ry = norm_autocorr(np.asarray(y)[start:], max_lag)
    first = 0 if include_zero else 1
    diff = rx[first:] - ry[first:]
    return float(np.mean(diff * diff))


def d_metric(
    x: np.ndarray, y: np.ndarray, teacher_period: int, window: DWindow = PAPER_WINDOW
) -> float:
    """d(X, Y) (Eq. 12) with the chosen window; teacher_period in frames."""
    n = min(len(x), len(y))
    max_lag = int(round(window.lag_factor * teacher_period))
    return d_lags(x[:n], y[:n], window.start_index(n), max_lag, window.include_zero)


def _full_autocorr_real(s: np.ndarray) -> np.ndarray:
    """Real part of the full autocorrelation, lags 0 … n−1 (unnormalised)."""
    n = len(s)
    size = 1 << (2 * n - 1).bit_length()
    spec = np.fft.fft(s, size)
    ac = np.fft.ifft(spec * np.conj(spec))[:n]
    return ac.real


def _limb_autocorrs(rows: np.ndarray, start: int, normalise: bool) -> np.ndarray:
    rows = np.atleast_2d(np.asarray(rows))[:, start:]
    out = np.empty(rows.shape, dtype=np.float64)
    for i, row in enumerate(rows):
        s = row - row.mean()
        ac = _full_autocorr_real(s)
        if normalise:
            ac = ac / ac[0] if ac[0] > 0 else np.zeros_like(ac)
        out[i] = ac
    return out


def _combined_autocorr(acs: np.ndarray, first: int) -> np.ndarray:
    """Sum over rows of ac[first:], leaving out rows whose maximum there is at ``first``."""
    total = np.zeros(max(0, acs.shape[1] - first))
    for ac in acs:
        seg = ac[first:]
        if len(seg) and int(np.argmax(seg)) != 0:
            total += seg
    return total


def published_autocorr_peak(rows: np.ndarray, start: int, min_lag: int) -> tuple[int, float]:
    """The study's peak routine, exactly (reference/README.md, metrics_cases).

    Per row: full autocorrelation of the mean-removed series (real part,
    unnormalised); a row whose maximum over lags min_lag+1 … sits on the first
    of them is left out; rows are summed. Returns (reported lag, height): the
    reported lag is one less than the true lag, and 0 when it equals
    ``min_lag`` (no peak).
    """
    total = _combined_autocorr(_limb_autocorrs(rows, start, normalise=False), min_lag + 1)
    if len(total) == 0:
        return 0, 0.0
    j = int(np.argmax(total))
    return (min_lag + j if j > 0 else 0), float(total[j])


@dataclass(frozen=True)
class Periodicity:
    """Period (frames, 0 = no peak), stability (peak height 0…1) and fundamental period (frames)."""

    period: int
    stability: float
    fundamental: int


PERIOD_CONVENTIONS = ("ours", "authors")


def periodicity(
    rows: np.ndarray, start: int = 0, min_lag: int | None = None, convention: str = "ours"
) -> Periodicity:
    """Period and stability of complex limb signals (rows: limbs, columns: frames).

    The study's rule on normalised autocorrelations: each row divided by its
    lag-0 value (real part), rows with no peak beyond ``min_lag`` left out,
    the others averaged over all rows; the period is the lag of the highest
    value over lags min_lag+1 … (the same lags the study searched, default
    min_lag 6 frames ≈ 0.1 s), reported as the true lag, and the stability
    is its height (0…1). The fundamental period is the shortest lag of a
    local peak at least 80 % as high as the highest one.

    convention "authors": the authors' autocorrelation routine searched from
    one lag later (min_lag + 2) and reported one frame less than the true lag
    (``published_autocorr_peak``); periods are then reported that way (0
    stays 0: no peak). "ours" (the default) reports the true lag.
    """
    if convention not in PERIOD_CONVENTIONS:
        raise ValueError(f"unknown period convention {convention!r}; expected {PERIOD_CONVENTIONS}")
    if min_lag is None:
        min_lag = int(math.floor(MIN_PERIOD_SECONDS / FRAME_SECONDS))
    shift = 1 if convention == "authors" else 0
    first = min_lag + 1 + shift
    acs = _limb_autocorrs(rows, start, normalise=True)
    curve = _combined_autocorr(acs, first) / acs.shape[0]
    if len(curve) == 0:
        return Periodicity(0, 0.0, 0)
    j = int(np.argmax(curve))
    height = float(curve[j])
    if j == 0:
        return Periodicity(0, height, 0)
    peaks, _ = find_peaks(curve[: j + 1])
    good = [int(p) for p in peaks if curve[p] >= 0.8 * height]
    fundamental = first + (good[0] if good else j)
    return Periodicity(period=first + j - shift, stability=height, fundamental=fundamental - shift)


@dataclass(frozen=True)
class LimbDelays:
    """Delay learning result for one limb: lags (frames) and mean peak height (−1: none)."""

    lags: tuple[int, ...]
    height: float


def cross_corr_lags(z: np.ndarray, s: np.ndarray, n_lags: int) -> np.ndarray:
    """c[k] = Σ_n z̃[n+k]·s̃[n] / len for k = 0 … n_lags−1, z̃, s̃ z-scored.

    This is ``numpy.correlate(z̃, s̃, "full") / len`` at indices len−1 … len+n_lags−2.
    """
    zz, ss = zscore(z), zscore(s)
    n = len(zz)
    out = np.zeros(n_lags)
    for k in range(min(n_lags, n)):
        out[k] = np.dot(zz[k:], ss[: n - k]) / n
    return out


def limb_delays(
    z_teacher: np.ndarray, steps: np.ndarray, period: int, distance: float = 0.05
) -> LimbDelays:
    """Delays from one limb's step train to the teacher input (Appendix A).

    Peaks of the cross-correlation over lags 0 … period−1 with height > 0,
    at least ⌈distance·period⌉ frames from a higher one; if none, the maximum
    when it is positive; otherwise no delay (height −1).
    """
    c = cross_corr_lags(z_teacher, steps, period)
    peaks, props = find_peaks(c, height=0, distance=max(1, math.ceil(distance * period)))
    if len(peaks):
        return LimbDelays(tuple(int(p) for p in peaks), float(np.mean(props["peak_heights"])))
    k = int(np.argmax(c))
    if c[k] > 0:
        return LimbDelays((k,), float(c[k]))
    return LimbDelays((), -1.0)
