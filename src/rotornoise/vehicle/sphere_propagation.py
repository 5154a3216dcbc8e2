"""Propagation of source noise spheres to stationary ground observers (issue 27, docs/maps.md).

A :class:`SourceSpheres` holds, per flight condition (state), the noise on a sphere of radius ``R_s`` around the
vehicle in its body frame (built by :mod:`rotornoise.chain.spheres`): complex amplitudes ``X_m(n)`` of the
rotation-frequency harmonics ``m f_r`` (``p = sum_m 2 Re(X_m e^{2 pi i m f_r (tau - tau_s)})`` at emission time
``tau``) and broadband band mean squares ``B(n, f)`` (no Doppler shift). For an observer at ``x`` and a reception
time ``t`` (:func:`receive`):

* emission time ``tau`` of the centre of mass, ``t = tau + |x - x_cm(tau)| / c``
  (:func:`rotornoise.vehicle.path.emission_times`), path length ``R`` and emission direction ``n`` (earth frame),
  ``n_B = A^T n`` in the body frame (``A`` body-to-earth: the state's inside a steady span, the flight's own
  attitude between states);
* the sphere's values in ``n_B``, bilinear in polar angle (non-uniform where refined) and azimuth (the tones'
  complex amplitudes, the broadband's log mean squares), in the state whose span holds ``tau`` or in the two states
  it lies between, combined linearly in time (:meth:`SourceSpheres.states_at`): log mean squares linearly, so levels
  linear in dB, and the tones geometrically, ``x0 (x1 / x0)^w``, each state's harmonic carried to ``tau`` by the
  rotors' own angle ``psi = int Omega dt`` (:meth:`SourceSpheres.rotation`);
* spherical spreading ``R_s / R`` in amplitude;
* Doppler shift: the tones are heard at ``m f_r D``, ``D = 1 / (1 - M . n)``, ``M = V(tau) / c``, and the band
  mean square at ``f`` is the source spectrum's at ``f (1 - M . n)`` (interpolated in log f, as the direct chain);
  the convective amplification is already in the sphere (its F1A is that of the moving source, and the pressure at
  a point does not depend on the observer's motion);
* ISO 9613-1 absorption ``alpha(f) R`` at the received frequency (:func:`rotornoise.vehicle.propagation
  .air_absorption`, tabulated once on a dense log-frequency grid);
* ground reflection from the image point ``(x, y, 2 z_g - z)``: the tones of the direct and reflected paths add
  coherently (each with its own direction, distance, delay and absorption), the broadband by energy; hard ground
  (reflection coefficient 1, the direct chain's model) or an impedance ground with the plane-wave reflection
  coefficient ``Q = (Z sin psi - 1) / (Z sin psi + 1)`` (grazing angle ``psi``) of the Delany-Bazley impedance
  (:func:`delany_bazley`);
* the tones into bands: each tone's mean square in the one band holding its frequency, or (``analyser``, what
  the maps use) in the shares the direct chain's windowed FFT gives a stationary tone of that frequency
  (:func:`rotornoise.vehicle.propagation.tone_bands`), one band-assignment definition for both paths.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rotornoise.atmosphere import Atmosphere
from rotornoise.errors import InputError
from rotornoise.motion.rigid_body import rotation_matrix
from rotornoise.signal.bands import Bands
from rotornoise.signal.weighting import weighting_gain
from rotornoise.vehicle.path import emission_times
from rotornoise.vehicle.propagation import ToneBands, air_absorption

__all__ = ["SourceSpheres", "sphere_directions", "delany_bazley", "reflection_coefficient", "Reception", "receive",
           "StraightPath", "NPD_DISTANCES_FT", "NPD_SIDES", "NPD_REFERENCE", "npd_levels",
           "npd_reference_atmosphere"]

NPD_DISTANCES_FT = (200.0, 400.0, 630.0, 1000.0, 2000.0, 4000.0, 6300.0, 10000.0, 16000.0, 25000.0)  # SAE AIR 1845
FOOT = 0.3048  # m
# observers 45 deg to the pilot's left (+e_y = z x e_x) and right of the track (14 CFR 36 App. H: sidelines at 45 deg)
NPD_SIDES = {"left": np.pi / 4, "centre": 0.0, "right": -np.pi / 4}
# the reference atmosphere of NPD data (SAE AIR 1845 / ECAC Doc 29: 25 C, 70 % relative humidity, 101.325 kPa)
NPD_REFERENCE = {"temperature": 298.15, "relative_humidity": 70.0, "pressure": 101325.0}  # K, %, Pa

_ALPHA_TABLE_HZ = (1.0, 1.0e5, 4001)  # log grid of the tabulated absorption (ratio 1.0029 between nodes)


@dataclass(frozen=True, eq=False)
class SourceSpheres:
    """Source noise spheres of a manoeuvre's flight conditions, steady spans and quasi-steady states (whose span
    is their own time) (SI units; module docstring).

    Attributes
    ----------
    span : ndarray, shape (n_s, 2)
        Steady span of each state [s].
    state_time : ndarray, shape (n_s,)
        Emission time ``tau_s`` of each state (the phase reference of its harmonics) [s].
    velocity : ndarray, shape (n_s, 3)
        Flight velocity, earth frame [m/s].
    attitude : ndarray, shape (n_s, 3, 3)
        Body-to-earth rotation.
    rotation_frequency : ndarray, shape (n_s,)
        f_r [Hz].
    polar, azimuth : ndarray
        Grids [rad]: polar 0..pi from body z (increasing, non-uniform where refined), azimuth uniform 0..2 pi
        (excluded) from body x towards y.
    radius : float
        R_s [m].
    tonal : ndarray, shape (n_s, n_p, n_a, n_h), complex, or None
        X_m at m = 1..n_h [Pa].
    band_centre : ndarray, shape (n_c,) or None
        Band centres of ``broadband`` [Hz] (the map's bands and one more at each end).
    broadband : ndarray, shape (n_s, n_p, n_a, n_c) or None
        Band mean squares at R_s [Pa^2].
    mechanisms : dict
        BPM mechanism -> its part of ``broadband``.
    rotor_angle : scipy.interpolate.PPoly or None
        The flight's ``int Omega dt`` [rad] against time [s] (None: ``2 pi f_r (tau - tau_s)`` of each state).
    state_angle : ndarray, shape (n_s,) or None
        ``rotor_angle`` at each ``state_time`` [rad].
    unresolved : ndarray, shape (n_u, 2)
        Emission-time intervals [s] between states that do not meet the state tolerance.
    """

    span: np.ndarray
    state_time: np.ndarray
    velocity: np.ndarray
    attitude: np.ndarray
    rotation_frequency: np.ndarray
    polar: np.ndarray
    azimuth: np.ndarray
    radius: float
    tonal: np.ndarray | None
    band_centre: np.ndarray | None
    broadband: np.ndarray | None
    mechanisms: dict = field(default_factory=dict)
    rotor_angle: object = None
    state_angle: np.ndarray | None = None
    unresolved: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    def states_at(self, tau):
        """The states heard at emission times ``tau`` [s] and the weight between them: ``(s0, s1, w)``, the
        state whose span holds ``tau`` (``w = 0``), or the last state before ``tau`` and the first after it with
        ``w`` linear in time from the end of the one's span to the start of the other's; before the first and after
        the last state, that state."""
        tau = np.asarray(tau, dtype=float)
        order = np.argsort(self.span[:, 0], kind="stable")
        lo, hi = self.span[order, 0], self.span[order, 1]
        n = lo.size
        k = np.searchsorted(lo, tau, side="right") - 1
        before = k < 0
        k = np.clip(k, 0, n - 1)
        k1 = np.minimum(k + 1, n - 1)
        held = before | (tau <= hi[k]) | (k1 == k)
        gap = np.where(held, 1.0, lo[k1] - hi[k])
        w = np.where(held, 0.0, np.clip((tau - hi[k]) / gap, 0.0, 1.0))
        return order[k], order[np.where(held, k, k1)], w

    def unresolved_at(self, tau) -> np.ndarray:
        """Whether each emission time ``tau`` [s] lies in an interval whose consecutive states differ by more than
        the state tolerance (:func:`rotornoise.chain.spheres.plan_states`)."""
        tau = np.asarray(tau, dtype=float)
        out = np.zeros(tau.shape, dtype=bool)
        for a, b in self.unresolved:
            out |= (tau >= a) & (tau <= b)
        return out

    def rotation(self, tau, s0, s1, w):
        """Rotation frequency ``f_r`` [Hz] at emission times ``tau`` [s] and the rotor turns since each of the two
        states' ``tau_s`` [-]: ``(f_r, turns0, turns1)``. Inside a steady span (``w = 0``, a span of nonzero
        length) ``f_r`` of the state and ``f_r (tau - tau_s)``; elsewhere from the flight's ``int Omega dt``
        where the spheres carry it (``rotor_angle``), else ``f_r`` of the states (linear in ``w``) times
        ``tau - tau_s``."""
        f0, f1 = self.rotation_frequency[s0], self.rotation_frequency[s1]
        f_r = (1.0 - w) * f0 + w * f1
        turns0, turns1 = f0 * (tau - self.state_time[s0]), f1 * (tau - self.state_time[s1])
        if self.rotor_angle is not None:
            varying = np.nonzero((w > 0) | (self.span[s0, 1] == self.span[s0, 0]))[0]
            if varying.size:
                t = tau[varying]
                angle = self.rotor_angle(t) / (2.0 * np.pi)
                f_r[varying] = self.rotor_angle(t, 1) / (2.0 * np.pi)
                turns0[varying] = angle - self.state_angle[s0[varying]] / (2.0 * np.pi)
                turns1[varying] = angle - self.state_angle[s1[varying]] / (2.0 * np.pi)
        return f_r, turns0, turns1


def sphere_directions(polar, azimuth) -> np.ndarray:
    """Unit vectors ``(sin theta cos phi, sin theta sin phi, cos theta)``, shape (n_p, n_a, 3), of polar angles
    ``polar`` and azimuths ``azimuth`` [rad]."""
    t, p = np.meshgrid(np.asarray(polar, dtype=float), np.asarray(azimuth, dtype=float), indexing="ij")
    return np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1)


def delany_bazley(frequency, flow_resistivity: float, density: float = 1.2) -> np.ndarray:
    """Normalised characteristic impedance ``Z = Z_c / (rho c)`` of a porous ground (Delany, M. E. and Bazley,
    E. N. (1970), "Acoustical properties of fibrous absorbent materials", Applied Acoustics 3, 105-116):
    ``Z = 1 + 0.0571 X^-0.754 - i 0.087 X^-0.732``, ``X = rho f / sigma``, for the ``e^{+i omega t}`` time
    dependence of the spheres' harmonics (the paper's fit holds for 0.01 < X < 1; grass is sigma = 100-300 kPa s/m^2,
    Embleton, Piercy and Daigle (1983), JASA 74, 1239-1244).

    Parameters
    ----------
    frequency : array_like
        f > 0 [Hz].
    flow_resistivity : float
        sigma [Pa s/m^2].
    density : float
        Air density rho [kg/m^3].
    """
    if not flow_resistivity > 0:
        raise InputError(f"the ground's flow resistivity must be > 0 Pa s/m^2, got {flow_resistivity}",
                         source="flow_resistivity")
    X = density * np.maximum(np.asarray(frequency, dtype=float), 1e-6) / flow_resistivity
    return 1.0 + 0.0571 * X ** -0.754 - 1j * 0.087 * X ** -0.732


def reflection_coefficient(impedance, sin_grazing) -> np.ndarray:
    """Plane-wave pressure reflection coefficient of a locally reacting ground, ``Q = (Z sin psi - 1) / (Z sin psi +
    1)`` (normalised impedance ``Z``, grazing angle ``psi``; Attenborough, Li and Horoshenkov (2007), Predicting
    Outdoor Sound, Eq. 2.14). Hard ground (``|Z| -> inf``) gives 1."""
    zs = np.asarray(impedance) * np.asarray(sin_grazing)
    return (zs - 1.0) / (zs + 1.0)


@dataclass(frozen=True, eq=False)
class Reception:
    """What an observer hears at sampled reception times (shapes (n_obs, n_t, ...)), absorption and ground included.

    Attributes
    ----------
    tonal_band : ndarray, shape (n_obs, n_t, n_b)
        Tonal mean square per band [Pa^2].
    tonal : ndarray, shape (n_obs, n_t)
        Tonal mean square of all tones kept [Pa^2].
    tonal_a : ndarray, shape (n_obs, n_t)
        Its A-weighted part [Pa^2].
    broadband : ndarray, shape (n_obs, n_t, n_b)
        Broadband band mean squares [Pa^2].
    distance : ndarray, shape (n_obs, n_t)
        Direct path length R [m].
    tau : ndarray, shape (n_obs, n_t)
        Emission time of the direct path [s].
    """

    tonal_band: np.ndarray
    tonal: np.ndarray
    tonal_a: np.ndarray
    broadband: np.ndarray
    distance: np.ndarray
    tau: np.ndarray


class _Absorption:
    """ISO 9613-1 alpha(f) [dB/m] tabulated on a dense log grid and interpolated in log f (alpha is smooth in f)."""

    def __init__(self, atmosphere: Atmosphere, enabled: bool):
        self.enabled = enabled
        if enabled:
            self.log_f = np.linspace(np.log(_ALPHA_TABLE_HZ[0]), np.log(_ALPHA_TABLE_HZ[1]), _ALPHA_TABLE_HZ[2])
            self.alpha = air_absorption(np.exp(self.log_f), atmosphere)

    def table(self):
        """``(ln f [ln Hz], alpha [dB/m])`` of the table (zeros without absorption), for the compiled tones."""
        if not self.enabled:
            return np.log(np.array(_ALPHA_TABLE_HZ[:2])), np.zeros(2)
        return self.log_f, self.alpha

    def __call__(self, f):
        if not self.enabled:
            return np.zeros_like(f)
        return np.interp(np.log(np.maximum(f, _ALPHA_TABLE_HZ[0])), self.log_f, self.alpha)


def _lookup(spheres: SourceSpheres, n_earth, attitude):
    """Bilinear stencil ``(i0, j0, j1, wp, wa)`` of the directions ``n_earth`` (P, 3) in the body frames
    ``attitude`` (P, 3, 3), on the spheres' polar angles (non-uniform where refined: ``searchsorted``) and uniform
    azimuths."""
    n_b = np.einsum("pji,pj->pi", attitude, n_earth)
    theta = np.arccos(np.clip(n_b[:, 2], -1.0, 1.0))
    phi = np.mod(np.arctan2(n_b[:, 1], n_b[:, 0]), 2.0 * np.pi)
    polar = spheres.polar
    i0 = np.clip(np.searchsorted(polar, theta, side="right") - 1, 0, polar.size - 2)
    wp = np.clip((theta - polar[i0]) / (polar[i0 + 1] - polar[i0]), 0.0, 1.0)
    n_a = spheres.azimuth.size
    v = phi / (2.0 * np.pi / n_a)
    j = np.floor(v)
    wa = v - j
    j0 = j.astype(np.int64) % n_a
    j1 = (j0 + 1) % n_a
    return i0, j0, j1, wp, wa


def _interp(values, state, stencil):
    """Bilinear interpolation of ``values`` (n_s, n_p, n_a, m) of the states ``state`` (P,) on the stencil of
    :func:`_lookup`, shape (P, m)."""
    i0, j0, j1, wp, wa = stencil
    n_s, n_p, n_a = values.shape[:3]
    flat = values.reshape(n_s * n_p * n_a, -1)
    row = (state * n_p + i0) * n_a
    wp, wa = wp[:, None], wa[:, None]
    low = np.take(flat, row + j0, axis=0)
    low += wa * (np.take(flat, row + j1, axis=0) - low)
    row += n_a
    high = np.take(flat, row + j0, axis=0)
    high += wa * (np.take(flat, row + j1, axis=0) - high)
    low += wp * (high - low)
    return low


def _between(x0, x1, w):
    """Complex amplitudes of two states combined at the weight ``w`` (P, 1) in time: ``x0 (x1 / x0)^w``, magnitude
    linear in dB and phase along the shorter arc (principal logarithm); linear where either is zero."""
    ok = (x0 != 0) & (x1 != 0)
    ratio = np.where(ok, x1, 1.0) / np.where(ok, x0, 1.0)
    return np.where(ok, x0 * np.exp(w * np.log(ratio)), (1.0 - w) * x0 + w * x1)


def _shift(log_msp, band_step, m_n):
    """Rows of ``log_msp`` (P, n_b + 2) on band centres uniform in log f (``band_step`` = ln of their ratio, one
    extra band at each end) read at ``f (1 - M.n)`` for each of the n_b inner bands, linear in log f: the shift
    ``d = ln(1 - M.n) / band_step`` is below one band (|M.n| < 0.2 for 1/3 octaves), so each band reads between its
    own centre and its neighbour on the side of ``d``."""
    d = (np.log1p(-m_n) / band_step)[:, None]
    mid = log_msp[:, 1:-1]
    slope = np.where(d > 0, log_msp[:, 2:] - mid, mid - log_msp[:, :-2])
    return mid + d * slope


def _path(spheres, path, xyz, t, c0):
    tau = emission_times(path, xyz, t, c0)
    inside = (tau >= path.t0) & (tau <= path.t1)
    tc = np.clip(tau, path.t0, path.t1)
    r = xyz - path.at(tc)
    R = np.linalg.norm(r, axis=1)
    n = r / R[:, None]
    m_n = np.einsum("pi,pi->p", path.velocity(tc), n) / c0
    s0, s1, w = spheres.states_at(tc)
    # the body frame: the state's within its span, the flight's own attitude at the emission between states (the
    # nearer state's on a path without attitude)
    attitude = spheres.attitude[np.where(w < 0.5, s0, s1)]
    between = np.nonzero(w > 0)[0]
    if between.size and hasattr(path, "euler"):
        attitude[between] = rotation_matrix(np.stack([e.spline(tc[between]) for e in path.euler], axis=-1))
    return tau, tc, inside, R, n, m_n, (s0, s1, w), _lookup(spheres, n, attitude)


def receive(spheres: SourceSpheres, path, positions, times, atmosphere: Atmosphere, bands: Bands,
            tonal_f_max: float, *, ground_height: float | None = None, flow_resistivity: float | None = None,
            absorption: bool = True, backend: str = "numba", analyser: ToneBands | None = None) -> Reception:
    """Band levels of the spheres' sound at stationary observers at reception times (module docstring).

    Parameters
    ----------
    spheres : SourceSpheres
        The source.
    path : FlightPath
        The centre-of-mass path (``at``, ``velocity``, ``t0``, ``t1``) [m, m/s, s].
    positions : ndarray, shape (n_obs, 3)
        Observers, earth frame [m].
    times : ndarray, shape (n_t,)
        Reception times [s].
    atmosphere : Atmosphere
        Speed of sound [m/s], density, and the ISO 9613-1 state.
    bands : Bands
        The bands of the result.
    tonal_f_max : float
        Highest received tone kept [Hz].
    ground_height : float or None
        Ground plane z [m] (None: no ground).
    flow_resistivity : float or None
        Delany-Bazley flow resistivity [Pa s/m^2] (None: hard ground).
    absorption : bool
        ISO 9613-1 absorption.
    backend : {"numba", "numpy"}
        The broadband sum, the tones and their band shares by the compiled kernels
        (:func:`rotornoise.vehicle.kernels.sphere_broadband`, :func:`~rotornoise.vehicle.kernels.sphere_tones`,
        :func:`~rotornoise.vehicle.kernels.tone_band_sum`) or the numpy reference path.
    analyser : ToneBands or None
        Each received tone's mean square goes into the bands as the direct chain's windowed FFT puts a stationary
        tone of its frequency (:func:`rotornoise.vehicle.propagation.tone_bands`); None: into the one band that
        holds its frequency.

    Returns
    -------
    Reception
    """
    if backend not in ("numba", "numpy"):
        raise InputError(f"backend must be 'numba' or 'numpy', got {backend!r}", source="backend")
    c0 = float(atmosphere.speed_of_sound)
    x = np.asarray(positions, dtype=float)
    t = np.asarray(times, dtype=float)
    n_obs, n_t, n_b = x.shape[0], t.size, len(bands)
    xyz = np.repeat(x, n_t, axis=0)
    tt = np.tile(t, n_obs)
    alpha = _Absorption(atmosphere, absorption)
    sets = [xyz]
    if ground_height is not None:
        image = xyz.copy()
        image[:, 2] = 2.0 * ground_height - image[:, 2]
        sets.append(image)
    P = xyz.shape[0]
    tonal_band = np.zeros((P, n_b))
    tonal = np.zeros(P)
    tonal_a = np.zeros(P)
    broadband = np.zeros((P, n_b))
    if spheres.broadband is not None:
        log_bb = np.log(np.maximum(spheres.broadband, 1e-300))  # interpolated in direction as log msp
        log_bb_flat = np.ascontiguousarray(log_bb.reshape(-1, log_bb.shape[-1]))
        steps = np.diff(np.log(spheres.band_centre))
        band_step = float(steps.mean())
        if np.ptp(steps) > 1e-6 * band_step or spheres.band_centre.size != n_b + 2:
            raise InputError("the spheres' bands must be the map's bands, uniform in log f, with one more band at "
                             "each end", source="spheres")
        alpha_b = alpha(bands.center)
    harmonics = spheres.tonal
    if harmonics is not None:
        # only the harmonics that can be heard below tonal_f_max (the slowest state, the smallest Doppler factor
        # 1 / (1 + M)); the others are dropped below anyway
        lowest = np.min(spheres.rotation_frequency) / (1.0 + np.max(np.linalg.norm(spheres.velocity, axis=1)) / c0)
        keep = max(1, min(harmonics.shape[-1], int(tonal_f_max // lowest)))
        harmonics = np.ascontiguousarray(harmonics[..., :keep])
        harmonics_flat = harmonics.reshape(-1, keep)
    amplitude = None
    f_direct = None
    direct = None
    n_p, n_a = spheres.polar.size, spheres.azimuth.size
    for k, points in enumerate(sets):
        tau, tc, inside, R, n, m_n, (s0, s1, w), stencil = _path(spheres, path, points, tt, c0)
        i0, j0, j1, wp, wa = stencil
        row0, row1 = (s0 * n_p + i0) * n_a, (s1 * n_p + i0) * n_a
        if k == 0:
            direct = (R, tau)
        spread = spheres.radius / R
        grazing = np.clip(-n[:, 2], 1e-6, 1.0)  # sin psi of the image ray (it points down to the image point)
        impedance = None
        if k == 1 and flow_resistivity is not None:
            impedance = lambda f: delany_bazley(f, flow_resistivity, float(atmosphere.density))  # noqa: E731
        if spheres.tonal is not None:
            f_r, turns0, turns1 = spheres.rotation(tc, s0, s1, w)
            if backend == "numba":
                from rotornoise.vehicle.kernels import sphere_tones

                a = np.empty((P, harmonics.shape[-1]), dtype=complex)
                f = np.empty(a.shape)
                sphere_tones(harmonics_flat, n_a, row0, row1, j0, j1, wp, wa, w, f_r, turns0, turns1, m_n,
                             spread * inside, R, *alpha.table(), a, f)
            else:
                m = np.arange(1, harmonics.shape[-1] + 1)[None, :]
                x = _interp(harmonics, s0, stencil) * np.exp(2j * np.pi * m * turns0[:, None])
                x1 = _interp(harmonics, s1, stencil) * np.exp(2j * np.pi * m * turns1[:, None])
                x = np.where((w > 0)[:, None], _between(x, x1, w[:, None]), x)
                f = f_r[:, None] * m / (1.0 - m_n[:, None])
                a = x * (spread * inside)[:, None] * 10.0 ** (-alpha(f) * R[:, None] / 20.0)
            if impedance is not None:
                a = a * reflection_coefficient(impedance(f), grazing[:, None])
            amplitude = a if amplitude is None else amplitude + a
            if k == 0:
                f_direct = f
        if spheres.broadband is not None:
            alpha_ln = (np.log(10.0) / 10.0) * alpha_b  # per metre, in ln of the mean square
            log_q2 = np.zeros((0, n_b))  # no ground loss (free field, or hard ground)
            if impedance is not None:
                q2 = np.abs(reflection_coefficient(impedance(bands.center)[None, :], grazing[:, None])) ** 2
                log_q2 = np.log(np.maximum(q2, 1e-300))
            if backend == "numba":
                from rotornoise.vehicle.kernels import sphere_broadband

                sphere_broadband(log_bb_flat, n_a, row0, row1, j0, j1, wp, wa, w, np.log1p(-m_n) / band_step,
                                 2.0 * np.log(spread), alpha_ln, R, log_q2, inside.astype(float), broadband)
            else:
                alpha_r = alpha_ln[None, :] * R[:, None]
                if log_q2.size:
                    alpha_r -= log_q2
                log_dir = _interp(log_bb, s0, stencil)
                log_dir += w[:, None] * (_interp(log_bb, s1, stencil) - log_dir)
                log_msp = _shift(log_dir, band_step, m_n)
                log_msp += (2.0 * np.log(spread))[:, None] - alpha_r
                broadband += np.exp(log_msp) * inside[:, None]
    if amplitude is not None:
        msp_h = 2.0 * np.abs(amplitude) ** 2
        msp_h = np.where(f_direct <= tonal_f_max, msp_h, 0.0)
        tonal = msp_h.sum(axis=1)
        tonal_a = (msp_h * weighting_gain(f_direct, "A")).sum(axis=1)
        if analyser is None:
            band = np.searchsorted(bands.upper, f_direct, side="right")
            ok = (f_direct >= bands.lower[0]) & (band < n_b)
            rows = np.broadcast_to(np.arange(P)[:, None], band.shape)
            np.add.at(tonal_band, (rows[ok], band[ok]), msp_h[ok])
        elif backend == "numba":
            from rotornoise.vehicle.kernels import tone_band_sum

            tone_band_sum(analyser.shares, float(analyser.step), np.ascontiguousarray(f_direct),
                          np.ascontiguousarray(msp_h), tonal_band)
        else:
            for h in range(msp_h.shape[1]):  # one (P, n_b) temporary at a time
                shares = analyser.at(f_direct[:, h])
                shares *= msp_h[:, h, None]
                tonal_band += shares
    shape = (n_obs, n_t)
    return Reception(tonal_band=tonal_band.reshape(*shape, n_b), tonal=tonal.reshape(shape),
                     tonal_a=tonal_a.reshape(shape), broadband=broadband.reshape(*shape, n_b),
                     distance=direct[0].reshape(shape), tau=direct[1].reshape(shape))


@dataclass(frozen=True)
class StraightPath:
    """The centre-of-mass path ``x0 + V t`` for ``t0 <= t <= t1`` (``at``, ``velocity`` as :class:`FlightPath`)."""

    x0: np.ndarray
    V: np.ndarray
    t0: float
    t1: float

    def at(self, t) -> np.ndarray:
        """Positions at times ``t`` (n,) [s], shape (n, 3) [m]."""
        return self.x0[None, :] + np.asarray(t, dtype=float)[:, None] * self.V[None, :]

    def velocity(self, t) -> np.ndarray:
        """Velocities, shape (n, 3) [m/s]."""
        return np.broadcast_to(self.V, (np.size(t), 3)).copy()


def npd_levels(spheres: SourceSpheres, state: int, atmosphere: Atmosphere, bands: Bands, tonal_f_max: float,
               distances=None, n_times: int = 801, absorption: bool = True) -> dict:
    """Noise-power-distance levels of one flight condition (a level, straight flyover at the state's velocity and
    attitude, free field): SEL and LAmax against the closest-approach distance for observers below the track
    (``centre``) and 45 deg to either side in the plane across it (``left``, ``right``: to the pilot's left, along
    ``e_y = e_z x e_x`` with ``e_x`` the flight direction and ``e_z`` up, and right; the sideline directions of
    helicopter noise certification, 14 CFR 36 Appendix H, sidelines 150 m beside a 150 m flyover).

    The reception histories (:func:`receive`) are sampled at ``n_times`` times over +-10 d / V about the closest
    approach (the levels there lie > 20 dB below it under spherical spreading alone); ``LAmax`` is the largest
    sampled A-weighted level (no time weighting), ``SEL = 10 lg(sum p_A^2 dt / (p_ref^2 1 s))``.

    Parameters
    ----------
    spheres : SourceSpheres
        The spheres.
    state : int
        The flight condition.
    atmosphere : Atmosphere
        Speed of sound and ISO 9613-1 state.
    bands : Bands
        The spheres' bands (without their two extra bands).
    tonal_f_max : float
        Highest tone kept [Hz].
    distances : array_like, optional
        Closest-approach distances [m] (default: SAE AIR 1845's, :data:`NPD_DISTANCES_FT`).
    n_times : int
        Reception samples per observer.
    absorption : bool
        ISO 9613-1 absorption.

    Returns
    -------
    dict
        ``distance`` (n_d,) [m] and, per side, ``SEL_<side>`` and ``LAmax_<side>`` (n_d,) [dB(A)].
    """
    d = np.asarray(FOOT * np.asarray(NPD_DISTANCES_FT) if distances is None else distances, dtype=float)
    V = np.asarray(spheres.velocity[state], dtype=float)
    speed = float(np.linalg.norm(V))
    if not speed > 0:
        raise InputError("noise-power-distance levels need a flight condition with forward speed", source="npd")
    one = _one_state(spheres, state)
    e_x = V / speed
    e_y = np.cross([0.0, 0.0, 1.0], e_x)
    e_y = e_y / np.linalg.norm(e_y) if np.linalg.norm(e_y) > 0 else np.array([0.0, 1.0, 0.0])
    e_z = np.cross(e_x, e_y)
    c0 = float(atmosphere.speed_of_sound)
    t_span = 10.0 * d.max() / speed
    path = StraightPath(np.zeros(3), V, -2.0 * t_span, 2.0 * t_span)
    gain = None
    out = {"distance": d}
    for side, beta in NPD_SIDES.items():
        sel, lamax = np.empty(d.size), np.empty(d.size)
        for k, dist in enumerate(d):
            x = dist * (np.sin(beta) * e_y - np.cos(beta) * e_z)
            half = 10.0 * dist / speed
            times = np.linspace(-half, half, n_times) + dist / c0
            rec = receive(one, path, x[None, :], times, atmosphere, bands, tonal_f_max, absorption=absorption)
            if gain is None:
                gain = weighting_gain(bands.center, "A")
            msp_a = rec.tonal_a[0] + rec.broadband[0] @ gain
            dt = times[1] - times[0]
            lamax[k] = 10.0 * np.log10(msp_a.max() / 4e-10)
            sel[k] = 10.0 * np.log10(msp_a.sum() * dt / 4e-10)
        out[f"SEL_{side}"], out[f"LAmax_{side}"] = sel, lamax
    return out


def npd_reference_atmosphere(atmosphere: Atmosphere) -> Atmosphere:
    """``atmosphere`` with the temperature, humidity and pressure of NPD data (:data:`NPD_REFERENCE`, SAE AIR 1845),
    which set the ISO 9613-1 absorption; its speed of sound and density (the source's, in the spheres) are kept."""
    from dataclasses import replace

    return replace(atmosphere, **NPD_REFERENCE)


def _one_state(spheres: SourceSpheres, state: int) -> SourceSpheres:
    """The spheres of one state, spanning all time (every emission hears it)."""
    from dataclasses import replace

    pick = slice(state, state + 1)
    return replace(spheres, span=np.array([[-np.inf, np.inf]]), state_time=spheres.state_time[pick],
                   rotor_angle=None, state_angle=None, unresolved=np.zeros((0, 2)),
                   velocity=spheres.velocity[pick], attitude=spheres.attitude[pick],
                   rotation_frequency=spheres.rotation_frequency[pick],
                   tonal=None if spheres.tonal is None else spheres.tonal[pick],
                   broadband=None if spheres.broadband is None else spheres.broadband[pick],
                   mechanisms={k: v[pick] for k, v in spheres.mechanisms.items()})
