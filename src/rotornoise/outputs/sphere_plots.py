"""Figures of the source noise spheres (``spheres.nc``, :mod:`rotornoise.chain.spheres`; docs/maps.md): per flight
condition, the A-weighted level of the tones and of the broadband at the sphere radius over the sphere's
directions (azimuth from body x towards body y, polar angle from body z, 0 up), in the frame moving with the
vehicle (no Doppler shift: the source's own frequencies). ``plots/spheres.png`` (:func:`write_sphere_plots`) and the
report's heat maps (:func:`rotornoise.outputs.report.results.flight_report`) show them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rotornoise.signal.weighting import weighting_gain

__all__ = ["sphere_a_levels", "plot_sphere_levels", "write_sphere_plots", "SPHERES_PLOT"]

SPHERES_PLOT = "spheres.png"
_FLOOR = 1e-30  # Pa^2 below which a direction has no sound of that part


def sphere_a_levels(ds) -> dict:
    """``{"tonal": L_A, "broadband": L_A}``, each (state, polar, azimuth) [dB(A) re 20 uPa] at the sphere radius,
    of a spheres dataset: the rotation-frequency harmonics ``L_tonal`` A-weighted at ``m f_r`` and the broadband
    bands ``L_broadband`` (without the two outer bands the spheres add for the Doppler shift) at their centres,
    summed by energy; parts the dataset lacks are left out."""
    out = {}
    if "L_tonal" in ds:
        m = ds["harmonic"].values
        f = ds["rotation_frequency"].values[:, None] * m[None, :]  # (state, harmonic)
        msp = 4e-10 * 10.0 ** (ds["L_tonal"].values / 10.0) * weighting_gain(f, "A")[:, None, None, :]
        out["tonal"] = 10.0 * np.log10(np.maximum(msp.sum(axis=-1), _FLOOR) / 4e-10)
    if "L_broadband" in ds:
        centre = ds["band"].values[1:-1]
        msp = 4e-10 * 10.0 ** (ds["L_broadband"].values[..., 1:-1] / 10.0) * weighting_gain(centre, "A")
        out["broadband"] = 10.0 * np.log10(np.maximum(msp.sum(axis=-1), _FLOOR) / 4e-10)
    return out


def plot_sphere_levels(azimuth_deg, polar_deg, levels, label: str, ax=None):
    """Levels (polar, azimuth) [dB(A)] over azimuth ``azimuth_deg`` and polar angle ``polar_deg`` [deg] as filled
    cells, the polar angle downwards from 0 (up) to 180 deg (down); returns the Axes."""
    from rotornoise.outputs.plots import axes_or_new

    ax = axes_or_new(ax)
    mesh = ax.pcolormesh(azimuth_deg, polar_deg, levels, shading="nearest", cmap="magma")
    ax.figure.colorbar(mesh, ax=ax, label="dB(A)")
    ax.set_ylim(180.0, 0.0)
    ax.set_xlabel("azimuth from body x [deg]")
    ax.set_ylabel("polar angle from body z [deg]")
    ax.set_title(label, fontsize="small")
    return ax


def write_sphere_plots(folder: str | Path, ds) -> list[Path]:
    """``plots/spheres.png``: one row per flight condition, the tones' and the broadband's A-weighted level
    (:func:`sphere_a_levels`) side by side."""
    import matplotlib.pyplot as plt

    from rotornoise.outputs.plots import save_figure

    levels = sphere_a_levels(ds)
    if not levels:
        return []
    n_s = ds.sizes["state"]
    fig, axes = plt.subplots(n_s, len(levels), figsize=(5.6 * len(levels), 3.4 * n_s), squeeze=False)
    az, pol = ds["azimuth"].values, ds["polar_angle"].values
    for s in range(n_s):
        speed = float(ds["speed"].values[s])
        span = (float(ds["span_start"].values[s]), float(ds["span_end"].values[s]))
        when = f"steady {span[0]:.1f}-{span[1]:.1f} s" if span[1] > span[0] else f"quasi-steady at {span[0]:.2f} s"
        for k, (part, values) in enumerate(levels.items()):
            plot_sphere_levels(az, pol, values[s], f"condition {s} ({when}, {speed:.3g} m/s): "
                               f"{part}, r = {float(ds.attrs.get('radius_m', np.nan)):g} m", ax=axes[s, k])
    return [save_figure(axes[0, 0], Path(folder) / "plots" / SPHERES_PLOT)]
