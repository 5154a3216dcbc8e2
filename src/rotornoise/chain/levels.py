"""The levels stage of the chain, the one place where levels are assembled from mean-square pressures, for both
branches and the noise-map chunks:

* :func:`periodic_levels`: a periodic run's narrowband and band spectra, BPF harmonics and directivity levels
  (``directivity.csv``: BPF harmonics, OASPL tonal / broadband / per BPM mechanism / total, dB and dB(A));
* :func:`window_levels`: a manoeuvre's per-window mean-square pressures (tonal + broadband, A-weighted) and its
  LAmax and SEL (:func:`rotornoise.vehicle.propagation.exposure_levels`, IEC 61672-1 ``L_AE``);
* :func:`observer_levels`: the per-observer levels of a manoeuvre's noise (LAmax, t_LAmax, SEL, EPNL, window LA
  and SPL), over all its windows or over each observer's own windows (a noise-map chunk).

Every level is taken by :func:`rotornoise.signal.decibels.level_db`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rotornoise.errors import InputError
from rotornoise.signal.bands import Bands, band_levels
from rotornoise.signal.decibels import SPL_FLOOR_DB, level_db
from rotornoise.signal.levels import harmonic_levels
from rotornoise.signal.spectra import Spectrum
from rotornoise.signal.weighting import weighting_gain
from rotornoise.vehicle.propagation import exposure_levels

__all__ = ["N_HARMONICS", "PeriodicLevels", "periodic_levels", "window_levels", "observer_levels", "epnl_levels"]

N_HARMONICS = 10  # blade-passing harmonics written to harmonics.csv


@dataclass(frozen=True, eq=False)
class PeriodicLevels:
    """The levels of a periodic run (SI; levels in dB re 20 uPa): ``levels`` directivity columns -> (n_obs,),
    ``harmonics`` component -> (n_obs, N_HARMONICS) mean square at k BPF [Pa^2], the narrowband frequencies [Hz]
    with the tonal mean square per bin, band mean squares of the tonal and broadband parts and the A-weighted
    total per band [Pa^2]."""

    levels: dict
    harmonics: dict | None
    narrowband_frequency: np.ndarray
    tonal_narrow_msp: np.ndarray | None
    tonal_band_msp: np.ndarray | None
    broadband_band_msp: np.ndarray | None
    total_band_msp_a: np.ndarray


def _band_msp(spectrum: Spectrum, bands: Bands) -> np.ndarray:
    """Band mean-square pressure of a tonal spectrum; NaN for bands the spectrum does not reach."""
    result = band_levels(spectrum, bands, method="centre")
    return np.where(result.covered[None, :], result.msp, np.nan)


def periodic_levels(tonal, broadband, bands: Bands, bpf: float, df: float, f_max: float, n_obs: int) -> PeriodicLevels:
    """Levels of a periodic run from its tonal spectra (``tonal.spectra``: thickness, loading, total; or None) and
    BPM broadband (a :class:`rotornoise.acoustics.bpm.BroadbandResult` on ``bands``, or None); ``bpf`` [Hz], the
    narrowband resolution ``df`` [Hz], the broadband's top frequency ``f_max`` [Hz]."""
    f_top = max(f_max if broadband is not None else 0.0,
                tonal.spectra["total"].frequency[-1] if tonal is not None else 0.0)
    frequency = np.arange(0.0, f_top + 0.5 * df, df)
    levels = {}
    harm = None
    tonal_narrow = tonal_band = None
    tonal_band_a = np.zeros((n_obs, len(bands)))
    if tonal is not None:
        spec = tonal.spectra
        n_f = spec["total"].frequency.size
        tonal_narrow = np.zeros((n_obs, frequency.size))
        tonal_narrow[:, :n_f] = spec["total"].msp[:, : frequency.size]
        tonal_narrow[:, n_f:] = np.nan  # above the tonal Nyquist frequency: not computed
        tonal_band = _band_msp(spec["total"], bands)
        weighted = spec["total"].weighted("A")  # A-weighting is exactly 0 at 0 Hz: the DC bin drops out
        tonal_band_a = np.nan_to_num(_band_msp(weighted, bands))
        harm = {k: harmonic_levels(spec[k], bpf, N_HARMONICS).msp for k in ("thickness", "loading", "total")}
        tonal_sum = spec["total"].select(f_min=0.5 * df).msp.sum(axis=-1)  # without the steady (DC) part
        tonal_sum_a = weighted.msp.sum(axis=-1)
        levels.update(
            bpf1_thickness_dB=level_db(harm["thickness"][:, 0]),
            bpf1_loading_dB=level_db(harm["loading"][:, 0]),
            bpf1_total_dB=level_db(harm["total"][:, 0]),
            bpf2_total_dB=level_db(harm["total"][:, 1]),
            oaspl_tonal_dB=level_db(tonal_sum),
            oaspl_tonal_dBA=level_db(tonal_sum_a),
        )
    else:
        tonal_sum = tonal_sum_a = np.zeros(n_obs)
    bb_band = None
    bb_band_a = np.zeros((n_obs, len(bands)))
    if broadband is not None:
        bb_band = broadband.mean_square
        bb_band_a = bb_band * weighting_gain(bands.center, "A")[None, :]
        levels.update(oaspl_broadband_dB=level_db(bb_band.sum(axis=-1)), oaspl_broadband_dBA=level_db(bb_band_a.sum(axis=-1)))
        levels.update({f"oaspl_{m}_dB": level_db(broadband.mechanism(m).sum(axis=-1)) for m in broadband.computed})
        bb_sum, bb_sum_a = bb_band.sum(axis=-1), bb_band_a.sum(axis=-1)
    else:
        bb_sum = bb_sum_a = np.zeros(n_obs)
    if tonal is not None or broadband is not None:  # a loads-only run has no levels
        levels.update(oaspl_total_dB=level_db(tonal_sum + bb_sum), oaspl_total_dBA=level_db(tonal_sum_a + bb_sum_a))
    return PeriodicLevels(levels=levels, harmonics=harm, narrowband_frequency=frequency, tonal_narrow_msp=tonal_narrow,
                          tonal_band_msp=tonal_band, broadband_band_msp=bb_band,
                          total_band_msp_a=tonal_band_a + bb_band_a)


def window_levels(tonal_energy, tonal_energy_a, broadband_band_msp, coverage, window_length: float, bands: Bands,
                  full):
    """Per-window levels of a manoeuvre: the tonal window energies and A-weighted energies (n_obs, n_w) [Pa^2 s],
    the broadband band mean squares (n_obs, n_w, n_bands) [Pa^2] (stationary within a window: energy = msp x
    int w^2 dt = msp T_w / 2 x the window's ``coverage`` of the record), the windows entirely inside the record
    (``full``). Returns ``(msp, msp_a, lamax, sel)``: total and A-weighted mean squares of the full windows
    (n_obs, n_full) [Pa^2], LAmax over the full windows and SEL over all [dB(A)]."""
    gain_band_a = weighting_gain(bands.center, "A")
    half = 0.5 * window_length
    bb_energy = broadband_band_msp * (half * coverage)[None, :, None]
    energy = tonal_energy + bb_energy.sum(axis=-1)
    energy_a = tonal_energy_a + (bb_energy * gain_band_a).sum(axis=-1)
    lamax, sel = exposure_levels(energy_a, window_length, full)
    return energy[:, full] / half, energy_a[:, full] / half, lamax, sel


def epnl_levels(noise, own=None):
    """EPNL per observer [EPNdB] (14 CFR 36 A36.4, :func:`rotornoise.signal.certification.epnl`) from the PNLT of
    each window's 1/3-octave bands, sampled at the window hop, over each observer's own windows (``own``, (n, n_w)
    bool, each row one contiguous run; default all); None when the bands do not cover 50 Hz - 10 kHz in thirds of
    an octave.

    The tone correction C (0 to :data:`~rotornoise.signal.certification.TONE_C_MAX` dB, A36.4.3.1) is computed
    where it can matter: from the first to the last window whose PNL + C_max reaches the observer's largest PNL
    less 10 dB, and the samples beside them that the down points and the bandsharing average read. Any other
    window has PNLT below PNLTM - 10 dB (PNLTM >= max PNL) whatever its C, outside the duration sum, so it is
    given C = 0 there (it stays below the threshold): the EPNL is the one of every window's C."""
    from rotornoise.signal import certification as cert

    try:
        spl = cert.pnl_band_levels(noise.bands.center, noise.tonal_band_msp + noise.broadband_band_msp)
    except InputError:
        return None
    hop = 0.5 * noise.window_length
    level = cert.pnl(spl)
    mine = np.ones(level.shape, dtype=bool) if own is None else np.asarray(own, dtype=bool)
    top = np.max(np.where(mine, level, -np.inf), axis=1, keepdims=True)
    reach = mine & (level + cert.TONE_C_MAX >= top - cert.DOWN_POINTS)
    k = np.arange(level.shape[1])
    side = max(1, int(math.floor(cert.BANDSHARING_HALF_WINDOW / hop + 1e-9)))  # the down points' neighbour, +-1 s
    first = np.where(reach.any(axis=1), np.argmax(reach, axis=1), level.shape[1])[:, None] - side
    last = (level.shape[1] - 1 - np.argmax(reach[:, ::-1], axis=1))[:, None] + side
    needed = (k[None, :] >= first) & (k[None, :] <= last)
    tones = np.zeros(level.shape)
    tones[needed] = cert.tone_correction(spl[needed])
    history = level + tones  # cert.pnlt(spl) where C is computed
    if own is None:
        return cert.epnl(history, hop, tones)[0]
    return np.array([cert.epnl(history[j, mine[j]], hop, tones[j, mine[j]])[0] for j in range(mine.shape[0])])


def observer_levels(noise, own=None, window_time=None) -> dict:
    """Per-observer levels of a manoeuvre's noise (:class:`rotornoise.chain.manoeuvre.FlightNoise`): ``LAmax``,
    ``SEL`` [dB(A)], ``t_LAmax`` [s], ``EPNL`` [EPNdB] (or None), the window centres ``window`` [s] and the window
    levels ``LA``, ``SPL`` [dB]. With ``own`` ((n_obs, n_w) bool) only each observer's own windows count, the
    others read the floor (a noise-map chunk; ``window_time`` the map's window centres)."""
    if own is None:
        return {"LAmax": noise.lamax, "SEL": noise.sel, "t_LAmax": noise.t_lamax, "window": noise.window_time,
                "EPNL": epnl_levels(noise),
                "LA": level_db(noise.msp_a, SPL_FLOOR_DB), "SPL": level_db(noise.msp, SPL_FLOOR_DB)}
    energy_a = np.where(own, noise.msp_a, 0.0) * (0.5 * noise.window_length)
    lamax, sel = exposure_levels(energy_a, noise.window_length)
    return {"LAmax": lamax, "SEL": sel, "t_LAmax": window_time[np.argmax(energy_a, axis=1)], "window": window_time,
            "EPNL": epnl_levels(noise, own),
            "LA": np.where(own, level_db(noise.msp_a, SPL_FLOOR_DB), SPL_FLOOR_DB),
            "SPL": np.where(own, level_db(noise.msp, SPL_FLOOR_DB), SPL_FLOOR_DB)}
