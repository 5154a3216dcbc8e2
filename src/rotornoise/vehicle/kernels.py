"""Compiled kernels of the vehicle's propagation (numba, compiled lazily and cached on disk): the broadband and the
tonal parts of :func:`rotornoise.vehicle.sphere_propagation.receive`, each one pass over the observer x
reception-time pairs, each pair between two states in time (the same state inside a steady span).

Per pair and band it does what the numpy reference path of that module does with whole arrays (kept as the
reference the tests compare to): the sphere's log band mean squares bilinear in polar angle and azimuth at the
band and at its neighbour on the side of the Doppler shift, linear in log f between them (the shift is below one
band), linear in time between the pair's two states, plus the spreading and absorption exponent, exponentiated
(:func:`rotornoise.acoustics.bpm.kernels.exp_batch`, the pair's bands in one vectorised pass) and added to the
result; nothing of size pairs x bands is built but the result. The tones (:func:`sphere_tones`): per
pair and harmonic the sphere's complex amplitude bilinear in polar angle and azimuth, the received frequency, the
tabulated absorption read linearly in log f (as ``numpy.interp``), spreading and the harmonic's phase (by
recurrence in the harmonic number), the two states' amplitudes combined geometrically (magnitude linear in dB,
phase along the shorter arc). The tones into bands (:func:`tone_band_sum`): per pair each harmonic's mean square
times the analyser's band shares of its frequency (:class:`rotornoise.vehicle.propagation.ToneBands`), added in
harmonic order as the numpy path adds them. Plain IEEE arithmetic (no ``fastmath``).
"""

from __future__ import annotations

import cmath
import math

import numpy as np
from numba import njit

from rotornoise.acoustics.bpm.kernels import exp_batch

__all__ = ["sphere_broadband", "sphere_tones", "tone_band_sum"]

_NEG_LN10_20 = -math.log(10.0) / 20.0  # 10^(x / 20) = e^(x ln(10) / 20): exp is twice as fast as pow


@njit(cache=True, error_model="numpy")
def sphere_broadband(log_bb, n_a, row0, row1, j0, j1, wp, wa, wt, shift, log_gain, alpha_ln, R, log_q2, weight, out):
    """Add the received broadband mean squares of every pair to ``out`` (P, n_b) [Pa^2].

    Parameters
    ----------
    log_bb : ndarray, shape (n_s n_p n_a, n_b + 2)
        ln of the spheres' band mean squares, directions flattened (state, polar, azimuth).
    n_a : int
        Azimuths per polar row.
    row0, row1 : ndarray of int64, shape (P,)
        Flat index of the stencil's lower polar row at azimuth 0, ``(s n_p + i0) n_a``, in the two states the
        pair's emission lies between (the same state inside a span).
    j0, j1 : ndarray of int64, shape (P,)
        Azimuth indices of the stencil.
    wp, wa : ndarray, shape (P,)
        Bilinear weights in polar angle and azimuth.
    wt : ndarray, shape (P,)
        Weight of the second state (linear in time; ln msp interpolated, so linear in dB).
    shift : ndarray, shape (P,)
        Doppler shift in bands, ``ln(1 - M.n) / ln(band ratio)`` (|shift| < 1).
    log_gain : ndarray, shape (P,)
        ``2 ln(R_s / R)``.
    alpha_ln : ndarray, shape (n_b,)
        ``ln(10) / 10 alpha(f_b)``, the ISO 9613-1 absorption of each band in ln of the mean square [1/m].
    R : ndarray, shape (P,)
        Path length [m].
    log_q2 : ndarray, shape (P, n_b) or (0, n_b)
        ln of the ground's energy reflection coefficient per pair and band; empty: none (free field or hard
        ground).
    weight : ndarray, shape (P,)
        1 where the emission lies inside the flight, else 0.
    out : ndarray, shape (P, n_b)
        Accumulated [Pa^2].
    """
    n_pairs, n_b = out.shape
    arg = np.empty(n_b)
    bits = np.empty(n_b)
    energy = np.empty(n_b)
    for p in range(n_pairs):
        if weight[p] == 0.0:
            continue
        w00 = (1.0 - wp[p]) * (1.0 - wa[p])
        w01 = (1.0 - wp[p]) * wa[p]
        w10 = wp[p] * (1.0 - wa[p])
        w11 = wp[p] * wa[p]
        d = shift[p]
        step = 1 if d > 0.0 else -1
        frac = abs(d)
        g = log_gain[p]
        t = wt[p]
        a00 = row0[p] + j0[p]
        a01 = row0[p] + j1[p]
        a10 = a00 + n_a
        a11 = a01 + n_a
        b00 = row1[p] + j0[p]
        b01 = row1[p] + j1[p]
        b10 = b00 + n_a
        b11 = b01 + n_a
        ground = log_q2.shape[0] > 0
        for b in range(n_b):
            c = b + 1
            n = c + step
            mid = w00 * log_bb[a00, c] + w01 * log_bb[a01, c] + w10 * log_bb[a10, c] + w11 * log_bb[a11, c]
            other = w00 * log_bb[a00, n] + w01 * log_bb[a01, n] + w10 * log_bb[a10, n] + w11 * log_bb[a11, n]
            if t > 0.0:
                mid1 = w00 * log_bb[b00, c] + w01 * log_bb[b01, c] + w10 * log_bb[b10, c] + w11 * log_bb[b11, c]
                other1 = w00 * log_bb[b00, n] + w01 * log_bb[b01, n] + w10 * log_bb[b10, n] + w11 * log_bb[b11, n]
                mid += t * (mid1 - mid)
                other += t * (other1 - other)
            loss = alpha_ln[b] * R[p] - (log_q2[p, b] if ground else 0.0)
            arg[b] = mid + frac * (other - mid) + g - loss
        exp_batch(arg, bits, energy)  # the pair's bands in one vectorised pass, within 1 ulp of exp
        for b in range(n_b):
            out[p, b] += weight[p] * energy[b]


@njit(cache=True, error_model="numpy")
def _bilinear(harmonics, a00, a01, n_a, u, v, m):
    a10 = a00 + n_a
    a11 = a01 + n_a
    low = harmonics[a00, m] + v * (harmonics[a01, m] - harmonics[a00, m])
    high = harmonics[a10, m] + v * (harmonics[a11, m] - harmonics[a10, m])
    return low + u * (high - low)


@njit(cache=True, error_model="numpy")
def sphere_tones(harmonics, n_a, row0, row1, j0, j1, wp, wa, wt, f_r, turns0, turns1, m_n, gain, R, log_f, alpha,
                 amplitude, frequency):
    """Received complex amplitudes ``amplitude`` (P, n_h) [Pa] and frequencies ``frequency`` (P, n_h) [Hz] of the
    harmonics m = 1..n_h of every pair (free field; the ground's reflection coefficient is applied by the caller).

    Parameters
    ----------
    harmonics : ndarray, complex, shape (n_s n_p n_a, n_h)
        The spheres' X_m, directions flattened (state, polar, azimuth) [Pa].
    n_a, row0, row1, j0, j1, wp, wa, wt
        The bilinear stencil in the two states and the second state's weight, as :func:`sphere_broadband`.
    f_r : ndarray, shape (P,)
        Rotation frequency at the emission [Hz].
    turns0, turns1 : ndarray, shape (P,)
        Rotor turns from each state's phase reference ``tau_s`` to the emission [-]: harmonic ``m`` of state ``s``
        is ``X_m e^{2 pi i m turns_s}``; the two states' are combined as ``x0 (x1 / x0)^wt`` (magnitude linear in
        dB, phase along the shorter arc; linear where either is zero).
    m_n : ndarray, shape (P,)
        ``M.n`` of the emission.
    gain : ndarray, shape (P,)
        Spreading ``R_s / R`` times 1 inside the flight, 0 outside.
    R : ndarray, shape (P,)
        Path length [m].
    log_f, alpha : ndarray, shape (n_f,)
        Absorption table: ln f uniform [ln Hz] and alpha [dB/m] (read at ln max(f, e^log_f[0]), clamped at the ends).
    amplitude : ndarray, complex, shape (P, n_h)
        Written [Pa].
    frequency : ndarray, shape (P, n_h)
        Written [Hz].
    """
    n_pairs, n_h = amplitude.shape
    n_f = log_f.size
    step = (log_f[n_f - 1] - log_f[0]) / (n_f - 1)
    f_low = math.exp(log_f[0])
    for p in range(n_pairs):
        u = wp[p]
        v = wa[p]
        t = wt[p]
        doppler = 1.0 - m_n[p]
        # e^{2 pi i m turns} by recurrence in m (one cos and sin per pair and state; round-off ~ n_h ulp)
        phase = 2.0 * math.pi * turns0[p]
        step0 = complex(math.cos(phase), math.sin(phase))
        phase = 2.0 * math.pi * turns1[p]
        step1 = complex(math.cos(phase), math.sin(phase))
        rot0 = step0
        rot1 = step1
        for m in range(n_h):
            f0 = f_r[p] * (m + 1)
            f = f0 / doppler
            frequency[p, m] = f
            if gain[p] == 0.0:
                amplitude[p, m] = 0.0
                continue
            x = _bilinear(harmonics, row0[p] + j0[p], row0[p] + j1[p], n_a, u, v, m) * rot0
            rot0 *= step0
            if t > 0.0:
                x1 = _bilinear(harmonics, row1[p] + j0[p], row1[p] + j1[p], n_a, u, v, m) * rot1
                rot1 *= step1
                if x != 0.0 and x1 != 0.0:
                    x = x * cmath.exp(t * cmath.log(x1 / x))
                else:
                    x = x + t * (x1 - x)
            lf = math.log(max(f, f_low))
            k = int(math.floor((lf - log_f[0]) / step))
            if k < 0:
                a = alpha[0]
            elif k >= n_f - 1:
                a = alpha[n_f - 1]
            else:
                a = alpha[k] + (alpha[k + 1] - alpha[k]) / (log_f[k + 1] - log_f[k]) * (lf - log_f[k])
            amplitude[p, m] = x * (gain[p] * math.exp(a * R[p] * _NEG_LN10_20))  # 10^(-a R / 20)


@njit(cache=True, error_model="numpy")
def tone_band_sum(shares, step, frequency, msp, out):
    """Add every pair's tones to its bands: ``out[p, :] += msp[p, h] shares[r, :]`` for the harmonics ``h`` in
    order, ``r = rint(frequency[p, h] / step)`` the nearest row of the analyser table (a tone outside the table adds
    nothing), as :meth:`rotornoise.vehicle.propagation.ToneBands.at` reads it; no (P, n_b) temporary per harmonic.

    Parameters
    ----------
    shares : ndarray, shape (n_rows, n_b)
        Band shares of a stationary tone at ``r step`` Hz [-].
    step : float
        Row spacing of the table [Hz].
    frequency : ndarray, shape (P, n_h)
        Received tone frequencies [Hz].
    msp : ndarray, shape (P, n_h)
        Their mean squares [Pa^2].
    out : ndarray, shape (P, n_b)
        Accumulated [Pa^2].
    """
    n_pairs, n_h = msp.shape
    n_rows, n_b = shares.shape
    for p in range(n_pairs):
        for h in range(n_h):
            r = int(round(frequency[p, h] / step))  # round half to even, as numpy.rint
            if r < 0 or r >= n_rows:
                continue
            m = msp[p, h]
            for b in range(n_b):
                out[p, b] += shares[r, b] * m
