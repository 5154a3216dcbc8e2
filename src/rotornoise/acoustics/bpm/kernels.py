"""Compiled (numba) kernels of the BPM spectral shapes evaluated on rotor arrays (element x observer x azimuth x
band): the blended shapes ``A`` (RP-1218 Eqs. (35)-(40)) and ``B`` (Eqs. (41)-(46)) and the bluntness shape
``G_5`` (Eqs. (75)-(82)).

The formulas are those of :mod:`rotornoise.acoustics.bpm.tblte` and :mod:`rotornoise.acoustics.bpm.bluntness`
(whose numpy functions, named after the report's symbols, stay the reference: tests/test_bpm_kernels.py checks
the kernels against them); here every element is computed in one pass with its branch chosen by ``if``, instead of
numpy's several full-array passes and masked copies. The per-element parameters (``A_R``, ``B_R``; ``mu``, ``m``,
``eta_0``, ``k`` of Eqs. (78)-(81)) broadcast against the shape argument without being copied (zero strides).

Compiled lazily on first call and cached on disk (``cache=True``); plain IEEE arithmetic (no ``fastmath``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["blended_shape", "bluntness_shape", "revolution_sum"]


@njit(cache=True, nogil=True, inline="always")
def _branch(a, top, a_1, l_0, l_1, a_2, c_3, c_2, c_1, c_0):
    # Eqs. (35), (36), (41), (42): a < a_1 peak branch, a <= a_2 line, above the cubic.
    if a < a_1:
        return top
    if a <= a_2:
        return a * l_0 + l_1
    return ((a * c_3 + c_2) * a + c_1) * a + c_0


@njit(cache=True, nogil=True)
def _blended_shape(x, ratio, peak, lo, hi, out):
    # out = S_min(|x|) + R (S_max(|x|) - S_min(|x|)) with the shared peak branch sqrt(p_0 - 886.788 a^2) - p_1.
    n0, n1, n2, n3 = x.shape
    for i in range(n0):
        for j in range(n1):
            for k in range(n2):
                for m in range(n3):
                    a = abs(x[i, j, k, m])
                    top = math.sqrt(max(peak[0] - a * 886.788 * a, 0.0)) - peak[1]
                    s_lo = _branch(a, top, lo[0], lo[1], lo[2], lo[3], lo[4], lo[5], lo[6], lo[7])
                    s_hi = _branch(a, top, hi[0], hi[1], hi[2], hi[3], hi[4], hi[5], hi[6], hi[7])
                    out[i, j, k, m] = s_lo + ratio[i, j, k, m] * (s_hi - s_lo)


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


@njit(cache=True, nogil=True)
def _bluntness_shape(eta, mu_0, m_0, e_0, k_0, mu_14, m_14, e_14, k_14, psi_deg, cap, out):
    # Eq. (75) between the Psi = 0 (modified ratio, Eq. (82)) and Psi = 14 deg curves, with the Appendix D limits
    # G_5 <= 0 and G_5 <= the 14-deg curve at h/delta*_avg = 0.25 (``cap``: its mu, m, eta_0, k).
    n0, n1, n2, n3 = eta.shape
    for i in range(n0):
        for j in range(n1):
            for k in range(n2):
                for m in range(n3):
                    e = eta[i, j, k, m]
                    g_0 = _g5_14(e, mu_0[i, j, k, m], m_0[i, j, k, m], e_0[i, j, k, m], k_0[i, j, k, m])
                    g_14 = _g5_14(e, mu_14[i, j, k, m], m_14[i, j, k, m], e_14[i, j, k, m], k_14[i, j, k, m])
                    g = min(g_0 + 0.0714 * psi_deg[i, j, k, m] * (g_14 - g_0), 0.0)
                    out[i, j, k, m] = min(g, _g5_14(e, cap[0], cap[1], cap[2], cap[3]))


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


def _as_4d(x):
    x = np.asarray(x, dtype=float)
    if x.ndim > 4:
        raise ValueError(f"BPM kernels take at most 4 dimensions, got {x.ndim}")
    return x.reshape((1,) * (4 - x.ndim) + x.shape)


def blended_shape(x, ratio, peak, fit_min, fit_max) -> np.ndarray:
    """``S_min(|x|) + R (S_max(|x|) - S_min(|x|))`` [dB] of the three-branch shapes of RP-1218 Eqs. (35)-(36),
    (40) (``A``) or (41)-(42), (46) (``B``), for ``x`` = log10 of a Strouhal ratio (any shape up to 4-D) and the
    interpolation factor ``ratio`` (broadcasting against it).

    ``peak`` = (curvature, offset) of the peak branch; ``fit_min``/``fit_max`` = (a_1, (line slope, intercept),
    a_2, (cubic c_3, c_2, c_1, c_0)) as in :mod:`rotornoise.acoustics.bpm.tblte`.
    """
    x = np.asarray(x, dtype=float)
    shape = np.broadcast_shapes(x.shape, np.shape(ratio))
    x4 = _as_4d(np.ascontiguousarray(np.broadcast_to(x, shape)))
    r4 = _as_4d(np.broadcast_to(np.asarray(ratio, dtype=float), shape))

    def flat(fit):
        return np.array([fit[0], *fit[1], fit[2], *fit[3]], dtype=float)

    out = np.empty(x4.shape)
    _blended_shape(x4, r4, np.asarray(peak, dtype=float), flat(fit_min), flat(fit_max), out)
    return out.reshape(shape)


def bluntness_shape(eta, params_0, params_14, psi_deg, params_cap) -> np.ndarray:
    """``G_5`` [dB] of RP-1218 Eq. (75) with the Appendix D limits, for ``eta = log10(St'''/St'''_peak)`` (up to
    4-D). ``params_0``/``params_14``: the (mu, m, eta_0, k) of Eqs. (78)-(81) at the modified ratio of Eq. (82)
    and at ``h/delta*_avg`` (each broadcasting against ``eta``); ``psi_deg`` the solid angle [deg];
    ``params_cap`` the four scalars at ``h/delta*_avg = 0.25``."""
    eta = np.asarray(eta, dtype=float)
    shape = np.broadcast_shapes(eta.shape, *(np.shape(p) for p in (*params_0, *params_14)), np.shape(psi_deg))
    e4 = _as_4d(np.ascontiguousarray(np.broadcast_to(eta, shape)))

    def view(p):
        return _as_4d(np.broadcast_to(np.asarray(p, dtype=float), shape))

    out = np.empty(e4.shape)
    _bluntness_shape(e4, *(view(p) for p in params_0), *(view(p) for p in params_14), view(psi_deg),
                     np.asarray(params_cap, dtype=float), out)
    return out.reshape(shape)
