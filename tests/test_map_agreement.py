"""Sphere and direct maps agree (issue 27 item 4, docs/maps.md "Agreement with the direct path"): both paths put a
tone into the 1/3-octave bands with one definition, the direct chain's sine-windowed FFT with bins shared by overlap
(vehicle.propagation.tone_bands), and the forward-flight example's maps agree within the issue's tolerances."""

import math

import numpy as np
import pytest

from rotornoise.signal.bands import band_levels, fractional_octave_bands
from rotornoise.signal.spectra import Spectrum
from rotornoise.vehicle.propagation import tone_bands, window_energies


def test_tone_bands_equal_the_direct_chains_analysis_of_a_stationary_tone():
    """A stationary tone cut into the direct chain's windows (window_energies: sine window, 0.5 s at the footprint
    quadcopter's source step) and summed into bands (band_levels, split) gives the tabulated shares: to 1e-6 of the
    tone's mean square in every band (the table leaves out the image at -f, below -100 dB here), at the BPF inside
    its band, near the band edge and at the third harmonic 2.3 Hz below the 500/630 Hz edge, where the window's main
    lobe straddles it and a share of -5 to -15 dB leaks into the next band, as the direct chain hears it."""
    bands = fractional_octave_bands(3, 20.0, 20000.0)
    dt = 1.0 / (32 * 5600 / 60)
    n = 2 * int(round(0.25 / dt))
    table = tone_bands(bands, n, dt, 800.0)
    t = np.arange(12 * n) * dt
    for row in (5800, 5990, 6150, 17917, 17980):  # 181.3, 187.2, 192.2, 559.9, 561.9 Hz: on the table's rows
        f0 = row * table.step
        _, freq, X = window_energies(math.sqrt(2.0) * 0.3 * np.cos(2 * np.pi * f0 * t + 0.4), dt, n)
        e = np.abs(X[6]) ** 2  # a window well inside the record
        direct = band_levels(Spectrum(freq, e), bands, method="split").msp / e.sum()
        np.testing.assert_allclose(table.at(f0), direct, rtol=0.0, atol=1e-6)
        assert table.at(f0).sum() == pytest.approx(1.0, abs=1e-8)  # the bins below 17.8 Hz: side lobes, ~1e-9
    edge = table.at(17980 * table.step)
    j = int(np.argmax(edge))
    assert -15.0 < 10 * np.log10(edge[j + 1] / edge[j]) < -2.0
    assert np.all(table.at(1e4) == 0.0)  # above the table: no share


@pytest.mark.slow
def test_forward_flight_sphere_and_direct_maps_agree_beyond_the_far_field(tmp_path):
    """The forward-flight example (examples/vehicles/quadcopter_forward_flight.toml: hover, acceleration to 10 m/s,
    cruise, 64 steps per revolution, hard ground, absorption) at two of its 100 ground observers, on the record of
    the whole map: beside and 25 m off the cruise track, beyond the 10 m sphere, LAmax heard in the cruise span
    (sphere_limits = 0). Sphere and direct maps within the issue's 1 dB in LAmax and SEL and 1 EPNdB (measured
    with docs/figures/make_map_agreement.py on all 100 observers, default sphere grid of 10 deg rows and 5 deg
    azimuths: at most 0.11 dB, 0.13 dB and 0.97 EPNdB, 95 % 0.10 / 0.10 / 0.24)."""
    from dataclasses import replace

    from conftest import REPO
    from rotornoise.acoustics.observers import Observers
    from rotornoise.case import load_case
    from rotornoise.chain.manoeuvre import fly_case
    from rotornoise.chain.maps import MapSettings, flight_map, record_window
    from rotornoise.chain.sphere_maps import sphere_map

    case = load_case(REPO / "examples" / "vehicles" / "quadcopter_forward_flight.toml")
    flight = fly_case(case, noise=False).flight
    layout = record_window(flight, case.observers, case.atmosphere, case.acoustics)  # the 100-observer map's record
    case = replace(case, acoustics=replace(case.acoustics, t_start=layout.t_start, t_end=layout.t_end))
    obs = Observers.points(case.observers.position[[55, 77]])
    np.testing.assert_allclose(obs.position[:, :2], [[5.0, 5.0], [25.0, 25.0]])
    sphere = sphere_map(case, flight, tmp_path / "s", MapSettings(workers=0), observers=obs).dataset
    direct = flight_map(case, flight, tmp_path / "d", MapSettings(workers=0), observers=obs).dataset
    np.testing.assert_array_equal(sphere["sphere_limits"].values, [0, 0])
    for name in ("LAmax", "SEL", "EPNL"):
        assert np.all(np.abs(sphere[name].values - direct[name].values) < 1.0), (name, sphere[name].values,
                                                                                 direct[name].values)
