"""What the BEMT solvers share: the options (`BEMTOptions`), the blade elements (`BladeElements`), the section
coefficients at an element's Reynolds and Mach numbers, angle wrapping and the message for elements without a
solution. The axial solver (:mod:`rotornoise.aero.bemt`) and the edgewise one (:mod:`rotornoise.aero.edgewise`)
both build on this module, so neither imports the other's internals.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from rotornoise.aero.corrections import LossParameters, loss_parameters, skew_factor
from rotornoise.atmosphere import Atmosphere
from rotornoise.errors import InputError, ModelError
from rotornoise.geometry.blade import BladeStations, Rotor, discretize

__all__ = ["BEMTOptions", "BladeElements", "blade_elements", "wrap_angle", "section_coefficients",
           "describe_elements", "raise_or_warn"]

log = logging.getLogger("rotornoise.aero.bemt")


@dataclass(frozen=True)
class BEMTOptions:
    """Model options of the BEMT solver.

    Attributes
    ----------
    tip_loss, hub_loss : bool
        Apply the tip and the hub loss factor.
    loss_model : str or LossParameters
        ``"prandtl"`` (Prandtl's factor, as CCBlade), ``"modified-prandtl"`` (FLOWVLM's
        ``hubtiploss_correction_modprandtl``) or explicit `LossParameters`.
    high_induction : str
        ``"buhl"``: Buhl's empirical relation where momentum theory fails (a < -0.4, turbulent
        windmill state); ``"none"``: momentum theory everywhere.
    swirl : bool
        Include the tangential (swirl) induction a'.
    skew_model : str
        Skewed-wake first-harmonic inflow for edgewise inflow: ``"pitt-peters"``, ``"coleman"``
        or ``"none"``.
    n_azimuth : int
        Number of azimuths of blade 0 solved for edgewise inflow.
    bracket_points : int
        Trial points per phi region when searching a bracket (CCBlade uses 10).
    tolerate_unconverged : bool
        If True, elements without a solution get zero loads and ``converged = False`` (logged as a
        warning) instead of raising ModelError.
    phi_tolerance : float
        Absolute tolerance on the inflow angle [rad].
    """

    tip_loss: bool = True
    hub_loss: bool = True
    loss_model: str | LossParameters = "prandtl"
    high_induction: str = "buhl"
    swirl: bool = True
    skew_model: str = "pitt-peters"
    n_azimuth: int = 72
    bracket_points: int = 20
    tolerate_unconverged: bool = False
    phi_tolerance: float = 1e-11

    def __post_init__(self):
        loss_parameters(self.loss_model)
        skew_factor(np.zeros(1), self.skew_model)
        if self.high_induction not in ("buhl", "none"):
            raise InputError(f"unknown high-induction model {self.high_induction!r}; expected 'buhl' or 'none'")
        if int(self.bracket_points) != self.bracket_points or self.bracket_points < 3:
            raise InputError(f"bracket_points must be an integer >= 3, got {self.bracket_points}")
        if int(self.n_azimuth) != self.n_azimuth or self.n_azimuth < 4:
            raise InputError(f"n_azimuth must be an integer >= 4, got {self.n_azimuth}")
        if not self.phi_tolerance > 0:
            raise InputError(f"phi_tolerance must be positive, got {self.phi_tolerance}")


@dataclass(frozen=True, eq=False)
class BladeElements:
    """What the solver needs of a blade: element geometry with the collective applied.

    Attributes
    ----------
    r, dr, chord : ndarray, shape (n,)
        Radius, width and chord of the elements [m].
    theta : ndarray, shape (n,)
        Pitch of the chord line from the rotor plane, twist + collective [rad].
    n_blades : int
        Number of blades B.
    rotation_sign : int
        +1 (ccw) or -1 (cw).
    r_hub, r_tip : float
        Hub and tip radius [m].
    """

    r: np.ndarray
    dr: np.ndarray
    chord: np.ndarray
    theta: np.ndarray
    n_blades: int
    rotation_sign: int
    r_hub: float
    r_tip: float

    @property
    def sigma_p(self) -> np.ndarray:
        """Local solidity sigma' = B c / (2 pi r) [-]."""
        return self.n_blades * self.chord / (2.0 * np.pi * self.r)


def blade_elements(rotor_or_stations, collective: float = 0.0, *, stations=None, n_blades=None,
                   rotation=None) -> BladeElements:
    """Collect the element geometry of a `Rotor` or `BladeStations` for the solver.

    Parameters
    ----------
    rotor_or_stations : Rotor or BladeStations
        A rotor (discretised with ``discretize(rotor)`` unless ``stations`` is given), or stations
        (then ``n_blades`` is required).
    collective : float
        Collective pitch added to the twist [rad].
    stations : BladeStations, optional
        Stations of the rotor's blade to use.
    n_blades : int, optional
        Number of blades when ``rotor_or_stations`` is a `BladeStations`.
    rotation : str, optional
        ``"ccw"`` (default) or ``"cw"`` when ``rotor_or_stations`` is a `BladeStations`.
    """
    if isinstance(rotor_or_stations, Rotor):
        rotor = rotor_or_stations
        st = stations if stations is not None else discretize(rotor)
        B, sign = rotor.n_blades, rotor.rotation_sign
    elif isinstance(rotor_or_stations, BladeStations) or hasattr(rotor_or_stations, "chord"):
        st = rotor_or_stations
        if n_blades is None:
            raise InputError("solving BladeStations needs n_blades (or pass the Rotor)")
        if int(n_blades) != n_blades or n_blades < 1:
            raise InputError(f"n_blades must be a positive integer, got {n_blades}")
        if rotation not in (None, "ccw", "cw"):
            raise InputError(f"rotation must be 'ccw' or 'cw', got {rotation!r}")
        B, sign = int(n_blades), -1 if rotation == "cw" else 1
    else:
        raise InputError(f"expected a Rotor or BladeStations, got {type(rotor_or_stations).__name__}")
    r = np.asarray(st.r, dtype=float)
    if np.any(r <= st.r_hub - 1e-12) or np.any(r >= st.r_tip):
        raise InputError(f"element radii must lie inside (Rhub, Rtip) = ({st.r_hub}, {st.r_tip}) m")
    return BladeElements(
        r=r,
        dr=np.asarray(st.dr, dtype=float),
        chord=np.asarray(st.chord, dtype=float),
        theta=np.asarray(st.twist, dtype=float) + collective,
        n_blades=B,
        rotation_sign=sign,
        r_hub=float(st.r_hub),
        r_tip=float(st.r_tip),
    )


def wrap_angle(angle):
    """Angle wrapped to [-pi, pi) [rad]."""
    return np.mod(angle + np.pi, 2.0 * np.pi) - np.pi


def section_coefficients(polars, alpha, W0, chord, atmosphere: Atmosphere):
    """Polar coefficients at angle ``alpha`` [rad] and the Reynolds and Mach numbers of speed ``W0``
    [m/s] on chord ``chord`` [m] (CCBlade evaluates both without induction, Ning 2014 Sec. 2).

    Returns (cl, cd, Re, Mach), each of the broadcast shape; axis 0 is the element index.
    """
    shape = np.broadcast_shapes(np.shape(alpha), np.shape(W0), np.shape(chord))

    def full(x):  # broadcast only what is not of the full shape already (the solver's per-element calls)
        x = np.asarray(x, dtype=float)
        return x if x.shape == shape else np.broadcast_to(x, shape)

    alpha = full(wrap_angle(alpha))
    Re = full(atmosphere.density * W0 * chord / atmosphere.dynamic_viscosity)
    Mach = full(W0 / atmosphere.speed_of_sound)
    cl, cd, _ = polars.coefficients(alpha, Re, Mach)
    return full(cl), full(cd), Re, Mach


def describe_elements(blade: BladeElements, mask) -> str:
    """The radii of the elements selected by ``mask``, for messages."""
    r = blade.r[mask]
    listed = ", ".join(f"{x:.5g} m (r/R = {x / blade.r_tip:.4f})" for x in r[:8])
    return listed + (f" and {r.size - 8} more" if r.size > 8 else "")


def raise_or_warn(blade, failed, reason: str, options: BEMTOptions):
    """Raise a ModelError naming the elements without a solution, or warn when ``options.tolerate_unconverged``."""
    message = f"BEMT found no solution for {int(np.sum(failed))} element(s) at r = {describe_elements(blade, failed)}: {reason}"
    if not options.tolerate_unconverged:
        raise ModelError(message, inputs={"rotor_speed": "change it", "collective": "change it",
                                          "flight_speed": "change it"})
    log.warning("%s; their loads are set to zero", message)
