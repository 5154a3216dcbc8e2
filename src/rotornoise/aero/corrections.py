"""Corrections of blade element momentum theory: hub and tip loss factors (Prandtl and FLOWVLM's
modified Prandtl), Buhl's high-induction (turbulent-wake) relation, and the skewed-wake first-harmonic
inflow factor (Coleman, Pitt-Peters).

All functions are pure and broadcast over their array arguments.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rotornoise.errors import InputError

__all__ = [
    "LossParameters",
    "PRANDTL",
    "MODIFIED_PRANDTL",
    "loss_parameters",
    "loss_factor",
    "buhl_axial_induction",
    "skew_factor",
    "F_FLOOR",
]

F_FLOOR = 1e-12  # smallest loss factor used (F = 0 exactly at the tip would divide by zero)


@dataclass(frozen=True)
class LossParameters:
    """Exponents of the generalised Prandtl loss function (FLOWVLM/FLOWUnsteady ``hubtiploss_correction``).

    ``F_tip = 2/pi acos(exp(-f_tip))``, ``f_tip = B/2 [(R_tip/r)^t1 - 1]^t2 / |sin phi|^t3`` and
    ``F_hub = 2/pi acos(exp(-f_hub))``, ``f_hub = B/2 [(r/R_hub)^h1 - 1]^h2 / |sin phi|^h3``
    (FLOWUnsteady documentation, "Hub/Tip Loss Correction"); ``|phi|`` is clipped below at the
    minimum angle before use. ``t = h = (1, 1, 1)`` and no clipping is Prandtl's factor as in CCBlade
    (Ning 2014, Sec. 2; docs/aerodynamics.md Eq. (B6)).

    Attributes
    ----------
    tip, hub : tuple of 3 floats
        Exponents (t1, t2, t3) and (h1, h2, h3) [-].
    tip_min_angle, hub_min_angle : float
        Smallest |phi| used in the tip and hub factors [rad].
    """

    tip: tuple[float, float, float] = (1.0, 1.0, 1.0)
    hub: tuple[float, float, float] = (1.0, 1.0, 1.0)
    tip_min_angle: float = 0.0
    hub_min_angle: float = 0.0


PRANDTL = LossParameters()
# FLOWVLM ``hubtiploss_correction_modprandtl``: ((2, 1, 0.25, 0.05 deg), (0.6, 5, 0.5, 10 deg))
MODIFIED_PRANDTL = LossParameters(
    tip=(2.0, 1.0, 0.25), hub=(0.6, 5.0, 0.5), tip_min_angle=np.radians(0.05), hub_min_angle=np.radians(10.0)
)


def loss_parameters(model) -> LossParameters:
    """The `LossParameters` of ``model``: ``"prandtl"``, ``"modified-prandtl"`` or a `LossParameters`."""
    if isinstance(model, LossParameters):
        return model
    table = {"prandtl": PRANDTL, "modified-prandtl": MODIFIED_PRANDTL}
    if model not in table:
        raise InputError(f"unknown loss model {model!r}; expected 'prandtl', 'modified-prandtl' or LossParameters")
    return table[model]


def _prandtl(f):
    return 2.0 / np.pi * np.arccos(np.exp(-f))


def loss_factor(r, phi, n_blades: int, r_hub: float, r_tip: float, params: LossParameters = PRANDTL,
                tip: bool = True, hub: bool = True) -> np.ndarray:
    """Combined hub and tip loss factor ``F = F_tip F_hub`` [-], floored at `F_FLOOR`.

    Parameters
    ----------
    r : ndarray
        Element radius [m].
    phi : ndarray
        Inflow angle [rad].
    n_blades : int
        Number of blades B.
    r_hub, r_tip : float
        Hub and tip radius [m]; with ``r_hub <= 0`` the hub factor is 1.
    params : LossParameters
        Loss-function exponents.
    tip, hub : bool
        Whether to apply the tip and the hub factor.
    """
    sphi = np.abs(np.sin(phi))
    F = np.ones(np.broadcast(r, phi).shape)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        if tip:
            t1, t2, t3 = params.tip
            s = np.maximum(sphi, np.sin(params.tip_min_angle))
            base = np.maximum((r_tip / r) ** t1 - 1.0, 0.0)
            F = F * _prandtl(0.5 * n_blades * base**t2 / s**t3)
        if hub and r_hub > 0:
            h1, h2, h3 = params.hub
            s = np.maximum(sphi, np.sin(params.hub_min_angle))
            base = np.maximum((r / r_hub) ** h1 - 1.0, 0.0)
            F = F * _prandtl(0.5 * n_blades * base**h2 / s**h3)
    return np.maximum(np.where(np.isnan(F), 1.0, F), F_FLOOR)  # F is in [0, 1] or NaN (0/0 at the ends): NaN -> 1


def buhl_axial_induction(k, F):
    """Axial induction ``a`` in the empirical (turbulent-wake) region from Buhl's relation.

    Buhl, "A new empirical relationship between thrust coefficient and induction factor for the
    turbulent windmill state", NREL/TP-500-36834 (2005), with the loss factor F
(docs/aerodynamics.md Eq. (B8)):
    ``C_T = 8/9 + (4F - 40/9) a_t + (50/9 - 4F) a_t^2`` for ``a_t > 0.4``, with the turbine
    induction ``a_t = -a`` (flow decelerated). Equating it to the blade-element thrust coefficient
    ``C_T = -4 k F (1 - a_t)^2`` (propeller convention, ``k = sigma' c_n / (4 F sin^2 phi) < -2/3``)
    gives a quadratic in ``a_t``; the root continuous with momentum theory at ``a_t = 0.4``
    (``k = -2/3``) is taken, in the form that stays regular when its leading coefficient vanishes.

    Parameters
    ----------
    k : ndarray
        Blade-element thrust parameter (sign-adjusted, < -2/3) [-].
    F : ndarray
        Loss factor [-].

    Returns
    -------
    ndarray
        Axial induction factor a = u / Vx (< -0.4) [-].
    """
    A = 50.0 / 9.0 - 4.0 * F + 4.0 * k * F
    B = 4.0 * F - 40.0 / 9.0 - 8.0 * k * F
    C = 8.0 / 9.0 + 4.0 * k * F
    disc = np.maximum(B * B - 4.0 * A * C, 0.0)
    a_t = -2.0 * C / (B + np.sqrt(disc))
    return -a_t


def skew_factor(chi, model: str = "pitt-peters"):
    """First-harmonic skewed-wake inflow factor ``K`` in ``u = u_0 (1 + K (r/R) cos psi)``.

    ``"coleman"``: ``K = tan(chi/2)`` (Coleman, Feingold & Stempin, NACA WR L-29, 1945);
    ``"pitt-peters"``: ``K = 15 pi / 32 tan(chi/2)`` (Pitt & Peters, Vertica 5, 1981; as used in
    AeroDyn's skewed-wake correction, Moriarty & Hansen, NREL/TP-500-36881, 2005, Sec. "Skewed Wake
    Correction"); docs/aerodynamics.md Eq. (C3);
    ``"none"``: ``K = 0``. ``psi = 0`` is the downstream edge of the disk.

    Parameters
    ----------
    chi : ndarray
        Wake skew angle from the rotor axis, in [0, pi/2] [rad].
    model : str
        ``"pitt-peters"``, ``"coleman"`` or ``"none"``.
    """
    if model == "pitt-peters":
        return 15.0 * np.pi / 32.0 * np.tan(0.5 * chi)
    if model == "coleman":
        return np.tan(0.5 * chi)
    if model == "none":
        return np.zeros_like(chi)
    raise InputError(f"unknown skewed-wake model {model!r}; expected 'pitt-peters', 'coleman' or 'none'")
