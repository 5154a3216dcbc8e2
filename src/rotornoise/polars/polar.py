"""The `Polar` type: section coefficients cl, cd, cm as smooth functions of (alpha [rad], Re, Mach).

A polar is built from one or more :class:`~rotornoise.geometry.polar_table.PolarTable` (one per Reynolds number):
each table is corrected (Prandtl-Glauert, Du-Selig/Eggers, Viterna-Corrigan, see
:mod:`rotornoise.polars.corrections`), sampled on a uniform angle grid and represented by a cubic spline that is
periodic over [-pi, pi) (C2: continuous value, slope and curvature everywhere, also across +-180 deg and at the
Viterna joins). Between Reynolds numbers the coefficients are interpolated linearly in log Re, clamped at the
ends. Evaluation finds the cell by arithmetic on the uniform grid (no search) in a compiled loop
(:mod:`rotornoise.polars.kernels`); the same kernel serves :class:`~rotornoise.polars.blade_polars.BladePolars`,
where each blade element has its own curves.
docs/polars.md explains the choices.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from scipy.interpolate import Akima1DInterpolator, CubicSpline

from rotornoise.errors import InputError, ModelError
from rotornoise.geometry.polar_table import PolarTable
from rotornoise.polars.corrections import (
    MACH_PG_WARN,
    PolarCorrections,
    SectionRotation,
    check_extrapolation_range,
    du_selig_lift,
    du_selig_lift_factor,
    eggers_drag,
    extrapolate_360,
    lift_linear_region,
    prandtl_glauert_factor,
)
from rotornoise.polars.kernels import evaluate_splines, periodic_spline

__all__ = ["Polar", "polar_from_tables", "correct_table", "correct_coefficients", "blend_tables", "N_CELLS", "SplineBank"]

log = logging.getLogger(__name__)

_NO_RE = np.zeros(0)
N_CELLS = 720  # cells of the angle grid: 0.5 deg over +-180 deg
_FULL_RANGE_TOL = np.radians(0.5)  # a table reaching +-(180 - this) deg counts as a full +-180 deg table


@dataclass(frozen=True, eq=False)
class SplineBank:
    """Piecewise-cubic curves of (cl, cd, cm) on uniform angle grids, one curve per row.

    Attributes
    ----------
    coefficients : ndarray, shape (m, n_cells, 12)
        Per curve and cell, the cubic coefficients in the local coordinate t in [0, 1): columns
        ``[q * 4 + p]`` hold the coefficient of t^(3 - p) of quantity q (0: cl, 1: cd, 2: cm).
    alpha_start : ndarray, shape (m,)
        Angle of the first grid node of each curve [rad].
    alpha_step : ndarray, shape (m,)
        Grid spacing of each curve [rad].
    """

    coefficients: np.ndarray
    alpha_start: np.ndarray
    alpha_step: np.ndarray

    @property
    def n_cells(self) -> int:
        """Cells per curve."""
        return int(self.coefficients.shape[1])

    @classmethod
    def stack(cls, banks: Sequence["SplineBank"]) -> "SplineBank":
        """Concatenate the curves of several banks (equal cell counts)."""
        return cls(
            coefficients=np.ascontiguousarray(np.concatenate([b.coefficients for b in banks], axis=0)),
            alpha_start=np.concatenate([b.alpha_start for b in banks]),
            alpha_step=np.concatenate([b.alpha_step for b in banks]),
        )

    @classmethod
    def from_samples(cls, alpha_nodes: np.ndarray, values: np.ndarray, periodic: bool) -> "SplineBank":
        """One curve through samples of (cl, cd, cm) at uniform nodes.

        Parameters
        ----------
        alpha_nodes : ndarray, shape (n_cells + 1,)
            Uniform nodes [rad].
        values : ndarray, shape (n_cells + 1, 3 k)
            cl, cd, cm at the nodes [-] (k curves side by side give rows of 12 k coefficients, to be
            reshaped by the caller); with ``periodic`` the last row must equal the first.
        periodic : bool
            Periodic spline (full +-180 deg polar) or not-a-knot spline (a table range only).
        """
        h = float(alpha_nodes[1] - alpha_nodes[0])
        values = np.asarray(values, dtype=float)
        if periodic:
            curves = cls.periodic(alpha_nodes, values.reshape(values.shape[0], -1, 3)).coefficients  # (k, n, 12)
            coefficients = curves.transpose(1, 0, 2).reshape(1, curves.shape[1], 4 * values.shape[1])
            return cls(np.ascontiguousarray(coefficients), np.array([alpha_nodes[0]]), np.array([h]))
        else:
            spline = CubicSpline(alpha_nodes, values, axis=0, bc_type="not-a-knot")
            c = spline.c  # (4, n_cells, 3 k), coefficient of (x - x_i)^(3 - p)
            local = c * (h ** np.arange(3, -1, -1.0))[:, None, None]
        coefficients = np.transpose(local, (1, 2, 0)).reshape(1, local.shape[1], 4 * values.shape[1])
        return cls(np.ascontiguousarray(coefficients), np.array([alpha_nodes[0]]), np.array([h]))

    @classmethod
    def periodic(cls, alpha_nodes: np.ndarray, values: np.ndarray) -> "SplineBank":
        """m periodic curves (one per row of the bank) through samples of (cl, cd, cm) at uniform nodes over a
        full period: the periodic cubic spline of each (scipy's ``CubicSpline(bc_type="periodic")``, at round-off),
        fitted by the compiled :func:`~rotornoise.polars.kernels.periodic_spline`.

        Parameters
        ----------
        alpha_nodes : ndarray, shape (n_cells + 1,)
            Uniform nodes [rad].
        values : ndarray, shape (n_cells + 1, m, 3)
            cl, cd, cm of each curve at the nodes [-]; the last row must equal the first.
        """
        values = np.ascontiguousarray(values, dtype=float)
        n_cells, m = values.shape[0] - 1, values.shape[1]
        coefficients = np.empty((m, n_cells, 12))
        periodic_spline(values, coefficients)
        h = float(alpha_nodes[1] - alpha_nodes[0])
        return cls(coefficients, np.full(m, float(alpha_nodes[0])), np.full(m, h))

    def evaluate(self, curve: np.ndarray, alpha: np.ndarray) -> np.ndarray:
        """(cl, cd, cm) of curves ``curve`` (int array) at angles ``alpha`` [rad] (same shapes): shape (..., 3).

        Vectorised numpy reference of :func:`~rotornoise.polars.kernels.evaluate_splines` (finite angles only).
        Angles are wrapped to [-pi, pi); on a curve that does not cover the full circle they are held at the
        ends of its range.
        """
        wrapped = np.mod(alpha + np.pi, 2.0 * np.pi) - np.pi
        u = (wrapped - self.alpha_start[curve]) / self.alpha_step[curve]
        n = self.n_cells
        np.clip(u, 0.0, float(n), out=u)
        cell = np.minimum(u.astype(np.intp), n - 1)
        t = (u - cell)[..., None]
        row = self.coefficients.reshape(-1, 12)[curve * n + cell]  # (..., 12)
        row = row.reshape(row.shape[:-1] + (3, 4))
        return ((row[..., 0] * t + row[..., 1]) * t + row[..., 2]) * t + row[..., 3]

    def evaluate_points(self, log_nodes: np.ndarray, group: np.ndarray, alpha: np.ndarray, log_re: np.ndarray):
        """(cl, cd, cm), shape (p, 3), of flat points with the compiled kernel, blending curves in log Re.

        Parameters
        ----------
        log_nodes : ndarray, shape (n_groups, n_re)
            ln Re of the curves of each group; curve index = group * n_re + j.
        group : ndarray of int, shape (p,)
            Group of each point.
        alpha : ndarray, shape (p,)
            Angles [rad].
        log_re : ndarray, shape (p,)
            ln Re of each point (may be empty when n_re == 1).
        """
        return evaluate_splines(
            self.coefficients.reshape(-1, 12),
            self.alpha_start,
            self.alpha_step,
            self.n_cells,
            np.ascontiguousarray(log_nodes, dtype=float),
            np.ascontiguousarray(group, dtype=np.intp),
            np.ascontiguousarray(alpha, dtype=float),
            np.ascontiguousarray(log_re, dtype=float),
        )


def _makima(alpha, values):
    return Akima1DInterpolator(alpha, values, axis=0, method="makima")


def correct_table(
    table: PolarTable,
    *,
    mach: float = 0.0,
    corrections: PolarCorrections = PolarCorrections(),
    rotation: SectionRotation | None = None,
    where: str | None = None,
) -> PolarTable:
    """Apply the attached-range corrections to a table: Prandtl-Glauert on lift, then Du-Selig/Eggers.

    Parameters
    ----------
    table : PolarTable
        2-D table at ``table.mach``.
    mach : float
        Mach number the polar is for [-].
    corrections : PolarCorrections
        Switches.
    rotation : SectionRotation, optional
        Needed when ``corrections.rotational`` is on.
    where : str, optional
        Name for messages (default: the table's name).

    Returns
    -------
    PolarTable
        A new table at Mach ``mach`` (inputs untouched).
    """
    where = where or table.name or "polar"
    cl, cd = correct_coefficients(table.alpha, table.cl[None, :], table.cd[None, :], mach=np.array([mach]),
                                  table_mach=np.array([table.mach]), corrections=corrections, rotations=[rotation],
                                  where=[where])
    out_mach = float(mach) if corrections.compressibility else table.mach
    return PolarTable(
        alpha=table.alpha, cl=cl[0], cd=cd[0], cm=table.cm, reynolds=table.reynolds, mach=out_mach, name=table.name
    )


def correct_coefficients(alpha, cl, cd, *, mach, table_mach, corrections: PolarCorrections, rotations, where):
    """The corrections of :func:`correct_table` for k tables with the same angles at once, row by row.

    Parameters
    ----------
    alpha : ndarray, shape (n,)
        Angles of the tables [rad].
    cl, cd : ndarray, shape (k, n)
        Lift and drag coefficients of each table [-].
    mach : ndarray, shape (k,)
        Mach number each table is corrected to [-].
    table_mach : ndarray, shape (k,)
        Mach number of each table's data [-].
    corrections : PolarCorrections
        Switches.
    rotations : sequence of SectionRotation or None, length k
        The section of each table (needed when ``corrections.rotational`` is on).
    where : sequence of str, length k
        Names for messages.

    Returns
    -------
    cl, cd : ndarray, shape (k, n)
        Corrected coefficients (inputs untouched).
    """
    cl = np.asarray(cl, dtype=float)
    cd = np.asarray(cd, dtype=float)
    if corrections.compressibility:
        for i in np.flatnonzero(np.asarray(mach) > MACH_PG_WARN):
            log.warning("%s: Mach %.3g is beyond Prandtl-Glauert's usual validity (M < %.1f)", where[i], mach[i],
                        MACH_PG_WARN)
        cl = cl * prandtl_glauert_factor(mach, table_mach)[:, None]
    if corrections.rotational:
        missing = [name for r, name in zip(rotations, where) if r is None]
        if missing:
            raise InputError(
                "the rotational correction needs the section's r/R, c/r and tip-speed ratio; give a "
                "SectionRotation or switch the correction off",
                source=missing[0],
            )
        cl_alpha, alpha0 = lift_linear_region(alpha, cl, corrections.linear_range, where)
        f_l = du_selig_lift_factor(list(rotations), cl_alpha)
        cl_3d = du_selig_lift(alpha, cl, cl_alpha[:, None], alpha0[:, None], f_l[:, None],
                              corrections.rotational_taper_start)
        cd = eggers_drag(alpha, cd, cl_3d - cl)
        cl = cl_3d
    return cl, cd


def _is_full_range(alpha) -> bool:
    return alpha[0] <= -np.pi + _FULL_RANGE_TOL and alpha[-1] >= np.pi - _FULL_RANGE_TOL


def _table_values(table: PolarTable, nodes: np.ndarray) -> np.ndarray:
    """(cl, cd, cm) of a table at ``nodes`` inside its range: the rows themselves when the nodes are the
    table's angles, else a modified-Akima (makima) interpolation."""
    data = np.column_stack([table.cl, table.cd, table.cm])
    if nodes.size == table.alpha.size and np.allclose(nodes, table.alpha, rtol=0.0, atol=1e-9):
        return data
    return _makima(table.alpha, data)(np.clip(nodes, table.alpha[0], table.alpha[-1]))


def _samples_from_table(table: PolarTable, corrections: PolarCorrections, cd_max: float, n_cells: int, where: str):
    """Grid nodes, (cl, cd, cm) samples and periodicity of a corrected table, extrapolated when Viterna is on."""
    alpha = table.alpha
    if _is_full_range(alpha):
        nodes = np.linspace(-np.pi, np.pi, n_cells + 1)
        samples = _table_values(table, nodes)
        samples[0] = samples[-1] = 0.5 * (samples[0] + samples[-1])
        return nodes, samples, True
    if not corrections.viterna:
        nodes = np.linspace(alpha[0], alpha[-1], n_cells + 1)
        return nodes, _table_values(table, nodes), False
    check_extrapolation_range(alpha, where)
    nodes = np.linspace(-np.pi, np.pi, n_cells + 1)
    inside = (nodes >= alpha[0] - 1e-12) & (nodes <= alpha[-1] + 1e-12)
    samples = np.empty((nodes.size, 3))
    samples[inside] = _table_values(table, nodes[inside])
    cl, cd, cm = extrapolate_360(
        alpha, table.cl, table.cd, table.cm, nodes[~inside], cd_max, corrections.reverse_lift_factor
    )
    samples[~inside] = np.column_stack([cl, cd, cm])
    samples[-1] = samples[0]
    return nodes, samples, True


@dataclass(frozen=True, eq=False)
class Polar:
    """Section coefficients as smooth functions of angle of attack, Reynolds and Mach number.

    Attributes
    ----------
    reynolds : ndarray, shape (n_re,)
        Reynolds numbers of the curves, increasing [-]; NaN for a single table of unknown Reynolds number.
    mach : float
        Mach number the curves were corrected to (Prandtl-Glauert reference) [-].
    bank : SplineBank
        One curve per Reynolds number.
    periodic : bool
        Whether the curves cover the full circle (else angles are held at the table ends).
    compressibility : bool
        Whether a different evaluation Mach number rescales the lift (Prandtl-Glauert on).
    name : str
        Description (section, source).
    """

    reynolds: np.ndarray
    mach: float
    bank: SplineBank
    periodic: bool = True
    compressibility: bool = True
    name: str = ""
    _log_re: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "_log_re", np.log(self.reynolds))

    @property
    def alpha_range(self) -> tuple[float, float]:
        """Angles covered by the curves [rad] (-pi, pi for a full polar)."""
        start = float(np.max(self.bank.alpha_start))
        stop = float(np.min(self.bank.alpha_start + self.bank.alpha_step * self.bank.n_cells))
        return start, stop

    def __call__(self, alpha, reynolds=None, mach=None):
        """cl, cd, cm at ``alpha`` [rad] (any value, wrapped to [-pi, pi)), ``reynolds`` [-], ``mach`` [-].

        Inputs broadcast (numpy rules). ``reynolds`` is needed when the polar has several Reynolds numbers
        (ignored with one) and is clamped to their range. ``mach`` None: the polar's own Mach number; otherwise the lift
        is rescaled by beta(M_polar) / beta(M) when compressibility is on.
        """
        arrays = [np.asarray(alpha, dtype=float)]
        if reynolds is not None:
            arrays.append(np.asarray(reynolds, dtype=float))
        if mach is not None:
            arrays.append(np.asarray(mach, dtype=float))
        arrays = np.broadcast_arrays(*arrays)
        shape = arrays[0].shape
        flat_alpha = np.ascontiguousarray(arrays[0], dtype=float).ravel()
        if self.reynolds.size > 1:
            if reynolds is None:
                raise InputError(
                    f"polar {self.name!r} has {self.reynolds.size} Reynolds numbers: give the Reynolds number"
                )
            log_re = np.log(np.ascontiguousarray(arrays[1], dtype=float).ravel())
        else:
            log_re = _NO_RE
        out = self.bank.evaluate_points(self._log_re[None, :], np.zeros(flat_alpha.size, dtype=np.intp), flat_alpha, log_re)
        out = out.reshape(shape + (3,))
        cl, cd, cm = out[..., 0], out[..., 1], out[..., 2]
        if mach is not None and self.compressibility:
            cl = cl * prandtl_glauert_factor(arrays[-1], self.mach)
        return cl, cd, cm

    def blend(self, other: "Polar", weight: float) -> "Polar":
        """The polar (1 - w) self + w other, as FLOWUnsteady blends the polars of two blade stations.

        Both must have the same Reynolds numbers, grids and Mach number (the blend of the spline coefficients
        equals the spline of the blended samples, the spline being linear in its data).

        Parameters
        ----------
        other : Polar
            Polar of the outboard station.
        weight : float
            Weight w of ``other``, in [0, 1] [-].
        """
        if not 0.0 <= weight <= 1.0:
            raise InputError(f"blending weight must be in [0, 1], got {weight}")
        same = (
            self.reynolds.shape == other.reynolds.shape
            and np.allclose(self.reynolds, other.reynolds, equal_nan=True)
            and np.allclose(self.bank.alpha_start, other.bank.alpha_start)
            and np.allclose(self.bank.alpha_step, other.bank.alpha_step)
            and self.bank.n_cells == other.bank.n_cells
            and np.isclose(self.mach, other.mach)
        )
        if not same:
            raise InputError(f"cannot blend polars {self.name!r} and {other.name!r}: different Reynolds numbers, grids or Mach")
        coefficients = (1.0 - weight) * self.bank.coefficients + weight * other.bank.coefficients
        bank = SplineBank(coefficients, self.bank.alpha_start, self.bank.alpha_step)
        return Polar(self.reynolds, self.mach, bank, self.periodic, self.compressibility, f"blend({self.name}, {other.name}, {weight:.3g})")


def blend_tables(inboard: PolarTable, outboard: PolarTable, weight: float, name: str = "") -> PolarTable:
    """Blend two stations' tables (1 - w) inboard + w outboard on the angles both cover (FLOWUnsteady).

    The angles are the union of both tables' angles inside the common range; each table is interpolated there
    with a modified-Akima (makima) curve.

    Parameters
    ----------
    inboard, outboard : PolarTable
        Tables of the two stations.
    weight : float
        Weight w of the outboard station, in [0, 1] [-].
    name : str
        Name of the result.

    Raises
    ------
    InputError
        Tables without a common range of at least three angles.
    """
    if weight <= 0.0:
        return inboard
    if weight >= 1.0:
        return outboard
    lo = max(inboard.alpha[0], outboard.alpha[0])
    hi = min(inboard.alpha[-1], outboard.alpha[-1])
    alpha = np.union1d(inboard.alpha, outboard.alpha)
    alpha = alpha[(alpha >= lo - 1e-12) & (alpha <= hi + 1e-12)]
    alpha = alpha[np.concatenate([[True], np.diff(alpha) > 1e-9])]
    if alpha.size < 3:
        raise InputError(
            f"polars {inboard.name!r} and {outboard.name!r} share fewer than 3 angles "
            f"({np.degrees(lo):.3g} to {np.degrees(hi):.3g} deg); they cannot be blended"
        )

    def at(table):
        return _table_values(table, alpha)

    mixed = (1.0 - weight) * at(inboard) + weight * at(outboard)
    re = None
    if inboard.reynolds is not None and outboard.reynolds is not None:
        re = float(np.exp((1 - weight) * np.log(inboard.reynolds) + weight * np.log(outboard.reynolds)))
    mach = (1.0 - weight) * inboard.mach + weight * outboard.mach
    return PolarTable(alpha, mixed[:, 0], np.maximum(mixed[:, 1], 0.0), mixed[:, 2], reynolds=re, mach=mach, name=name)


def polar_from_tables(
    tables: Sequence[PolarTable],
    *,
    mach: float = 0.0,
    corrections: PolarCorrections = PolarCorrections(),
    rotation: SectionRotation | None = None,
    blade_aspect_ratio: float | None = None,
    n_cells: int = N_CELLS,
    name: str = "",
) -> Polar:
    """Build a :class:`Polar` from tables at one or more Reynolds numbers.

    Each table goes through :func:`correct_table` (Prandtl-Glauert to ``mach``, Du-Selig/Eggers with
    ``rotation``) and the Viterna-Corrigan extrapolation (:func:`~rotornoise.polars.corrections.extrapolate_360`),
    is sampled on a uniform grid of ``n_cells`` cells over +-180 deg and turned into a periodic cubic spline.

    Parameters
    ----------
    tables : sequence of PolarTable
        One table per Reynolds number (distinct Reynolds numbers; a single table may have ``reynolds=None``).
    mach : float
        Mach number of the polar [-].
    corrections : PolarCorrections
        Which corrections apply.
    rotation : SectionRotation, optional
        Section on a rotating blade (needed by the rotational correction).
    blade_aspect_ratio : float, optional
        Used for CDmax when ``corrections.cd_max`` and ``corrections.aspect_ratio`` are None [-].
    n_cells : int
        Grid cells over the full circle (or over the table when Viterna is off).
    name : str
        Name of the polar.

    Raises
    ------
    InputError
        No tables, repeated or missing Reynolds numbers, a table that cannot be extrapolated (named).
    """
    if not tables:
        raise InputError(f"polar {name!r}: no tables given")
    if n_cells < 8:
        raise InputError(f"n_cells must be >= 8, got {n_cells}")
    if len(tables) > 1 and any(t.reynolds is None for t in tables):
        missing = [t.name for t in tables if t.reynolds is None]
        raise InputError(f"tables {missing} have no Reynolds number; it is needed to combine several tables")
    order = sorted(range(len(tables)), key=lambda i: tables[i].reynolds or 0.0)
    tables = [tables[i] for i in order]
    reynolds = np.array([np.nan if t.reynolds is None else float(t.reynolds) for t in tables])
    if reynolds.size > 1 and np.any(np.diff(reynolds) <= 0):
        raise InputError(f"polar {name!r}: the tables' Reynolds numbers must differ, got {reynolds.tolist()}")
    cd_max = corrections.resolved_cd_max(blade_aspect_ratio) if corrections.viterna else 0.0
    sampled = []
    for table in tables:
        where = table.name or name or "polar"
        corrected = correct_table(table, mach=mach, corrections=corrections, rotation=rotation, where=where)
        sampled.append(_samples_from_table(corrected, corrections, cd_max, n_cells, where))
    periodic = [p for _, _, p in sampled]
    if all(periodic):  # one fit for all Reynolds numbers' curves (same nodes)
        bank = SplineBank.periodic(sampled[0][0], np.stack([v for _, v, _ in sampled], axis=1))
    else:
        bank = SplineBank.stack([SplineBank.from_samples(nodes, v, p) for nodes, v, p in sampled])
    samples = bank.coefficients[:, :, 7]  # cd at each cell's left node
    if np.any(samples < 0):
        raise ModelError(f"polar {name!r}: negative drag after the corrections", inputs={"drag_limit": "raise it", "blade": "check its polar tables"})
    polar_mach = float(mach) if corrections.compressibility else float(tables[0].mach)
    return Polar(reynolds, polar_mach, bank, all(periodic), corrections.compressibility, name)
