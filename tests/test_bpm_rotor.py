"""Rotor integration of the BPM model: frames, Doppler shift, revolution average and contracts.

References: the single-segment model of NASA RP-1218 in its wind-tunnel frame (a non-rotating element that
translates through still air with its observers is exactly that case), hand-derived retarded geometry for
observers on the rotor axis and straight ahead of a blade element, mirror and axial symmetry of a hovering
rotor, and the far-field inverse-square law. Frames: docs/architecture.md (hub frame, e_t = s z x e_r).
"""

from __future__ import annotations

import logging

import numpy as np
import pytest

from rotornoise.acoustics.bpm import BroadbandSettings, ElementFlow, airfoil_self_noise, rotor_broadband
from rotornoise.errors import InputError, ModelError
from rotornoise.signal.bands import band_to_narrowband, fractional_octave_bands

C0 = 340.3
NU = 1.46e-5
MECH = ("tblte_pressure", "tblte_suction", "separation", "lblvs", "bluntness", "tip")
FLOOR_DB = -100.0  # the report's code floor; far below it the shape polynomials underflow double precision
BANDS = fractional_octave_bands(3, 100.0, 40000.0).center  # IEC 61260-1 1/3-octave mid-bands 100 Hz - 40 kHz


def _broadband(r, dr, chord, W, alpha, *, phi, tripped=False, h=None, Psi=None, tip=None, n_azimuth=16,
               alpha_tip=None, tip_lift_slope_ratio=1.0, band_centers=BANDS, **operating):
    """rotor_broadband with the element arrays and model choices as keywords (test shorthand)."""
    flow = ElementFlow(r=r, dr=dr, chord=chord, W=W, alpha=alpha, phi=phi, te_thickness=h)
    settings = BroadbandSettings(tripped=tripped, tip=tip, tip_lift_slope_ratio=tip_lift_slope_ratio,
                                 bluntness=h is not None, te_solid_angle=np.radians(14.0) if Psi is None else Psi,
                                 n_azimuth=n_azimuth)
    return rotor_broadband(flow, operating.pop("observers"), settings, band_centers=band_centers,
                           alpha_tip=alpha_tip, **operating)


def _assert_levels_equal(actual, desired, atol=1e-9):
    """Levels equal to ``atol`` dB where the reference is above FLOOR_DB, and both below it elsewhere."""
    audible = desired > FLOOR_DB
    np.testing.assert_allclose(actual[audible], desired[audible], atol=atol)
    assert np.all(actual[~audible] < FLOOR_DB + atol)


def _rotor(n=12, R=0.12):
    """A small two-bladed hovering rotor (DJI-9443-like size, 5400 rpm) with BEMT-like inflow."""
    r = np.linspace(0.25 * R, 0.97 * R, n)
    omega = 5400 * 2 * np.pi / 60
    vi = 3.0
    return dict(r=r, dr=np.full(n, 0.75 * R / n), chord=np.linspace(0.025, 0.012, n), W=np.hypot(omega * r, vi),
                alpha=np.radians(np.linspace(7.0, 3.0, n)), phi=np.arctan2(vi, omega * r), omega=omega)


def _run(geom, observers, **kw):
    g = dict(geom)
    args = dict(phi=g.pop("phi"), omega=g.pop("omega"), n_blades=2, rotation_sign=1, observers=observers,
                speed_of_sound=C0, nu=NU, tripped=False, h=3e-4, Psi=np.radians(12.0), tip="round")
    args.update(kw)
    return _broadband(g["r"], g["dr"], g["chord"], g["W"], g["alpha"], **args)


@pytest.mark.parametrize("tripped", [True, False])
def test_non_rotating_translating_element_is_the_wind_tunnel_case(tripped):
    """One element, omega = 0, moving along +z_hub at U through still air with the chord along -z_hub
    (phi + alpha = 90 deg) and the observer moving with it: source and observer are at rest relative to each
    other in a uniform stream, the BPM report's own setting. Placing the observer at retarded (r_e, Theta_e,
    Phi_e) in the element frame (x_e = -z_hub, y_e = e_r = x_hub, z_e = -y_hub for s = +1) must reproduce the
    single-airfoil spectra of every mechanism to 1e-9 dB (no Doppler shift, Eqs. (B1), (B2) recovered)."""
    U, c, L, r = 60.0, 0.2, 0.3, 0.8
    r_e, th, ph = 1.5, np.radians(125.0), np.radians(65.0)
    x_e, y_e, z_e = np.array([0, 0, -1.0]), np.array([1.0, 0, 0]), np.array([0, -1.0, 0])
    R_e = r_e * (np.cos(th) * x_e + np.sin(th) * np.cos(ph) * y_e + np.sin(th) * np.sin(ph) * z_e)
    obs = np.array([r, 0.0, 0.0]) + R_e - U * (r_e / C0) * np.array([0, 0, 1.0])
    common = dict(h=1e-3, Psi=np.radians(14.0), tip="flat", alpha_tip=np.radians(6.0), tip_lift_slope_ratio=0.8)
    rot = _broadband([r], [L], [c], [U], [np.radians(4.0)], phi=[np.radians(86.0)], n_blades=1, omega=0.0,
                          rotation_sign=1, observers=obs, speed_of_sound=C0, nu=NU, tripped=tripped,
                          axial_velocity=U, **common)
    one = airfoil_self_noise(rot.band_centers, chord=c, span=L, U=U, alpha=np.radians(4.0), r_e=r_e, Theta_e=th,
                             Phi_e=ph, speed_of_sound=C0, nu=NU, tripped=tripped, **common)
    for name in MECH:
        ref = getattr(one, name)
        if ref is None:
            assert getattr(rot, name) is None
            continue
        _assert_levels_equal(rot.spl(name)[0], ref)


def test_doppler_shift_for_an_observer_ahead_of_the_element():
    """One azimuth sample (psi = 0) of a ccw rotor: the element at r x_hub moves along +y_hub with Omega r; an
    observer at R (0, cos b, sin b) from it (ahead and above) sees it approach with M cos b. Hand geometry:
    chord x_e = -y_hub, so Theta_e = 180 deg - b, Phi_e = 90 deg, and Eq. (B1) with M = Omega r / c_0 holds
    exactly; the band received at f comes from the band emitted at f (1 - M cos b). The rotor result must
    equal the single-airfoil spectrum evaluated at those emission frequencies (1e-9 dB)."""
    r, omega, c, L, b, R = 0.1, 700.0, 0.02, 0.01, np.radians(30.0), 2.0
    M = omega * r / C0
    obs = np.array([r, 0.0, 0.0]) + R * np.array([0.0, np.cos(b), np.sin(b)])
    rot = _broadband([r], [L], [c], [omega * r], [np.radians(3.0)], phi=[np.radians(-3.0)], n_blades=1,
                          omega=omega, rotation_sign=1, observers=obs, speed_of_sound=C0, nu=NU, tripped=False,
                          n_azimuth=1)
    f = rot.band_centers
    one = airfoil_self_noise(f * (1.0 - M * np.cos(b)), chord=c, span=L, U=omega * r, alpha=np.radians(3.0),
                             r_e=R, Theta_e=np.pi - b, Phi_e=np.pi / 2, speed_of_sound=C0, nu=NU, tripped=False)
    for name in ("tblte_pressure", "tblte_suction", "separation", "lblvs"):
        _assert_levels_equal(rot.spl(name)[0], getattr(one, name))


def test_on_axis_observer_in_hover():
    """Observer on the rotor axis at height H: every azimuth has the same geometry, no Doppler shift
    (M_s . n = 0). Hand geometry for an element at r with pitch theta: r_e = sqrt(r^2 + H^2),
    cos Theta_e = -H sin(theta)/r_e, sin^2 Phi_e = H^2 cos^2(theta)/(r^2 + H^2 cos^2 theta); the convective
    factors reduce to (1 - 0.8 M cos Theta_e)^-2 (eddies only). So the rotor level is B times the wind-tunnel
    spectrum at those angles corrected by 10 log10[(1 + M cos)(1 + 0.2 M cos)^2 / (1 - 0.8 M cos)^2] (1e-9 dB)."""
    r, omega, c, L, H, B = 0.09, 565.0, 0.02, 0.01, 1.5, 3
    alpha, phi = np.radians(5.0), np.radians(4.0)
    theta = alpha + phi
    rot = _broadband([r], [L], [c], [omega * r], [alpha], phi=[phi], n_blades=B, omega=omega,
                          rotation_sign=-1, observers=[[0.0, 0.0, H]], speed_of_sound=C0, nu=NU, tripped=True)
    r_e = np.hypot(r, H)
    cos_t = -H * np.sin(theta) / r_e
    sin2_phi = (H * np.cos(theta)) ** 2 / (r**2 + (H * np.cos(theta)) ** 2)
    one = airfoil_self_noise(rot.band_centers, chord=c, span=L, U=omega * r, alpha=alpha, r_e=r_e,
                             Theta_e=np.arccos(cos_t), Phi_e=np.arcsin(np.sqrt(sin2_phi)), speed_of_sound=C0,
                             nu=NU, tripped=True)
    M = omega * r / C0
    corr = 10 * np.log10((1 + M * cos_t) * (1 + 0.2 * M * cos_t) ** 2 / (1 - 0.8 * M * cos_t) ** 2)
    for name in ("tblte_pressure", "tblte_suction", "separation"):
        _assert_levels_equal(rot.spl(name)[0], getattr(one, name) + corr + 10 * np.log10(B))


def test_mirror_symmetry_of_rotation_sense():
    """A cw rotor heard at (x, -y, z) equals the ccw rotor heard at (x, y, z) (mirror image in the x-z plane),
    for every mechanism, band and observer (1e-9 dB)."""
    geom = _rotor()
    obs = np.array([[1.2, 0.7, -0.9], [-0.4, 1.5, 0.3], [0.9, -0.2, 1.4]])
    ccw = _run(geom, obs, rotation_sign=1)
    cw = _run(geom, obs * np.array([1.0, -1.0, 1.0]), rotation_sign=-1)
    for name in MECH:
        np.testing.assert_allclose(cw.spl(name), ccw.spl(name), atol=1e-9)


def test_hover_is_axisymmetric():
    """In hover the revolution average does not depend on the observer's azimuth: rotating an observer by
    2 pi / n_azimuth permutes the samples (equal to 1e-9 dB); by an arbitrary 17 deg it agrees within 0.02 dB
    with 32 samples at 2 m (sampling error of the average; measured 0.006 dB)."""
    geom = _rotor()
    base = np.array([1.5, 0.0, -1.2])

    def rotz(a):
        return np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]]) @ base

    res = _run(geom, np.stack([base, rotz(2 * np.pi / 32 * 5), rotz(np.radians(17.0))]), n_azimuth=32)
    spl = res.spl()
    np.testing.assert_allclose(spl[1], spl[0], atol=1e-9)
    np.testing.assert_allclose(spl[2], spl[0], atol=0.02)


def test_far_field_inverse_square():
    """Far from the rotor, doubling the distance (40 R -> 80 R, 45 deg below the disk) lowers every band by
    6.02 dB within 0.01 dB (the residual, 0.002 dB, is the O(R/d) change of the retarded angles)."""
    geom = _rotor()
    d = np.array([np.cos(np.radians(-45.0)), 0.0, np.sin(np.radians(-45.0))])
    res = _run(geom, np.stack([40 * 0.12 * d, 80 * 0.12 * d]))
    np.testing.assert_allclose(res.spl()[0] - res.spl()[1], 20 * np.log10(2.0), atol=0.01)


def test_azimuth_sampling_converges():
    """The 16-sample revolution average (the default) is within 0.05 dB of a 128-sample one in every band within
    20 dB of the peak, for an observer at 1.9 m, 45 deg below the disk (measured 0.010 dB; 8 samples: 0.09 dB).
    In the rotor plane the Doppler swing is largest and 16 samples are 0.8 dB off (32: 0.17 dB), see docs."""
    geom = _rotor()
    obs = 1.9 * np.array([[np.cos(np.radians(-45.0)), 0.0, np.sin(np.radians(-45.0))]])
    coarse, fine = _run(geom, obs, n_azimuth=16).spl()[0], _run(geom, obs, n_azimuth=128).spl()[0]
    relevant = fine > fine.max() - 20.0
    np.testing.assert_allclose(coarse[relevant], fine[relevant], atol=0.05)


def test_narrowband_conserves_band_energy():
    """BroadbandResult.narrowband spreads each band over its width: on a 2-Hz grid covering all bands the sum per
    observer equals the total band mean square (1e-9 relative)."""
    geom = _rotor(n=6)
    bands = fractional_octave_bands(3, 100.0, 10000.0)
    res = _run(geom, [[1.0, 0.0, -1.0], [0.0, 2.0, 0.5]], band_centers=bands.center)
    f = np.arange(1.0, 12000.0, 2.0)
    np.testing.assert_allclose(band_to_narrowband(res.band_centers, res.mean_square, f).sum(axis=1), res.mean_square.sum(axis=1), rtol=1e-9)


def test_total_is_sum_of_mechanisms_and_optional_parts_absent():
    """The total is the mean-square sum of the mechanisms; a tripped rotor without h and tip has no LBL-VS,
    bluntness or tip part."""
    geom = _rotor(n=6)
    full = _run(geom, [[1.0, 0.0, -1.0]])
    np.testing.assert_allclose(full.mean_square, sum(full.mechanism(m) for m in MECH), rtol=1e-12)
    bare = _run(geom, [[1.0, 0.0, -1.0]], tripped=True, h=None, Psi=None, tip=None)
    assert bare.lblvs is None and bare.bluntness is None and bare.tip is None
    with pytest.raises(InputError):
        bare.mechanism("tip")


def test_stall_is_logged(caplog):
    """Elements beyond the stall switch are reported once per call at INFO, naming blade elements."""
    geom = _rotor(n=6)
    geom["alpha"] = np.radians(np.linspace(18.0, 4.0, 6))
    with caplog.at_level(logging.INFO, logger="rotornoise.acoustics.bpm"):
        _run(geom, [[1.0, 0.0, -1.0]])
    assert "blade element" in caplog.text and "stalled" in caplog.text


@pytest.mark.parametrize("change", [dict(rotation_sign=0), dict(omega=-1.0), dict(n_azimuth=0), dict(n_blades=0),
                                    dict(observers=[[1.0, 2.0]]), dict(chord_scale=-1.0), dict(short_dr=True),
                                    dict(h=-1e-3), dict(tip="pointy"), dict(axial_velocity=400.0)])
def test_bad_input_raises(change):
    """Impossible rotor input raises InputError: rotation sign not +-1, negative speed, no samples or blades,
    wrong observer shape, negative chord or h, per-element arrays of the wrong length, unknown tip, supersonic
    axial speed."""
    geom = _rotor(n=6)
    change = dict(change)
    if change.pop("chord_scale", None):
        geom["chord"] = -geom["chord"]
    if change.pop("short_dr", None):
        geom["dr"] = geom["dr"][:-1]
    observers = change.pop("observers", [[1.0, 0.0, -1.0]])
    with pytest.raises(InputError):
        _run(geom, observers, **change)


def test_observer_on_a_blade_element_is_a_model_error():
    """An observer exactly at a blade element position has no retarded distance: ModelError."""
    geom = _rotor(n=6)
    with pytest.raises(ModelError):
        _run(geom, [[geom["r"][2], 0.0, 0.0]])


def test_observer_blocks_on_threads_equal_one_block(monkeypatch):
    """Observer blocks computed on two threads at once give the numbers of one block on one thread, bit for bit
    (each observer's levels depend on it alone), in the observers' order."""
    import rotornoise.acoustics.bpm.rotor as bpm_rotor

    geom = _rotor()
    a = np.radians(np.linspace(-80.0, 80.0, 9))
    observers = 1.9 * np.column_stack([np.cos(a), np.zeros_like(a), np.sin(a)])
    monkeypatch.setattr(bpm_rotor, "block_threads", lambda: 1)
    one = _run(geom, observers)
    monkeypatch.setattr(bpm_rotor, "block_threads", lambda: 2)
    monkeypatch.setattr(bpm_rotor, "MAX_BLOCK_VALUES", 12 * 16 * 34 * 2 * 2)  # two observers a block: 5 blocks
    monkeypatch.setattr(bpm_rotor, "SERIAL_BELOW", 0)
    two = _run(geom, observers)
    for name in ("mean_square", *(m for m in bpm_rotor.MECHANISMS if getattr(one, m) is not None)):
        assert np.array_equal(getattr(one, name), getattr(two, name)), name
