"""Aircraft noise-certification metrics and sound-level-meter levels.

* **PNL** (perceived noise level, PNdB) of 1/3-octave band levels, 14 CFR Part 36 Appendix A section A36.4.2
  (identical to ICAO Annex 16 Vol. I Appendix 2 section 4.2): each of the 24 bands 50 Hz - 10 kHz is turned into
  perceived noisiness n [noy] by the mathematical formulation of the noy tables (A36.4.7, constants of
  Table A36-3), the noys are combined, ``N = 0.85 n_max + 0.15 sum n`` (A36.4.2.1(b)), and
  ``PNL = 40 + 33.22 lg N`` (A36.4.2.1(c)).
* **PNLT**, tone-corrected PNL, by the ten-step procedure of A36.4.3.1 and the tone-correction factors of
  Table A36-2: ``PNLT = PNL + C`` (A36.4.3.1(j)).
* **EPNL** of a PNLT history sampled at ``dt`` (0.5 s in the standard, A36.4.5.3): the maximum PNLTM (with the
  bandsharing adjustment of A36.4.4.2 when tone corrections are given) plus the duration correction
  ``D = 10 lg[(1/T) sum dt 10^(PNLT/10)] - PNLTM`` over the samples between the 10 dB-down points, T = 10 s
  (A36.4.5.2, A36.4.5.4): ``EPNL = PNLTM + D`` (A36.4.1.3(e)).
* **LAeq** and **LASmax**: the A-weighted equivalent continuous level and the maximum of the slow
  exponentially time-weighted level, tau = 1 s (IEC 61672-1:2013 Eqs. (2) and (7)), of a pressure signal;
  :func:`a_weighted_signal` applies the IEC 61672-1 A-weighting to a time signal.

Every function works on arrays with leading axes (observers, time steps) and the bands or samples on the
last axis. Levels are in dB re 20 uPa; noys, PNdB and EPNdB as the standard defines them.

The noy constants below are Table A36-3 of 14 CFR Part 36 Appendix A (Table A2-3 of ICAO Annex 16 Vol. I). The
CFR's text (e.g. the 2019 edition, p. 790) prints the formulation of A36.4.7 but the table only as an image, so
the primary table could not be read here. What is checked instead (tests/test_signal_certification.py): every
M(e) and M(d) follows from the break levels through the continuity of the formulation at SPL(b) and SPL(e)
(A36.4.7.2(c)) to the table's 6 decimals; SPL(a) is where lines (a) and (b) cross, within 0.06 dB; M(b) = M(c)
= lg 2 / 10 (noisiness doubling every 10 dB) where the standard says so. All 240 entries also equal an
independently typed copy (SQAT's ``NOY_FORMULATING_TABLE.m``, G. F. Greco 2023, via its Python port), and
the 120 break levels a second one; a third (pyNA) prints SPL(a) = 79.0 dB at 100 Hz, where the crossing of
the lines (79.85 dB) and both other copies give 79.9.
"""

from __future__ import annotations

import math

import numpy as np

from rotornoise.errors import InputError
from rotornoise.signal.weighting import a_weighting_db

__all__ = [
    "DURATION_T0",
    "HALF_SECOND",
    "PNL_BAND_CENTRES",
    "SLOW_TAU",
    "a_weighted_signal",
    "epnl",
    "laeq",
    "las_history",
    "lasmax",
    "noy",
    "pnl",
    "pnl_band_levels",
    "pnlt",
    "tone_correction",
]

# 14 CFR Part 36 Table A36-3 (ICAO Annex 16 Vol. I Table A2-3): band i = 1..24, nominal centre [Hz], SPL(a),
# SPL(b), SPL(c), SPL(d), SPL(e) [dB], M(b), M(c), M(d), M(e) [per dB]. SPL(a) = inf where the table has
# no discontinuity (bands 10-22; M(c) is then unused and listed as 0).
_TABLE_A36_3 = np.array([
    # f       SPL(a)  SPL(b) SPL(c) SPL(d) SPL(e)  M(b)      M(c)      M(d)      M(e)
    [50.0,    91.0,   64.0,  52.0,  49.0,  55.0,   0.043478, 0.030103, 0.079520, 0.058098],
    [63.0,    85.9,   60.0,  51.0,  44.0,  51.0,   0.040570, 0.030103, 0.068160, 0.058098],
    [80.0,    87.3,   56.0,  49.0,  39.0,  46.0,   0.036831, 0.030103, 0.068160, 0.052288],
    [100.0,   79.9,   53.0,  47.0,  34.0,  42.0,   0.036831, 0.030103, 0.059640, 0.047534],
    [125.0,   79.8,   51.0,  46.0,  30.0,  39.0,   0.035336, 0.030103, 0.053013, 0.043573],
    [160.0,   76.0,   48.0,  45.0,  27.0,  36.0,   0.033333, 0.030103, 0.053013, 0.043573],
    [200.0,   74.0,   46.0,  43.0,  24.0,  33.0,   0.033333, 0.030103, 0.053013, 0.040221],
    [250.0,   74.9,   44.0,  42.0,  21.0,  30.0,   0.032051, 0.030103, 0.053013, 0.037349],
    [315.0,   94.6,   42.0,  41.0,  18.0,  27.0,   0.030675, 0.030103, 0.053013, 0.034859],
    [400.0,   np.inf, 40.0,  40.0,  16.0,  25.0,   0.030103, 0.0,      0.053013, 0.034859],
    [500.0,   np.inf, 40.0,  40.0,  16.0,  25.0,   0.030103, 0.0,      0.053013, 0.034859],
    [630.0,   np.inf, 40.0,  40.0,  16.0,  25.0,   0.030103, 0.0,      0.053013, 0.034859],
    [800.0,   np.inf, 40.0,  40.0,  16.0,  25.0,   0.030103, 0.0,      0.053013, 0.034859],
    [1000.0,  np.inf, 40.0,  40.0,  16.0,  25.0,   0.030103, 0.0,      0.053013, 0.034859],
    [1250.0,  np.inf, 38.0,  38.0,  15.0,  23.0,   0.030103, 0.0,      0.059640, 0.034859],
    [1600.0,  np.inf, 34.0,  34.0,  12.0,  21.0,   0.029960, 0.0,      0.053013, 0.040221],
    [2000.0,  np.inf, 32.0,  32.0,  9.0,   18.0,   0.029960, 0.0,      0.053013, 0.037349],
    [2500.0,  np.inf, 30.0,  30.0,  5.0,   15.0,   0.029960, 0.0,      0.047712, 0.034859],
    [3150.0,  np.inf, 29.0,  29.0,  4.0,   14.0,   0.029960, 0.0,      0.047712, 0.034859],
    [4000.0,  np.inf, 29.0,  29.0,  5.0,   14.0,   0.029960, 0.0,      0.053013, 0.034859],
    [5000.0,  np.inf, 30.0,  30.0,  6.0,   15.0,   0.029960, 0.0,      0.053013, 0.034859],
    [6300.0,  np.inf, 31.0,  31.0,  10.0,  17.0,   0.029960, 0.0,      0.068160, 0.037349],
    [8000.0,  44.3,   37.0,  34.0,  17.0,  23.0,   0.042285, 0.029960, 0.079520, 0.037349],
    [10000.0, 50.7,   41.0,  37.0,  21.0,  29.0,   0.042285, 0.029960, 0.059640, 0.043573],
])
PNL_BAND_CENTRES = _TABLE_A36_3[:, 0].copy()  # Hz, nominal centres of the 24 bands of A36.4.2.1(a)
PNL_BAND_CENTRES.setflags(write=False)
_SPL_A, _SPL_B, _SPL_C, _SPL_D, _SPL_E = (_TABLE_A36_3[:, j] for j in range(1, 6))
_M_B, _M_C, _M_D, _M_E = (_TABLE_A36_3[:, j] for j in range(6, 10))

PNL_OFFSET = 40.0  # PNdB, A36.4.2.1(c): PNL = 40.0 + 33.22 lg N
PNL_SLOPE = 33.22  # PNdB per decade of noy, A36.4.2.1(c) (= 10 / lg 2 to the standard's 4 digits)
NOY_MAX_WEIGHT = 0.85  # A36.4.2.1(b): N = 0.85 n(k) + 0.15 sum n(i, k)
NOY_SUM_WEIGHT = 0.15
TONE_FIRST_BAND = 3  # A36.4.3.1(a): slopes start at band 3 (80 Hz)
SLOPE_CHANGE_LIMIT = 5.0  # dB, A36.4.3.1(b): encircle slopes whose change exceeds 5 dB
TONE_F_MIN = 1.5  # dB, A36.4.3.1(h): only level differences F >= 1.5 dB are noted
TONE_C_MAX = 20.0 / 3.0  # dB, the largest tone correction of Table A36-2 (F >= 20 dB, 500 Hz - 5 kHz)
DURATION_T0 = 10.0  # s, normalising time T of the duration correction (A36.4.5.4)
HALF_SECOND = 0.5  # s, the standard's PNLT sampling interval dt (A36.4.5.3(a))
DOWN_POINTS = 10.0  # dB, the duration correction integrates PNLT above PNLTM - 10 dB (A36.4.5.1)
BANDSHARING_HALF_WINDOW = 1.0  # s, A36.4.4.2: average of C(k) over +-1 s about PNLTM (five 0.5-s samples)
SLOW_TAU = 1.0  # s, time constant of the IEC 61672-1 "slow" (S) time weighting (section 5.8.1)


def _levels(spl, what: str = "band levels") -> np.ndarray:
    spl = np.asarray(spl, dtype=float)
    if not np.all(np.isfinite(spl)):
        raise InputError(f"{what} must be finite dB values")
    return spl


def _pnl_bands(spl) -> np.ndarray:
    spl = _levels(spl)
    if spl.shape[-1:] != (24,):
        raise InputError(f"PNL needs the 24 one-third octave bands 50 Hz - 10 kHz on the last axis, got shape "
                         f"{spl.shape} (use pnl_band_levels to pick them from a band spectrum)")
    return spl


def noy(spl) -> np.ndarray:
    """Perceived noisiness n [noy] of the 24 one-third octave band levels, 14 CFR Part 36 A36.4.7.3.

    With the constants of Table A36-3 (band i on the last axis)::

        SPL >= SPL(a):           n = 10^(M(c) (SPL - SPL(c)))        (a)
        SPL(b) <= SPL < SPL(a):  n = 10^(M(b) (SPL - SPL(b)))        (b)
        SPL(e) <= SPL < SPL(b):  n = 0.3 10^(M(e) (SPL - SPL(e)))    (c)
        SPL(d) <= SPL < SPL(e):  n = 0.1 10^(M(d) (SPL - SPL(d)))    (d)
        SPL < SPL(d):            n = 0

    Parameters
    ----------
    spl : array_like, shape (..., 24)
        Band levels of the bands 50 Hz ... 10 kHz [dB re 20 uPa].
    """
    spl = _pnl_bands(spl)
    n = np.zeros_like(spl)
    d = (spl >= _SPL_D) & (spl < _SPL_E)
    e = (spl >= _SPL_E) & (spl < _SPL_B)
    b = (spl >= _SPL_B) & (spl < _SPL_A)
    c = spl >= _SPL_A
    with np.errstate(over="ignore"):
        n = np.where(d, 0.1 * 10.0 ** (_M_D * (spl - _SPL_D)), n)
        n = np.where(e, 0.3 * 10.0 ** (_M_E * (spl - _SPL_E)), n)
        n = np.where(b, 10.0 ** (_M_B * (spl - _SPL_B)), n)
        n = np.where(c, 10.0 ** (_M_C * (spl - _SPL_C)), n)
    return n


def pnl(spl) -> np.ndarray:
    """Perceived noise level PNL [PNdB] of the 24 one-third octave band levels, 14 CFR Part 36 A36.4.2.1.

    ``N = 0.85 n_max + 0.15 sum_i n_i`` (step 2) and ``PNL = 40 + 33.22 lg N`` (step 3). A spectrum with no
    noisiness at all (every band below SPL(d)) has N = 0 and no finite PNL; it is given the floor of
    :data:`rotornoise.signal.levels.SPL_FLOOR_DB` (-100 PNdB) so that outputs never hold -inf.

    Parameters
    ----------
    spl : array_like, shape (..., 24)
        Band levels of the bands 50 Hz ... 10 kHz [dB re 20 uPa].
    """
    from rotornoise.signal.levels import SPL_FLOOR_DB

    n = noy(spl)
    total = NOY_MAX_WEIGHT * n.max(axis=-1) + NOY_SUM_WEIGHT * n.sum(axis=-1)
    floor = 10.0 ** ((SPL_FLOOR_DB - PNL_OFFSET) / PNL_SLOPE)
    return PNL_OFFSET + PNL_SLOPE * np.log10(np.maximum(total, floor))


def tone_correction(spl) -> np.ndarray:
    """Tone-correction factor C [dB] of one-third octave spectra, the ten steps of 14 CFR Part 36 A36.4.3.1.

    Bands are numbered i = 1..24 (50 Hz ... 10 kHz); the procedure uses bands 3..24:

    1. slopes ``s(i) = SPL(i) - SPL(i-1)`` for i = 4..24 (s(3) has no value);
    2. encircle ``s(i)`` where ``|s(i) - s(i-1)| > 5`` dB;
    3. encircle ``SPL(i)`` if the encircled ``s(i)`` is positive and greater than ``s(i-1)``; encircle
       ``SPL(i-1)`` if the encircled ``s(i)`` is zero or negative and ``s(i-1)`` is positive;
    4. ``SPL'(i) = (SPL(i-1) + SPL(i+1)) / 2`` for encircled bands below 24, ``SPL'(24) = SPL(23) + s(23)``
       for band 24, ``SPL' = SPL`` elsewhere;
    5. slopes ``s'(i) = SPL'(i) - SPL'(i-1)`` for i = 4..24, ``s'(3) = s'(4)``, ``s'(25) = s'(24)``;
    6. ``sbar(i) = (s'(i) + s'(i+1) + s'(i+2)) / 3`` for i = 3..23;
    7. background ``SPL''(3) = SPL(3)``, ``SPL''(i) = SPL''(i-1) + sbar(i-1)`` for i = 4..24;
    8. ``F(i) = SPL(i) - SPL''(i)``, kept where F >= 1.5 dB;
    9. ``C(i)`` from F(i) and Table A36-2 (bands 3..24): for 50 <= f < 500 Hz and 5 < f <= 10 kHz
       ``C = F/3 - 1/2`` (1.5 <= F < 3), ``F/6`` (3 <= F < 20), ``3 1/3`` (F >= 20); for 500 <= f <= 5000 Hz
       ``C = 2F/3 - 1``, ``F/3``, ``6 2/3``;
    10. ``C = max_i C(i)``.

    One compiled pass per spectrum (:func:`rotornoise.signal.kernels.tone_correction`).

    Parameters
    ----------
    spl : array_like, shape (..., 24)
        Band levels of the bands 50 Hz ... 10 kHz [dB re 20 uPa].

    Returns
    -------
    ndarray, shape (...)
        C [dB], >= 0.
    """
    from rotornoise.signal.kernels import tone_correction as compiled

    spl = _pnl_bands(spl)
    centre = PNL_BAND_CENTRES[TONE_FIRST_BAND - 1:]
    mid = (centre >= 500.0) & (centre <= 5000.0)  # Table A36-2's middle range
    L = spl[..., TONE_FIRST_BAND - 1:].reshape(-1, centre.size)  # bands 3..24
    return compiled(L, mid, SLOPE_CHANGE_LIMIT, TONE_F_MIN, TONE_C_MAX).reshape(spl.shape[:-1])


def pnlt(spl) -> np.ndarray:
    """Tone-corrected perceived noise level PNLT = PNL + C [PNdB], 14 CFR Part 36 A36.4.3.1(j).

    Parameters
    ----------
    spl : array_like, shape (..., 24)
        Band levels of the bands 50 Hz ... 10 kHz [dB re 20 uPa].
    """
    return pnl(spl) + tone_correction(spl)


def _down_point_range(history: np.ndarray, threshold: float) -> tuple[int, int]:
    """First and last sample of the duration integral, A36.4.5.2 and A36.4.5.5: the first and the last crossing
    of PNLTM - 10 dB over the whole record (with several peaks, the limits that give the longest duration, so
    dips below the threshold between the peaks are integrated too), each moved to the sample nearest the
    threshold (A36.4.5.2: the time interval "to the nearest dt")."""
    above = np.flatnonzero(history >= threshold)
    k1, k2 = int(above[0]), int(above[-1])
    if k1 > 0 and abs(history[k1 - 1] - threshold) < abs(history[k1] - threshold):
        k1 -= 1
    if k2 < history.size - 1 and abs(history[k2 + 1] - threshold) < abs(history[k2] - threshold):
        k2 += 1
    return k1, k2


def epnl(pnlt_history, dt: float = HALF_SECOND, tone_corrections=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Effective perceived noise level of PNLT histories, 14 CFR Part 36 A36.4.4-A36.4.5.

    ``EPNL = PNLTM + D`` with ``D = 10 lg[(1/T) sum_k dt 10^(PNLT(k)/10)] - PNLTM``, T = 10 s, the sum over
    the samples from the first to the last 10 dB-down point (the samples nearest PNLTM - 10 dB, A36.4.5.2; with
    several peaks the first and the last crossing, the longest duration, A36.4.5.5); for dt = 0.5 s this is
    ``10 lg sum 10^(PNLT/10) - PNLTM - 13`` (A36.4.5.4). With ``tone_corrections``, PNLTM gets the bandsharing
    adjustment of A36.4.4.2: if C at PNLTM is below the average of C over the samples within +-1 s of it (five
    samples at the standard's 0.5 s, nine at 0.25 s), PNLTM is raised by the difference.

    A record that does not fall 10 dB below its maximum at one end is integrated to that end (the EPNL is
    then a lower bound); the caller can check ``pnlt_history`` at the ends.

    Parameters
    ----------
    pnlt_history : array_like, shape (..., n_k)
        PNLT(k) at equal steps [PNdB], time on the last axis.
    dt : float
        Sampling interval [s] (0.5 s in the standard; shorter only with approved limits, A36.4.5.3(b)).
    tone_corrections : array_like, shape (..., n_k), optional
        C(k) [dB] of the same samples (for the bandsharing adjustment).

    Returns
    -------
    epnl, pnltm, duration_correction : ndarray, shape (...)
        EPNL [EPNdB], PNLTM [PNdB] and D [dB].
    """
    history = _levels(pnlt_history, "PNLT histories")
    dt = float(dt)
    if not (np.isfinite(dt) and dt > 0):
        raise InputError(f"PNLT sampling interval must be > 0 s, got {dt}")
    if history.ndim < 1 or history.shape[-1] < 1:
        raise InputError("EPNL needs at least one PNLT sample on the last axis")
    corr = None if tone_corrections is None else np.broadcast_to(_levels(tone_corrections, "tone corrections"),
                                                                 history.shape)
    flat = history.reshape(-1, history.shape[-1])
    flat_c = None if corr is None else corr.reshape(flat.shape)
    out_e, out_m, out_d = (np.empty(flat.shape[0]) for _ in range(3))
    half = int(math.floor(BANDSHARING_HALF_WINDOW / dt + 1e-9))  # samples within +-1 s of PNLTM
    for j, h in enumerate(flat):
        k_max = int(np.argmax(h))
        pnltm = float(h[k_max])
        k1, k2 = _down_point_range(h, pnltm - DOWN_POINTS)
        seg = h[k1:k2 + 1]
        d = 10.0 * math.log10(dt / DURATION_T0 * float(np.sum(10.0 ** ((seg - pnltm) / 10.0))))
        if flat_c is not None:
            window = flat_c[j, max(0, k_max - half):k_max + half + 1]
            pnltm += max(0.0, float(np.mean(window)) - float(flat_c[j, k_max]))
        out_m[j] = pnltm
        out_d[j] = d
        out_e[j] = pnltm + d
    shape = history.shape[:-1]
    return out_e.reshape(shape), out_m.reshape(shape), out_d.reshape(shape)


def pnl_band_levels(centres, band_msp) -> np.ndarray:
    """The 24 band levels of A36.4.2.1 [dB] picked from a 1/3-octave band spectrum.

    Parameters
    ----------
    centres : array_like, shape (n_b,)
        Band centres (exact or nominal) of IEC 61260-1 base-10 1/3-octave bands [Hz].
    band_msp : array_like, shape (..., n_b)
        Band mean-square pressures [Pa^2].

    Raises
    ------
    InputError
        If a band 50 Hz ... 10 kHz is missing.
    """
    from rotornoise.signal.decibels import SPL_FLOOR_DB, level_db

    centres = np.asarray(centres, dtype=float)
    msp = np.asarray(band_msp, dtype=float)
    if msp.shape[-1:] != centres.shape:
        raise InputError("one band mean-square pressure per band centre expected on the last axis")
    idx = np.array([int(np.argmin(np.abs(np.log(centres / f)))) for f in PNL_BAND_CENTRES])
    ratio = np.abs(np.log(centres[idx] / PNL_BAND_CENTRES))
    if np.any(ratio > np.log(10.0 ** (1.0 / 60.0))):  # more than 1/6 of a 1/3 octave from the nominal centre
        missing = ", ".join(f"{f:g}" for f in PNL_BAND_CENTRES[ratio > np.log(10.0 ** (1.0 / 60.0))])
        raise InputError(f"PNL needs the 1/3-octave bands 50 Hz - 10 kHz; missing: {missing} Hz "
                         "(set the band range to cover 45 Hz - 11.2 kHz)")
    return level_db(msp[..., idx], SPL_FLOOR_DB)


def a_weighted_signal(p, sample_rate: float) -> np.ndarray:
    """A-weighted pressure signal: the record filtered by the IEC 61672-1 A-weighting magnitude (Eq. E.6).

    Zero-phase filtering in the frequency domain (``rfft``, gain ``10^(A(f)/20)``, ``irfft``) of the record
    zero-padded by its own length, so the filter does not wrap the end of the record onto its start. A
    zero-phase filter has the same level at every frequency as the standard's minimum-phase one, so
    energy-based levels (LAeq, SEL) are the same; a level after exponential time weighting can differ in its
    first milliseconds by the filter's phase, not at all for stationary signals.

    Parameters
    ----------
    p : array_like, shape (..., n_t)
        Pressure [Pa], time on the last axis.
    sample_rate : float
        [Hz].
    """
    p = _signal(p, sample_rate)
    n = p.shape[-1]
    n_fft = 2 * n
    gain = 10.0 ** (a_weighting_db(np.fft.rfftfreq(n_fft, 1.0 / sample_rate)) / 20.0)
    return np.fft.irfft(np.fft.rfft(p, n_fft, axis=-1) * gain, n_fft, axis=-1)[..., :n]


def _signal(p, sample_rate) -> np.ndarray:
    p = np.asarray(p, dtype=float)
    if p.ndim < 1 or p.shape[-1] < 2 or not np.all(np.isfinite(p)):
        raise InputError("a pressure signal needs at least 2 finite samples on its last axis")
    if not (np.isfinite(sample_rate) and sample_rate > 0):
        raise InputError(f"sample rate must be > 0 Hz, got {sample_rate}")
    return p


def laeq(p_a, sample_rate: float) -> np.ndarray:
    """Equivalent continuous level ``10 lg(mean(p_A^2) / p_ref^2)`` [dB] of an (A-weighted) pressure signal,
    IEC 61672-1:2013 Eq. (2) over the whole record.

    Parameters
    ----------
    p_a : array_like, shape (..., n_t)
        A-weighted pressure [Pa] (:func:`a_weighted_signal`).
    sample_rate : float
        [Hz].
    """
    from rotornoise.signal.decibels import SPL_FLOOR_DB, level_db

    p_a = _signal(p_a, sample_rate)
    return level_db(np.mean(p_a**2, axis=-1), SPL_FLOOR_DB)


def las_history(p_a, sample_rate: float, tau: float = SLOW_TAU) -> np.ndarray:
    """Exponentially time-weighted level L_AS(t) [dB] of an A-weighted pressure signal, IEC 61672-1 Eq. (7)::

        L(t) = 10 lg[ (1/tau) int_{-inf}^{t} p_A^2(xi) e^{-(t - xi)/tau} d xi / p_ref^2 ]

    evaluated exactly for a signal whose square is constant over each sample step:
    ``y_n = a y_{n-1} + (1 - a) p_n^2``, ``a = exp(-dt / tau)``, starting from silence.

    Parameters
    ----------
    p_a : array_like, shape (..., n_t)
        A-weighted pressure [Pa].
    sample_rate : float
        [Hz].
    tau : float
        Time constant [s]; 1 s is "slow" (S), 0.125 s "fast" (F) (IEC 61672-1 section 5.8.1).
    """
    from scipy.signal import lfilter

    from rotornoise.signal.decibels import SPL_FLOOR_DB, level_db

    p_a = _signal(p_a, sample_rate)
    if not (np.isfinite(tau) and tau > 0):
        raise InputError(f"time constant must be > 0 s, got {tau}")
    a = math.exp(-1.0 / (sample_rate * tau))
    y = lfilter([1.0 - a], [1.0, -a], p_a**2, axis=-1)
    return level_db(np.maximum(y, 0.0), SPL_FLOOR_DB)


def lasmax(p_a, sample_rate: float, tau: float = SLOW_TAU) -> np.ndarray:
    """Maximum slow time-weighted A level LASmax [dB] of an A-weighted pressure signal (:func:`las_history`).

    Parameters
    ----------
    p_a : array_like, shape (..., n_t)
        A-weighted pressure [Pa].
    sample_rate : float
        [Hz].
    tau : float
        Time constant [s] (1 s: slow).
    """
    return las_history(p_a, sample_rate, tau).max(axis=-1)

