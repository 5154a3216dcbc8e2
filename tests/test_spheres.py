"""Source noise spheres and their propagation to ground observers (issue 27, docs/maps.md).

The vehicle of tests/test_maps_physics.py: one DJI 9443 rotor at 5600 RPM (16 steps per revolution, 0.1 s
windows, hard ground, BPM broadband) flying a straight, level pass at 10 m/s and 10 m height."""

import math
from pathlib import Path

import numpy as np
import pytest

from rotornoise.acoustics.noise import noise
from rotornoise.acoustics.observers import Observers
from rotornoise.atmosphere import isa
from rotornoise.case import Case
from rotornoise.chain.manoeuvre import fly_case, source_providers
from rotornoise.chain.maps import MapSettings, flight_map
from rotornoise.chain.sphere_maps import sphere_map
from rotornoise.chain.spheres import (
    SPHERES_FILE,
    SphereSettings,
    SphereState,
    compute_spheres,
    plan_states,
    sphere_block,
    state_block,
)
from rotornoise.motion.rigid_body import rotation_matrix
from rotornoise.signal.bands import fractional_octave_bands
from rotornoise.vehicle.path import FlightPath, source_step
from rotornoise.vehicle.propagation import air_absorption, tone_bands
from rotornoise.vehicle.sphere_propagation import (
    SourceSpheres,
    delany_bazley,
    npd_levels,
    receive,
    reflection_coefficient,
    sphere_directions,
)
from rotornoise.vehicle.steady_windows import frozen_flight, steady_spans
from test_maps_physics import _data

CLIMB = Path(__file__).resolve().parents[1] / "examples" / "vehicles" / "two_rotor_climb.toml"


def _db(msp):
    return 10.0 * np.log10(np.maximum(msp, 1e-300) / 4e-10)


@pytest.fixture(scope="module")
def steady(shared_data):
    case = Case.from_dict(_data(shared_data, duration=3.0, broadband=True))
    return case, fly_case(case, noise=False).flight


def test_sphere_equals_the_direct_f1a_at_observers_moving_with_the_vehicle(steady):
    """The sphere's harmonics (one revolution of the reused steady sources, FFT) equal the F1A record of explicit
    sources at the same co-moving observers over two revolutions: the record is periodic with one revolution and its
    harmonic amplitudes agree to round-off (1e-9 of the largest)."""
    case, flight = steady
    atm, s = case.atmosphere, case.acoustics
    R = 10.0
    polar, azimuth = np.radians([30.0, 90.0, 150.0]), np.radians([0.0, 120.0])
    block = sphere_block(flight, (0.0, 3.0), polar, azimuth, atm, s, R)
    c0 = float(atm.speed_of_sound)
    tau_s = 1.5
    path = FlightPath.of(flight)
    V = path.velocity(np.array([tau_s]))[0]
    A = rotation_matrix(flight.trajectory.euler[np.argmin(np.abs(flight.trajectory.times - tau_s))])
    n = sphere_directions(polar, azimuth).reshape(-1, 3) @ A.T
    start = path.at(np.array([tau_s]))[0] - V * tau_s + R * (n - V / c0)
    obs = Observers(start, np.broadcast_to(V, start.shape).copy(), tuple(f"o{k}" for k in range(n.shape[0])))
    dtau = source_step(flight, s.steps_per_revolution)
    n_t = s.steps_per_revolution
    tau = flight.trajectory.times[0] + dtau * np.arange(int(0.9 / dtau), int(2.4 / dtau))
    p = 0.0
    for prov in source_providers(flight, s, dtau, steady_reuse=False):
        h = noise(prov(tau), obs, atm, t_start=tau_s + R / c0, duration=2 * n_t * dtau, dt=dtau, periodic=False)
        p = p + h.thickness[:, :2 * n_t] + h.loading[:, :2 * n_t]
    np.testing.assert_allclose(p[:, :n_t], p[:, n_t:], atol=1e-9 * np.abs(p).max())
    X = np.fft.rfft(p[:, :n_t], axis=1)[:, 1:(n_t + 1) // 2] / n_t
    got = block["tonal"].reshape(X.shape)
    np.testing.assert_allclose(got, X, rtol=0, atol=1e-9 * np.abs(X).max())


def test_far_field_levels_fall_6_db_per_doubling_of_the_radius(steady):
    """From the default radius (10 m) on, the BPF level falls 6.02 dB per doubling within 0.2 dB (measured 6.08-6.20
    dB from 10 to 20 m, 6.05-6.11 dB from 20 to 40 m: the F1A near-field terms decay) and the broadband (BPM, a
    far-field model) by 6.02 dB to 0.01 dB."""
    case, flight = steady
    pol, az = np.radians([120.0, 150.0]), np.radians([0.0, 90.0])
    levels = []
    for R in (10.0, 20.0, 40.0):
        b = sphere_block(flight, (0.0, 3.0), pol, az, case.atmosphere, case.acoustics, R)
        levels.append((_db(2 * np.abs(b["tonal"][..., 1]) ** 2), _db(b["broadband"].sum(-1))))
    for (t0, b0), (t1, b1) in zip(levels[:-1], levels[1:]):
        assert np.all(np.abs(t0 - t1 - 20 * np.log10(2)) < 0.2)
        assert np.all(np.abs(b0 - b1 - 20 * np.log10(2)) < 0.01)


def test_polar_grid_converges(steady):
    """Linear interpolation between polar rows (the propagation's: complex tones, log band mean squares), against
    the sphere computed at the midpoints, on a 2.5 deg block at 0 and 90 deg azimuth. 10 deg rows (the default base
    grid): BPF within the refinement tolerance of 0.5 dB everywhere (measured 0.41 dB at 95 deg; 5 deg rows: 0.11
    dB), so the tones need no refinement here; broadband OASPL within 0.5 dB except at the cusp of the rotor-plane
    minimum (BPM's directivity zero, 10 dB below the maximum), where it misses by more (measured 0.74 dB at 85 deg;
    5 deg rows: 1.20 dB at 82.5 deg) and the refinement adds rows (test_refined_grid_meets_its_tolerance)."""
    case, flight = steady
    fine = np.radians(np.arange(0.0, 180.01, 2.5))
    b = sphere_block(flight, (0.0, 3.0), fine, np.radians([0.0, 90.0]), case.atmosphere, case.acoustics, 10.0)
    for arr, k, tol, cusp_tol in ((2 * np.abs(b["tonal"][..., 1]) ** 2, 4, 0.5, 0.5),
                                  (2 * np.abs(b["tonal"][..., 1]) ** 2, 2, 0.15, 0.15),
                                  (b["broadband"].sum(-1), 4, 0.5, 1.0), (b["broadband"].sum(-1), 2, 0.15, 1.3)):
        coarse, mid = arr[::k], arr[k // 2::k]
        err = np.abs(_db(0.5 * (coarse[:-1] + coarse[1:])) - _db(mid))
        lvl = _db(mid)
        at = np.degrees(fine[k // 2::k])
        cusp = np.abs(at[:, None] - np.degrees(fine[np.argmin(_db(arr), axis=0)])[None, :]) < 6
        assert np.all(err[~cusp] < tol)
        assert np.all(err < cusp_tol)
        assert lvl.max() - lvl[cusp].max() > 5.0 or not np.any(cusp)


def test_refined_grid_meets_its_tolerance(steady):
    """The refined sphere (compute_spheres: 10 deg rows plus rows where the midpoint check missed by more than
    0.5 dB) against the sphere computed at the midpoint of every final polar interval, at 0 and 90 deg azimuth:
    the propagation's interpolation (complex tones, log band mean squares) misses the BPF level and the broadband
    OASPL by at most the refinement tolerance, 0.5 dB, wherever the level lies within 30 dB of the sphere's
    maximum (measured: 0.16 dB BPF at 115 deg, 0.41 dB broadband at 83.1 deg; rows added at 75, 77.5, 82.5, 83.75,
    85, 87.5, 95, 125 and 135 deg), and the grid holds every 10 deg row plus refined rows."""
    from rotornoise.chain.spheres import _indicators

    case, flight = steady
    sph = compute_spheres(flight, case.atmosphere, case.acoustics)
    deg = np.degrees(sph.polar)
    assert set(np.round(np.arange(0.0, 180.1, 10.0), 9)) <= set(np.round(deg, 9))
    extra = deg[~np.isclose(deg % 10.0, 0.0) & ~np.isclose(deg % 10.0, 10.0)]
    assert np.any(np.abs(extra - 85.0) < 3.0)  # the broadband's rotor-plane cusp
    mid = 0.5 * (sph.polar[:-1] + sph.polar[1:])
    j = [0, 18]  # azimuth 0 and 90 deg
    got = sphere_block(flight, (0.0, 3.0), mid, sph.azimuth[j], case.atmosphere, case.acoustics, 10.0)
    guess = {"tonal": 0.5 * (sph.tonal[0, :-1][:, j] + sph.tonal[0, 1:][:, j]),
             "broadband": np.sqrt(sph.broadband[0, :-1][:, j] * sph.broadband[0, 1:][:, j])}
    want, est = _indicators(got, 2), _indicators(guess, 2)
    top = _indicators({"tonal": sph.tonal[0], "broadband": sph.broadband[0]}, 2).max(axis=(0, 1))
    loud = want > top - 30.0
    assert np.all(np.abs(est - want)[loud] <= 0.5)


def test_quasi_steady_state_of_a_steady_step_equals_the_steady_sphere(steady):
    """The quasi-steady state of a step inside a steady span (frozen_flight, its own source step and rotor phase,
    harmonics turned by the real rotors' lead) equals the steady span's sphere at the same time: tones to 1e-9 of
    the largest amplitude (the same F1A of the same sources, the phase referred to the same rotor angle; round-off
    of the time and angle arithmetic), broadband to 1e-12 relative; the frozen flight is steady from end to end."""
    case, flight = steady
    k = int(np.argmin(np.abs(flight.trajectory.times - 1.5)))
    frozen = frozen_flight(flight, k, 5)
    assert steady_spans(frozen) == [(frozen.trajectory.times[0], frozen.trajectory.times[-1])]
    np.testing.assert_allclose(frozen.trajectory.velocity_earth, flight.trajectory.velocity_earth[[k] * 11], atol=1e-12)
    polar, azimuth = np.radians([30.0, 95.0, 150.0]), np.radians([0.0, 130.0])
    ref = sphere_block(flight, (0.0, 3.0), polar, azimuth, case.atmosphere, case.acoustics, 10.0)
    got = state_block(flight, SphereState(1.5, (1.5, 1.5), k), polar, azimuth, case.atmosphere, case.acoustics, 10.0)
    np.testing.assert_allclose(got["tonal"], ref["tonal"], rtol=0, atol=1e-9 * np.abs(ref["tonal"]).max())
    np.testing.assert_allclose(got["broadband"], ref["broadband"], rtol=1e-12)


@pytest.fixture(scope="module")
def climb():
    from rotornoise.case.model import load_case

    case = load_case(CLIMB)
    return case, fly_case(case, noise=False).flight


@pytest.mark.slow
def test_quasi_steady_states_of_the_two_rotor_climb_meet_the_state_tolerance(climb):
    """two_rotor_climb (no steady span: RPM ramp 5000 -> 6000 between 0.5 and 1.5 s, accelerating climb): the states
    plan_states chooses include both ends and are denser over the ramp; between consecutive states, the probes of
    the states a quarter and three quarters of the way (not the midpoints the planner checked) lie within the state
    tolerance (0.5 dB) of the levels interpolated in dB between the two (measured: at most 0.27 dB)."""
    from rotornoise.chain.spheres import PROBE_STEP, _grid, _indicators, _miss

    case, flight = climb
    settings = SphereSettings()
    states, unresolved = plan_states(flight, case.atmosphere, case.acoustics, settings)
    times = flight.trajectory.times
    steps = [st.step for st in states]
    assert unresolved == [] and steps[0] == 0 and steps[-1] == times.size - 1
    assert sum(1 for st in states if 0.5 <= st.time <= 1.5) > sum(1 for st in states if st.time > 1.5)
    polar, azimuth = _grid(PROBE_STEP)

    def probe(k):
        block = state_block(flight, SphereState(float(times[k]), (times[k], times[k]), k), polar, azimuth,
                            case.atmosphere, case.acoustics, settings.radius)
        return _indicators(block, 2)

    ends = {k: probe(k) for k in steps}
    worst = 0.0
    for a, b in zip(steps[:-1], steps[1:]):
        for k in sorted({a + (b - a) // 4, a + 3 * (b - a) // 4} - {a, b}):
            worst = max(worst, _miss(ends[a], ends[b], probe(k), (times[k] - times[a]) / (times[b] - times[a])))
    assert worst <= settings.state_tolerance_db


@pytest.mark.slow
def test_two_rotor_climb_sphere_map_agrees_with_the_direct_map(climb, tmp_path):
    """two_rotor_climb on the sphere path (quasi-steady states only) against the direct time-domain chain at three
    of its microphones (10 m to the side, 0 m high; closest approach 10.2, 14.3 and 31.7 m, beyond the 10 m
    sphere): within 1 dB in LAmax and SEL and 1 EPNdB (issue 27 item 4; measured at all 7 microphones: LAmax 0.07 dB,
    SEL 0.12 dB, EPNL 0.17 EPNdB at most), none flagged."""
    case, flight = climb
    obs = Observers.points([[0.0, 10.0, 0.0], [10.0, 10.0, 0.0], [-30.0, 10.0, 0.0]])
    direct = flight_map(case, flight, tmp_path / "d", MapSettings(workers=0), observers=obs).dataset
    sphere = sphere_map(case, flight, tmp_path / "s", MapSettings(workers=0), observers=obs).dataset
    np.testing.assert_array_equal(sphere["sphere_limits"].values, 0)
    for name in ("LAmax", "SEL", "EPNL"):
        assert np.all(np.abs(sphere[name].values - direct[name].values) < 1.0), name


def test_states_in_time_and_their_interpolation():
    """states_at: inside a span its state (w = 0), between spans the two neighbours with w linear from the end of
    one to the start of the next, clamped before the first and after the last; receive interpolates the levels of
    the two in dB: a stationary omnidirectional source whose second state is 10 dB louder (broadband and tone)
    is heard w 10 dB louder at the emission w of the way between them (closed form: spreading only, no absorption,
    to 1e-9 dB)."""
    atm = isa()
    polar, azimuth = np.linspace(0.0, math.pi, 7), np.arange(12) * math.radians(30.0)
    bands = fractional_octave_bands(3, 100.0, 5000.0)
    ratio = bands.center[1] / bands.center[0]
    centre = np.concatenate([[bands.center[0] / ratio], bands.center, [bands.center[-1] * ratio]])
    B0, A, Rs = 1e-6, 0.02, 10.0
    bb = np.stack([np.full((7, 12, centre.size), B0), np.full((7, 12, centre.size), 10 * B0)])
    tone = np.stack([np.full((7, 12, 1), A), np.full((7, 12, 1), A * math.sqrt(10))]).astype(complex)
    sph = SourceSpheres(span=np.array([[0.0, 2.0], [4.0, 4.0]]), state_time=np.array([1.0, 4.0]),
                        velocity=np.zeros((2, 3)), attitude=np.stack([np.eye(3)] * 2),
                        rotation_frequency=np.array([100.0, 100.0]), polar=polar, azimuth=azimuth, radius=Rs,
                        tonal=tone, band_centre=centre, broadband=bb)
    s0, s1, w = sph.states_at(np.array([-1.0, 1.0, 2.5, 3.0, 4.0, 6.0]))
    np.testing.assert_array_equal(s0, [0, 0, 0, 0, 1, 1])
    np.testing.assert_array_equal(s1, [0, 0, 1, 1, 1, 1])
    np.testing.assert_allclose(w, [0, 0, 0.25, 0.5, 0, 0])
    c = float(atm.speed_of_sound)
    d = 50.0
    times = np.array([1.0, 2.5, 3.0, 3.5]) + d / c  # emission at 1, 2.5, 3, 3.5 s
    for backend in ("numba", "numpy"):
        rec = receive(sph, _Line([0.0, 0.0, 20.0], [0.0, 0.0, 0.0], 0.0, 5.0), np.array([[d, 0.0, 20.0]]), times,
                      atm, bands, 1e4, absorption=False, backend=backend)
        gain = 10 * np.log10((Rs / d) ** 2) + 10 * np.array([0.0, 0.25, 0.5, 0.75])
        np.testing.assert_allclose(_db(rec.broadband[0].sum(-1)), _db(B0 * len(bands)) + gain, atol=1e-9)
        np.testing.assert_allclose(_db(rec.tonal[0]), _db(2 * A**2) + gain, atol=1e-9)


class _Line:
    """Straight path x0 + V t for t0..t1."""

    def __init__(self, x0, V, t0, t1):
        self.x0, self.V, self.t0, self.t1 = np.asarray(x0, float), np.asarray(V, float), t0, t1

    def at(self, t):
        return self.x0[None, :] + np.asarray(t, float)[:, None] * self.V[None, :]

    def velocity(self, t):
        return np.broadcast_to(self.V, (np.size(t), 3))


def _emission(x, t, x0, V, c):
    """Closed-form emission time of a straight path: |x - x0 - V tau| = c (t - tau), the root tau < t of
    (c^2 - V^2) tau^2 - 2 (c^2 t - V.d) tau + c^2 t^2 - d^2 = 0 with d = x - x0."""
    d = x - x0
    a = c * c - V @ V
    b = -2.0 * (c * c * t - d @ V)
    cc = c * c * t * t - d @ d
    return (-b - math.sqrt(b * b - 4 * a * cc)) / (2 * a)


def test_moving_point_source_of_known_directivity_matches_its_closed_form():
    """A synthetic sphere: one tone X_1 = A (1 + cos(theta) / 2) at f_r = 200 Hz and a broadband spectrum
    B = B0 (f / 1 kHz)^-2 (a power law: exact under interpolation in log f), moving at 30 m/s along x at 15 m height
    over hard ground (z = 0). Closed forms at an observer x and reception time t: emission time of the straight path
    (quadratic, :func:`_emission`), R = |x - x_e|, n = (x - x_e)/R, D = 1 / (1 - V.n / c); tone amplitude
    a = A (1 + n_z / 2) (R_s / R) 10^(-alpha(f_r D) R / 20) e^(2 pi i f_r tau) per path (direct, and image at
    (x, y, -z)), msp = 2 |a_d + a_i|^2 (hard-ground interference); broadband B0 (f (1 - V.n/c) / 1 kHz)^-2
    (R_s / R)^2 10^(-alpha(f) R / 10) summed over both paths. Tolerance 0.02 dB: the 5 deg bilinear interpolation of
    the cos directivity (error <= (5 deg)^2 / 16 = 5e-4 relative) and the tabulated absorption."""
    atm = isa()
    c = float(atm.speed_of_sound)
    step = math.radians(5.0)
    polar = np.linspace(0.0, math.pi, 37)
    azimuth = np.arange(72) * step
    n_b = sphere_directions(polar, azimuth)
    A, B0, Rs, fr = 0.02, 1e-6, 10.0, 200.0
    bands = fractional_octave_bands(3, 100.0, 5000.0)
    ratio = bands.center[1] / bands.center[0]
    centre = np.concatenate([[bands.center[0] / ratio], bands.center, [bands.center[-1] * ratio]])
    tonal = (A * (1 + 0.5 * n_b[..., 2]))[None, :, :, None].astype(complex)
    bb = np.broadcast_to(B0 * (centre / 1000.0) ** -2, (1, 37, 72, centre.size)).copy()
    V = np.array([30.0, 0.0, 0.0])
    x0 = np.array([-100.0, 0.0, 15.0])
    sph = SourceSpheres(span=np.array([[0.0, 10.0]]), state_time=np.array([0.0]), velocity=V[None], attitude=np.eye(3)[None],
                        rotation_frequency=np.array([fr]), polar=polar, azimuth=azimuth, radius=Rs, tonal=tonal,
                        band_centre=centre, broadband=bb)
    obs = np.array([[0.0, 0.0, 1.2], [20.0, 40.0, 1.2], [-30.0, -15.0, 4.0]])
    times = np.array([2.5, 3.4, 4.1])
    rec = receive(sph, _Line(x0, V, 0.0, 10.0), obs, times, atm, bands, 1e4, ground_height=0.0)
    for i, x in enumerate(obs):
        for j, t in enumerate(times):
            amp, broad = 0.0, 0.0
            for xo in (x, x * [1, 1, -1]):
                tau = _emission(xo, t, x0, V, c)
                r = xo - (x0 + V * tau)
                R = np.linalg.norm(r)
                n = r / R
                D = 1 / (1 - V @ n / c)
                amp = amp + A * (1 + 0.5 * n[2]) * Rs / R * 10 ** (-air_absorption(fr * D, atm) * R / 20) * np.exp(
                    2j * np.pi * fr * tau)
                broad = broad + B0 * (bands.center / D / 1000.0) ** -2 * (Rs / R) ** 2 * 10 ** (
                    -air_absorption(bands.center, atm) * R / 10)
            assert _db(rec.tonal[i, j]) == pytest.approx(_db(2 * abs(amp) ** 2), abs=0.02)
            np.testing.assert_allclose(_db(rec.broadband[i, j]), _db(broad), atol=0.02)
    ref = receive(sph, _Line(x0, V, 0.0, 10.0), obs, times, atm, bands, 1e4, ground_height=0.0, backend="numpy")
    np.testing.assert_allclose(rec.broadband, ref.broadband, rtol=1e-12)  # the kernel and the numpy reference


def test_compiled_kernels_match_the_numpy_reference():
    """The tones and the broadband of receive by the compiled kernels (vehicle.kernels) against the numpy reference
    path (backend="numpy"): two states of different rotation frequency and attitude with a gap between their spans
    (levels interpolated in time there), six harmonics of arbitrary complex amplitudes and random band levels on a
    10 deg sphere with two refined polar rows (non-uniform polar angle), a climbing path, absorption and a
    Delany-Bazley ground, observers on both sides and emission times outside the flight. The two paths do the same
    arithmetic in another order (bilinear weights, the absorption table read, the phase as cos + i sin, the
    complex logarithm), so they agree to round-off: rtol 1e-9 on mean squares whose dynamic range here is < 1e6."""
    atm = isa()
    rng = np.random.default_rng(27)
    polar = np.sort(np.concatenate([np.linspace(0.0, math.pi, 19), np.radians([85.0, 87.5])]))
    azimuth = np.arange(36) * math.radians(10.0)
    tonal = (rng.normal(size=(2, 21, 36, 6)) + 1j * rng.normal(size=(2, 21, 36, 6))) * 0.01
    bands = fractional_octave_bands(3, 100.0, 5000.0)
    ratio = bands.center[1] / bands.center[0]
    centre = np.concatenate([[bands.center[0] / ratio], bands.center, [bands.center[-1] * ratio]])
    bb = 1e-7 * np.exp(rng.normal(size=(2, 21, 36, centre.size)))
    V = np.array([[12.0, 0.0, 0.0], [10.0, 0.0, 3.0]])
    sph = SourceSpheres(span=np.array([[0.0, 4.0], [6.0, 10.0]]), state_time=np.array([2.0, 8.0]), velocity=V,
                        attitude=np.stack([rotation_matrix(np.array([0.0, 0.1, 0.0])),
                                                  rotation_matrix(np.array([0.05, -0.1, 0.3]))]),
                        rotation_frequency=np.array([150.0, 170.0]), polar=polar, azimuth=azimuth, radius=10.0,
                        tonal=tonal, band_centre=centre, broadband=bb)
    obs = np.array([[0.0, 0.0, 1.2], [40.0, 30.0, 1.2], [-60.0, -25.0, 4.0], [150.0, 5.0, 1.2]])
    times = np.linspace(-1.0, 12.0, 40)
    kw = dict(ground_height=0.0, flow_resistivity=200e3)
    line = _Line([-50.0, 0.0, 20.0], [11.0, 0.0, 1.5], 0.0, 10.0)
    rec = receive(sph, line, obs, times, atm, bands, 900.0, **kw)
    ref = receive(sph, line, obs, times, atm, bands, 900.0, backend="numpy", **kw)
    assert 0.5 * ref.tonal.size < np.count_nonzero(ref.tonal) < ref.tonal.size  # heard, and outside the flight
    assert np.any((ref.tau > 4.0) & (ref.tau < 6.0))  # emissions between the states
    for k in ("tonal", "tonal_a", "tonal_band", "broadband"):
        np.testing.assert_allclose(getattr(rec, k), getattr(ref, k), rtol=1e-9, atol=1e-18, err_msg=k)
    # the tones into bands as the direct chain's analyser puts them (vehicle.kernels.tone_band_sum against ToneBands.at)
    analyser = tone_bands(bands, 1024, 1.0 / 8192.0, 900.0)
    rec = receive(sph, line, obs, times, atm, bands, 900.0, analyser=analyser, **kw)
    ref = receive(sph, line, obs, times, atm, bands, 900.0, backend="numpy", analyser=analyser, **kw)
    assert np.count_nonzero(ref.tonal_band.sum(-1)) > 0.5 * ref.tonal.size
    np.testing.assert_allclose(rec.tonal_band, ref.tonal_band, rtol=1e-9, atol=1e-18)


def test_delany_bazley_ground_limits():
    """The plane-wave reflection coefficient of the Delany-Bazley ground: |Q| < 1 at every angle, Q -> -1 at grazing
    incidence, Q -> 1 for a very large flow resistivity (hard ground), and the impedance's real part > 1."""
    f = np.array([100.0, 1000.0, 5000.0])
    Z = delany_bazley(f, 200e3)
    assert np.all(Z.real > 1.0)
    assert np.all(np.abs(reflection_coefficient(Z, 0.3)) < 1.0)
    np.testing.assert_allclose(reflection_coefficient(Z, 1e-9), -1.0, atol=1e-6)
    np.testing.assert_allclose(reflection_coefficient(delany_bazley(f, 1e15), 0.5), 1.0, atol=1e-3)


def test_sphere_map_agrees_with_the_direct_map_beyond_the_far_field(steady, tmp_path):
    """Sphere and direct maps (tonal + broadband, hard ground, absorption) within 1 dB in LAmax and SEL and 1 EPNdB
    at every observer whose closest approach lies beyond the sphere radius (measured: 0.07 dB at most); the one
    observer nearer than the radius is flagged (sphere_limits = 1); spheres.nc carries the radius, the reference
    pressure and units."""
    import xarray as xr

    case, flight = steady
    obs = Observers.points([[0, 0, 1.2], [0, 5, 1.2], [3, 15, 1.2], [0, 30, 1.2], [-5, -20, 1.2]])
    direct = flight_map(case, flight, tmp_path / "d", MapSettings(workers=0), observers=obs).dataset
    sphere = sphere_map(case, flight, tmp_path / "s", MapSettings(workers=0), observers=obs).dataset
    np.testing.assert_array_equal(sphere["sphere_limits"].values, [1, 0, 0, 0, 0])
    far = sphere["sphere_limits"].values == 0
    for name in ("LAmax", "SEL", "EPNL"):
        assert np.all(np.abs(sphere[name].values - direct[name].values)[far] < 1.0), name
    with xr.open_dataset(Path(tmp_path / "s" / SPHERES_FILE)) as ds:
        assert ds.attrs["radius_m"] == 10.0 and ds.attrs["reference_pressure_Pa"] == 2e-5
        assert ds["L_broadband"].dims == ("state", "polar_angle", "azimuth", "band")
        assert ds["L_tonal"].attrs["units"] == "0.1 lg(re 4e-10 Pa2)"
        assert ds.sizes["azimuth"] == 72 and ds.sizes["polar_angle"] >= 20  # the 10 deg rows and refined ones
        assert set(np.round(np.arange(0.0, 180.1, 10.0), 9)) <= set(np.round(ds["polar_angle"].values, 9))


def _case_file(tmp_path, shared_data, **acoustics):
    import tomli_w

    data = _data(shared_data, duration=3.0)
    data["observers"] = {"type": "grid", "grid_x_m": [-20.0, 20.0, 3], "grid_y_m": [-20.0, 20.0, 3], "height_m": 1.2}
    data["acoustics"].update(acoustics)
    path = tmp_path / "case.toml"
    path.write_bytes(tomli_w.dumps(data).encode())
    return path


def test_map_cli_uses_spheres_by_default_and_the_case_table_or_direct_flag_chooses(shared_data, tmp_path):
    """`run CASE --map` writes spheres.nc, npd.csv (10 distances of the one flight condition), noise_map.nc (method
    "spheres") and the PNG maps, and no noise_map.vtu (the case's [output] vtk = false);
    `--direct` and `[acoustics] map_method = "direct"` write the direct map (its chunk store, no spheres.nc), and
    the two agree within 1 dB in LAmax and SEL where no observer is nearer than the sphere radius."""
    import xarray as xr

    from rotornoise.cli.main import main

    case_path = _case_file(tmp_path, shared_data)
    assert main(["--quiet", "run", str(case_path), "--out", str(tmp_path / "s"), "--map", "--workers", "0"]) == 0
    assert (tmp_path / "s" / SPHERES_FILE).is_file() and not (tmp_path / "s" / "noise_map.vtu").exists()
    assert (tmp_path / "s" / "plots" / "noise_map_lamax.png").is_file()
    npd = (tmp_path / "s" / "npd.csv").read_text().splitlines()
    assert npd[0].startswith("state,speed_m_s,climb_m_s,distance_ft,distance_m,SEL_left_dBA") and len(npd) == 11
    assert main(["--quiet", "run", str(case_path), "--out", str(tmp_path / "d"), "--map", "--direct",
                 "--workers", "0", "--no-plots"]) == 0
    assert not (tmp_path / "d" / SPHERES_FILE).exists() and (tmp_path / "d" / "chunks").is_dir()
    table = _case_file(tmp_path, shared_data, map_method="direct")
    assert main(["--quiet", "run", str(table), "--out", str(tmp_path / "t"), "--map", "--workers", "0",
                 "--no-plots"]) == 0
    assert not (tmp_path / "t" / SPHERES_FILE).exists()
    with xr.open_dataset(tmp_path / "s" / "noise_map.nc") as s, xr.open_dataset(tmp_path / "d" / "noise_map.nc") as d:
        assert s.attrs["method"] == "spheres"
        far = s["sphere_limits"].values == 0
        assert far.sum() >= 6
        for k in ("LAmax", "SEL"):
            assert np.all(np.abs(s[k].values - d[k].values)[far] < 1.0), k


def test_sphere_map_on_dask_equals_serial(steady, tmp_path):
    """States, polar rows and observer chunks as Dask tasks on a 2-worker LocalCluster give the serial map of the
    same chunks bit for bit (the same functions on the same inputs), with every worker given chunks (9 observers in chunks of 2);
    other chunks change the levels by round-off only (1e-9 dB: each observer's sums are the same, the arrays'
    shapes differ)."""
    case, flight = steady
    obs = Observers.points([[x, y, 1.2] for x in (-20.0, 0.0, 20.0) for y in (-30.0, 15.0, 40.0)])
    dask = sphere_map(case, flight, tmp_path / "b", MapSettings(workers=2), observers=obs)
    assert dask.stats["workers"] == 2 and len(dask.stats["chunks"]) >= 4
    serial = sphere_map(case, flight, tmp_path / "a", MapSettings(workers=0, chunk_observers=2), observers=obs)
    one = sphere_map(case, flight, tmp_path / "c", MapSettings(workers=0, chunk_observers=9), observers=obs)
    for k in ("LAmax", "SEL", "t_LAmax", "LA", "SPL"):
        assert np.array_equal(serial.dataset[k].values, dask.dataset[k].values), k
        np.testing.assert_allclose(one.dataset[k].values, serial.dataset[k].values, rtol=0, atol=1e-9, err_msg=k)


def test_npd_levels_of_an_omnidirectional_source_follow_their_closed_form():
    """An omnidirectional source of flat broadband B0 per band (Doppler then leaves it unchanged) at 20 m/s, free
    field, no absorption: LAmax = 10 lg(B_A (R_s/d)^2 / p_ref^2) at closest approach d and
    SEL = 10 lg(B_A R_s^2 2 atan(10) / (V d) / p_ref^2) over the +-10 d / V sampled (the integral of
    1 / (d^2 + V^2 tau^2); the odd Doppler term dt/dtau - 1 integrates to ~0); so SEL falls 3.01 dB and LAmax 6.02 dB
    per doubling of the distance, the same left, centre and right. 0.02 dB: the sampling of the record."""
    atm = isa()
    bands = fractional_octave_bands(3, 100.0, 5000.0)
    ratio = bands.center[1] / bands.center[0]
    centre = np.concatenate([[bands.center[0] / ratio], bands.center, [bands.center[-1] * ratio]])
    polar, azimuth = np.linspace(0.0, math.pi, 19), np.arange(36) * math.radians(10.0)
    B0, Rs, V = 1e-6, 10.0, 20.0
    sph = SourceSpheres(span=np.array([[0.0, 10.0]]), state_time=np.array([5.0]), velocity=np.array([[V, 0, 0]]),
                        attitude=np.eye(3)[None], rotation_frequency=np.array([100.0]), polar=polar, azimuth=azimuth,
                        radius=Rs, tonal=None, band_centre=centre, broadband=np.full((1, 19, 36, centre.size), B0))
    npd = npd_levels(sph, 0, atm, bands, 1e4, distances=[61.0, 122.0, 244.0], absorption=False)
    from rotornoise.signal.weighting import weighting_gain

    b_a = B0 * weighting_gain(bands.center, "A").sum()
    d = npd["distance"]
    for side in ("left", "centre", "right"):
        np.testing.assert_allclose(npd[f"LAmax_{side}"], 10 * np.log10(b_a * (Rs / d) ** 2 / 4e-10), atol=0.02)
        np.testing.assert_allclose(npd[f"SEL_{side}"], 10 * np.log10(b_a * Rs**2 * 2 * np.arctan(10) / (V * d) / 4e-10),
                                   atol=0.02)


def test_rotors_at_different_speeds_take_the_direct_path(shared_data, tmp_path):
    """Two rotors at 5600 and 5000 RPM: no single period for the vehicle's tones, so sphere_map refuses the flight
    naming --direct, and noise_map (the --map default) computes the direct map instead (no spheres.nc)."""
    from rotornoise.chain.sphere_maps import noise_map
    from rotornoise.chain.spheres import one_speed
    from rotornoise.errors import InputError

    data = _data(shared_data, duration=1.0)
    rotor = dict(data["vehicle"]["rotors"][0])
    data["vehicle"]["rotors"] = [{**rotor, "position_m": [0.0, 0.2, 0.0]},
                                 {**rotor, "name": "r1", "position_m": [0.0, -0.2, 0.0], "rpm": 5000}]
    case = Case.from_dict(data)
    flight = fly_case(case, noise=False).flight
    assert not one_speed(flight)
    with pytest.raises(InputError, match="--direct"):
        sphere_map(case, flight, tmp_path / "s", MapSettings(workers=0))
    _, result = noise_map(case, tmp_path / "m", MapSettings(workers=0))
    assert not (tmp_path / "m" / SPHERES_FILE).exists() and np.all(np.isfinite(result.dataset["LAmax"].values))


def test_bad_map_method_names_its_key(shared_data):
    """`[acoustics] map_method` other than "spheres" or "direct" is an input error naming the key."""
    from rotornoise.errors import InputError

    data = _data(shared_data)
    data["acoustics"]["map_method"] = "sphere"
    with pytest.raises(InputError, match="map_method"):
        Case.from_dict(data)
