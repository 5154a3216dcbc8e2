"""Source noise spheres (issue 27, docs/maps.md): the noise of each flight condition of a manoeuvre on a sphere
around the vehicle, in the frame that moves with it, computed once with the full chain and carried to any number of
ground observers by :mod:`rotornoise.vehicle.sphere_propagation`.

**States** (:func:`plan_states`). One state per steady span of the flight
(:func:`rotornoise.vehicle.steady_windows.steady_spans`: constant velocity, attitude, rates, rotor speeds, tilts and
load harmonics), taken at the span's middle ``tau_s``; outside the spans, quasi-steady states at manoeuvre steps
(:func:`rotornoise.vehicle.steady_windows.frozen_flight`: the step's condition held over a short steady flight),
chosen so that a state midway between two consecutive ones lies within ``state_tolerance_db`` of the levels
interpolated between them (the propagation interpolates them in dB, linear in time).

**Directions.** In the body frame, polar angle ``theta`` from the body z axis (0 up, pi down) and azimuth ``phi``
from the body x axis towards y, ``n_B = (sin theta cos phi, sin theta sin phi, cos theta)``, on a grid of polar
rows every ``step`` (default 10 deg) and azimuths every ``azimuth_step`` (default 5 deg; ``tests/test_spheres.py``
measures the interpolation error of each, docs/maps.md) with polar rows added where a midpoint check misses by more
than ``refine_tolerance_db`` (:func:`compute_spheres`); a pole row is one direction, computed once.

**Tonal** (the manoeuvre's F1A stage, :func:`rotornoise.acoustics.noise.noise`, with the manoeuvre's sources,
:func:`rotornoise.chain.manoeuvre.source_providers`): an observer that moves with the vehicle at its velocity ``V``,
placed at ``x_cm(t) + R (n - M)`` (``M = V / c``), hears at ``t = tau_s + R / c + s`` the sound the centre of mass
emitted at ``tau_s + s`` from the distance ``R`` in the direction ``n`` (earth frame). In steady flight its record
is periodic with one revolution ``T`` (all rotors at one speed), and one revolution of ``N`` samples gives the
complex amplitudes ``X_m`` of the rotation-frequency harmonics ``m f_r`` (``p = sum_m 2 Re(X_m e^{2 pi i m f_r
(tau - tau_s)})``, emission time ``tau``). The pressure at a point does not depend on the observer's motion, so the
sphere holds the source's convective amplification through the medium at rest; a ground observer only hears it at
the Doppler-shifted frequency (:mod:`rotornoise.vehicle.sphere_propagation`).

**Broadband** (the manoeuvre's BPM stage, :func:`rotornoise.chain.manoeuvre.rotor_state_broadband`): each rotor's
revolution-averaged spectrum at the sphere point in its hub frame, summed over the rotors, per mechanism, on the
case's bands widened by one band at each end (for the Doppler shift), without Doppler shift.

States and blocks of polar rows are Dask tasks (:func:`compute_spheres`, :mod:`rotornoise.chain.cluster`); the
result is written as CF netCDF ``spheres.nc`` (:func:`spheres_dataset`).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from rotornoise.acoustics.noise import noise
from rotornoise.acoustics.observers import Observers
from rotornoise.acoustics.settings import AcousticSettings
from rotornoise.atmosphere import Atmosphere
from rotornoise.chain.manoeuvre import rotor_state_broadband, source_providers
from rotornoise.errors import InputError
from rotornoise.logs import OnceFilter
from rotornoise.motion.kinematics import SplineHistory
from rotornoise.motion.rigid_body import rotation_matrix
from rotornoise.signal.bands import fractional_octave_bands
from rotornoise.vehicle.path import FlightPath, max_mach, source_margin, source_step
from rotornoise.vehicle.sphere_propagation import SourceSpheres, sphere_directions
from rotornoise.vehicle.steady_windows import frozen_flight, steady_spans

log = logging.getLogger(__name__)

__all__ = ["SphereSettings", "SphereState", "one_speed", "flight_condition", "plan_states", "rotor_angle", "state_block", "sphere_block",
           "compute_spheres", "spheres_dataset", "SPHERES_FILE"]

SPHERES_FILE = "spheres.nc"
P_REF = 20e-6  # reference pressure [Pa]


@dataclass(frozen=True)
class SphereSettings:
    """How the source spheres are computed.

    Attributes
    ----------
    radius : float
        Sphere radius [m], in the acoustic far field of the vehicle (default 10 m: ``tests/test_spheres.py``
        measures 1/r spreading from there on, within 0.2 dB per doubling for the tones, for a DJI 9443 rotor).
    step : float
        Polar step of the base grid [rad] (default 10 deg, refined where levels change fast:
        ``refine_tolerance_db``; ``tests/test_spheres.py`` measures the interpolation error of each grid).
    azimuth_step : float
        Azimuth step [rad] (default 5 deg: near the rotor plane the BPM revolution average of 16 blade positions
        varies by up to 6 dB around the vehicle with a 45 deg period, and the tones' lobes need it too).
    rows_per_task : int
        Polar rows per Dask task.
    state_tolerance_db : float
        Largest difference between the source levels of a state midway between two consecutive states and the
        levels interpolated between them (BPF level and broadband OASPL in every probe direction,
        :func:`plan_states`) [dB].
    max_states : int
        Cap on the number of states (steady and quasi-steady).
    refine_tolerance_db : float
        Largest error of the polar interpolation at the midpoint of two rows (:func:`compute_spheres`) [dB]; 0
        turns the refinement off.
    min_step : float
        Smallest polar spacing of the refinement [rad] (default 1.25 deg, the rows the BPM cusp at the rotor
        plane needs).
    mirror : bool
        Let a map whose flight and spheres are mirror symmetric about a vertical plane compute one side of it
        (:func:`rotornoise.chain.sphere_maps.mirror_plane`; the same levels to round-off).

    The ground is the propagation's, not the sphere's: ``[acoustics] ground``
    (:attr:`rotornoise.acoustics.settings.AcousticSettings.ground_flow_resistivity`).
    """

    radius: float = 10.0
    step: float = math.radians(10.0)
    azimuth_step: float = math.radians(5.0)
    rows_per_task: int = 4
    state_tolerance_db: float = 0.5
    max_states: int = 48
    refine_tolerance_db: float = 0.5
    min_step: float | None = None
    mirror: bool = True

    def __post_init__(self):
        if not self.radius > 0:
            raise InputError(f"the sphere radius must be > 0 m, got {self.radius}", source="sphere radius")
        for name, step, least in (("step", self.step, 2), ("azimuth_step", self.azimuth_step, 4)):
            n = math.pi / step
            if not (step > 0 and abs(n - round(n)) < 1e-9 and round(n) >= least):
                raise InputError(f"the sphere {name} must divide 180 deg, got {math.degrees(step):.6g} deg",
                                 source=f"sphere {name}")
        if not (self.state_tolerance_db > 0 and self.max_states >= 1):
            raise InputError(f"the state tolerance must be > 0 dB and max_states >= 1, got {self.state_tolerance_db} "
                             f"dB and {self.max_states}", source="sphere states")
        if not self.refine_tolerance_db >= 0 or (self.min_step is not None and not 0 < self.min_step <= self.step):
            raise InputError("the refinement tolerance must be >= 0 dB and min_step in (0, step]",
                             source="sphere refinement")


@dataclass(frozen=True)
class SphereState:
    """A flight condition of the spheres.

    Attributes
    ----------
    time : float
        Emission time ``tau_s`` of the state, the phase reference of its harmonics [s].
    span : tuple of float
        The steady span it stands for [s]; ``(time, time)`` for a quasi-steady state.
    step : int or None
        The manoeuvre step of a quasi-steady state (:func:`rotornoise.vehicle.steady_windows.frozen_flight`); None
        for a steady span (its middle).
    """

    time: float
    span: tuple
    step: int | None = None


PROBE_STEP = math.radians(30.0)  # directions of the state probes (7 x 12)
PROBE_FLOOR_DB = 20.0  # probe levels are compared down to this far below their maximum
MAX_STATE_CHANGE_DB = 3.0  # largest level change between consecutive states (bounds the nearest state's error)
REFINE_RANGE_DB = 30.0  # the refinement checks directions down to this far below a state's maximum
REFINE_CHECK_AZIMUTH = math.radians(30.0)  # azimuth spacing of the refinement's midpoint checks
MIN_STEP = math.radians(1.25)  # default smallest polar spacing of the refinement


def _grid(step: float, azimuth_step: float | None = None):
    n_p = int(round(math.pi / step))
    polar = np.linspace(0.0, math.pi, n_p + 1)
    n_a = 2 * int(round(math.pi / (step if azimuth_step is None else azimuth_step)))
    azimuth = np.arange(n_a) * (2.0 * math.pi / n_a)
    return polar, azimuth


def one_speed(flight) -> bool:
    """Whether all rotors turn at one speed (to 1e-9 of the fastest) at every step of the flight, as the spheres'
    tones need (one period of the vehicle's sound)."""
    omega = np.asarray(flight.omega, dtype=float)
    return not np.any(np.ptp(omega, axis=1) > 1e-9 * np.max(omega))


def _one_speed(flight):
    if not one_speed(flight):
        raise InputError("source spheres need all rotors at one speed at every step of the flight (one period of the "
                         "vehicle's tones); run the map with --direct", source="[vehicle.rotors] rpm")


def _state(flight, span, c0):
    path = FlightPath.of(flight)
    tau = 0.5 * (span[0] + span[1])
    times = flight.trajectory.times
    k = int(np.argmin(np.abs(times - tau)))
    euler = flight.trajectory.euler[k]
    omega = np.asarray(flight.omega[k], dtype=float)
    if np.ptp(omega) > 1e-9 * np.max(omega):
        raise InputError("source spheres need all rotors at one speed in a flight condition (one period of the "
                         "vehicle's tones); run the map with --direct", source="[vehicle.rotors] rpm")
    return tau, path.velocity(np.array([tau]))[0], rotation_matrix(euler), float(omega[0])


def rotor_angle(flight):
    """``int Omega dt`` of the flight's rotors [rad] against time [s] (a scipy ``PPoly``; all rotors at one speed)."""
    return SplineHistory.from_rate(flight.trajectory.times, np.asarray(flight.omega, dtype=float)[:, 0]).spline


_CACHE_SIZE = 4  # flights (and their source providers) kept per process: a worker's consecutive tasks of a state
_cache: list = []  # (tag, flight, parameters, value), most recent last


def _cached(tag: str, flight, parameters: tuple, make):
    """``make()`` once per ``(tag, flight, parameters)`` in this process (the last :data:`_CACHE_SIZE` kept): the
    frozen flight of a state and the source providers of a flight, which every task of the state (a block of polar
    rows) would build again (splines of the loads and the motion: 10 % of a sphere's time). The flight is compared
    by identity and held by the entry, so an entry is never mistaken for another flight's."""
    for entry in _cache:
        if entry[0] == tag and entry[1] is flight and entry[2] == parameters:
            return entry[3]
    value = make()
    _cache.append((tag, flight, parameters, value))
    del _cache[:-_CACHE_SIZE]
    return value


def _frozen(flight, state: SphereState, atmosphere: Atmosphere, settings: AcousticSettings):
    """The quasi-steady flight of ``state`` long enough for one revolution and the emission margins, and the rotor
    angle ``delta`` [rad] by which the real rotors lead the frozen ones at ``tau_s`` (cached per flight and step,
    :func:`_cached`)."""
    return _cached("frozen", flight, (state.step, float(atmosphere.speed_of_sound), settings.steps_per_revolution),
                   lambda: _make_frozen(flight, state, atmosphere, settings))


def _make_frozen(flight, state: SphereState, atmosphere: Atmosphere, settings: AcousticSettings):
    c0 = float(atmosphere.speed_of_sound)
    times = flight.trajectory.times
    k = state.step
    omega = float(np.asarray(flight.omega, dtype=float)[k, 0])
    if not omega > 0:
        raise InputError(f"a source sphere needs turning rotors; the rotors stand still at {times[k]:.4g} s: run the "
                         "map with --direct", source="[vehicle.rotors] rpm")
    revolution = 2.0 * math.pi / omega
    dtau = revolution / settings.steps_per_revolution
    margin = 2.0 * flight.vehicle.size / (c0 * (1.0 - min(max_mach(flight, c0), 0.95))) + 8.0 * dtau
    dt = float(times[1] - times[0])
    frozen = frozen_flight(flight, k, int(math.ceil((revolution + margin + dtau) / dt)) + 2)
    delta = float(rotor_angle(flight)(times[k]) - rotor_angle(frozen)(times[k]))
    return frozen, delta


def state_block(flight, state: SphereState, polar_rows, azimuth, atmosphere: Atmosphere, settings: AcousticSettings,
                radius: float) -> dict:
    """One task: the sphere of ``state`` (:func:`sphere_block`): of its steady span, or of the quasi-steady flight
    of its step (:func:`rotornoise.vehicle.steady_windows.frozen_flight`) with the harmonics turned by the real
    rotors' lead ``delta`` (``X_m e^{i m delta}``: the frozen flight's sound depends on time only through the rotor
    angle, so its harmonics then refer to the real rotors' angle at ``tau_s``)."""
    if state.step is None:
        return sphere_block(flight, state.span, polar_rows, azimuth, atmosphere, settings, radius)
    frozen, delta = _frozen(flight, state, atmosphere, settings)
    t = frozen.trajectory.times
    out = sphere_block(frozen, (float(t[0]), float(t[-1])), polar_rows, azimuth, atmosphere, settings, radius)
    if "tonal" in out:
        m = np.arange(1, out["tonal"].shape[-1] + 1)
        out["tonal"] = out["tonal"] * np.exp(1j * m * delta)
    return out


def sphere_block(flight, span, polar_rows, azimuth, atmosphere: Atmosphere, settings: AcousticSettings,
                 radius: float, steady_reuse: bool = True) -> dict:
    """One task: the sphere of the state of ``span`` on the polar angles ``polar_rows`` x ``azimuth`` [rad] at
    ``radius`` [m] (module docstring). Returns a dict with ``tonal`` (n_p, n_a, n_h) complex harmonic amplitudes
    [Pa], ``broadband`` (n_p, n_a, n_b + 2) [Pa^2] and ``mechanisms`` name -> (n_p, n_a, n_b + 2) [Pa^2]."""
    from rotornoise.chain.cluster import single_threaded

    c0 = float(atmosphere.speed_of_sound)
    tau_s, velocity, attitude, omega = _state(flight, span, c0)
    polar_rows = np.asarray(polar_rows, dtype=float)
    n_body = sphere_directions(polar_rows, np.asarray(azimuth, dtype=float))
    shape = n_body.shape[:2]
    # a pole row (polar angle 0 or pi) is one direction at every azimuth: computed once, at the first azimuth
    pole = np.abs(np.sin(polar_rows)) < 1e-12
    direction = np.arange(shape[0] * shape[1]).reshape(shape)
    direction[pole] = direction[pole, :1]
    kept, slot = np.unique(direction, return_inverse=True)  # the directions computed; each point's among them
    slot = slot.ravel()
    n_earth = n_body.reshape(-1, 3)[kept] @ attitude.T
    x_c = FlightPath.of(flight).at(np.array([tau_s]))[0]
    out: dict = {}
    with single_threaded():
        if settings.tonal:
            dtau = source_step(flight, settings.steps_per_revolution)
            n_rev = 2.0 * math.pi / omega / dtau
            if abs(n_rev - round(n_rev)) > 1e-6:
                raise InputError("source spheres need the fastest rotor's revolution to be a whole number of source "
                                 "steps; run the map with --direct", source="[acoustics] steps_per_revolution")
            n_t = int(round(n_rev))
            start = x_c - velocity * tau_s + radius * (n_earth - velocity / c0)
            observers = Observers(start, np.broadcast_to(velocity, start.shape).copy(),
                                  tuple(f"s{k}" for k in range(start.shape[0])))
            margin = source_margin(flight, c0, dtau)
            times = flight.trajectory.times
            j0 = int(math.floor((tau_s - margin - times[0]) / dtau))
            j1 = int(math.ceil((tau_s + n_t * dtau + margin - times[0]) / dtau))
            tau = times[0] + dtau * np.arange(j0, j1 + 1)
            if tau[0] < span[0] or tau[-1] > span[1]:
                raise InputError(f"the steady span {span[0]:.4g}..{span[1]:.4g} s is shorter than one revolution and "
                                 "the emission margin; run the map with --direct", source="[manoeuvre]")
            p = np.zeros((start.shape[0], n_t))
            providers = _cached("sources", flight, (dtau, settings.thickness, steady_reuse),
                                lambda: source_providers(flight, settings, dtau, steady_reuse))
            for provider in providers:
                history = noise(provider(tau), observers, atmosphere, t_start=tau_s + radius / c0,
                                duration=n_t * dtau, dt=dtau, periodic=False)
                p += history.thickness[:, :n_t] + history.loading[:, :n_t]
            X = np.fft.rfft(p, axis=1) / n_t
            out["tonal"] = X[slot, 1:(n_t + 1) // 2].reshape(*shape, -1)  # m = 1 .. below Nyquist
        if settings.broadband:
            bpm_log = logging.getLogger("rotornoise.acoustics.bpm.rotor")
            once = OnceFilter()  # one warning per kind, not one per rotor and block
            bpm_log.addFilter(once)
            bands = fractional_octave_bands(settings.band_fraction, settings.f_min, settings.f_max)
            ratio = bands.center[1] / bands.center[0]
            centres = np.concatenate([[bands.center[0] / ratio], bands.center, [bands.center[-1] * ratio]])
            point = x_c + radius * n_earth
            total = np.zeros((point.shape[0], centres.size))
            parts: dict = {}
            for i, r in enumerate(flight.vehicle.rotors):
                hub = x_c + attitude @ r.position
                R_bh = r.hub_rotation(np.array([tau_s]))[0]
                p_hub = (point - hub) @ attitude @ R_bh
                bb = rotor_state_broadband(flight, i, tau_s, p_hub, atmosphere, settings.broadband_model, centres)
                total += bb.mechanism("total")
                for name in bb.computed:
                    parts[name] = parts.get(name, 0.0) + bb.mechanism(name)
            bpm_log.removeFilter(once)
            out["broadband"] = total[slot].reshape(*shape, -1)
            out["mechanisms"] = {k: v[slot].reshape(*shape, -1) for k, v in parts.items()}
    return out


def _indicators(block: dict, blades: int) -> np.ndarray:
    """Levels that measure a sphere (n_p, n_a): the BPF level and the broadband OASPL [dB], shape (n_p, n_a, k)."""
    from rotornoise.signal.decibels import level_db

    parts = []
    if "tonal" in block and block["tonal"].shape[-1] >= blades:
        parts.append(level_db(2.0 * np.abs(block["tonal"][..., blades - 1]) ** 2, -300.0))
    if "broadband" in block:
        parts.append(level_db(block["broadband"].sum(axis=-1), -300.0))
    return np.stack(parts, axis=-1)


def _floored(*levels):
    """Indicator arrays floored :data:`PROBE_FLOOR_DB` below the largest maximum of each kind among them."""
    top = np.max([x.max(axis=(0, 1)) for x in levels], axis=0) - PROBE_FLOOR_DB
    return [np.maximum(x, top) for x in levels]


def _change(a, b) -> float:
    """Largest level difference [dB] of two states' probes (:func:`_floored`)."""
    a, b = _floored(a, b)
    return float(np.max(np.abs(a - b)))


def _miss(a, b, mid, w: float) -> float:
    """Largest difference [dB] between the probe of a state between two others and the levels interpolated
    between theirs (linear in dB at the weight ``w`` in time, as the propagation does)."""
    a, b, mid = _floored(a, b, mid)
    return float(np.max(np.abs(mid - (a + w * (b - a)))))


def _share(client, flight):
    """The flight for the tasks: itself, or on ``client`` scattered to every worker once, under a key of its own
    (``hash=False``: the map's own scatter of the same flight must not share, and so release, it)."""
    return flight if client is None else client.scatter(flight, broadcast=True, hash=False)


def _run(client, flight, fn, args):
    """``fn(flight, *a)`` for every ``a`` of ``args``, in this process or as Dask tasks on ``client`` (``flight``
    then the future of :func:`_share`)."""
    if client is None or not args:
        return [fn(flight, *a) for a in args]
    from rotornoise.chain.cluster import gather_logged, logged_call

    return gather_logged(client, [client.submit(logged_call, fn, flight, *a, pure=False) for a in args])


def flight_condition(flight) -> np.ndarray:
    """The flight's condition per step, shape (n_t, k): velocity, Euler angles, body rates, rotor speeds and tilts
    and load harmonics (the quantities of :func:`rotornoise.vehicle.steady_windows.steady_spans`), each group
    divided by its largest magnitude (at least 1 in its SI unit) [-]."""
    traj = flight.trajectory
    n = traj.times.size
    groups = [traj.velocity_earth, traj.euler, traj.rates, flight.omega, flight.tilt]
    groups += [np.asarray(h).reshape(n, -1) for h in flight.harmonics]
    out = []
    for g in groups:
        g = np.asarray(g, dtype=float).reshape(n, -1)
        if g.size:
            out.append(g / max(1.0, float(np.max(np.abs(g)))))
    return np.concatenate(out, axis=1)


def _split_step(condition, times, a: int, b: int) -> int:
    """The step strictly between ``a`` and ``b`` where the flight's condition departs most from its linear
    interpolation in time between the two (a kink of the manoeuvre, where levels interpolated between the ends miss
    most); the middle step where the condition is linear."""
    j = np.arange(a + 1, b)
    w = ((times[j] - times[a]) / (times[b] - times[a]))[:, None]
    chord = condition[a][None, :] + w * (condition[b] - condition[a])[None, :]
    dev = np.max(np.abs(condition[j] - chord), axis=1)
    if not dev.max() > 1e-9:
        return (a + b) // 2
    return int(j[np.argmax(dev)])


def plan_states(flight, atmosphere: Atmosphere, settings: AcousticSettings, spheres: SphereSettings | None = None,
                client=None, shared=None):
    """The flight conditions of the spheres: one state per steady span (its middle,
    :func:`rotornoise.vehicle.steady_windows.steady_spans`) and, in the unsteady parts, quasi-steady states at
    manoeuvre steps, chosen so that the source levels of consecutive states differ by less than
    ``state_tolerance_db``.

    Each unsteady interval between two steady spans (or the flight's ends) starts with the states at its ends (a
    steady span's own state, or a quasi-steady state at the flight's first or last step) and is cut at the
    manoeuvre step where the flight's condition departs most from its linear interpolation between the ends
    (:func:`flight_condition`, :func:`_split_step`: a kink of the manoeuvre; the middle step where it is linear),
    which becomes a state, unless the state there (its probe) lies within ``state_tolerance_db`` of the levels
    interpolated between the ends (linear in dB and time, as the propagation reads them) and the ends differ by at
    most :data:`MAX_STATE_CHANGE_DB`. A probe is the state's sphere on a
    30 deg grid (7 x 12 directions): the BPF level (harmonic ``B`` of the first rotor) and the broadband OASPL in
    each direction, compared down to 20 dB below their maximum (interference nulls do not count). Intervals one
    step long are not halved (the manoeuvre's own data are linear between steps); an interval one step long
    whose ends differ by more than :data:`MAX_STATE_CHANGE_DB`, or one left when ``max_states`` is reached, is
    returned as unresolved. The probes are Dask tasks on ``client`` (``shared``: the flight scattered by
    :func:`_share`, else scattered here).

    Returns
    -------
    states : list of SphereState
        In time order.
    unresolved : list of (float, float)
        Emission-time intervals [s] between consecutive states that differ by more than the tolerance.
    """
    spheres = SphereSettings() if spheres is None else spheres
    _one_speed(flight)
    shared = _share(client, flight) if shared is None else shared
    times = flight.trajectory.times
    n = times.size
    spans = steady_spans(flight)
    steady = [SphereState(0.5 * (lo + hi), (lo, hi)) for lo, hi in spans]
    # unsteady intervals (k_a, k_b) in steps between the spans' end steps and the flight's ends
    edges = [(int(np.searchsorted(times, lo - 1e-9)), int(np.searchsorted(times, hi - 1e-9))) for lo, hi in spans]
    gaps = []
    last = 0
    for a, b in edges:
        if a > last:
            gaps.append((last, a))
        last = b
    if last < n - 1:
        gaps.append((last, n - 1))
    ends = {k for g in gaps for k in g} - {e for pair in edges for e in pair}  # flight ends outside any span
    quasi = set(ends)
    if len(steady) + len(quasi) > spheres.max_states:
        raise InputError(f"the flight needs more than max_states = {spheres.max_states} source-sphere states",
                         source="max_states")
    polar, azimuth = _grid(PROBE_STEP)
    blades = flight.vehicle.rotors[0].rotor.n_blades
    condition = flight_condition(flight)
    probes: dict = {}

    def probe(ks):
        ks = [k for k in ks if k not in probes]
        states = [SphereState(float(times[k]), (float(times[k]), float(times[k])), k) for k in ks]
        blocks = _run(client, shared, state_block, [(st, polar, azimuth, atmosphere, settings, spheres.radius)
                                                     for st in states])
        probes.update({k: _indicators(b, blades) for k, b in zip(ks, blocks)})

    pending = [g for g in gaps if g[1] > g[0]]
    probe({k for g in pending for k in g})
    unresolved = []
    while pending:
        halves = [(a, b) for a, b in pending if b - a >= 2]
        for a, b in pending:
            if b - a < 2 and _change(probes[a], probes[b]) > MAX_STATE_CHANGE_DB:
                unresolved.append((float(times[a]), float(times[b])))
        cut = {(a, b): _split_step(condition, times, a, b) for a, b in halves}
        probe(set(cut.values()))
        split = []
        for a, b in halves:
            mid = cut[(a, b)]
            w = (times[mid] - times[a]) / (times[b] - times[a])
            if (_change(probes[a], probes[b]) <= MAX_STATE_CHANGE_DB
                    and _miss(probes[a], probes[b], probes[mid], w) <= spheres.state_tolerance_db):
                continue
            if len(steady) + len(quasi) >= spheres.max_states:
                unresolved.append((float(times[a]), float(times[b])))
                continue
            quasi.add(mid)
            split += [(a, mid), (mid, b)]
        pending = split
    if unresolved:
        log.warning("source spheres: %d interval(s) of the flight do not meet the state tolerance (%.3g dB between "
                    "interpolated and computed levels, %.3g dB between consecutive states; max_states %d or one "
                    "step apart); observers heard from there are flagged (sphere_limits 2)", len(unresolved),
                    spheres.state_tolerance_db, MAX_STATE_CHANGE_DB, spheres.max_states)
    states = steady + [SphereState(float(times[k]), (float(times[k]), float(times[k])), k) for k in quasi]
    log.info("source spheres: %d steady and %d quasi-steady state(s) from %d probes", len(steady), len(quasi),
             len(probes))
    return sorted(states, key=lambda st: st.time), sorted(unresolved)


def _rows(client, flight, states, rows, azimuth, atmosphere, settings, spheres):
    """Blocks of every state on the polar angles ``rows`` [rad], in tasks of ``rows_per_task`` rows; returns per
    state a dict like :func:`sphere_block`'s."""
    per = spheres.rows_per_task
    parts = [rows[a:a + per] for a in range(0, len(rows), per)]
    jobs = [(s, k) for s in range(len(states)) for k in range(len(parts))]
    blocks = _run(client, flight, state_block, [(states[s], parts[k], azimuth, atmosphere, settings, spheres.radius)
                                                 for s, k in jobs])
    out = []
    for s in range(len(states)):
        mine = [b for (t, _), b in zip(jobs, blocks) if t == s]
        one = {}
        for key in ("tonal", "broadband"):
            if key in mine[0]:
                one[key] = np.concatenate([b[key] for b in mine], axis=0)
        if "mechanisms" in mine[0]:
            one["mechanisms"] = {m: np.concatenate([b["mechanisms"][m] for b in mine], axis=0)
                                 for m in mine[0]["mechanisms"]}
        out.append(one)
    return out


def _midpoint_error(low: dict, high: dict, mid: dict, blades: int, top) -> np.ndarray:
    """Error [dB] of the propagation's polar interpolation at the midpoint of two rows (the tones' complex
    amplitudes and the broadband's log band mean squares, halfway), against the sphere computed there: the BPF
    level and the broadband OASPL, shape (n_rows, n_a, k), where the computed level lies within
    :data:`REFINE_RANGE_DB` of the state's maximum ``top`` (k,) [dB] (else 0)."""
    guess = {}
    if "tonal" in mid:
        guess["tonal"] = 0.5 * (low["tonal"] + high["tonal"])
    if "broadband" in mid:
        log = 0.5 * (np.log(np.maximum(low["broadband"], 1e-300)) + np.log(np.maximum(high["broadband"], 1e-300)))
        guess["broadband"] = np.exp(log)
    got, want = _indicators(guess, blades), _indicators(mid, blades)
    return np.where(want > np.asarray(top) - REFINE_RANGE_DB, np.abs(got - want), 0.0)


def compute_spheres(flight, atmosphere: Atmosphere, settings: AcousticSettings, spheres: SphereSettings | None = None,
                    client=None) -> SourceSpheres:
    """The source spheres of every flight condition of ``flight`` (:func:`plan_states`; module docstring), as Dask
    tasks of ``rows_per_task`` polar rows on ``client`` (None: in this process).

    **Refinement.** On the base grid (``step`` x ``azimuth_step``), each polar interval is checked at its midpoint:
    the sphere there, computed every :data:`REFINE_CHECK_AZIMUTH` in azimuth for every state, against the
    propagation's interpolation between the interval's rows (:func:`_midpoint_error`); where it misses by more than
    ``refine_tolerance_db`` the midpoint row is added on every azimuth and its two halves are checked in the next
    round, down to ``min_step``."""
    spheres = SphereSettings() if spheres is None else spheres
    c0 = float(atmosphere.speed_of_sound)
    shared = _share(client, flight)
    plan, unresolved = plan_states(flight, atmosphere, settings, spheres, client, shared)
    polar, azimuth = _grid(spheres.step, spheres.azimuth_step)
    blades = flight.vehicle.rotors[0].rotor.n_blades
    grid = _rows(client, shared, plan, list(polar), azimuth, atmosphere, settings, spheres)
    rows = {float(p): [{k: (v[i] if k != "mechanisms" else {m: w[i] for m, w in v.items()}) for k, v in g.items()}
                       for g in grid] for i, p in enumerate(polar)}
    tops = [_indicators(g, blades).max(axis=(0, 1)) for g in grid]
    min_step = MIN_STEP if spheres.min_step is None else spheres.min_step
    stride = max(1, int(round(REFINE_CHECK_AZIMUTH / (azimuth[1] - azimuth[0]))))
    check = azimuth[::stride]
    pending = [(float(a), float(b)) for a, b in zip(polar[:-1], polar[1:])]
    while spheres.refine_tolerance_db > 0 and pending:
        pending = [(a, b) for a, b in pending if 0.5 * (b - a) >= min_step * (1.0 - 1e-9)]
        if not pending:
            break
        mids = [0.5 * (a + b) for a, b in pending]
        probe = _rows(client, shared, plan, mids, check, atmosphere, settings, spheres)
        refine = []
        for i, (a, b) in enumerate(pending):
            err = 0.0
            for s in range(len(plan)):
                lo = {k: v[::stride][None] for k, v in rows[a][s].items() if k != "mechanisms"}
                hi = {k: v[::stride][None] for k, v in rows[b][s].items() if k != "mechanisms"}
                md = {k: v[i:i + 1] for k, v in probe[s].items() if k != "mechanisms"}
                err = max(err, float(np.max(_midpoint_error(lo, hi, md, blades, tops[s]))))
            if err > spheres.refine_tolerance_db:
                refine.append(i)
        if not refine:
            break
        new = [mids[i] for i in refine]
        full = _rows(client, shared, plan, new, azimuth, atmosphere, settings, spheres)
        for i, p in enumerate(new):
            rows[p] = [{k: (v[i] if k != "mechanisms" else {m: w[i] for m, w in v.items()}) for k, v in g.items()}
                       for g in full]
        log.info("source spheres: %d polar row(s) added at %s deg", len(new),
                 ", ".join(f"{math.degrees(p):.4g}" for p in new))
        pending = [half for i in refine for half in ((pending[i][0], mids[i]), (mids[i], pending[i][1]))]
    polar = np.array(sorted(rows))
    first = rows[polar[0]][0]

    def stack(key, sub=None):
        if key not in first:
            return None
        return np.stack([np.stack([rows[p][s][key] if sub is None else rows[p][s][key][sub] for p in polar])
                         for s in range(len(plan))])

    mechanisms = {} if "mechanisms" not in first else {m: stack("mechanisms", m) for m in first["mechanisms"]}
    band_centre = None
    if settings.broadband:
        bands = fractional_octave_bands(settings.band_fraction, settings.f_min, settings.f_max)
        ratio = bands.center[1] / bands.center[0]
        band_centre = np.concatenate([[bands.center[0] / ratio], bands.center, [bands.center[-1] * ratio]])
    conditions = []
    for st in plan:
        if st.step is None:
            conditions.append(_state(flight, st.span, c0))
        else:
            frozen, _ = _frozen(flight, st, atmosphere, settings)
            t = frozen.trajectory.times
            conditions.append(_state(frozen, (float(t[0]), float(t[-1])), c0))
    angle = rotor_angle(flight)
    return SourceSpheres(
        span=np.array([st.span for st in plan], dtype=float), state_time=np.array([st.time for st in plan]),
        velocity=np.array([c[1] for c in conditions]), attitude=np.array([c[2] for c in conditions]),
        rotation_frequency=np.array([c[3] for c in conditions]) / (2.0 * math.pi),
        polar=polar, azimuth=azimuth, radius=float(spheres.radius), tonal=stack("tonal"),
        band_centre=band_centre, broadband=stack("broadband"), mechanisms=mechanisms,
        rotor_angle=angle, state_angle=angle(np.array([st.time for st in plan])),
        unresolved=np.array(unresolved, dtype=float).reshape(-1, 2),
    )


def spheres_dataset(spheres: SourceSpheres, case_name: str = ""):
    """CF netCDF dataset of the spheres (``spheres.nc``): harmonic levels ``L_tonal`` (state, polar_angle, azimuth,
    harmonic) with their phases, broadband band levels ``L_broadband`` and one ``L_<mechanism>`` per BPM mechanism
    (state, polar_angle, azimuth, band), levels in dB re 20 uPa ("0.1 lg(re 4e-10 Pa2)"); the radius and the
    reference pressure as attributes."""
    import xarray as xr

    from rotornoise._version import __version__
    from rotornoise.signal.decibels import SPL_FLOOR_DB, level_db

    level_units = "0.1 lg(re 4e-10 Pa2)"
    coords = {
        "state": ("state", np.arange(spheres.state_time.size), {"units": "1", "long_name": "flight condition"}),
        "polar_angle": ("polar_angle", np.degrees(spheres.polar),
                        {"units": "degree", "long_name": "polar angle from the body z axis (0: up)"}),
        "azimuth": ("azimuth", np.degrees(spheres.azimuth),
                    {"units": "degree", "long_name": "azimuth from the body x axis towards body y"}),
        "state_time": ("state", spheres.state_time, {"units": "s", "long_name": "emission time of the state"}),
        "span_start": ("state", spheres.span[:, 0],
                       {"units": "s", "long_name": "start of the steady span (the state time if quasi-steady)"}),
        "span_end": ("state", spheres.span[:, 1],
                     {"units": "s", "long_name": "end of the steady span (the state time if quasi-steady)"}),
        "quasi_steady": ("state", (spheres.span[:, 1] == spheres.span[:, 0]).astype(np.int8),
                         {"units": "1", "long_name": "kind of flight condition", "flag_values": np.array([0, 1], dtype=np.int8),
                          "flag_meanings": "steady_span quasi_steady_state"}),
        "rotation_frequency": ("state", spheres.rotation_frequency,
                               {"units": "Hz", "long_name": "rotor rotation frequency"}),
        "speed": ("state", np.linalg.norm(spheres.velocity, axis=1),
                  {"units": "m s-1", "long_name": "flight speed"}),
    }
    data = {}
    if spheres.tonal is not None:
        coords["harmonic"] = ("harmonic", np.arange(1, spheres.tonal.shape[-1] + 1),
                              {"units": "1", "long_name": "harmonic of the rotation frequency"})
        data["L_tonal"] = (("state", "polar_angle", "azimuth", "harmonic"),
                           level_db(2.0 * np.abs(spheres.tonal) ** 2, SPL_FLOOR_DB),
                           {"units": level_units, "long_name": "tonal harmonic level at the sphere radius"})
        data["phase_tonal"] = (("state", "polar_angle", "azimuth", "harmonic"), np.angle(spheres.tonal),
                               {"units": "rad", "long_name": "harmonic phase, referred to the state's emission time"})
    if spheres.broadband is not None:
        coords["band"] = ("band", spheres.band_centre, {"units": "Hz", "long_name": "band centre frequency"})
        dims = ("state", "polar_angle", "azimuth", "band")
        data["L_broadband"] = (dims, level_db(spheres.broadband, SPL_FLOOR_DB),
                               {"units": level_units, "long_name": "broadband band level at the sphere radius"})
        for name, msp in spheres.mechanisms.items():
            data[f"L_{name}"] = (dims, level_db(msp, SPL_FLOOR_DB),
                                 {"units": level_units, "long_name": f"broadband band level, BPM {name}"})
    from rotornoise.outputs.cf import describe

    ds = describe(xr.Dataset(data, coords=coords), f"rotornoise {__version__}: source noise spheres",
                  "body axes of the vehicle, moving with it (docs/maps.md)", "rotornoise run --map")
    attrs = {k: v for k, v in ds.attrs.items() if k != "featureType"}  # a grid of directions, not a CF feature
    ds.attrs = {**attrs, "case": case_name, "radius_m": spheres.radius, "reference_pressure_Pa": P_REF}
    if spheres.unresolved.size:
        ds.attrs["unresolved_intervals_s"] = spheres.unresolved.ravel()
    return ds
