"""Certification metrics against 14 CFR Part 36 Appendix A and IEC 61672-1: noy table, PNL, tone correction,
EPNL duration correction, LAeq and slow time weighting."""

import math

import numpy as np
import pytest

from rotornoise.constants import P_REF
from rotornoise.errors import InputError
from rotornoise.signal import certification as cert

QUIET = -50.0  # dB, a band level below SPL(d) of every band (0 noy)


def _single(band_hz: float, level: float) -> np.ndarray:
    spl = np.full(24, QUIET)
    spl[list(cert.PNL_BAND_CENTRES).index(band_hz)] = level
    return spl


def test_pnl_of_1khz_band_at_40db_is_40_pndb():
    """A36.4.2.1: 40 dB at 1 kHz is 1 noy (Table A36-3: SPL(b) = 40), N = 0.85 + 0.15 = 1, PNL = 40 PNdB."""
    spl = _single(1000.0, 40.0)
    assert cert.noy(spl)[13] == pytest.approx(1.0, abs=1e-12)
    assert cert.pnl(spl) == pytest.approx(40.0, abs=1e-9)


@pytest.mark.parametrize(
    "band, level, noys",
    [
        # The standard's definition points of the noy curves (A36.4.7.2(c)): n = 1 at SPL(b), n = 0.3 at
        # SPL(e), n = 0.1 at SPL(d), Table A36-3.
        (1000.0, 40.0, 1.0), (1000.0, 25.0, 0.3), (1000.0, 16.0, 0.1),
        (50.0, 64.0, 1.0), (50.0, 55.0, 0.3), (50.0, 49.0, 0.1),
        (3150.0, 29.0, 1.0), (3150.0, 14.0, 0.3), (3150.0, 4.0, 0.1),
        (10000.0, 41.0, 1.0), (10000.0, 29.0, 0.3), (10000.0, 21.0, 0.1),
        # Noisiness doubles every 10 dB above SPL(b) at 1 kHz (M(b) = 0.030103 = lg 2 / 10): 100 dB is
        # 2^6 = 64 noy; at 50 Hz above SPL(a) = 91 dB, n = 10^(0.030103 (SPL - 52)), 101 dB -> 2^4.9 noy.
        (1000.0, 100.0, 64.0), (50.0, 101.0, 2.0 ** 4.9),
    ],
)
def test_noy_at_tabulated_points(band, level, noys):
    """Noy values at points fixed by Table A36-3 of 14 CFR Part 36 (tolerance: the table's 6-digit slopes)."""
    i = list(cert.PNL_BAND_CENTRES).index(band)
    assert cert.noy(_single(band, level))[i] == pytest.approx(noys, rel=2e-4)


def test_noy_formulation_is_continuous_at_every_breakpoint():
    """A36.4.7.2(c): the lines meet at SPL(a), SPL(b) (log n = 0) and SPL(e) (log n = log 0.3); the lowest line
    starts at SPL(d) with log n = -1 (n = 0 below, tested above). Each break ties a slope to two intercepts,
    so this checks the typed constants of the table (tolerance 0.3%: the table's SPL(a) are rounded to
    0.1 dB)."""
    eps = 1e-9
    table = cert._TABLE_A36_3
    for i in range(24):
        for col in (1, 2, 5):  # SPL(a), SPL(b), SPL(e)
            x = table[i, col]
            if not np.isfinite(x):
                continue
            below = np.full(24, QUIET)
            above = np.full(24, QUIET)
            below[i], above[i] = x - eps, x + eps
            lo, hi = cert.noy(below)[i], cert.noy(above)[i]
            assert hi == pytest.approx(lo, rel=3e-3), (cert.PNL_BAND_CENTRES[i], col)


def test_noy_table_constants_follow_from_the_standards_own_formulation():
    """Table A36-3 checked against the defining formulation of A36.4.7 (the CFR text holds the table only as an
    image; docs/metrics.md): the lines (c)-(b) meet at SPL(b) (n = 1 = 0.3 10^(M(e)(SPL(b) - SPL(e)))), (d)-(c)
    at SPL(e) (0.1 10^(M(d)(SPL(e) - SPL(d))) = 0.3), so M(e) = lg(1/0.3) / (SPL(b) - SPL(e)) and
    M(d) = lg 3 / (SPL(e) - SPL(d)) to the table's 6 decimals (1e-6); (a)-(b) meet at SPL(a) =
    (M(b) SPL(b) - M(c) SPL(c)) / (M(b) - M(c)) within 0.06 dB (the table prints SPL(a) to 0.1 dB; the
    largest departure is 100 Hz: 79.9 printed, 79.846 where its lines cross, a jump of 0.08 % in n); above
    SPL(a) and in the
    mid bands (400 Hz - 1.25 kHz) above SPL(b) noisiness doubles every 10 dB, M = lg 2 / 10 = 0.030103 (to
    the table's 6 decimals); the high bands' 0.029960 is the standard's own value (2 dB per 10 dB less)."""
    t = cert._TABLE_A36_3
    f, spl_a, spl_b, spl_c, spl_d, spl_e, m_b, m_c, m_d, m_e = t.T
    np.testing.assert_allclose(m_e, math.log10(1 / 0.3) / (spl_b - spl_e), atol=1e-6, rtol=0)
    np.testing.assert_allclose(m_d, math.log10(3.0) / (spl_e - spl_d), atol=1e-6, rtol=0)
    finite = np.isfinite(spl_a)
    crossing = (m_b * spl_b - m_c * spl_c)[finite] / (m_b - m_c)[finite]
    np.testing.assert_allclose(spl_a[finite], crossing, atol=0.06, rtol=0)
    doubling = math.log10(2.0) / 10.0
    np.testing.assert_allclose(m_c[:9], doubling, atol=5e-7)
    np.testing.assert_allclose(m_b[(f >= 400) & (f <= 1250)], doubling, atol=5e-7)
    assert np.all(~finite[9:22]) and np.all(m_c[9:22] == 0.0)  # no (a) line in bands 10-22


def test_pnl_combination_rule():
    """A36.4.2.1(b)-(c): two bands of 2 and 1 noy give N = 0.85 * 2 + 0.15 * 3 = 2.15, PNL = 40 + 33.22 lg 2.15."""
    spl = np.full(24, QUIET)
    spl[13] = 50.0  # 1 kHz, 2 noy
    spl[12] = 40.0  # 800 Hz, 1 noy
    assert cert.pnl(spl) == pytest.approx(40.0 + 33.22 * math.log10(2.15), abs=1e-6)


def test_pnl_is_vectorised_over_leading_axes():
    rng = np.random.default_rng(3)
    spl = rng.uniform(20.0, 90.0, size=(3, 4, 24))
    loop = np.array([[cert.pnlt(spl[a, b]) for b in range(4)] for a in range(3)])
    assert np.allclose(cert.pnlt(spl), loop, atol=0.0, rtol=0.0)


def test_tone_correction_one_protruding_band_on_a_slope():
    """Hand computation of A36.4.3.1 for a spectrum falling 2 dB per band with band 18 (2.5 kHz) 8 dB above:

    step 1: s(i) = -2 except s(18) = +6, s(19) = -10;
    step 2: |s(18) - s(17)| = 8, |s(19) - s(18)| = 16 and |s(20) - s(19)| = 8 exceed 5: s(18), s(19), s(20)
    encircled;
    step 3: s(18) = 6 > 0 and > s(17): SPL(18) encircled; s(19) <= 0 with s(18) > 0: SPL(18) again; s(20):
    s(19) is not positive, nothing;
    step 4: SPL'(18) = (SPL(17) + SPL(19)) / 2, the straight line;
    steps 5-7: s' = -2 everywhere, sbar = -2, SPL'' is the straight line;
    step 8: F(18) = 8 dB; step 9 (Table A36-2, 500 - 5000 Hz, 3 <= F < 20): C = F / 3 = 8/3 dB.
    """
    spl = 80.0 - 2.0 * np.arange(24)
    spl[17] += 8.0
    assert cert.tone_correction(spl) == pytest.approx(8.0 / 3.0, abs=1e-12)
    assert cert.pnlt(spl) - cert.pnl(spl) == pytest.approx(8.0 / 3.0, abs=1e-12)


def test_tone_correction_in_the_top_band():
    """Flat 60 dB with band 24 (10 kHz) at 67 dB: s(24) = 7 is encircled (|7 - 0| > 5) and positive, so SPL(24)
    is encircled and SPL'(24) = SPL(23) + s(23) = 60 (step 4(c)); the background is flat, F(24) = 7 dB and
    Table A36-2 above 5 kHz gives C = F / 6 = 7/6 dB."""
    spl = np.full(24, 60.0)
    spl[23] = 67.0
    assert cert.tone_correction(spl) == pytest.approx(7.0 / 6.0, abs=1e-12)


def test_tone_correction_small_differences_are_ignored():
    """Flat 60 dB with band 10 (400 Hz) at 62 dB: no slope change exceeds 5 dB, the smoothed background gives
    F(10) = 62 - (60 + 2/3) = 4/3 dB < 1.5 dB (step 8), so C = 0."""
    spl = np.full(24, 60.0)
    spl[9] = 62.0
    assert cert.tone_correction(spl) == 0.0
    assert cert.tone_correction(np.full(24, 60.0)) == 0.0


def test_epnl_of_triangular_history_matches_closed_form():
    """PNLT rising and falling linearly at a dB/s, sampled every 0.5 s with the 10 dB-down points on samples
    (a = 2 dB/s, K = 10 samples each side). The standard's sum is a geometric series:
    D = 10 lg[(dt/T)(1 + 2 r (1 - r^K) / (1 - r))], r = 10^(-a dt / 10). The integral form (A36.4.5.1)
    D = 10 lg[2 * 10 * 0.9 / (T a ln 10)] agrees within 0.1 dB (the sum is a rectangle rule that counts the
    peak and both end samples whole: 0.07 dB more here)."""
    a, dt, K, peak = 2.0, 0.5, 10, 95.0
    k = np.arange(-K - 6, K + 7)
    history = peak - a * np.abs(k) * dt
    e, m, d = cert.epnl(history, dt)
    r = 10.0 ** (-a * dt / 10.0)
    d_sum = 10.0 * math.log10(dt / 10.0 * (1.0 + 2.0 * r * (1.0 - r**K) / (1.0 - r)))
    assert m == pytest.approx(peak, abs=1e-12)
    assert d == pytest.approx(d_sum, abs=1e-10)
    assert e == pytest.approx(peak + d_sum, abs=1e-10)
    d_int = 10.0 * math.log10(2.0 * 10.0 * 0.9 / (10.0 * a * math.log(10.0)))
    assert d == pytest.approx(d_int, abs=0.1)


def test_epnl_steady_10s_event_has_no_duration_correction():
    """A PNLT constant for 10 s (20 samples of 0.5 s) between silence: D = 10 lg(20 * 0.5 / 10) = 0."""
    history = np.concatenate([np.full(5, 40.0), np.full(20, 90.0), np.full(5, 40.0)])
    e, _, d = cert.epnl(history[None, :])
    assert d[0] == pytest.approx(0.0, abs=1e-12) and e[0] == pytest.approx(90.0, abs=1e-12)


def test_epnl_bandsharing_raises_pnltm_to_the_average_tone_correction():
    """A36.4.4.2: C at PNLTM = 0 while the five samples around it average 1 dB: PNLTM is raised by 1 dB."""
    history = np.array([60.0, 70.0, 80.0, 90.0, 80.0, 70.0, 60.0])
    c = np.array([0.0, 1.25, 1.25, 0.0, 1.25, 1.25, 0.0])
    e0, m0, _ = cert.epnl(history)
    e1, m1, _ = cert.epnl(history, tone_corrections=c)
    assert m1 - m0 == pytest.approx(1.0, abs=1e-12) and e1 - e0 == pytest.approx(1.0, abs=1e-12)


def test_epnl_double_peak_uses_the_first_and_last_down_points():
    """A36.4.5.5: with two peaks (90 and 89 PNdB, 0.5 s samples) and a dip to 70 PNdB between them, the 10 dB-down
    points are the first and the last crossing of PNLTM - 10 = 80 PNdB (samples 1 and 7), the longest duration;
    the dip is integrated. By hand: D = 10 lg[(0.5/10)(10^-1 + 1 + 10^-1.2 + 10^-2 + 10^-1.2 + 10^-0.1 + 10^-1)]
    = -9.725 dB, where the first dip alone would stop the integral at sample 3 (D = -12.354 dB)."""
    history = np.array([60.0, 80.0, 90.0, 78.0, 70.0, 78.0, 89.0, 80.0, 60.0])
    e, m, d = cert.epnl(history)
    terms = [10**-1, 1.0, 10**-1.2, 10**-2, 10**-1.2, 10**-0.1, 10**-1]
    d_hand = 10.0 * math.log10(0.5 / 10.0 * sum(terms))
    assert d_hand == pytest.approx(-9.7253, abs=5e-4)
    assert m == pytest.approx(90.0, abs=1e-12)
    assert d == pytest.approx(d_hand, abs=1e-10) and e == pytest.approx(90.0 + d_hand, abs=1e-10)
    # order does not matter: the higher peak second gives the same down points
    assert cert.epnl(history[::-1])[2] == pytest.approx(d_hand, abs=1e-10)


@pytest.mark.parametrize("dt, expected", [(0.5, 3.0 / 5.0), (0.25, 6.0 / 9.0)])
def test_bandsharing_averages_over_one_second_whatever_the_step(dt, expected):
    """A36.4.4.2 averages C(k) over +-1 s about PNLTM. C(t) = 1.5 dB for 0.75 s <= |t| <= 1 s and 0 elsewhere:
    at 0.5 s the five samples t = 0, +-0.5, +-1 s average 2 x 1.5 / 5 = 0.6 dB; at 0.25 s the nine samples
    within +-1 s average 4 x 1.5 / 9 = 0.667 dB (a five-sample window, +-0.5 s at this step, would give 0).
    C at PNLTM is 0, so PNLTM rises by that average."""
    t = np.arange(-6.0, 6.0 + 1e-9, dt)
    history = 95.0 - 2.0 * np.abs(t)
    c = np.where((np.abs(t) >= 0.75 - 1e-9) & (np.abs(t) <= 1.0 + 1e-9), 1.5, 0.0)
    _, m0, _ = cert.epnl(history, dt)
    _, m1, _ = cert.epnl(history, dt, tone_corrections=c)
    assert m1 - m0 == pytest.approx(expected, abs=1e-12)


def test_pnl_band_levels_requires_the_24_bands():
    from rotornoise.signal.bands import fractional_octave_bands

    bands = fractional_octave_bands(3, 20.0, 20000.0)
    msp = np.ones((2, len(bands)))
    assert cert.pnl_band_levels(bands.center, msp).shape == (2, 24)
    narrow = fractional_octave_bands(3, 100.0, 5000.0)
    with pytest.raises(InputError, match="missing"):
        cert.pnl_band_levels(narrow.center, np.ones(len(narrow)))


@pytest.mark.parametrize("burst", [0.2, 0.5, 0.002])
def test_lasmax_of_tone_burst_matches_exponential(burst):
    """IEC 61672-1:2013 Eq. (8): a tone burst of duration T_b reads delta = 10 lg(1 - exp(-T_b / tau)) below the
    steady level (Table 4, S: 200 ms -> -7.4 dB, 2 ms -> -27.0 dB). 4 kHz burst, 1 Pa amplitude, 48 kHz; the
    tolerance 0.02 dB covers the 2f ripple of the squared sine."""
    fs, f = 48000.0, 4000.0
    t = np.arange(int(3.0 * fs)) / fs
    p = np.where((t >= 0.5) & (t < 0.5 + burst), np.sin(2 * np.pi * f * (t - 0.5)), 0.0)
    steady = 10.0 * math.log10(0.5 / P_REF**2)
    expected = steady + 10.0 * math.log10(1.0 - math.exp(-burst / cert.SLOW_TAU))
    assert cert.lasmax(p, fs) == pytest.approx(expected, abs=0.02)


def test_laeq_and_a_weighting_of_a_tone():
    """A 1 kHz tone of 1 Pa amplitude: A(1 kHz) = 0 dB, LAeq = 10 lg(0.5 / p_ref^2) = 90.97 dB; at 100 Hz
    A = -19.1 dB (IEC 61672-1 Table 3), within 0.05 dB."""
    fs = 48000.0
    t = np.arange(int(fs)) / fs
    tones = np.stack([np.sin(2 * np.pi * 1000.0 * t), np.sin(2 * np.pi * 100.0 * t)])
    levels = cert.laeq(cert.a_weighted_signal(tones, fs)[:, 2400:-2400], fs)
    ref = 10.0 * math.log10(0.5 / P_REF**2)
    assert levels[0] == pytest.approx(ref, abs=0.01)
    assert levels[1] == pytest.approx(ref - 19.1, abs=0.05)


def test_map_epnl_computes_tone_corrections_only_where_they_can_matter():
    """chain.levels.epnl_levels computes C only near the windows that can reach PNLTM - 10 dB (PNL + 20/3 dB); it
    must equal the EPNL of the PNLT of every window (cert.pnlt, cert.epnl with C everywhere) to round-off, for
    flyover-like histories (a peak 40 dB above the ends) with strong tones in random bands, a second peak, and
    each observer's own contiguous run of windows (a map chunk's ``own``)."""
    from types import SimpleNamespace

    from rotornoise.chain.levels import epnl_levels
    from rotornoise.signal.bands import fractional_octave_bands

    rng = np.random.default_rng(36)
    bands = fractional_octave_bands(3, 25.0, 12500.0)
    n_obs, n_w = 40, 160
    t = np.arange(n_w)[None, :, None]
    peak = rng.uniform(30, 130, size=(n_obs, 1, 1))
    level = 75.0 - 40.0 * np.abs(t - peak) / 40.0 - 0.01 * (t - peak) ** 2 + rng.normal(0, 1.5, (n_obs, n_w, 1))
    level = level + 12.0 * np.exp(-0.5 * ((t - 40.0) / 3.0) ** 2) * (np.arange(n_obs)[:, None, None] % 3 == 0)
    shape = -0.3 * np.abs(np.arange(len(bands)) - 15)[None, None, :]
    tone = np.zeros((n_obs, n_w, len(bands)))
    tone[np.arange(n_obs), :, rng.integers(8, len(bands), n_obs)] = rng.uniform(0, 25, (n_obs, n_w))
    msp = 4e-10 * 10 ** ((level + shape + tone) / 10)
    noise = SimpleNamespace(bands=bands, tonal_band_msp=msp, broadband_band_msp=0 * msp, window_length=1.0)
    spl = cert.pnl_band_levels(bands.center, msp)
    full = cert.pnlt(spl)
    want = cert.epnl(full, 0.5, cert.tone_correction(spl))[0]
    np.testing.assert_allclose(epnl_levels(noise), want, rtol=0, atol=1e-9)
    lo, hi = rng.integers(0, 40, n_obs), rng.integers(110, n_w, n_obs)
    own = (np.arange(n_w)[None, :] >= lo[:, None]) & (np.arange(n_w)[None, :] <= hi[:, None])
    c = cert.tone_correction(spl)
    want_own = [cert.epnl(full[k, own[k]], 0.5, c[k, own[k]])[0] for k in range(n_obs)]
    np.testing.assert_allclose(epnl_levels(noise, own), want_own, rtol=0, atol=1e-9)
    assert np.mean(c > 0) > 0.3  # tone corrections present
