"""Six-degree-of-freedom rigid-body dynamics of a vehicle (thesis Sec. 3.3.1, Eqs. 3.1-3.7).

Frames (docs/vehicles.md): the earth frame E is inertial with x_E forward/north, y_E left/west, z_E up, gravity
along -z_E; the body frame B is fixed to the vehicle at its centre of mass with x_B forward (nose), y_B left,
z_B up (the thrust axis of a level multirotor, z_hub of docs/architecture.md for its rotors). The state vector
has 12 entries, in this order:

======  ===========  =========================================================  =======
index   symbol       meaning                                                    unit
======  ===========  =========================================================  =======
0-2     x, y, z      position of the centre of mass in E                        m
3-5     phi, theta,  roll, pitch, yaw: Z-Y-X Euler angles of B relative to E    rad
        psi          (yaw psi about z_E, then pitch theta about the new y, then
                     roll phi about x_B); positive roll lowers the right (-y_B)
                     side, positive pitch lowers the nose, positive yaw turns
                     the nose left (towards +y_E)
6-8     u, v, w      velocity of the centre of mass relative to E, in B axes    m/s
9-11    p, q, r      angular velocity of B relative to E, in B axes             rad/s
======  ===========  =========================================================  =======

Equations: position rate = R v_B, R = Rz(psi) Ry(theta) Rx(phi) the body-to-earth rotation; Euler-angle rates
from the inverse of thesis Eq. 3.1; Newton's law m (dv_B/dt + omega x v_B) = R^T (0, 0, -m g) + F + F_D, which
is thesis Eq. 3.3 written in body axes, with the linear drag F_D = -k_D v_B; Euler's equations
I domega/dt = tau - omega x (I omega) (thesis Eqs. 3.4-3.5, Eq. 3.7 for a diagonal I). Note: thesis Eq. 3.2
prints the Z-X-Z Euler rotation matrix, which does not match the Z-Y-X rate relation of its Eq. 3.1; this module
uses the Z-Y-X matrix consistent with Eq. 3.1 throughout. The applied force F and moment tau (thrust, rotor
reaction torques, wing loads) come from a callback of time and state, so BEMT/VLM can be plugged in; rotor
gyroscopic moments, blade flapping and wind are ignored unless the callback adds them (as in the thesis).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from rotornoise.constants import G0
from rotornoise.errors import InputError, ModelError

__all__ = [
    "STATE_SIZE",
    "POSITION",
    "EULER",
    "VELOCITY",
    "RATES",
    "RigidBody",
    "Trajectory",
    "ForceCallback",
    "initial_state",
    "rotation_matrix",
    "euler_rates",
    "state_derivative",
    "simulate",
    "cross_quadcopter_inertia",
    "cross_quadcopter",
    "cross_quadcopter_rotors",
    "rotor_wrench",
    "hover_thrust",
]

log = logging.getLogger(__name__)

STATE_SIZE = 12
POSITION = slice(0, 3)  # x, y, z in the earth frame [m]
EULER = slice(3, 6)  # roll, pitch, yaw [rad]
VELOCITY = slice(6, 9)  # u, v, w in body axes [m/s]
RATES = slice(9, 12)  # p, q, r in body axes [rad/s]
_GIMBAL_LOCK_COS = 1e-6  # |cos(pitch)| below which the Euler-angle rates are undefined

ForceCallback = Callable[[float, np.ndarray], tuple[np.ndarray, np.ndarray]]
"""``forces(t [s], state (12,)) -> (force (3,) [N], moment (3,) [N m])`` in body axes, moment about the centre
of mass; everything applied except gravity and the linear drag of :class:`RigidBody`."""


@dataclass(frozen=True, eq=False)
class RigidBody:
    """Mass properties of a vehicle and its linear drag.

    Attributes
    ----------
    mass : float
        Total mass m [kg].
    inertia : ndarray, shape (3, 3)
        Inertia matrix I about the centre of mass in body axes [kg m^2]; symmetric positive definite.
    drag_coefficient : ndarray, shape (3,)
        Linear drag k_D per body axis, F_D = -k_D v_B [N s/m] (a scalar gives the thesis' isotropic friction).
    gravity : float
        Gravitational acceleration g [m/s^2].
    """

    mass: float
    inertia: np.ndarray
    drag_coefficient: np.ndarray = 0.0
    gravity: float = G0

    def __post_init__(self):
        if not np.isfinite(self.mass) or self.mass <= 0:
            raise InputError(f"mass must be positive [kg], got {self.mass}")
        inertia = np.asarray(self.inertia, dtype=float)
        if inertia.shape == (3,):
            inertia = np.diag(inertia)
        if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
            raise InputError(f"inertia must be a 3x3 matrix or 3 principal moments [kg m^2], got {self.inertia!r}")
        if not np.allclose(inertia, inertia.T, rtol=1e-12, atol=1e-15 * np.abs(inertia).max()):
            raise InputError("inertia matrix must be symmetric")
        principal = np.linalg.eigvalsh(inertia)
        if principal[0] <= 0:
            raise InputError(f"inertia matrix must be positive definite, principal moments {principal}")
        if principal[2] > (principal[0] + principal[1]) * (1 + 1e-9):
            raise InputError(f"principal moments {principal} violate the triangle inequality of a real body")
        drag = np.broadcast_to(np.asarray(self.drag_coefficient, dtype=float), (3,)).copy()
        if not np.all(np.isfinite(drag)) or np.any(drag < 0):
            raise InputError(f"linear drag coefficients must be >= 0 [N s/m], got {self.drag_coefficient!r}")
        if not np.isfinite(self.gravity) or self.gravity < 0:
            raise InputError(f"gravity must be >= 0 [m/s^2], got {self.gravity}")
        object.__setattr__(self, "inertia", inertia)
        object.__setattr__(self, "drag_coefficient", drag)


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Time history of the 12 states (module docstring for their order and units).

    Attributes
    ----------
    times : ndarray, shape (n,)
        Times t [s], increasing.
    states : ndarray, shape (n, 12)
        State vectors.
    """

    times: np.ndarray
    states: np.ndarray

    @property
    def position(self) -> np.ndarray:
        """Centre-of-mass position in the earth frame, shape (n, 3) [m]."""
        return self.states[:, POSITION]

    @property
    def euler(self) -> np.ndarray:
        """Roll, pitch, yaw, shape (n, 3) [rad]."""
        return self.states[:, EULER]

    @property
    def velocity_body(self) -> np.ndarray:
        """u, v, w in body axes, shape (n, 3) [m/s]."""
        return self.states[:, VELOCITY]

    @property
    def rates(self) -> np.ndarray:
        """p, q, r in body axes, shape (n, 3) [rad/s]."""
        return self.states[:, RATES]

    @property
    def rotation(self) -> np.ndarray:
        """Body-to-earth rotation matrices R, shape (n, 3, 3) [-]."""
        return rotation_matrix(self.euler)

    @property
    def velocity_earth(self) -> np.ndarray:
        """Velocity in the earth frame R v_B, shape (n, 3) [m/s]."""
        return np.einsum("nij,nj->ni", self.rotation, self.velocity_body)


def initial_state(position=(0.0, 0.0, 0.0), euler=(0.0, 0.0, 0.0), velocity_body=(0.0, 0.0, 0.0),
                  rates=(0.0, 0.0, 0.0)) -> np.ndarray:
    """State vector from its parts.

    Parameters
    ----------
    position : array_like, shape (3,)
        x, y, z in the earth frame [m].
    euler : array_like, shape (3,)
        Roll, pitch, yaw [rad].
    velocity_body : array_like, shape (3,)
        u, v, w [m/s].
    rates : array_like, shape (3,)
        p, q, r [rad/s].
    """
    parts = [np.asarray(v, dtype=float) for v in (position, euler, velocity_body, rates)]
    if any(p.shape != (3,) for p in parts):
        raise InputError("position, euler, velocity_body and rates must each have 3 components")
    state = np.concatenate(parts)
    if not np.all(np.isfinite(state)):
        raise InputError("initial state has non-finite values")
    return state


def rotation_matrix(euler) -> np.ndarray:
    """Body-to-earth rotation R = Rz(psi) Ry(theta) Rx(phi) of Z-Y-X Euler angles (consistent with thesis Eq. 3.1).

    Parameters
    ----------
    euler : array_like, shape (..., 3)
        Roll phi, pitch theta, yaw psi [rad].

    Returns
    -------
    ndarray, shape (..., 3, 3)
        R, such that a vector v_B in body axes is R v_B in earth axes.
    """
    e = np.asarray(euler, dtype=float)
    if e.shape[-1:] != (3,):
        raise InputError(f"Euler angles need a last axis of 3, got shape {e.shape}")
    cf, sf = np.cos(e[..., 0]), np.sin(e[..., 0])
    ct, st = np.cos(e[..., 1]), np.sin(e[..., 1])
    cp, sp = np.cos(e[..., 2]), np.sin(e[..., 2])
    rows = [
        [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
        [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
        [-st, ct * sf, ct * cf],
    ]
    return np.stack([np.stack(np.broadcast_arrays(*row), axis=-1) for row in rows], axis=-2)


def euler_rates(euler, rates) -> np.ndarray:
    """Euler-angle rates from body rates, the inverse of thesis Eq. 3.1.

    phi' = p + (q sin phi + r cos phi) tan theta; theta' = q cos phi - r sin phi;
    psi' = (q sin phi + r cos phi) / cos theta.

    Parameters
    ----------
    euler : array_like, shape (..., 3)
        Roll, pitch, yaw [rad].
    rates : array_like, shape (..., 3)
        p, q, r [rad/s].

    Returns
    -------
    ndarray, shape (..., 3)
        Roll, pitch and yaw rates [rad/s].
    """
    e = np.asarray(euler, dtype=float)
    w = np.asarray(rates, dtype=float)
    cf, sf = np.cos(e[..., 0]), np.sin(e[..., 0])
    ct = np.cos(e[..., 1])
    if np.any(np.abs(ct) < _GIMBAL_LOCK_COS):
        raise ModelError("pitch angle at +-90 deg: Z-Y-X Euler-angle rates are undefined (gimbal lock)",
                         inputs={"attitude": "keep the pitch angle away from +-90 deg"})
    p, q, r = w[..., 0], w[..., 1], w[..., 2]
    a = q * sf + r * cf
    return np.stack([p + a * np.tan(e[..., 1]), q * cf - r * sf, a / ct], axis=-1)


def state_derivative(body: RigidBody, state, force, moment) -> np.ndarray:
    """Time derivative of the state (thesis Eqs. 3.1, 3.3, 3.5; module docstring).

    Parameters
    ----------
    body : RigidBody
        Mass, inertia, drag, gravity.
    state : array_like, shape (12,)
        Current state.
    force : array_like, shape (3,)
        Applied force in body axes, excluding gravity and linear drag [N].
    moment : array_like, shape (3,)
        Applied moment about the centre of mass in body axes [N m].

    Returns
    -------
    ndarray, shape (12,)
    """
    return np.array(_derivative(body.mass, body.gravity, _inertia_tuple(body), tuple(body.drag_coefficient),
                                state, force, moment))


def _inertia_tuple(body: RigidBody):
    inertia = body.inertia
    inverse = np.linalg.inv(inertia)
    return tuple(float(v) for v in inertia.ravel()), tuple(float(v) for v in inverse.ravel())


def _derivative(m, g, inertia, drag, state, force, moment):
    """Scalar implementation of the equations of motion (fast for small systems; see state_derivative)."""
    _, _, _, phi, theta, psi, u, v, w, p, q, r = (float(s) for s in state)
    fx, fy, fz = (float(f) for f in force)
    mx, my, mz = (float(t) for t in moment)
    (i00, i01, i02, i10, i11, i12, i20, i21, i22), (j00, j01, j02, j10, j11, j12, j20, j21, j22) = inertia
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    if abs(ct) < _GIMBAL_LOCK_COS:
        raise ModelError("pitch angle reached +-90 deg: Z-Y-X Euler-angle rates are undefined (gimbal lock)",
                         inputs={"attitude": "keep the pitch angle away from +-90 deg"})
    r00, r01, r02 = cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf
    r10, r11, r12 = sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf
    r20, r21, r22 = -st, ct * sf, ct * cf
    dx = r00 * u + r01 * v + r02 * w
    dy = r10 * u + r11 * v + r12 * w
    dz = r20 * u + r21 * v + r22 * w
    a = q * sf + r * cf
    dphi = p + a * st / ct
    dtheta = q * cf - r * sf
    dpsi = a / ct
    mg = m * g
    gx, gy, gz = -mg * r20, -mg * r21, -mg * r22  # R^T (0, 0, -m g)
    du = (fx + gx - drag[0] * u) / m - (q * w - r * v)
    dv = (fy + gy - drag[1] * v) / m - (r * u - p * w)
    dw = (fz + gz - drag[2] * w) / m - (p * v - q * u)
    hx = i00 * p + i01 * q + i02 * r
    hy = i10 * p + i11 * q + i12 * r
    hz = i20 * p + i21 * q + i22 * r
    tx = mx - (q * hz - r * hy)
    ty = my - (r * hx - p * hz)
    tz = mz - (p * hy - q * hx)
    dp = j00 * tx + j01 * ty + j02 * tz
    dq = j10 * tx + j11 * ty + j12 * tz
    dr = j20 * tx + j21 * ty + j22 * tz
    return dx, dy, dz, dphi, dtheta, dpsi, du, dv, dw, dp, dq, dr


def simulate(
    body: RigidBody,
    forces: ForceCallback,
    state0,
    t_end: float,
    dt: float,
    *,
    t_start: float = 0.0,
    method: str = "rk4",
    rtol: float = 1e-9,
    atol: float = 1e-12,
) -> Trajectory:
    """Integrate the equations of motion from ``t_start`` to ``t_end``.

    Parameters
    ----------
    body : RigidBody
        Vehicle.
    forces : callable
        :data:`ForceCallback`, ``forces(t, state) -> (force, moment)`` in body axes [N], [N m].
    state0 : array_like, shape (12,)
        Initial state (:func:`initial_state`).
    t_end : float
        Final time [s].
    dt : float
        Output interval, and the step of the fixed-step method [s]; (t_end - t_start) / dt must be an integer.
    t_start : float
        Initial time [s].
    method : str
        ``"rk4"``: classical fixed-step fourth-order Runge-Kutta (one callback per stage, 4 per step), the
        choice for a time-stepped vehicle simulation. Otherwise a :func:`scipy.integrate.solve_ivp` method name
        (``"RK45"``, ``"DOP853"``, ``"Radau"``, ...), adaptive, sampled at the same output times.
    rtol, atol : float
        Tolerances of the adaptive methods [-], [state units].

    Returns
    -------
    Trajectory
    """
    y0 = np.asarray(state0, dtype=float)
    if y0.shape != (STATE_SIZE,) or not np.all(np.isfinite(y0)):
        raise InputError(f"initial state must be {STATE_SIZE} finite numbers, got shape {y0.shape}")
    if not (np.isfinite(t_start) and np.isfinite(t_end) and t_end > t_start):
        raise InputError(f"need t_end > t_start, got {t_start} .. {t_end} s")
    if not np.isfinite(dt) or dt <= 0:
        raise InputError(f"time step must be positive [s], got {dt}")
    n_float = (t_end - t_start) / dt
    n_steps = int(round(n_float))
    if n_steps < 1 or abs(n_float - n_steps) > 1e-9 * max(1.0, n_float):
        raise InputError(f"(t_end - t_start) / dt = {n_float:.12g} must be a positive integer")
    times = t_start + dt * np.arange(n_steps + 1)
    m, g = body.mass, body.gravity
    inertia = _inertia_tuple(body)
    drag = tuple(float(k) for k in body.drag_coefficient)

    def rhs(t, y):
        force, moment = forces(t, y)
        return _derivative(m, g, inertia, drag, y, force, moment)

    if method.lower() == "rk4":
        states = np.empty((n_steps + 1, STATE_SIZE))
        states[0] = y0
        y = [float(v) for v in y0]
        idx = range(STATE_SIZE)
        for n in range(n_steps):
            t = float(times[n])
            k1 = rhs(t, y)
            k2 = rhs(t + 0.5 * dt, [y[i] + 0.5 * dt * k1[i] for i in idx])
            k3 = rhs(t + 0.5 * dt, [y[i] + 0.5 * dt * k2[i] for i in idx])
            k4 = rhs(t + dt, [y[i] + dt * k3[i] for i in idx])
            y = [y[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in idx]
            states[n + 1] = y
        if not np.all(np.isfinite(states)):
            raise ModelError("the integration produced non-finite states (force callback or time step)",
                             inputs={"time_step": "lower it"})
        return Trajectory(times=times, states=states)

    from scipy.integrate import solve_ivp  # imported when a vehicle flies (29 ms)

    result = solve_ivp(lambda t, y: rhs(t, y), (t_start, float(times[-1])), y0, method=method, t_eval=times,
                       rtol=rtol, atol=atol)
    if not result.success:
        raise ModelError(f"solve_ivp ({method}) failed: {result.message}", inputs={"time_step": "lower it"})
    log.debug("solve_ivp %s: %d right-hand-side evaluations", method, result.nfev)
    return Trajectory(times=result.t, states=result.y.T.copy())


def cross_quadcopter_inertia(arm_length: float, motor_mass: float, rod_mass: float, hub_mass: float = 0.0,
                             hub_radius: float = 0.0) -> np.ndarray:
    """Inertia matrix of a cross quadcopter (thesis Eq. 3.6): two thin uniform rods crossed at the centre, a point
    mass (motor) at each of the four rod ends, and an optional uniform solid sphere as central body.

    I_xx = I_yy = m_rod L^2 / 3 + 2 m_motor L^2 + 2/5 M r^2, I_zz = 2 m_rod L^2 / 3 + 4 m_motor L^2 + 2/5 M r^2
    (rod of length 2L about its centre: m_rod (2L)^2 / 12). The same matrix holds for the "+" and "x" layouts
    (the in-plane inertia is isotropic).

    Parameters
    ----------
    arm_length : float
        Distance L from the centre to each motor [m].
    motor_mass : float
        Mass of one motor (with its rotor) [kg].
    rod_mass : float
        Mass of one rod, spanning two opposite motors [kg].
    hub_mass : float
        Mass M of the central body [kg].
    hub_radius : float
        Radius r of the central body [m].

    Returns
    -------
    ndarray, shape (3, 3)
        Diagonal inertia matrix [kg m^2].
    """
    for name, value in (("arm length", arm_length), ("motor mass", motor_mass), ("rod mass", rod_mass),
                        ("hub mass", hub_mass), ("hub radius", hub_radius)):
        if not np.isfinite(value) or value < 0:
            raise InputError(f"quadcopter {name} must be >= 0, got {value}")
    if arm_length == 0:
        raise InputError("quadcopter arm length must be positive [m]")
    hub = 0.4 * hub_mass * hub_radius**2
    i_xx = rod_mass * arm_length**2 / 3.0 + 2.0 * motor_mass * arm_length**2 + hub
    i_zz = 2.0 * rod_mass * arm_length**2 / 3.0 + 4.0 * motor_mass * arm_length**2 + hub
    return np.diag([i_xx, i_xx, i_zz])


def cross_quadcopter(arm_length: float, motor_mass: float, rod_mass: float, hub_mass: float = 0.0,
                     hub_radius: float = 0.0, drag_coefficient=0.0, gravity: float = G0) -> RigidBody:
    """Rigid body of a cross quadcopter, total mass 2 m_rod + 4 m_motor + M (:func:`cross_quadcopter_inertia`).

    Parameters as :func:`cross_quadcopter_inertia`, plus ``drag_coefficient`` [N s/m] and ``gravity`` [m/s^2].
    """
    inertia = cross_quadcopter_inertia(arm_length, motor_mass, rod_mass, hub_mass, hub_radius)
    return RigidBody(mass=2.0 * rod_mass + 4.0 * motor_mass + hub_mass, inertia=inertia,
                     drag_coefficient=drag_coefficient, gravity=gravity)


def cross_quadcopter_rotors(arm_length: float, configuration: str = "x", height: float = 0.0):
    """Hub positions and rotation senses of a quadcopter's rotors in body axes.

    Rotor k sits at azimuth 2 pi k / 4 from +x_B towards +y_B ("+": front, left, back, right) or at
    pi/4 + 2 pi k / 4 ("x": front-left, back-left, back-right, front-right); adjacent rotors turn in opposite
    senses, rotor 0 counter-clockwise seen from above (``rotation_sign`` +1, docs/architecture.md).

    Parameters
    ----------
    arm_length : float
        Distance from the centre of mass to each hub in the x-y plane [m].
    configuration : {"x", "+"}
        Layout.
    height : float
        Hub height above the centre of mass, along +z_B [m].

    Returns
    -------
    positions : ndarray, shape (4, 3)
        Hub centres [m].
    rotation_signs : ndarray, shape (4,)
        +1 (ccw) or -1 (cw).
    """
    if configuration not in ("x", "+"):
        raise InputError(f"quadcopter configuration must be 'x' or '+', got {configuration!r}")
    if not np.isfinite(arm_length) or arm_length <= 0:
        raise InputError(f"arm length must be positive [m], got {arm_length}")
    azimuth = 0.5 * np.pi * np.arange(4) + (0.25 * np.pi if configuration == "x" else 0.0)
    positions = np.column_stack([arm_length * np.cos(azimuth), arm_length * np.sin(azimuth), np.full(4, height)])
    return positions, np.array([1, -1, 1, -1])


def rotor_wrench(positions, axes, rotation_signs, thrusts, torques):
    """Force and moment of a set of rotors on the body.

    Rotor i pushes along its thrust axis a_i (z_hub) with thrust T_i and, through its motor, applies the reaction
    of its aerodynamic torque Q_i (positive when the rotor absorbs power, as BEMT's torque), -s_i Q_i a_i, to the
    body (s_i = +1 for counter-clockwise rotation about a_i). F = sum T_i a_i, M = sum r_i x T_i a_i - s_i Q_i a_i.

    Parameters
    ----------
    positions : array_like, shape (n, 3)
        Hub centres relative to the centre of mass, body axes [m].
    axes : array_like, shape (n, 3) or (3,)
        Thrust directions (normalised here), body axes [-].
    rotation_signs : array_like, shape (n,)
        +1 (ccw) or -1 (cw).
    thrusts : array_like, shape (n,)
        Thrusts [N].
    torques : array_like, shape (n,)
        Aerodynamic torques [N m].

    Returns
    -------
    force, moment : ndarray, shape (3,)
        Body axes [N], [N m] about the centre of mass.
    """
    r = np.atleast_2d(np.asarray(positions, dtype=float))
    a = np.asarray(axes, dtype=float)
    a = a / np.sqrt(np.sum(a * a, axis=-1, keepdims=True))
    f = np.asarray(thrusts, dtype=float)[..., None] * a  # (n, 3) thrust vectors
    f = f + np.zeros_like(r)
    q = (np.asarray(rotation_signs, dtype=float) * np.asarray(torques, dtype=float))[..., None] * a
    force = f.sum(axis=0)
    rx, ry, rz = r[:, 0], r[:, 1], r[:, 2]
    fx, fy, fz = f[:, 0], f[:, 1], f[:, 2]
    arm_moment = np.array([(ry * fz - rz * fy).sum(), (rz * fx - rx * fz).sum(), (rx * fy - ry * fx).sum()])
    moment = arm_moment - (q + np.zeros_like(r)).sum(axis=0)
    return force, moment


def hover_thrust(body: RigidBody, n_rotors: int = 1) -> float:
    """Thrust per rotor that balances the weight in level hover, m g / n_rotors [N]."""
    if int(n_rotors) != n_rotors or n_rotors < 1:
        raise InputError(f"number of rotors must be a positive integer, got {n_rotors!r}")
    return body.mass * body.gravity / n_rotors
