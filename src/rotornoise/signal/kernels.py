"""Compiled kernels of the psychoacoustic metrics (numba, compiled lazily and cached on disk), the one compiled
module of :mod:`rotornoise.signal`.

* :func:`nonlinear_decay`: the nonlinear temporal decay of the core loudness of ISO 532-1:2017 (time-varying
  Zwicker loudness, clauses 6.2-6.3 and the program of its Annex A), the hot loop of the time-varying loudness
  (about 90 % of MoSQITo 1.2's ``loudness_zwtv``, which runs it as one numpy operation per 21 us sub-step);
* :func:`specific_loudness`: the specific loudness N'(z) on 0.1 Bark steps and the loudness N of core loudnesses
  (ISO 532-1:2017 clause 5.3 and the program of its Annex A, used for each time step in clause 6.3), one pass per time step in one
  compiled loop (MoSQITo's vectorised form of it was 1.5 s for a 10 s record);
* :func:`core_loudness`: the core loudness N'_c of the 21 critical bands from 28 third-octave band levels
  (ISO 532-1:2017 clause 5.2 and its Annex A program), one compiled pass per spectrum: the stationary loudness of
  every time step of a noise map's band histories (:func:`rotornoise.signal.psychoacoustics.loudness_from_bands`;
  MoSQITo 1.2's ``_main_loudness`` builds Python lists per spectrum, 5-11 us each, 50-100 core-seconds for a
  40 000-observer map), and of the time-varying loudness's 2 kHz core-loudness history;
* :func:`tone_correction`: the tone-correction factor C of 14 CFR Part 36 A36.4.3.1 (its ten steps, one compiled
  pass per 1/3-octave spectrum; the steps are listed at :func:`rotornoise.signal.certification.tone_correction`):
  the EPNL of every window of a noise map (the vectorised numpy form built 20 arrays of the spectra's size, 40 %
  of a sphere map's levels stage);
* :func:`daniel_weber_roughness`: the roughness of one 200 ms spectrum per frame, Daniel & Weber's model
  (numpy, all 47 channels of a frame in one array operation; MoSQITo 1.2's ``roughness_dw`` loops in Python
  over channels and spectral components, 8 s per second of signal).

**Nonlinear temporal decay (ISO 532-1:2017).** Post-masking is modelled by the standard as an RC network fed by
the core loudness N'_c(t) of each of the 21 critical bands through a diode: the output u_o (capacitor C1)
follows a rising input at once, and when the input falls below it, it decays either through C1 alone with the
long time constant tau_long = 15 ms, or, while C1 is charged above the second capacitor C2 (state u_2), through
the coupled two-capacitor network, whose impulse response is the second-order system

    s^2 + P s + Q = 0,   P = (tau_var + tau_long) / (tau_var tau_short),   Q = 1 / (tau_short tau_var)

with tau_short = 5 ms and tau_var = 75 ms; while the input rises, C2 charges towards it with tau_var. The
standard evaluates the network at 2 kHz samples of N'_c, each interpolated linearly onto 24 sub-steps
(dt = 1 / 48 kHz). Over one sub-step with the eigenvalues lambda_1,2 = -P/2 +- sqrt(P^2/4 - Q),
e_k = exp(lambda_k dt) and d = tau_var (lambda_1 - lambda_2), the exact solution of the coupled discharge is

    u_2 <- B0 u_o - B1 u_2,     u_o <- B2 u_o - B3 u_2
    B0 = (e1 - e2) / d
    B1 = ((tau_var lambda_2 + 1) e1 - (tau_var lambda_1 + 1) e2) / d
    B2 = ((tau_var lambda_1 + 1) e1 - (tau_var lambda_2 + 1) e2) / d
    B3 = (tau_var lambda_1 + 1) (tau_var lambda_2 + 1) (e1 - e2) / d

the single-capacitor decay ``u_o <- B4 u_o`` with B4 = exp(-dt / tau_long), and the charging of C2
``u_2 <- (u_2 - u_i) B5 + u_i`` with B5 = exp(-dt / tau_var). The diode clips the output to the input
(u_o >= u_i) and C2 never exceeds C1. The output at each 2 kHz sample is u_o at the sub-step of the sample
itself. The network starts discharged (u_o = u_2 = 0), as the standard's program.

**Specific loudness from the core loudness (ISO 532-1:2017).** The core loudness N'_c,i of the 21 critical
bands (upper limits z_up,i) is spread towards higher critical-band rates by the upper slopes of the masking
pattern, whose steepness USL(j, i) [sone/Bark per Bark] depends on the band and on the range j of specific
loudness it falls in (the tables RNS, USL of the standard). From z = 0, N'_1 = 0, band by band: where the pattern
is below the band's core loudness it rises to it and stays flat to z_up,i; where it is above, it falls along the
slope of its range, N' = N'_1 - USL (z - z_1), to the range's lower end or the core loudness, whichever comes
first (then the next range, or flat), or to z_up,i. N is the integral of the piecewise-linear pattern (trapezia),
N'(z) its samples at z = 0.1, 0.2, ..., 24 Bark; N is rounded as in the standard's program (to 0.001 sone up
to 16 sone, 0.01 sone above) and negative N is 0.

**Core loudness from third-octave levels (ISO 532-1:2017 clause 5.2; the program of E. Zwicker, H. Fastl et al.,
J. Acoust. Soc. Jpn. (E) 12, 1 (1991), as in the standard's Annex A).** The 28 levels L_i [dB re 20 uPa] of the
bands 25 Hz - 12.5 kHz. The 11 bands up to 250 Hz are corrected for the equal-loudness contours, X_i = L_i +
DLL(j, i) with j the first range whose bound RAP(j) - DLL(j, i) is not below L_i (the last range, j = 7, above
them all), and their intensities summed into the first three critical bands (bands 1-6, 7-9, 10-11), LCB_k =
10 lg(sum 10^(X_i / 10)); with the bands 315 Hz - 12.5 kHz they give the 20 critical-band levels LE_k, less the
ear's transmission A0_k; above the threshold in quiet LTQ_k, LE_k is adapted to the critical band (less DCB_k) and

    N'_c,k = 0.0635 10^(0.025 LTQ_k) ((1 - s + s 10^((LE_k - LTQ_k) / 10))^0.25 - 1),   s = 0.25,

0 at or below the threshold or where negative; the 21st band is 0; the lowest band is corrected for the slope of
the threshold within it, N'_c,1 <- N'_c,1 min(1, 0.4 + 0.32 N'_c,1^0.2). Free field (the diffuse-field
correction DDF is not applied). MoSQITo 1.2's vectorised range search takes DLL = 0 instead of the last range's
DLL(7, i) for levels above RAP(6) - DLL(6, i) (101-118 dB in the bands up to 200 Hz); below that the two agree
(tests/test_sphere_loudness.py).

**Roughness (Daniel & Weber, Acustica 83, 113-123, 1997).** Each 200 ms frame's amplitude spectrum A(f_k)
(Blackman window, MoSQITo ``comp_spectrum``) is weighted by the outer- and middle-ear filter a0(z) and the
components above the threshold in quiet L_TQ(z_k) are kept, at level L_k = 20 lg(a0 A / 20 uPa) and
critical-band rate z_k. Each spreads over the 47 channels at z_i = i / 2 Bark (i = 1..47) with the excitation
slopes of the model: lower slope s1 = -27 dB/Bark, upper slope s2 = min(-24 - 230 Hz / f_k + 0.2 L_k / dB, 0)
dB/Bark, a part kept only above the channel's excitation threshold (L_TQ at z_i). The channels next to
z_k (2 z_k rounded down and up) take the component whole; a lower channel i is attenuated by the slope to
the centre of channel i + 1, a higher one by the slope to that of channel i - 1 (the discretisation of
MoSQITo 1.2, whose numbers against the model's published values are the reference). Then, per channel:

    e_i(t)  = | IFFT(sum_k a_ik a0 A_k) |                       specific excitation, rectified
    h0_i    = mean(e_i),    h_BP,i = IFFT(H_i(f) FFT(e_i - h0_i))   modulation band-pass H_i
    m_i     = min(rms(h_BP,i) / h0_i, 1)                        modulation depth (0 where h0_i = 0)
    k_i     = corr(h_BP,i, h_BP,i+2)                             correlation 1 Bark apart (0 for a zero channel)
    R       = 0.25 sum_i g(z_i) (m_i k_i-2 k_i)^2  asper         (k_i-2 and k_i alone at the ends)

with the weights g(z_i) and H_i of the model (MoSQITo ``_gzi_weighting``, ``_H_weighting``). The
rectified excitation is one inverse real FFT per channel; the band-passed envelope is only needed through its
second moments, which Parseval's theorem gives from the few modulation bins where H_i is non-zero.

Plain IEEE arithmetic (no ``fastmath``); compiled lazily on first call and cached on disk (``cache=True``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "DECAY_RATE",
    "DECAY_SUBSTEPS",
    "TAU_LONG",
    "TAU_SHORT",
    "TAU_VAR",
    "core_loudness",
    "daniel_weber_roughness",
    "decay_coefficients",
    "nonlinear_decay",
    "specific_loudness",
    "total_loudness",
]

DECAY_RATE = 2000.0  # Hz, rate of the core-loudness history of ISO 532-1 time-varying loudness
DECAY_SUBSTEPS = 24  # linear-interpolation sub-steps per 2 kHz sample (ISO 532-1 Annex A program)
TAU_SHORT = 0.005  # s, ISO 532-1:2017 nonlinear temporal decay
TAU_LONG = 0.015  # s
TAU_VAR = 0.075  # s
EQUAL_TOLERANCE = 1e-5  # sone/Bark, input taken as equal to the output (the standard's program)


def decay_coefficients(rate: float = DECAY_RATE, substeps: int = DECAY_SUBSTEPS) -> np.ndarray:
    """B0..B5 of the nonlinear temporal decay over one sub-step (module docstring).

    Parameters
    ----------
    rate : float
        Rate of the core-loudness samples [Hz].
    substeps : int
        Sub-steps per sample.
    """
    dt = 1.0 / (rate * substeps)
    p = (TAU_VAR + TAU_LONG) / (TAU_VAR * TAU_SHORT)
    q = 1.0 / (TAU_SHORT * TAU_VAR)
    root = math.sqrt(p * p / 4.0 - q)
    l1, l2 = -p / 2.0 + root, -p / 2.0 - root
    d = TAU_VAR * (l1 - l2)
    e1, e2 = math.exp(l1 * dt), math.exp(l2 * dt)
    return np.array([(e1 - e2) / d,
                     ((TAU_VAR * l2 + 1.0) * e1 - (TAU_VAR * l1 + 1.0) * e2) / d,
                     ((TAU_VAR * l1 + 1.0) * e1 - (TAU_VAR * l2 + 1.0) * e2) / d,
                     (TAU_VAR * l1 + 1.0) * (TAU_VAR * l2 + 1.0) * (e1 - e2) / d,
                     math.exp(-dt / TAU_LONG),
                     math.exp(-dt / TAU_VAR)])


@njit(cache=True)
def _decay(core, b, substeps, equal_tol):  # pragma: no cover - compiled
    n_band, n_t = core.shape
    out = np.empty_like(core)
    for z in range(n_band):
        uo = 0.0
        u2 = 0.0
        for k in range(n_t):
            nxt = core[z, k + 1] if k + 1 < n_t else 0.0
            step = (nxt - core[z, k]) / substeps
            for i in range(substeps):
                ui = core[z, k] + i * step
                if ui < uo:  # discharge
                    if uo > u2:  # through both capacitors
                        u2_new = uo * b[0] - u2 * b[1]
                        uo_new = uo * b[2] - u2 * b[3]
                        if ui > uo_new:
                            uo_new = ui
                        if u2_new > uo_new:
                            u2_new = uo_new
                    else:  # through C1 alone
                        uo_new = uo * b[4]
                        if ui > uo_new:
                            uo_new = ui
                        u2_new = uo_new
                elif abs(ui - uo) < equal_tol:  # steady: C2 charges only while below the output
                    uo_new = ui
                    u2_new = (u2 - ui) * b[5] + ui if uo > u2 else ui
                else:  # rising input: the output follows, C2 charges
                    uo_new = ui
                    u2_new = (u2 - ui) * b[5] + ui
                uo = uo_new
                u2 = u2_new
                if i == 0:
                    out[z, k] = uo
    return out


def nonlinear_decay(core_loudness) -> np.ndarray:
    """Core loudness after the ISO 532-1:2017 nonlinear temporal decay (module docstring).

    Parameters
    ----------
    core_loudness : array_like, shape (n_bands, n_t)
        Core loudness N'_c of each critical band [sone/Bark] at 2 kHz (0.5 ms steps).

    Returns
    -------
    ndarray, shape (n_bands, n_t)
        [sone/Bark], same steps.
    """
    core = np.ascontiguousarray(core_loudness, dtype=float)
    if core.ndim != 2:
        raise ValueError("core loudness needs shape (n_bands, n_t)")
    return _decay(core, decay_coefficients(), DECAY_SUBSTEPS, EQUAL_TOLERANCE)


ROUGHNESS_CHANNELS = 47  # channels at z_i = i / 2 Bark, Daniel & Weber (1997)
LOWER_SLOPE = -27.0  # dB/Bark, s1 of Daniel & Weber (1997)


def daniel_weber_roughness(spectra, freq, bark, ear_db, threshold_db, channel_threshold_db, g, h, n_fft):
    """Roughness R [asper] of each frame, Daniel & Weber's model (module docstring).

    Parameters
    ----------
    spectra : array_like, shape (n_f, n_frames)
        Complex or amplitude spectrum of each 200 ms frame [Pa] at ``freq`` (bins 1..n_fft/2).
    freq, bark : array_like, shape (n_f,)
        Bin frequencies [Hz] and their critical-band rate [Bark].
    ear_db : array_like, shape (n_f,)
        Outer- and middle-ear filter a0 [dB].
    threshold_db : array_like, shape (n_f,)
        Threshold in quiet at the bins [dB re 20 uPa].
    channel_threshold_db : array_like, shape (47,)
        Excitation threshold of each channel [dB re 20 uPa].
    g : array_like, shape (47,)
        Channel weights g(z_i) [asper per unit (m k k)^2].
    h : array_like, shape (47, n_fft)
        Modulation band-pass H_i of each channel on the FFT bins [-].
    n_fft : int
        Frame length in samples (even).

    Returns
    -------
    ndarray, shape (n_frames,)
        [asper].
    """
    spectra = np.asarray(spectra)
    if spectra.ndim == 1:
        spectra = spectra[:, None]
    n_half = n_fft // 2
    h = np.asarray(h, dtype=float)[:, :n_half + 1]
    mod_bins = np.nonzero(np.any(h != 0.0, axis=0))[0]
    h_mod = h[:, mod_bins]
    gain = 10.0 ** (np.asarray(ear_db, dtype=float) / 20.0)
    z_ch = np.arange(1, ROUGHNESS_CHANNELS + 1) / 2.0
    ch = np.arange(ROUGHNESS_CHANNELS)
    ch_thr = np.asarray(channel_threshold_db, dtype=float)
    g = np.asarray(g, dtype=float)
    out = np.empty(spectra.shape[1])
    for f_i in range(spectra.shape[1]):
        weighted = gain * spectra[:, f_i]
        with np.errstate(divide="ignore"):
            level = 20.0 * np.log10(np.abs(weighted) / 2e-5)
        aud = np.nonzero(level > threshold_db)[0]
        if aud.size == 0:
            out[f_i] = 0.0
            continue
        lev, zk = level[aud, None], bark[aud, None]
        s2 = np.minimum(-24.0 - 230.0 / freq[aud, None] + 0.2 * lev, 0.0)
        lo, hi = np.floor(2.0 * zk) - 1.0, np.ceil(2.0 * zk) - 1.0
        # channel i < lo: lower slope to the centre of channel i + 1; i > hi: upper slope to that of i - 1
        below = LOWER_SLOPE * (zk - z_ch[None, :] - 0.5) + lev
        above = s2 * (z_ch[None, :] - 0.5 - zk) + lev
        thr_below = np.append(ch_thr[1:], np.inf)[None, :]
        thr_above = np.concatenate([[np.inf], ch_thr[:-1]])[None, :]
        att = np.where(ch < lo, np.where(below > thr_below, 10.0 ** ((below - lev) / 20.0), 0.0),
                       np.where(ch > hi, np.where(above > thr_above, 10.0 ** ((above - lev) / 20.0), 0.0), 1.0))
        exc = np.zeros((ROUGHNESS_CHANNELS, n_half + 1), dtype=complex)
        # real(ifft(x)) of a one-sided x is irfft of x / 2 (x_0 whole); the bins sit at index k - 1 as in MoSQITo
        exc[:, aud] = att.T * weighted[aud][None, :] * np.where(aud == 0, 1.0, 0.5)[None, :]
        e = np.abs(n_fft * np.fft.irfft(exc, n_fft, axis=1))
        h0 = e.mean(axis=1)
        y = np.fft.rfft(e - h0[:, None], axis=1)[:, mod_bins] * h_mod  # spectrum of h_BP (its DC is 0)
        power = 2.0 * np.sum(np.abs(y) ** 2, axis=1) / n_fft**2  # mean(h_BP^2), Parseval
        m = np.where(h0 > 0, np.minimum(np.sqrt(power) / np.where(h0 > 0, h0, 1.0), 1.0), 0.0)
        cross = 2.0 * np.sum((y[:-2] * np.conj(y[2:])).real, axis=1) / n_fft**2
        norm = np.sqrt(power[:-2] * power[2:])
        k = np.zeros(ROUGHNESS_CHANNELS)
        k[:-2] = np.where(norm > 0, cross / np.where(norm > 0, norm, 1.0), 0.0)
        kk = np.ones(ROUGHNESS_CHANNELS)
        kk[:45] *= k[:45]
        kk[2:] *= k[:45]
        out[f_i] = 0.25 * float(np.sum(g * (m * kk) ** 2))
    return out


ZUP = np.array([0.9, 1.8, 2.8, 3.5, 4.4, 5.4, 6.6, 7.9, 9.2, 10.6, 12.3, 13.8, 15.2, 16.7, 18.1, 19.3, 20.6, 21.8, 22.7,
                23.6, 24.0])  # Bark, upper limits of the 21 critical bands of ISO 532-1:2017
RNS = np.array([21.5, 18.0, 15.1, 11.5, 9.0, 6.1, 4.4, 3.1, 2.13, 1.36, 0.82, 0.42, 0.30, 0.22, 0.15, 0.10, 0.035,
                0.0])  # sone/Bark, ranges of specific loudness of the upper slopes, ISO 532-1:2017
USL = np.array([  # sone/Bark per Bark, steepness of the upper slopes per range (rows) and band group, ISO 532-1:2017
    (13.0, 8.2, 6.3, 5.5, 5.5, 5.5, 5.5, 5.5), (9.0, 7.5, 6.0, 5.1, 4.5, 4.5, 4.5, 4.5),
    (7.8, 6.7, 5.6, 4.9, 4.4, 3.9, 3.9, 3.9), (6.2, 5.4, 4.6, 4.0, 3.5, 3.2, 3.2, 3.2),
    (4.5, 3.8, 3.6, 3.2, 2.9, 2.7, 2.7, 2.7), (3.7, 3.0, 2.8, 2.35, 2.2, 2.2, 2.2, 2.2),
    (2.9, 2.3, 2.1, 1.9, 1.8, 1.7, 1.7, 1.7), (2.4, 1.7, 1.5, 1.35, 1.3, 1.3, 1.3, 1.3),
    (1.95, 1.45, 1.3, 1.15, 1.1, 1.1, 1.1, 1.1), (1.5, 1.2, 0.94, 0.86, 0.82, 0.82, 0.82, 0.82),
    (0.72, 0.67, 0.64, 0.63, 0.62, 0.62, 0.62, 0.62), (0.59, 0.53, 0.51, 0.50, 0.42, 0.42, 0.42, 0.42),
    (0.40, 0.33, 0.26, 0.24, 0.24, 0.22, 0.22, 0.22), (0.27, 0.21, 0.20, 0.18, 0.17, 0.17, 0.17, 0.17),
    (0.16, 0.15, 0.14, 0.12, 0.11, 0.11, 0.11, 0.11), (0.12, 0.11, 0.10, 0.08, 0.08, 0.08, 0.08, 0.08),
    (0.09, 0.08, 0.07, 0.06, 0.06, 0.06, 0.06, 0.05), (0.06, 0.05, 0.03, 0.02, 0.02, 0.02, 0.02, 0.02)])
N_BARK = 240  # specific-loudness samples, 0.1 Bark apart
BARK_TOL = 1e-8  # Bark, a sample at z is on the pattern piece ending at z2 when z <= z2 + BARK_TOL


@njit(cache=True)
def _slopes(nm, zup_all, rns, usl, n_bark, tol):  # pragma: no cover - compiled
    n_band, n_t = nm.shape
    n_total = np.zeros(n_t)
    ns = np.zeros((n_bark, n_t))
    last = rns.size - 1
    for t in range(n_t):
        total = 0.0
        z1 = 0.0
        n1 = 0.0
        iz = 0
        j = 0
        for i in range(n_band):
            zup = zup_all[i]
            ig = min(max(i - 1, 0), usl.shape[1] - 1)
            nmi = nm[i, t]
            while True:
                if n1 > nmi:  # the pattern falls along the upper slope of its range
                    n2 = max(rns[j], nmi)
                    dz = (n1 - n2) / usl[j, ig]
                    z2 = z1 + dz
                    if z2 > zup:
                        z2 = zup
                        dz = z2 - z1
                        n2 = n1 - dz * usl[j, ig]
                    total += dz * (n1 + n2) / 2.0
                    while iz < n_bark and 0.1 * (iz + 1) <= z2 + tol:
                        ns[iz, t] = n1 - (0.1 * (iz + 1) - z1) * usl[j, ig]
                        iz += 1
                    if n2 <= rns[j] + tol and j < last:
                        j += 1
                else:  # it rises to the core loudness and stays flat to the band's end
                    j = 0
                    while j < last and rns[j] >= nmi:
                        j += 1
                    z2 = zup
                    n2 = nmi
                    total += n2 * (z2 - z1)
                    while iz < n_bark and 0.1 * (iz + 1) <= z2 + tol:
                        ns[iz, t] = n2
                        iz += 1
                n1 = n2
                z1 = z2
                if z1 >= zup - tol:
                    break
        total = max(total, 0.0)
        n_total[t] = math.floor(total * 1000.0 + 0.5) / 1000.0 if total <= 16.0 else math.floor(total * 100.0 + 0.5) / 100.0
    return n_total, ns


def specific_loudness(core_loudness) -> tuple[np.ndarray, np.ndarray]:
    """Loudness N [sone] and specific loudness N'(z) [sone/Bark] at z = 0.1..24 Bark from core loudness (module
    docstring, ISO 532-1:2017 upper slopes).

    Parameters
    ----------
    core_loudness : array_like, shape (21,) or (21, n_t)
        Core loudness of the 21 critical bands [sone/Bark].

    Returns
    -------
    n : ndarray, shape () or (n_t,)
        [sone].
    n_specific : ndarray, shape (240,) or (240, n_t)
        [sone/Bark].
    """
    core = np.asarray(core_loudness, dtype=float)
    single = core.ndim == 1
    core = np.ascontiguousarray(core[:, None] if single else core)
    if core.shape[0] != ZUP.size:
        raise ValueError(f"core loudness needs {ZUP.size} critical bands on its first axis")
    n, ns = _slopes(core, ZUP, RNS, USL, N_BARK, BARK_TOL)
    return (n[0], ns[:, 0]) if single else (n, ns)


RAP = np.array([45.0, 55.0, 65.0, 71.0, 80.0, 90.0, 100.0, 120.0])  # dB, level ranges of the low-frequency correction
DLL = np.array([  # dB, correction of the bands 25-250 Hz per range (rows), ISO 532-1:2017 Table A.3
    (-32, -24, -16, -10, -5, 0, -7, -3, 0, -2, 0), (-29, -22, -15, -10, -4, 0, -7, -2, 0, -2, 0),
    (-27, -19, -14, -9, -4, 0, -6, -2, 0, -2, 0), (-25, -17, -12, -9, -3, 0, -5, -2, 0, -2, 0),
    (-23, -16, -11, -7, -3, 0, -4, -1, 0, -1, 0), (-20, -14, -10, -6, -3, 0, -4, -1, 0, -1, 0),
    (-18, -12, -9, -6, -2, 0, -3, -1, 0, -1, 0), (-15, -10, -8, -4, -2, 0, -3, -1, 0, -1, 0)], dtype=float)
LTQ = np.array([30, 18, 12, 8, 7, 6, 5, 4, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3], dtype=float)  # dB, threshold in quiet
A0 = np.array([0, 0, 0, 0, 0, 0, 0, 0, 0, 0, -0.5, -1.6, -3.2, -5.4, -5.6, -4, -1.5, 2, 5, 12])  # dB, ear transmission
DCB = np.array([-0.25, -0.6, -0.8, -0.8, -0.5, 0, 0.5, 1.1, 1.5, 1.7, 1.8, 1.8, 1.7, 1.6, 1.4, 1.2, 0.8, 0.5, 0,
                -0.5])  # dB, third-octave to critical-band level
N_THIRD_OCTAVES = 28  # bands 25 Hz - 12.5 kHz
LOW_BAND_LIMIT_DB = 120.0  # dB, highest level of the bands up to 250 Hz that the correction tables cover
P_REF_SQUARED = 4.0e-10  # Pa^2, (20 uPa)^2
_CORE_TABLES = (  # the tables above as intensities 10^(L / 10): range bounds, DLL gains, thresholds, gains, scales
    np.ascontiguousarray(10.0 ** ((RAP[:, None] - DLL) / 10.0)), np.ascontiguousarray(10.0 ** (DLL / 10.0)),
    10.0 ** ((LTQ + A0) / 10.0), 10.0 ** (-(A0 + DCB + LTQ) / 10.0), 0.0635 * 10.0 ** (0.025 * LTQ))


@njit(cache=True)
def _core(intensity, first, bound, dll_gain, threshold, gain, scale, out):  # pragma: no cover - compiled
    n_t = intensity.shape[0]
    n_r = bound.shape[0]
    lcb = np.empty(3)
    for t in range(n_t):
        lcb[0] = 0.0
        lcb[1] = 0.0
        lcb[2] = 0.0
        for i in range(11):
            x = intensity[t, first + i]
            j = 0
            while j < n_r - 1 and x > bound[j, i]:
                j += 1
            lcb[0 if i < 6 else (1 if i < 9 else 2)] += x * dll_gain[j, i]
        for k in range(20):
            x = lcb[k] if k < 3 else intensity[t, first + k + 8]
            nm = 0.0
            if x > threshold[k]:
                nm = scale[k] * (math.sqrt(math.sqrt(0.75 + 0.25 * x * gain[k])) - 1.0)
                if nm < 0.0:
                    nm = 0.0
            out[k, t] = nm
        out[20, t] = 0.0
        if out[0, t] > 0.0:
            korry = 0.4 + 0.32 * out[0, t] ** 0.2
            if korry <= 1.0:
                out[0, t] *= korry


def core_loudness(band_msp, first: int = 0) -> np.ndarray:
    """Core loudness N'_c [sone/Bark] of the 21 critical bands from third-octave band mean squares, free field
    (module docstring, ISO 532-1:2017 clause 5.2; computed on the intensities ``I = p^2 / (20 uPa)^2 =
    10^(L / 10)``, so that only the square roots of the loudness transformation are evaluated).

    Parameters
    ----------
    band_msp : array_like, shape (n_t, n_bands)
        Band mean squares [Pa^2]; the bands ``first .. first + 27`` are 25 Hz - 12.5 kHz, those up to 250 Hz at
        most :data:`LOW_BAND_LIMIT_DB`.
    first : int
        Index of the 25 Hz band.

    Returns
    -------
    ndarray, shape (21, n_t)
    """
    x = np.asarray(band_msp, dtype=float)
    if x.ndim != 2 or not 0 <= first <= x.shape[1] - N_THIRD_OCTAVES:
        raise ValueError(f"core loudness needs (n_t, n_bands) band mean squares with the {N_THIRD_OCTAVES} bands "
                         f"25 Hz - 12.5 kHz from band {first}")
    out = np.empty((ZUP.size, x.shape[0]))
    _core(x / P_REF_SQUARED, int(first), *_CORE_TABLES, out)
    return out


def total_loudness(core_loudness) -> np.ndarray:
    """Loudness N [sone] of core loudnesses (21, n_t) [sone/Bark], the N of :func:`specific_loudness` without
    sampling N'(z) (the same compiled pass with no Bark samples)."""
    core = np.ascontiguousarray(np.asarray(core_loudness, dtype=float))
    if core.ndim != 2 or core.shape[0] != ZUP.size:
        raise ValueError(f"core loudness needs {ZUP.size} critical bands on its first axis")
    return _slopes(core, ZUP, RNS, USL, 0, BARK_TOL)[0]


@njit(cache=True)
def _tone_correction(L, mid, slope_limit, f_min, c_max, out):  # pragma: no cover - compiled
    # L (n, 22): bands 3..24 (index j = band - 3); mid (22,): 500 Hz - 5 kHz bands. Steps of A36.4.3.1 (a)-(j).
    n_s, n = L.shape
    s = np.empty(n - 1)
    mark = np.empty(n, dtype=np.bool_)
    Lp = np.empty(n)
    sp = np.empty(n + 1)
    for q in range(n_s):
        for j in range(n - 1):  # (a) s[j] = s(j + 4) = SPL(j + 4) - SPL(j + 3)
            s[j] = L[q, j + 1] - L[q, j]
        for j in range(n):
            mark[j] = False
        for j in range(1, n - 1):  # (b) encircle s where it changes by > 5 dB; (c) encircle its SPL
            if abs(s[j] - s[j - 1]) > slope_limit:
                if s[j] > 0.0 and s[j] > s[j - 1]:
                    mark[j + 1] = True
                elif s[j] <= 0.0 and s[j - 1] > 0.0:
                    mark[j] = True
        for j in range(n):  # (d) new levels SPL' of the encircled bands
            Lp[j] = L[q, j]
        for j in range(1, n - 1):
            if mark[j]:
                Lp[j] = 0.5 * (L[q, j - 1] + L[q, j + 1])
        if mark[n - 1]:
            Lp[n - 1] = L[q, n - 2] + s[n - 3]
        for j in range(n - 1):  # (e) new slopes s', with s'(3) = s'(4) and s'(25) = s'(24)
            sp[j + 1] = Lp[j + 1] - Lp[j]
        sp[0] = sp[1]
        sp[n] = sp[n - 1]
        background = L[q, 0]  # (g) SPL''(3) = SPL(3)
        total = 0.0
        c = 0.0
        for j in range(n):
            if j > 0:  # (f) average slope sbar(j - 1), (g) SPL''(i) = SPL''(i - 1) + sbar(i - 1)
                total += (sp[j - 1] + sp[j] + sp[j + 1]) / 3.0
                background = L[q, 0] + total
            f = L[q, j] - background  # (h) F = SPL - SPL'', kept from 1.5 dB
            if f < f_min:
                continue
            if mid[j]:  # (i) Table A36-2
                v = 2.0 * f / 3.0 - 1.0 if f < 3.0 else (f / 3.0 if f < 20.0 else c_max)
            else:
                v = f / 3.0 - 0.5 if f < 3.0 else (f / 6.0 if f < 20.0 else 0.5 * c_max)
            if v > c:  # (j) the largest C
                c = v
        out[q] = c


def tone_correction(levels, mid, slope_limit: float, f_min: float, c_max: float) -> np.ndarray:
    """Tone-correction factors C [dB] of the 1/3-octave band levels ``levels`` (n, 22) [dB] of bands 3..24 of
    14 CFR Part 36 A36.4.2.1 (80 Hz - 10 kHz); ``mid`` (22,) marks the bands of 500 Hz - 5 kHz (Table A36-2),
    ``slope_limit`` the 5 dB of step (b), ``f_min`` the 1.5 dB of step (h), ``c_max`` the 6 2/3 dB of Table
    A36-2."""
    L = np.ascontiguousarray(levels, dtype=float)
    out = np.empty(L.shape[0])
    _tone_correction(L, np.ascontiguousarray(mid, dtype=np.bool_), float(slope_limit), float(f_min), float(c_max), out)
    return out
