"""Plots of results (PNG, matplotlib). Each function takes data (SI arrays) and ``ax=None`` and returns the
``ax``; matplotlib is imported lazily (Agg backend when no display is set) so the physics never needs it.

Conventions (issue 20): directivity as a half polar over the elevation -90..90 deg from the rotor plane, negative
below (docs/architecture.md), radial tick labels outside the data; 1/3-octave spectra as steps over the band
edges; narrowband levels labelled per Delta f bin; overlapping curves told apart by dashes and markers. Figures
have fixed layouts (no ``tight_layout``: a figure is cheap to save).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

DYNAMIC_RANGE_DB = 80.0  # dB shown below the highest level of a spectrum plot
POLAR_MARGIN_DB = 5.0  # dB between the lowest level on a directivity plot and its radial start
POLAR_SPAN_DB = 40.0  # largest default radial span of a directivity plot [dB]
FIGURE_SIZE_IN = (6.4, 4.2)  # inches
FIGURE_DPI = 100  # pixels per inch of the PNGs: matplotlib's screen default; cost grows with the pixels
PNG_COMPRESSION = 1  # zlib level of the PNGs: level 1 encodes several times faster than the default 6
FIXED_LAYOUT = "rotornoise-fixed-layout"  # figure label: margins set when the figure was made
LINE_STYLES = ("-", "--", "-.", ":")
MARKERS = ("o", "s", "^", "v", "D", "x")
MAX_REPRESENTATIVE = 3  # observers with their own figure by default

__all__ = [
    "drop_flat_interior",
    "pyplot",
    "axes_or_new",
    "new_figure",
    "distinct_style",
    "representative_observers",
    "observer_grid",
    "band_edges",
    "plot_spanwise_loading",
    "plot_pressure_history",
    "plot_narrowband",
    "plot_third_octave",
    "plot_directivity",
    "save_figure",
    "frequency_label",
    "warm_up",
]


def pyplot():
    """matplotlib.pyplot, with the non-interactive Agg backend unless one is chosen already."""
    import matplotlib

    if "MPLBACKEND" not in os.environ:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


_MARGINS = {"left": 0.12, "right": 0.96, "bottom": 0.13, "top": 0.9}
_POLAR_MARGINS = {"left": 0.02, "right": 0.62, "bottom": 0.08, "top": 0.88}


def new_figure(nrows: int = 1, ncols: int = 1, *, figsize=FIGURE_SIZE_IN, polar: bool = False, margins=None,
               **subplots):
    """A figure with fixed margins (``margins``: fractions for ``subplots_adjust``) and its axes."""
    plt = pyplot()
    fig, axes = plt.subplots(nrows, ncols, figsize=figsize, label=FIXED_LAYOUT,
                             subplot_kw={"projection": "polar"} if polar else None, **subplots)
    fig.subplots_adjust(**(margins or (_POLAR_MARGINS if polar else _MARGINS)))
    return fig, axes


def axes_or_new(ax, **subplot):
    """``ax``, or the axes of a new fixed-layout figure when ``ax`` is None (every plot function takes
    ``ax=None``); ``subplot_kw={"projection": "polar"}`` makes a polar one."""
    if ax is not None:
        return ax
    polar = (subplot.get("subplot_kw") or {}).get("projection") == "polar"
    return new_figure(polar=polar)[1]


def distinct_style(n: int, marker_every: int | None = None, n_curves: int = 1) -> dict:
    """Line style of the ``n``-th of ``n_curves`` curves of a plot: a dash pattern and, with ``marker_every``
    (samples between markers), a marker whose first sample is staggered by ``n / n_curves`` of that interval, so
    identical overlapping curves stay visible."""
    style = {"ls": LINE_STYLES[n % len(LINE_STYLES)]}
    if marker_every:
        start = (n * marker_every) // max(n_curves, 1) % marker_every
        style.update(marker=MARKERS[n % len(MARKERS)], markevery=(start, marker_every), ms=5, mfc="none")
    return style


def representative_observers(levels, n: int, k: int = MAX_REPRESENTATIVE) -> list[int]:
    """Indices of at most ``k`` representative observers among ``n``: the loudest by ``levels`` (when given),
    then the first, the last and an even spread over the index range."""
    chosen = []
    if levels is not None and np.any(np.isfinite(levels)):
        chosen.append(int(np.nanargmax(levels)))
    spread = [0, n - 1, *np.linspace(0, n - 1, min(n, k)).round().astype(int).tolist()]
    for i in spread:
        if len(chosen) < k and int(i) not in chosen:
            chosen.append(int(i))
    return sorted(chosen)


def observer_grid(xy, values):
    """``(xs, ys, grid)`` when the observer positions ``xy`` (n, 2) [m] fill a rectangular grid (every x with
    every y), with ``values`` placed on it (ny, nx); None otherwise (a line, a circle, scattered points)."""
    xy = np.asarray(xy, dtype=float)
    xs, ys = np.unique(xy[:, 0]), np.unique(xy[:, 1])
    if xs.size < 2 or ys.size < 2 or xs.size * ys.size != xy.shape[0]:
        return None
    grid = np.full((ys.size, xs.size), np.nan)
    grid[np.searchsorted(ys, xy[:, 1]), np.searchsorted(xs, xy[:, 0])] = values
    if np.isnan(grid).any():
        return None
    return xs, ys, grid


def band_edges(centers) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper edges [Hz] of contiguous fractional-octave bands from their centres [Hz]: geometric
    means of neighbouring centres, the end bands mirrored (exact for exact IEC 61260-1 mid-band frequencies)."""
    c = np.asarray(centers, dtype=float)
    if c.size < 2:
        return c * 2 ** (-1 / 6), c * 2 ** (1 / 6)
    mid = np.sqrt(c[:-1] * c[1:])
    lower = np.concatenate([[c[0] ** 2 / mid[0]], mid])
    upper = np.concatenate([mid, [c[-1] ** 2 / mid[-1]]])
    return lower, upper


def save_figure(ax, path: str | Path) -> Path:
    """Save the figure of ``ax`` to ``path`` (PNG at :data:`FIGURE_DPI`) atomically and close it. Figures made here keep their
    fixed margins; others are fitted with ``tight_layout``."""
    from rotornoise.io.outputs import atomic_path

    path = Path(path)
    fig = ax.figure
    if fig.get_label() != FIXED_LAYOUT:
        fig.tight_layout()
    with atomic_path(path) as tmp:
        fmt = path.suffix.lstrip(".") or "png"
        extra = {"pil_kwargs": {"compress_level": PNG_COMPRESSION}} if fmt == "png" else {}
        fig.savefig(tmp, dpi=FIGURE_DPI, format=fmt, **extra)
    pyplot().close(fig)
    return path


def warm_up() -> None:
    """Import matplotlib and draw a small throwaway figure (font loading, text layout and PNG encoder set-up, about
    0.1 s once per process), so the figures that follow cost only their own drawing."""
    import io

    fig, ax = new_figure(figsize=(2.0, 1.5))
    plot_narrowband(np.array([50.0, 100.0, 2000.0]), {"a": np.array([10.0, 20.0, 30.0])}, ax=ax, title="warm-up")
    fig.savefig(io.BytesIO(), dpi=20, format="png", pil_kwargs={"compress_level": PNG_COMPRESSION})
    pyplot().close(fig)


def plot_spanwise_loading(r, Np, Tp, *, r_tip=None, reference=None, ax=None):
    """Normal and tangential load per unit span [N/m] against r [m] (or r/R when ``r_tip`` [m] is given).

    ``reference``: optional ``(r, Np, label)`` curve to overlay (e.g. URANS loading).
    """
    ax = axes_or_new(ax)
    x = np.asarray(r) / r_tip if r_tip else np.asarray(r)
    ax.plot(x, Np, "-o", ms=2.5, label="Np (normal, thrust)")
    ax.plot(x, Tp, "--s", ms=2.5, label="Tp (tangential)")
    if reference is not None:
        rr, nn, label = reference
        ax.plot(rr, nn, "k^", ms=4, label=label)
    _labels(ax, "r/R" if r_tip else "r [m]", "load per unit span [N/m]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def plot_pressure_history(time, curves: dict, *, ax=None, title="", remove_mean: bool = True):
    """Acoustic pressure [Pa] against time [s] (shown in ms); ``curves`` maps labels to arrays. With
    ``remove_mean`` the mean over the record (a static offset that no microphone measures) is removed."""
    ax = axes_or_new(ax)
    for n, (label, p) in enumerate(curves.items()):
        p = np.asarray(p, dtype=float)
        ax.plot(np.asarray(time) * 1e3, p - p.mean() if remove_mean else p, label=label, lw=1.2,
                **distinct_style(n))
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))  # short tick labels: the fixed margins keep the
    _labels(ax, "observer time [ms]",  # y label in view
            "acoustic pressure p' [Pa]" + (" (mean removed)" if remove_mean else ""))
    _title(ax, title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return ax


LOG_MINOR_SUBS = (2.0, 5.0)  # minor ticks and grid lines per decade of a frequency axis: matplotlib's default eight
# make a third of a spectrum figure's drawing time (each tick is a set of artists)


def frequency_label(value: float, _position=None) -> str:
    """A frequency tick label [Hz] in plain text: 20, 100, 1k, 2.5k, 10k (no mathtext to lay out)."""
    if value >= 1000.0:
        return f"{value / 1000.0:g}k"
    return f"{value:g}"


def _log_frequency_axis(ax):
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    ax.set_xscale("log")
    ax.xaxis.set_major_formatter(FuncFormatter(frequency_label))
    ax.xaxis.set_minor_locator(LogLocator(base=10.0, subs=LOG_MINOR_SUBS))
    ax.xaxis.set_minor_formatter(NullFormatter())


def _title(ax, title: str, y: float = 1.0, **text) -> None:
    """The title at a fixed height ``y`` [axes fraction] (matplotlib otherwise measures every tick label to place
    it)."""
    ax.set_title(title, y=y, **text)


LABEL_OFFSET_PT = (22.0, 38.0)  # x label below, y label left of the axes [points]: tick labels, ticks and pads


def _labels(ax, xlabel: str, ylabel: str) -> None:
    """Axis labels; on a figure made here (fixed layout) at :data:`LABEL_OFFSET_PT` from the axes, so that
    drawing does not measure every tick label to place them (on a caller's axes matplotlib places them)."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if ax.figure.get_label() == FIXED_LAYOUT:
        from matplotlib.transforms import offset_copy

        dx, dy = LABEL_OFFSET_PT
        ax.xaxis.set_label_coords(0.5, 0.0, transform=offset_copy(ax.transAxes, fig=ax.figure, y=-dx, units="points"))
        ax.yaxis.set_label_coords(0.0, 0.5, transform=offset_copy(ax.transAxes, fig=ax.figure, x=-dy, units="points"))


def _limit_levels(ax, curves):
    peaks = [np.nanmax(np.asarray(v, dtype=float)) for v in curves.values()
             if np.any(np.isfinite(np.asarray(v, dtype=float)))]
    if peaks:
        top = max(peaks)
        ax.set_ylim(top - DYNAMIC_RANGE_DB, top + 5.0)


def drop_flat_interior(x, y, tolerance: float = 1e-6):
    """``(x, y)`` without the interior points of runs of equal ``y`` (within ``tolerance``, in the units of ``y``:
    dB for spectra; runs of non-finite values, gaps, count as equal): the same line to the eye, drawn from fewer
    vertices. A broadband spectrum spread over the narrowband bins is
    constant across each 1/3-octave band, so thousands of bins become a few dozen segments; rendering cost (and an
    HTML report's size) grows with the vertices."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if y.size < 3:
        return x, y
    gap = ~np.isfinite(y)
    with np.errstate(invalid="ignore"):
        equal = (np.abs(y[1:] - y[:-1]) <= tolerance) | (gap[1:] & gap[:-1])
    same = np.zeros(y.size, dtype=bool)
    same[1:-1] = equal[:-1] & equal[1:]
    return x[~same], y[~same]


def plot_narrowband(frequency, curves: dict, *, ax=None, title="", f_max=None, style=None, bin_width=None):
    """Narrowband SPL [dB re 20 uPa] per frequency bin against frequency [Hz]; ``curves`` maps labels to level
    arrays (NaN = no energy); ``bin_width`` [Hz] (default: the spacing of ``frequency``) is named in the y label."""
    ax = axes_or_new(ax)
    frequency = np.asarray(frequency, dtype=float)
    for n, (label, spl) in enumerate(curves.items()):
        kw = {"lw": 1.0, "ls": LINE_STYLES[n % len(LINE_STYLES)]}
        kw.update((style or {}).get(label, {}))
        if kw.get("ls", "-") in ("none", "None", "", " "):
            ax.plot(frequency, spl, label=label, **kw)  # markers: every point is drawn
        else:
            ax.plot(*drop_flat_interior(frequency, spl), label=label, **kw)
    _log_frequency_axis(ax)
    positive = frequency[frequency > 0]
    ax.set_xlim(left=max(float(positive.min()) if positive.size else 1.0, 20.0),
                right=f_max or float(np.max(frequency)))
    _limit_levels(ax, curves)
    if bin_width is None and frequency.size > 1:
        bin_width = float(np.median(np.diff(frequency)))
    _labels(ax, "frequency [Hz]", "SPL per \N{GREEK CAPITAL LETTER DELTA}f bin [dB re 20 uPa]"
            + (f", \N{GREEK CAPITAL LETTER DELTA}f = {bin_width:.3g} Hz" if bin_width else ""))
    _title(ax, title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def plot_third_octave(centers, curves: dict, *, ax=None, title="", style=None, edges=None):
    """1/3-octave band levels [dB re 20 uPa] drawn as steps over each band's edges [Hz]; ``edges`` = ``(lower,
    upper)`` (default :func:`band_edges` of ``centers``)."""
    ax = axes_or_new(ax)
    lower, upper = edges if edges is not None else band_edges(centers)
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    x = np.column_stack([lower, upper]).ravel()
    for n, (label, spl) in enumerate(curves.items()):
        spl = np.asarray(spl, dtype=float)
        kw = {"lw": 1.4, "ls": LINE_STYLES[n % len(LINE_STYLES)]}
        kw.update((style or {}).get(label, {}))
        ax.plot(x, np.repeat(spl, 2), label=label, **kw)
    _log_frequency_axis(ax)
    ax.set_xlim(lower.min(), upper.max())
    _limit_levels(ax, curves)
    _labels(ax, "frequency [Hz] (1/3-octave band edges)", "band SPL [dB re 20 uPa]")
    _title(ax, title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def plot_directivity(angle, curves: dict, *, ax=None, title="", style=None, r_min=None, half=True):
    """Half-polar directivity: levels [dB] against the elevation ``angle`` [rad] from the rotor plane (0 = in
    plane, negative = below, docs/architecture.md), shown -90..90 deg (``half=False``: the full circle).
    ``curves`` maps labels to arrays (or ``(angle, levels)`` pairs). ``r_min`` [dB]: radial start (default
    :data:`POLAR_MARGIN_DB` below the lowest level, at most :data:`POLAR_SPAN_DB` under the highest); levels
    below it are drawn on it, never lost."""
    if ax is None:
        ax = axes_or_new(None, subplot_kw={"projection": "polar"})
    data = {}
    for label, d in curves.items():
        a, lv = d if isinstance(d, tuple) else (angle, d)
        a, lv = np.asarray(a, dtype=float), np.asarray(lv, dtype=float)
        a = np.mod(a + np.pi, 2 * np.pi) - np.pi  # (-180, 180] deg: a circle's 355 deg is -5 deg, next to 0
        if a.size > 1:
            order = np.argsort(a)
            a, lv = a[order], lv[order]
        data[label] = (a, lv)
    finite = [lv[np.isfinite(lv)] for _, lv in data.values()]
    finite = np.concatenate(finite) if finite else np.array([])
    if r_min is None and finite.size:
        r_min = max(5 * np.floor((finite.min() - POLAR_MARGIN_DB) / 5),
                    5 * np.ceil((finite.max() + 1) / 5) - POLAR_SPAN_DB)
    for n, (label, (a, lv)) in enumerate(data.items()):
        kw = {"ls": LINE_STYLES[n % len(LINE_STYLES)], "lw": 1.3}
        kw.update((style or {}).get(label, {}))
        ax.plot(a, lv if r_min is None else np.maximum(lv, r_min), label=label, **kw)
    if finite.size:
        ax.set_rlim(r_min, 5 * np.ceil((finite.max() + 1) / 5))
    if half:
        ax.set_thetamin(-90)
        ax.set_thetamax(90)
        ax.set_thetagrids(np.arange(-90, 91, 30), [f"{d:d}°" for d in range(-90, 91, 30)])
        ax.set_rlabel_position(-90)  # along the straight edge below the centre, outside the data
    ax.tick_params(axis="y", labelsize=7)
    _title(ax, title, y=1.07, fontsize=10)  # above the 90 deg label
    ax.legend(loc="upper left", bbox_to_anchor=(1.05, 1.0), fontsize=7)
    return ax
