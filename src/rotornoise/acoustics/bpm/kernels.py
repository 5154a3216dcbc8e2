"""Compiled (numba) kernels of the BPM levels evaluated on rotor arrays (element x observer x azimuth x band): every
per-segment mechanism level in one pass (:func:`segment_levels`: TBL-TE pressure side, suction side and
angle of attack, RP-1218 Eqs. (25)-(30) with the shapes ``A``, Eqs. (35)-(40), and ``B``, Eqs. (41)-(46); LBL-VS,
Eq. (53) with ``G_1``, Eq. (57); bluntness, Eq. (70) with ``G_5``, Eqs. (75)-(82)) and the energy sum over elements
and azimuths (:func:`revolution_sum`); :func:`segment_sums` fuses the two for a rotor's mechanisms (the same
numbers, no level array stored).

The per-segment terms (scaling terms, amplitudes, interpolation factors, Strouhal offsets) come from
:func:`rotornoise.acoustics.bpm.tblte.tblte_terms`, :func:`~rotornoise.acoustics.bpm.lblvs.lblvs_terms` and
:func:`~rotornoise.acoustics.bpm.bluntness.bluntness_terms` (numpy, one value per segment); here only what depends
on the frequency is evaluated per point, with its branch chosen by ``if``, in the order of the numpy reference
functions (``tblte_log``, ``lblvs_log``, ``bluntness_log``, which tests/test_bpm_kernels.py compares to), so that
the two agree to round-off. Each segment's terms are read once (one row per term, one column per segment) and its bands
evaluated in the inner loop.

The energies ``10^(L / 10)`` of :func:`segment_sums` go through :func:`exp_batch`, an exponential of a segment's
levels in one branch-free loop that the compiler turns into vector instructions (Cody and Waite's reduction
``x = k ln 2 + r``, ``|r| <= ln(2) / 2``, with ``ln 2`` split in two parts so that ``k ln 2`` is exact, and the Taylor
polynomial of ``e^r`` to degree 13, whose remainder ``|r|^14 / 14!`` is below 2e-18; ``2^k`` built in the exponent
bits: W. J. Cody and W. Waite (1980), *Software Manual for the Elementary Functions*, ch. 6). Within 1 ulp of the C
library's ``exp`` (``tests/test_bpm_kernels.py``, 3 million arguments) and three times faster here (1.3 against
3.7 ns): five exponentials per element x blade position x observer x band were three quarters of a source noise
sphere's time. Arguments below -708 (levels below -3 075 dB, and the ``-inf`` of mechanisms that do not apply)
give 0.

Compiled lazily on first call and cached on disk (``cache=True``); plain IEEE arithmetic (no ``fastmath``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["segment_levels", "segment_sums", "revolution_sum", "exp_batch"]


_LOG2E = 1.4426950408889634  # 1 / ln 2
_LN2_HI = 6.93147180369123816490e-01  # ln 2, upper part: k _LN2_HI is exact for |k| < 2^11
_LN2_LO = 1.90821492927058770002e-10  # ln 2 - _LN2_HI
_SHIFTER = 6755399441055744.0  # 1.5 2^52: x + _SHIFTER rounds x to an integer held in the low mantissa bits
_SHIFTER_BITS = 4843621399236968448  # the bits of _SHIFTER
_EXP_LOW = -708.0  # below: 0 (e^-708 = 3.3e-308, the smallest normal double is 2.2e-308)


@njit(cache=True, nogil=True)
def exp_batch(x, bits, out):
    """``out[i] = exp(x[i])`` for the finite or ``-inf`` arguments ``x`` (n,), within 1 ulp (module docstring);
    ``bits`` (n,) float scratch. Arguments below -708 give 0, above 709 are clamped there."""
    n = x.shape[0]
    for i in range(n):
        v = min(max(x[i], _EXP_LOW), 709.0)
        t = v * _LOG2E + _SHIFTER
        k = t - _SHIFTER  # round(v / ln 2)
        r = (v - k * _LN2_HI) - k * _LN2_LO
        p = 1.0 / 6227020800.0  # Taylor coefficients 1/13! ... 1/0!, Horner
        p = p * r + 1.0 / 479001600.0
        p = p * r + 1.0 / 39916800.0
        p = p * r + 1.0 / 3628800.0
        p = p * r + 1.0 / 362880.0
        p = p * r + 1.0 / 40320.0
        p = p * r + 1.0 / 5040.0
        p = p * r + 1.0 / 720.0
        p = p * r + 1.0 / 120.0
        p = p * r + 1.0 / 24.0
        p = p * r + 1.0 / 6.0
        p = p * r + 0.5
        p = p * r + 1.0
        p = p * r + 1.0
        bits[i] = t
        out[i] = p if x[i] >= _EXP_LOW else 0.0
    k_bits = bits.view(np.int64)
    for i in range(n):
        k_bits[i] = (k_bits[i] - _SHIFTER_BITS + 1023) << 52  # 2^k: the biased exponent k + 1023
    scale = k_bits.view(np.float64)
    for i in range(n):
        out[i] *= scale[i]


@njit(cache=True, nogil=True, inline="always")
def _branch(a, top, a_1, l_0, l_1, a_2, c_3, c_2, c_1, c_0):
    # Eqs. (35), (36), (41), (42): a < a_1 peak branch, a <= a_2 line, above the cubic.
    if a < a_1:
        return top
    if a <= a_2:
        return a * l_0 + l_1
    return ((a * c_3 + c_2) * a + c_1) * a + c_0


@njit(cache=True, nogil=True, inline="always")
def _blended(x, ratio, peak, lo, hi):
    # S_min(|x|) + R (S_max(|x|) - S_min(|x|)) with the shared peak branch sqrt(p_0 - 886.788 a^2) - p_1.
    a = abs(x)
    top = math.sqrt(max(peak[0] - a * 886.788 * a, 0.0)) - peak[1]
    s_lo = _branch(a, top, lo[0], lo[1], lo[2], lo[3], lo[4], lo[5], lo[6], lo[7])
    s_hi = _branch(a, top, hi[0], hi[1], hi[2], hi[3], hi[4], hi[5], hi[6], hi[7])
    return s_lo + ratio * (s_hi - s_lo)


@njit(cache=True, nogil=True, inline="always")
def _g1(x, breaks):
    # Eq. (57) in x = log10(St'/St'_peak).
    if x <= breaks[0]:
        return 39.8 * x - 11.12
    if x <= breaks[1]:
        return 98.409 * x + 2.0
    if x <= breaks[2]:
        return -5.076 + math.sqrt(max(2.484 - 506.25 * x * x, 0.0))
    if x <= breaks[3]:
        return -98.409 * x + 2.0
    return -39.8 * x - 11.12


@njit(cache=True, nogil=True, inline="always")
def _g5_14(eta, mu, m, eta_0, k):
    # Eq. (76): the Psi = 14 deg shape in its four ranges of eta.
    if eta < eta_0:
        return m * eta + k
    if eta < 0.0:
        return 2.5 * math.sqrt(max(1.0 - (eta / mu) ** 2, 0.0)) - 2.5
    if eta < 0.03616:
        return math.sqrt(max(1.5625 - 1194.99 * eta * eta, 0.0)) - 1.25
    return -155.543 * eta + 4.375


@njit(cache=True, nogil=True, inline="always")
def _one_segment(q, log10_f, tb, a_fit, b_fit, lv, laminar, g1_breaks, bt, blunt, g5, cap, do_lblvs, do_blunt, dst):
    # dst[m, f]: m = TBL-TE p, s, alpha, LBL-VS, bluntness of segment q, f band. Rows of tb: stalled (0/1),
    # scale_p, scale_s, scale_s_low, off_p, off_s, off_s2, k1m3, d_k1, k2, a_R, b_R, a_R_stall; of lv: scale, off,
    # peak; of bt: scale, g4, off, psi_deg; of g5: mu, m, eta_0, k at the modified ratio of Eq. (82), then at
    # h/delta*_avg. The segment's terms are read once, then its bands evaluated.
    a_peak, a_lo, a_hi = a_fit[0:2], a_fit[2:10], a_fit[10:18]
    b_peak, b_lo, b_hi = b_fit[0:2], b_fit[2:10], b_fit[10:18]
    n_f = log10_f.shape[1]
    stalled = tb[0, q] > 0.5
    scale_p, scale_s, scale_s_low = tb[1, q], tb[2, q], tb[3, q]
    off_p, off_s, off_s2 = tb[4, q], tb[5, q], tb[6, q]
    k1m3, d_k1, k2 = tb[7, q], tb[8, q], tb[9, q]
    a_R, b_R, a_R_stall = tb[10, q], tb[11, q], tb[12, q]
    for m in range(n_f):
        lf = log10_f[q, m]
        if stalled:  # Eqs. (28)-(30)
            dst[0, m] = -np.inf
            dst[1, m] = -np.inf
            dst[2, m] = scale_s_low + _blended(lf + off_s2, a_R_stall, a_peak, a_lo, a_hi) + k2
        else:  # Eqs. (25)-(27)
            dst[0, m] = scale_p + _blended(lf + off_p, a_R, a_peak, a_lo, a_hi) + k1m3 + d_k1
            dst[1, m] = scale_s + _blended(lf + off_s, a_R, a_peak, a_lo, a_hi) + k1m3
            dst[2, m] = scale_s + _blended(lf + off_s2, b_R, b_peak, b_lo, b_hi) + k2
    if do_lblvs:  # Eq. (53)
        on = laminar[q]
        scale, off, peak = lv[0, q], lv[1, q], lv[2, q]
        for m in range(n_f):
            dst[3, m] = scale + _g1(log10_f[q, m] + off, g1_breaks) + peak if on else -np.inf
    if do_blunt:  # Eq. (70), G_5 by Eq. (75) with the Appendix D limits
        on = blunt[q]
        scale, g4, off, psi_deg = bt[0, q], bt[1, q], bt[2, q], bt[3, q]
        mu_0, m_0, e_0, k_0 = g5[0, q], g5[1, q], g5[2, q], g5[3, q]
        mu_14, m_14, e_14, k_14 = g5[4, q], g5[5, q], g5[6, q], g5[7, q]
        for m in range(n_f):
            if not on:
                dst[4, m] = -np.inf
                continue
            e = log10_f[q, m] + off
            g_0 = _g5_14(e, mu_0, m_0, e_0, k_0)
            g_14 = _g5_14(e, mu_14, m_14, e_14, k_14)
            g = min(g_0 + 0.0714 * psi_deg * (g_14 - g_0), 0.0)
            g = min(g, _g5_14(e, cap[0], cap[1], cap[2], cap[3]))
            dst[4, m] = scale + g4 + g


@njit(cache=True, nogil=True)
def _segment_levels(log10_f, tb, a_fit, b_fit, lv, laminar, g1_breaks, bt, blunt, g5, cap, do_lblvs, do_blunt, out):
    # out[m, s, f]: the levels of :func:`_one_segment` of every segment s.
    for q in range(log10_f.shape[0]):
        _one_segment(q, log10_f, tb, a_fit, b_fit, lv, laminar, g1_breaks, bt, blunt, g5, cap, do_lblvs, do_blunt,
                     out[:, q, :])


@njit(cache=True, nogil=True)
def _segment_sums(log10_f, tb, a_fit, b_fit, lv, laminar, g1_breaks, bt, blunt, g5, cap, do_lblvs, do_blunt,
                  weight, n_o, n_n, out):
    # out[m, o, f] = sum_e sum_n weight[q] 10^(L_m[q, f] / 10) with q = (e n_o + o) n_n + n: the levels of
    # :func:`_one_segment` summed as :func:`_revolution_sum` sums them (the same terms in the same order, each
    # energy by exp_batch, within 1 ulp), without storing them; LBL-VS (m = 3) and bluntness (m = 4) only when
    # computed (0 otherwise).
    n_f = log10_f.shape[1]
    c = math.log(10.0) / 10.0
    n_m = 5 if do_blunt else (4 if do_lblvs else 3)  # the rows computed (a row not computed stays -inf: 0)
    dst = np.full((5, n_f), -np.inf)
    arg = np.empty(n_m * n_f)
    bits = np.empty(n_m * n_f)
    energy = np.empty(n_m * n_f)
    out[:, :, :] = 0.0
    for q in range(log10_f.shape[0]):
        _one_segment(q, log10_f, tb, a_fit, b_fit, lv, laminar, g1_breaks, bt, blunt, g5, cap, do_lblvs, do_blunt,
                     dst)
        for m in range(n_m):
            for f in range(n_f):
                arg[m * n_f + f] = dst[m, f] * c
        exp_batch(arg, bits, energy)
        o = (q // n_n) % n_o
        w = weight[q]
        for m in range(n_m):
            for f in range(n_f):
                out[m, o, f] += w * energy[m * n_f + f]


@njit(cache=True, nogil=True)
def _revolution_sum(level_db, weight, out):
    # out[o, f] = sum_e sum_n weight[e, o, n] 10^(level_db[e, o, n, f] / 10), one pass, no 4-D temporary.
    n_e, n_o, n_n, n_f = level_db.shape
    c = math.log(10.0) / 10.0
    out[:, :] = 0.0
    for e in range(n_e):
        for o in range(n_o):
            for n in range(n_n):
                w = weight[e, o, n]
                for f in range(n_f):
                    out[o, f] += w * math.exp(level_db[e, o, n, f] * c)


def revolution_sum(level_db, weight) -> np.ndarray:
    """``sum_e sum_n w_eon 10^(L_eonf / 10)``, shape (O, F), of levels ``level_db`` (E, O, N, F) [dB] and weights
    ``weight`` (E, O, N) [-]: the energy sum of :func:`rotornoise.acoustics.bpm.rotor.rotor_broadband` over
    elements and azimuths (in units of the levels' reference pressure squared)."""
    level_db = np.ascontiguousarray(np.broadcast_to(np.asarray(level_db, dtype=float),
                                                    np.shape(weight) + np.shape(level_db)[-1:]))
    out = np.empty((level_db.shape[1], level_db.shape[3]))
    _revolution_sum(level_db, np.ascontiguousarray(weight, dtype=float), out)
    return out


def _fit(peak, fit_min, fit_max) -> np.ndarray:
    # (peak curvature, offset), then per curve (a_1, line slope, intercept, a_2, cubic c_3, c_2, c_1, c_0).
    return np.array([*peak, fit_min[0], *fit_min[1], fit_min[2], *fit_min[3], fit_max[0], *fit_max[1], fit_max[2],
                     *fit_max[3]], dtype=float)


def _kernel_arguments(log10_f, tblte, lblvs, laminar, bluntness):
    """The compiled kernels' arguments (all but the output) of :func:`segment_levels`'s inputs, and the broadcast
    shape of the levels."""
    from rotornoise.acoustics.bpm import bluntness as bl_module
    from rotornoise.acoustics.bpm import lblvs as lv_module
    from rotornoise.acoustics.bpm import tblte as tb_module

    tb_names = ("stalled", "scale_p", "scale_s", "scale_s_low", "off_p", "off_s", "off_s2", "k1m3", "d_k1", "k2",
                "a_R", "b_R", "a_R_stall")
    terms = [tblte[n] for n in tb_names]
    if lblvs is not None:
        terms += [lblvs[n] for n in ("scale", "off", "peak")] + [laminar]
    if bluntness is not None:
        x = bluntness["x"]
        g5 = [*bl_module._G_5_parameters(6.724 * x * x - 4.019 * x + 1.107), *bl_module._G_5_parameters(x)]
        terms += [bluntness[n] for n in ("scale", "g4", "off", "psi_deg", "blunt")] + g5
    shape = np.broadcast_shapes(np.shape(log10_f), *(np.shape(t) for t in terms))
    shape = shape or (1,)
    segments = shape[:-1]
    n_f, n_s = shape[-1], int(np.prod(segments))

    def per_segment(t):  # the term without its band axis (which must be of length 1)
        t = np.asarray(t)
        t = t.reshape((1,) * (len(shape) - t.ndim) + t.shape)
        if t.shape[-1] != 1:
            raise ValueError("the per-segment terms must not vary along the band axis (last axis of length 1)")
        return np.broadcast_to(t[..., 0], segments)

    def rows(terms, dtype=float):  # (k, n_s) contiguous: each term once per segment
        out = np.empty((len(terms), n_s), dtype=dtype)
        for i, t in enumerate(terms):
            out[i] = per_segment(t).ravel()
        return out

    tb = rows([tblte[n] for n in tb_names])
    lv = rows([lblvs[n] for n in ("scale", "off", "peak")]) if lblvs is not None else np.zeros((3, 1))
    lam = rows([laminar], bool)[0] if lblvs is not None else np.zeros(1, dtype=bool)
    if bluntness is not None:
        bt = rows([bluntness[n] for n in ("scale", "g4", "off", "psi_deg")])
        blunt = rows([bluntness["blunt"]], bool)[0]
        g5 = rows(g5)
    else:
        bt, blunt, g5 = np.zeros((4, 1)), np.zeros(1, dtype=bool), np.zeros((8, 1))
    cap = np.array([float(v) for v in bl_module._G_5_parameters(0.25)])
    lf = np.ascontiguousarray(np.broadcast_to(np.asarray(log10_f, dtype=float), shape)).reshape(n_s, n_f)
    arguments = (lf, tb, _fit(tb_module._A_PEAK, tb_module._A_MIN, tb_module._A_MAX),
                 _fit(tb_module._B_PEAK, tb_module._B_MIN, tb_module._B_MAX), lv, lam, np.array(lv_module.G_1_BREAKS),
                 bt, blunt, g5, cap, lblvs is not None, bluntness is not None)
    return arguments, np.broadcast_shapes(np.shape(log10_f), *(np.shape(t) for t in terms))


_NAMES = ("tblte_pressure", "tblte_suction", "separation", "lblvs", "bluntness")


def segment_levels(log10_f, tblte, lblvs=None, laminar=None, bluntness=None) -> dict:
    """Per-segment mechanism levels [dB] at log10 frequencies, in one compiled pass.

    Parameters
    ----------
    log10_f : ndarray, up to 4-D
        ``log10`` of the source-frame band frequency [log10 Hz], band axis last.
    tblte : dict
        :func:`rotornoise.acoustics.bpm.tblte.tblte_terms`, each entry broadcasting against ``log10_f``.
    lblvs : dict, optional
        :func:`rotornoise.acoustics.bpm.lblvs.lblvs_terms`; with ``laminar`` (bool, broadcasting) the segments
        where LBL-VS applies (``-inf`` elsewhere). None: not computed.
    bluntness : dict, optional
        :func:`rotornoise.acoustics.bpm.bluntness.bluntness_terms` (``-inf`` where the edge is sharp). None: not
        computed.

    Returns
    -------
    dict
        ``tblte_pressure``, ``tblte_suction``, ``separation``, ``lblvs``, ``bluntness`` (None when not computed),
        each of the broadcast shape; equal to ``tblte_log``, ``lblvs_log`` and ``bluntness_log`` to round-off.
    """
    arguments, full = _kernel_arguments(log10_f, tblte, lblvs, laminar, bluntness)
    out = np.empty((5,) + arguments[0].shape)
    _segment_levels(*arguments, out)
    levels = dict(zip(_NAMES, (out[q].reshape(full) for q in range(5))))
    return {**levels, "lblvs": levels["lblvs"] if lblvs is not None else None,
            "bluntness": levels["bluntness"] if bluntness is not None else None}


def segment_sums(log10_f, weight, tblte, lblvs=None, laminar=None, bluntness=None) -> dict:
    """``sum_e sum_n w_eon 10^(L_eonf / 10)``, shape (O, F), of each mechanism's levels (:func:`segment_levels`,
    shape (E, O, N, F)) with weights ``weight`` (E, O, N) [-], in one compiled pass that stores no level: the
    levels' :func:`revolution_sum` (the same terms added in the same order, each energy within 1 ulp: :func:`exp_batch`), without the
    (E, O, N, F) arrays of the five mechanisms (40 MB per block of a 72-microphone run, written and read again).

    Returns
    -------
    dict
        The mechanisms of :func:`segment_levels`, each (O, F) [units of the levels' reference pressure squared],
        None when not computed.
    """
    arguments, full = _kernel_arguments(log10_f, tblte, lblvs, laminar, bluntness)
    if len(full) != 4 or tuple(np.shape(weight)) != full[:3]:
        raise ValueError(f"levels of shape (E, O, N, F) and weights (E, O, N) expected, got {full} and "
                         f"{np.shape(weight)}")
    n_o, n_n = full[1], full[2]
    out = np.empty((5, n_o, full[3]))
    _segment_sums(*arguments, np.ascontiguousarray(weight, dtype=float).ravel(), n_o, n_n, out)
    return {name: None if (name == "lblvs" and lblvs is None) or (name == "bluntness" and bluntness is None)
            else out[m] for m, name in enumerate(_NAMES)}
