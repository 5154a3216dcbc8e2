"""Airfoil section contours: the `Contour` type, its checks, and NACA 4-digit sections.

Contours are unit-chord coordinates in Selig order (trailing edge -> upper surface -> leading edge ->
lower surface -> trailing edge), as in FLOWUnsteady's database and XFOIL.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from rotornoise.errors import InputError

__all__ = ["Contour", "naca4", "is_naca4_name", "MIN_CONTOUR_POINTS"]

MIN_CONTOUR_POINTS = 20  # fewest points accepted for a section contour
_CLOSED_TOL = 0.05  # max trailing-edge gap, chord fractions, for a "closed" contour
_NACA4 = re.compile(r"^naca\s*(\d)(\d)(\d\d)$", re.IGNORECASE)


@dataclass(frozen=True, eq=False)
class Contour:
    """Unit-chord airfoil contour in Selig order.

    Attributes
    ----------
    x, y : ndarray, shape (n,)
        Coordinates divided by the chord [-].
    name : str
        Section name (file name or NACA designation).
    """

    x: np.ndarray
    y: np.ndarray
    name: str = ""

    @classmethod
    def from_points(cls, x, y, name: str = "", source: str | None = None) -> "Contour":
        """Validate and build a contour.

        Raises
        ------
        InputError
            If there are fewer than 20 points, the contour is not closed at the trailing edge,
            or is not in Selig order (upper surface first, counter-clockwise).
        """
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        where = source or name or "contour"
        if x.shape != y.shape or x.ndim != 1:
            raise InputError("x/c and y/c must be 1-D arrays of equal length", source=where)
        if x.size < MIN_CONTOUR_POINTS:
            raise InputError(
                f"contour has {x.size} points, at least {MIN_CONTOUR_POINTS} are needed", source=where
            )
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise InputError("contour has non-finite coordinates", source=where)
        span = x.max() - x.min()
        if span <= 0:
            raise InputError("contour has zero chord", source=where)
        gap = np.hypot(x[0] - x[-1], y[0] - y[-1]) / span
        te_first = (x[0] - x.min()) / span
        te_last = (x[-1] - x.min()) / span
        if te_first < 1 - _CLOSED_TOL or te_last < 1 - _CLOSED_TOL or gap > _CLOSED_TOL:
            raise InputError(
                "contour is not closed at the trailing edge: first and last points must both be at "
                f"x/c = 1 within {_CLOSED_TOL} (found x/c = {te_first:.3f} and {te_last:.3f}, gap "
                f"{gap:.3f} chords)",
                source=where,
            )
        signed_area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
        i_le = int(np.argmin(x))
        if signed_area <= 0 or not (0 < i_le < x.size - 1):
            raise InputError(
                "contour is not in Selig order (trailing edge -> upper surface -> leading edge -> "
                "lower surface -> trailing edge)",
                source=where,
            )
        return cls(x=x, y=y, name=name)

    @cached_property
    def signed_area(self) -> float:
        """Cross-section area divided by chord squared [-] (shoelace formula); computed once (a contour is
        immutable), as are the other shape properties."""
        x, y = self.x, self.y
        return float(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))

    @cached_property
    def thickness_ratio(self) -> float:
        """Maximum thickness divided by chord [-], upper minus lower surface at equal x/c."""
        xu, yu, xl, yl = self.surfaces()
        xs = np.linspace(max(xu.min(), xl.min()), min(xu.max(), xl.max()), 400)
        return float(np.max(np.interp(xs, xu, yu) - np.interp(xs, xl, yl)))

    @cached_property
    def trailing_edge_thickness(self) -> float:
        """Trailing-edge gap divided by chord [-]."""
        return float(np.hypot(self.x[0] - self.x[-1], self.y[0] - self.y[-1]))

    @cached_property
    def centroid(self) -> tuple[float, float, float]:
        """``(area, x_c, y_c)``: area over chord squared and area centroid over chord (shoelace formulas); a
        contour without area gets area 0 and its mean point."""
        x, y = self.x, self.y
        cross = x * np.roll(y, -1) - np.roll(x, -1) * y
        area = 0.5 * np.sum(cross)
        if area <= 0:
            return 0.0, float(np.mean(x)), float(np.mean(y))
        cx = np.sum((x + np.roll(x, -1)) * cross) / (6.0 * area)
        cy = np.sum((y + np.roll(y, -1)) * cross) / (6.0 * area)
        return float(area), float(cx), float(cy)

    def surfaces(self):
        """Upper and lower surfaces, each ordered by increasing x: ``(xu, yu, xl, yl)``."""
        i_le = int(np.argmin(self.x))
        xu, yu = self.x[: i_le + 1][::-1], self.y[: i_le + 1][::-1]
        xl, yl = self.x[i_le:], self.y[i_le:]
        return xu, yu, xl, yl

    def digest(self) -> str:
        """Stable hash of the coordinates (cache key)."""
        data = np.round(np.concatenate([self.x, self.y]), 10).tobytes()
        return hashlib.sha256(data).hexdigest()[:16]


def is_naca4_name(name: str) -> bool:
    """Whether ``name`` is a NACA 4-digit designation such as ``naca4412`` or ``NACA 0012``."""
    return bool(_NACA4.match(name.strip()))


def naca4(name: str, n_per_side: int = 80, closed_te: bool = True) -> Contour:
    """NACA 4-digit section from its designation.

    Thickness and camber lines from Abbott & von Doenhoff, *Theory of Wing Sections* (1959),
    Eqs. (6.2) and (6.4); points clustered at both edges by cosine spacing. With ``closed_te``
    the last thickness coefficient is -0.1036 (closed trailing edge) instead of -0.1015.

    Parameters
    ----------
    name : str
        Designation, e.g. ``"naca4412"`` (m = 4 % camber at p = 40 % chord, t = 12 %).
    n_per_side : int
        Points on each surface.
    closed_te : bool
        Close the trailing edge.
    """
    match = _NACA4.match(name.strip())
    if not match:
        raise InputError(f"{name!r} is not a NACA 4-digit designation (e.g. 'naca4412')")
    m = int(match.group(1)) / 100.0
    p = int(match.group(2)) / 10.0
    t = int(match.group(3)) / 100.0
    if t <= 0:
        raise InputError(f"{name!r}: thickness must be positive")
    if m > 0 and p <= 0:
        raise InputError(f"{name!r}: a cambered section needs a camber position p > 0")
    beta = np.linspace(0.0, np.pi, n_per_side)
    xc = 0.5 * (1.0 - np.cos(beta))
    a4 = -0.1036 if closed_te else -0.1015
    yt = 5.0 * t * (0.2969 * np.sqrt(xc) - 0.1260 * xc - 0.3516 * xc**2 + 0.2843 * xc**3 + a4 * xc**4)
    if m > 0:
        fore = xc < p
        yc = np.where(fore, m / p**2 * (2 * p * xc - xc**2), m / (1 - p) ** 2 * (1 - 2 * p + 2 * p * xc - xc**2))
        dyc = np.where(fore, 2 * m / p**2 * (p - xc), 2 * m / (1 - p) ** 2 * (p - xc))
    else:
        yc = np.zeros_like(xc)
        dyc = np.zeros_like(xc)
    th = np.arctan(dyc)
    xu, yu = xc - yt * np.sin(th), yc + yt * np.cos(th)
    xl, yl = xc + yt * np.sin(th), yc - yt * np.cos(th)
    x = np.concatenate([xu[::-1], xl[1:]])
    y = np.concatenate([yu[::-1], yl[1:]])
    return Contour.from_points(x, y, name=name.strip().lower().replace(" ", ""))
