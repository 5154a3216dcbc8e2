"""The compiled BPM kernels (rotornoise.acoustics.bpm.kernels) against the numpy functions written from RP-1218's
equations: the per-segment levels of every mechanism (``segment_levels``) against ``tblte.tblte_log`` (Eqs.
(25)-(50), shapes ``A``/``B`` by ``_A_shape``/``_B_shape``), ``lblvs.lblvs_log`` (Eqs. (53)-(60)) and
``bluntness.bluntness_log`` (Eqs. (70)-(82), ``_G_5``), the numpy references kept for these tests; and the
revolution sum against the energy sum."""

import numpy as np
import pytest

from rotornoise.acoustics.bpm import bl_thickness, bluntness, lblvs, tblte
from rotornoise.acoustics.bpm.self_noise import segment_levels

RNG = np.random.default_rng(11)
NU, C0 = 1.4529e-5, 340.46  # the report's air (m^2/s, m/s)


def _rotor_segments(n_e=9, n_o=3, n_n=4, tripped=False):
    """Element x observer x azimuth x band inputs as the rotor integration builds them: per-element flow and
    boundary layer (E, 1, 1, 1), distances and directivities per (E, O, N, 1), Doppler-shifted bands."""
    def el(x):
        return np.asarray(x)[:, None, None, None]

    U = RNG.uniform(15.0, 220.0, n_e)
    chord = RNG.uniform(0.005, 0.3, n_e)
    alpha = np.radians(np.linspace(0.0, 22.0, n_e))  # attached, the separation switch, stalled
    bl = bl_thickness.boundary_layer(chord, U, alpha, NU, tripped)
    h = np.where(np.arange(n_e) % 3 == 0, 0.0, RNG.uniform(1e-5, 3e-3, n_e))  # sharp and blunt edges
    seg = (n_e, n_o, n_n, 1)
    log10_f = (np.log10(np.geomspace(10.0, 40e3, 34)) + np.log10(RNG.uniform(0.8, 1.25, seg)))
    return dict(U=el(U), M=el(U / C0), chord=el(chord), alpha_star_deg=el(np.degrees(alpha)),
                bl=bl_thickness.BoundaryLayer(el(bl.delta_p), el(bl.delta_s), el(bl.delta_star_p), el(bl.delta_star_s)),
                span=el(RNG.uniform(0.002, 0.02, n_e)), r_e=RNG.uniform(0.3, 30.0, seg),
                Dh=RNG.uniform(0.05, 2.0, seg), Dl=RNG.uniform(0.05, 1.5, seg), h=el(h), Psi=np.radians(14.0),
                log10_f=log10_f)


@pytest.mark.parametrize("tripped", [False, True])
def test_segment_levels_equal_the_numpy_reference(tripped):
    """All five levels of rotor-shaped segments over every branch (attached and stalled TBL-TE; LBL-VS on part of
    the segments by the Reynolds limit; sharp and blunt trailing edges; 10 Hz - 40 kHz): the kernel performs the
    numpy reference's operations in the same order, so the levels agree to a few ulps of 200 dB (1e-11 dB), and
    the absent contributions are -inf at the same places."""
    s = _rotor_segments(tripped=tripped)
    bl = s["bl"]
    Re_c = s["U"] * s["chord"] / NU
    limit = float(np.median(Re_c))
    got = segment_levels(s["log10_f"], U=s["U"], M=s["M"], chord=s["chord"], alpha_star_deg=s["alpha_star_deg"],
                         bl=bl, span=s["span"], r_e=s["r_e"], Dh=s["Dh"], Dl=s["Dl"], nu=NU, tripped=tripped,
                         h=s["h"], Psi=s["Psi"], lblvs_max_reynolds=limit)
    common = dict(U=s["U"], M=s["M"], span=s["span"], r_e=s["r_e"], Dh=s["Dh"])
    tb = tblte.tblte_log(s["log10_f"], Re_c=Re_c, alpha_star_deg=s["alpha_star_deg"], delta_star_p=bl.delta_star_p,
                         delta_star_s=bl.delta_star_s, Dl=s["Dl"], nu=NU, **common)
    blunt = bluntness.bluntness_log(s["log10_f"], h=s["h"], Psi=s["Psi"],
                                    delta_star_avg=0.5 * (bl.delta_star_p + bl.delta_star_s), **common)
    expected = {"tblte_pressure": tb.spl_p, "tblte_suction": tb.spl_s, "separation": tb.spl_alpha, "bluntness": blunt}
    if tripped:
        assert got["lblvs"] is None
    else:
        lv = lblvs.lblvs_log(s["log10_f"], Re_c=Re_c, alpha_star=np.radians(s["alpha_star_deg"]), delta_p=bl.delta_p,
                             **common)
        expected["lblvs"] = np.where(Re_c < limit, lv, -np.inf)
    assert np.any(tb.stalled) and not np.all(tb.stalled)
    for name, ref in expected.items():
        value = got[name]
        assert value.shape == (9, 3, 4, 34), name
        assert np.any(np.isfinite(ref)) and np.any(np.isneginf(ref)) == (name != "separation"), name
        np.testing.assert_allclose(value, np.broadcast_to(ref, value.shape), rtol=0, atol=1e-11, err_msg=name)
    np.testing.assert_array_equal(got["stalled"], tb.stalled)


def test_single_segment_levels_equal_the_numpy_reference():
    """The one-segment path of airfoil_self_noise (a band vector against scalars) through the same kernel."""
    bl = bl_thickness.boundary_layer(np.array([0.2286]), np.array([71.3]), np.radians([5.4]), NU, False)
    log10_f = np.log10(np.geomspace(100.0, 20e3, 23))
    kw = dict(U=71.3, M=71.3 / C0, span=0.4572, r_e=1.22, Dh=1.0)
    got = segment_levels(log10_f, chord=0.2286, alpha_star_deg=5.4, bl=bl, Dl=1.0, nu=NU, tripped=False, **kw)
    tb = tblte.tblte_log(log10_f, Re_c=71.3 * 0.2286 / NU, alpha_star_deg=5.4, delta_star_p=bl.delta_star_p,
                         delta_star_s=bl.delta_star_s, Dl=1.0, nu=NU, **kw)
    lv = lblvs.lblvs_log(log10_f, Re_c=71.3 * 0.2286 / NU, alpha_star=np.radians(5.4), delta_p=bl.delta_p, **kw)
    for name, ref in (("tblte_pressure", tb.spl_p), ("tblte_suction", tb.spl_s), ("separation", tb.spl_alpha),
                      ("lblvs", lv)):
        np.testing.assert_allclose(got[name], ref, rtol=0, atol=1e-11, err_msg=name)
    assert got["bluntness"] is None


def test_revolution_sum_equals_the_energy_sum():
    """kernels.revolution_sum = sum over elements and azimuths of w 10^(L/10) (numpy einsum), -inf levels adding 0."""
    from rotornoise.acoustics.bpm.kernels import revolution_sum

    level = RNG.uniform(-20.0, 90.0, size=(5, 3, 8, 34))
    level[0, :, :, :5] = -np.inf  # a mechanism that is off for some bands
    weight = RNG.uniform(0.5, 1.5, size=(5, 3, 8))
    expected = np.einsum("eonf,eon->of", 10.0 ** (level / 10.0), weight)
    np.testing.assert_allclose(revolution_sum(level, weight), expected, rtol=1e-13, atol=0)


@pytest.mark.parametrize("tripped", [False, True])
def test_segment_energy_is_the_revolution_sum_of_the_levels(tripped):
    """The fused pass (self_noise.segment_energy: levels summed as they are computed, none stored) against
    segment_levels followed by revolution_sum, for every mechanism over every branch (stalled, part-laminar, sharp
    and blunt edges): the same operations in the same order, each energy by exp_batch within 1 ulp of the C
    library's exp that revolution_sum uses, so the same sums to 1e-14 relative (sums of positive terms: at most
    1 ulp, 1.1e-16, apart); LBL-VS None exactly when no segment is laminar."""
    from rotornoise.acoustics.bpm.kernels import revolution_sum
    from rotornoise.acoustics.bpm.self_noise import segment_energy

    s = _rotor_segments(tripped=tripped)
    limit = float(np.median(s["U"] * s["chord"] / NU))
    kw = dict(U=s["U"], M=s["M"], chord=s["chord"], alpha_star_deg=s["alpha_star_deg"], bl=s["bl"], span=s["span"],
              r_e=s["r_e"], Dh=s["Dh"], Dl=s["Dl"], nu=NU, tripped=tripped, h=s["h"], Psi=s["Psi"],
              lblvs_max_reynolds=limit)
    levels = segment_levels(s["log10_f"], **kw)
    weight = RNG.uniform(0.5, 1.5, size=(9, 3, 4))
    sums = segment_energy(np.broadcast_to(s["log10_f"], (9, 3, 4, 34)), weight, **kw)
    assert (sums["lblvs"] is None) == tripped
    for name in ("tblte_pressure", "tblte_suction", "separation", "lblvs", "bluntness"):
        if levels[name] is None:
            assert sums[name] is None, name
            continue
        expected = revolution_sum(levels[name], weight)
        assert sums[name].shape == (3, 34) and np.all(expected > 0.0), name
        np.testing.assert_allclose(sums[name], expected, rtol=1e-14, atol=0, err_msg=name)


def test_exp_batch_is_within_one_ulp_of_the_c_library():
    """acoustics.bpm.kernels.exp_batch (Cody-Waite reduction, degree-13 Taylor polynomial, exponent bits) against
    numpy's exp (the C library's, correctly rounded to within 0.5-1 ulp): within 1 ulp of it over -708..709, on a
    uniform grid of 2 million arguments and 1 million random ones in the range of BPM energies (levels of -350 to
    170 dB: arguments -80 to 40); 0 below -708 and for -inf (a mechanism that does not apply); 1 at 0 exactly."""
    from rotornoise.acoustics.bpm.kernels import exp_batch

    rng = np.random.default_rng(7)
    x = np.concatenate([np.linspace(-708.0, 709.0, 2_000_001), rng.uniform(-80.0, 40.0, 1_000_000)])
    out = np.empty_like(x)
    exp_batch(x, np.empty_like(x), out)
    ref = np.exp(x)
    assert np.max(np.abs(out - ref) / np.spacing(ref)) <= 1.0
    edge = np.array([-np.inf, -1000.0, -708.5, 0.0])
    got = np.empty(4)
    exp_batch(edge, np.empty(4), got)
    assert got.tolist() == [0.0, 0.0, 0.0, 1.0]
