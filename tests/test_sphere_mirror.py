"""A map whose flight and source spheres are mirror symmetric about a vertical plane computes one side of it
(issue 27 speed, docs/maps.md): chain.sphere_maps.mirror_plane finds the plane only for a flight in it with the
body x-z plane in it and spheres symmetric to round-off; mirror_representatives pairs the observers; a mirrored
observer's levels are those its image computes, which the physics says it hears (a symmetric source heard at both
images gives the same levels to round-off)."""

import math
from dataclasses import replace

import numpy as np
import pytest

from rotornoise.case import Case
from rotornoise.chain.manoeuvre import fly_case
from rotornoise.chain.maps import record_window
from rotornoise.chain.sphere_maps import _tonal_f_max, mirror_plane, mirror_representatives, sphere_chunk
from rotornoise.chain.spheres import compute_spheres
from rotornoise.vehicle.sphere_propagation import SourceSpheres
from test_maps_physics import _data


@pytest.fixture(scope="module")
def level_pass(shared_data):
    case = Case.from_dict(_data(shared_data, duration=3.0, broadband=True))
    return case, fly_case(case, noise=False).flight


def _symmetric_spheres(case, flight, rng, symmetric=True):
    """One state of random tones and broadband (the case's bands and one more at each end) on a 10 deg x 10 deg
    sphere, made symmetric about the body x-z plane (averaged with their mirror image) unless ``symmetric`` is
    False; level attitude, the pass's speed."""
    from rotornoise.signal.bands import fractional_octave_bands

    polar, azimuth = np.linspace(0.0, math.pi, 19), np.arange(36) * math.radians(10.0)
    mirror = (-np.arange(36)) % 36
    ac = case.acoustics
    bands = fractional_octave_bands(ac.band_fraction, ac.f_min, ac.f_max)
    ratio = bands.center[1] / bands.center[0]
    centre = np.concatenate([[bands.center[0] / ratio], bands.center, [bands.center[-1] * ratio]])
    tonal = (rng.normal(size=(1, 19, 36, 8)) + 1j * rng.normal(size=(1, 19, 36, 8))) * 0.01
    bb = 1e-7 * np.exp(rng.normal(size=(1, 19, 36, centre.size)))
    if symmetric:
        tonal = 0.5 * (tonal + tonal[:, :, mirror])
        bb = np.sqrt(bb * bb[:, :, mirror])
    t = flight.trajectory.times
    return SourceSpheres(span=np.array([[t[0], t[-1]]]), state_time=np.array([0.5 * (t[0] + t[-1])]),
                         velocity=np.array([[10.0, 0.0, 0.0]]), attitude=np.eye(3)[None],
                         rotation_frequency=np.array([5600.0 / 60.0]), polar=polar, azimuth=azimuth, radius=10.0,
                         tonal=tonal, band_centre=centre, broadband=bb)


def test_mirror_plane_needs_a_flight_in_the_plane_and_symmetric_spheres(level_pass):
    """The level pass along y = 0 (no roll, yaw or sideways speed) with symmetric spheres: the plane y = 0; the same
    spheres with one tone changed by 1e-6 of the largest, or spheres of random levels: none; a single rotor
    turning one way (the pass's own spheres, computed): none, its sound is not mirror symmetric."""
    case, flight = level_pass
    rng = np.random.default_rng(27)
    sym = _symmetric_spheres(case, flight, rng)
    assert mirror_plane(flight, sym) == pytest.approx(0.0, abs=1e-9)
    tonal = sym.tonal.copy()
    tonal[0, 9, 3, 0] += 1e-6 * np.max(np.abs(tonal))
    assert mirror_plane(flight, replace(sym, tonal=tonal)) is None
    assert mirror_plane(flight, _symmetric_spheres(case, flight, rng, symmetric=False)) is None
    tilted = replace(sym, attitude=np.array([[[1.0, 0.0, 0.0], [0.0, math.cos(0.1), -math.sin(0.1)],
                                             [0.0, math.sin(0.1), math.cos(0.1)]]]))  # rolled 0.1 rad
    assert mirror_plane(flight, tilted) is None
    from rotornoise.chain.spheres import SphereSettings

    own = compute_spheres(flight, case.atmosphere, case.acoustics,
                          SphereSettings(step=math.radians(30.0), azimuth_step=math.radians(30.0),
                                         refine_tolerance_db=0.0))
    assert mirror_plane(flight, own) is None


def test_mirror_representatives_pair_each_observer_with_its_image():
    """A 5 x 4 grid symmetric about y = 1 m plus one observer without an image: each observer below the plane
    takes its image's levels, those on or above it and the lone one their own."""
    x, y = np.meshgrid([0.0, 10.0, 20.0, 30.0, 40.0], [-5.0, -1.0, 3.0, 7.0], indexing="ij")
    pos = np.stack([x.ravel(), y.ravel(), np.full(x.size, 1.2)], axis=1)
    pos = np.vstack([pos, [[5.0, -3.0, 1.2]]])
    rep = mirror_representatives(pos, 1.0)
    for k, q in enumerate(pos):
        if q[1] < 1.0 and k < 20:
            assert np.allclose(pos[rep[k]], [q[0], 2.0 - q[1], q[2]])
        else:
            assert rep[k] == k
    assert np.unique(rep).size == 11


def test_mirror_images_hear_the_same_levels(level_pass):
    """A symmetric source on the level pass, heard at observers and their images about y = 0 (hard ground,
    absorption, tones and broadband): LAmax, SEL, EPNL, the window levels and the loudness agree to 1e-9 dB (or
    sone): what the map copies is what the mirrored observers compute."""
    case, flight = level_pass
    sym = _symmetric_spheres(case, flight, np.random.default_rng(5))
    layout = record_window(flight, case.observers, case.atmosphere, case.acoustics)
    f_top = _tonal_f_max(flight, case.atmosphere, case.acoustics)
    acoustic = replace(case.acoustics, t_start=layout.t_start, t_end=layout.t_end)
    pos = np.array([[0.0, 5.0, 1.2], [3.0, 15.0, 1.2], [-4.0, 2.5, 4.0]])
    image = pos * np.array([1.0, -1.0, 1.0])
    a, _ = sphere_chunk(sym, flight, pos, np.arange(3), layout, case.atmosphere, acoustic, f_top)
    b, _ = sphere_chunk(sym, flight, image, np.arange(3), layout, case.atmosphere, acoustic, f_top)
    for name in ("LAmax", "SEL", "EPNL", "LA", "SPL"):
        np.testing.assert_allclose(a[name].values, b[name].values, rtol=0, atol=1e-9, err_msg=name)
    assert np.ptp(a["LAmax"].values) > 1.0  # the observers differ from each other
