"""The noise-optimisation problem: the design vector -> `Case` mapping (:class:`DesignSpace`), the fast
evaluation settings, the objective (thesis Eq. 5.2 EAOASPL and its variants) and the constraint handling.

**Design vector.** One entry per scalar variable (tip radius [m], RPM, collective [deg]) and per control
point of each spanwise distribution, in the configuration's units (:mod:`rotornoise.studies.config`).
A distribution in ``scale`` mode is multiplied by its factor. In ``points`` mode the control-point values
are interpolated in r/R by PCHIP (monotone between points, no overshoot; constant beyond the end points)
and applied at the distribution's own knots: the chord multiplied by the factor, the twist shifted by the
offset [deg], the leading-edge sweep and height shifted by the offset times Rtip; the blade is first resampled
(:func:`resampled_blade`) so that the reshaped distributions stay smooth. The tip radius is applied last,
scaling the blade geometrically (:func:`rotornoise.studies.variants.apply_variant`).

**Objective** (thesis Eq. 5.2): ``EAOASPL = 10 log10 sum_i 10^(OASPL_i / 10)`` over the evaluation
observers; or the energy average ``10 log10 (1/N sum_i 10^(OASPL_i / 10))``, or ``max_i OASPL_i``; of the
total (tonal + broadband), tonal or broadband OASPL, unweighted or A-weighted. Observers without energy
(a tonal level on the rotor axis) add nothing.

**Other quantities** (``[objective] quantity``, :func:`observer_values`): the A-weighted OASPL (``dba``) and the
PNLT of each observer's 1/3-octave spectrum (``pnlt``, 14 CFR 36 A36.4.3) are levels and are aggregated as
above; loudness N [sone] (``loudness_n``, ISO 532-1 stationary; a steady hover is stationary), N5 [sone]
(``loudness_n5``, ISO 532-1 time-varying) and psychoacoustic annoyance (``annoyance``,
Zwicker & Fastl Eq. 16.2 with F = 0) are linear in perceived magnitude and are aggregated directly: ``eaoaspl``
sums them over the observers, ``energy_average`` takes their mean, ``max`` their maximum. Those three come
from ``signal_s`` seconds of synthesised signal per observer (tonal period plus seeded broadband,
``signal.synthesis.synthesize``): MoSQITo costs about 0.2-0.6 s per observer for N, 2-8 s per second of signal
and observer for N5, and 7-12 s more for the roughness in annoyance (one core, depending on the machine's
load; benchmarks/bench_metrics.py), against about 0.3-1.6 s for the prediction itself.

**Constraints** are handled by a penalty that ranks every feasible design above every infeasible one and
every infeasible one above a failed one (Deb's feasibility rules in static form): the energy handed to
differential evolution is the objective [dB] for a feasible design, ``INFEASIBLE_ENERGY + 100 v`` for a
design violating the constraints by the summed relative violation ``v``, and ``FAILED_ENERGY`` for a
design whose aerodynamics or acoustics raise `ModelError`/`InputError` (the reason is kept). No design
stops the run.
"""

from __future__ import annotations

import logging
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.interpolate import PchipInterpolator

from rotornoise.acoustics.observers import Observers
from rotornoise.case import Case
from rotornoise.case.input_keys import locate, naming_inputs
from rotornoise.errors import InputError, ModelError
from rotornoise.geometry.blade import BladeGeometry, Distribution
from rotornoise.studies.cases import admissible_resolution
from rotornoise.studies.config import (
    ConstraintSettings,
    EvaluationSettings,
    ObjectiveSettings,
    OptimizationConfig,
)
from rotornoise.studies.variants import apply_variant, with_blade

__all__ = [
    "DesignVariable",
    "DesignSpace",
    "Requirements",
    "Evaluation",
    "NoiseObjective",
    "evaluation_case",
    "resampled_blade",
    "objective_value",
    "observer_values",
    "build_objective",
    "INFEASIBLE_ENERGY",
    "FAILED_ENERGY",
    "CONSTRAINT_TOLERANCE",
    "DEFAULT_EVALUATION_ANGLES_DEG",
]

log = logging.getLogger(__name__)

INFEASIBLE_ENERGY = 1.0e3  # energy offset of a design violating a constraint (far above any level in dB)
FAILED_ENERGY = 1.0e4  # energy of a design whose prediction failed
OBJECTIVE_KEYS = {"objective": ["[objective] quantity, component (optimiser file)"],
                  "observers": ["[evaluation.observers] (optimiser file)"]}  # keys of a failed design's inputs
VIOLATION_WEIGHT = 100.0  # energy per unit of summed relative constraint violation
CONSTRAINT_TOLERANCE = 1e-9  # relative slack of the constraints (a design equal to a bound is feasible)
RESAMPLE_POINTS = 81  # knots per distribution of a reshaped blade (resampled_blade)
DEFAULT_EVALUATION_ANGLES_DEG = tuple(float(a) for a in np.arange(-90.0, 90.1, 15.0))
_UNITS = {"tip_radius": "m", "rpm": "rpm", "collective_deg": "deg"}
_POINT_UNITS = {"chord": "-", "twist": "deg", "sweep": "Rtip", "height": "Rtip"}


@dataclass(frozen=True)
class DesignVariable:
    """One entry of the design vector: ``name`` (CSV column), ``group`` (config table), bounds, the base
    design's value and the unit (configuration units, see module docstring)."""

    name: str
    group: str
    lower: float
    upper: float
    baseline: float
    unit: str


@dataclass(frozen=True, eq=False)
class DesignSpace:
    """The design vector and its mapping onto a case (module docstring).

    Attributes
    ----------
    variables : tuple of DesignVariable
        Entries in design-vector order.
    specs : tuple of VariableSpec
        The configuration tables, in the same order (each covers one or more entries).

    The resampled base blade (:func:`resampled_blade`) is computed once per blade object and kept: every design
    of a run reshapes the same base blade.
    """

    variables: tuple
    specs: tuple
    _resampled: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @classmethod
    def from_specs(cls, specs, case: Case) -> "DesignSpace":
        """Design space of configuration tables ``specs`` about the base ``case``."""
        rotor = case.rotor.rotor
        base_scalar = {"tip_radius": rotor.r_tip, "rpm": case.operating.rpm,
                       "collective_deg": float(np.degrees(case.operating.collective))}
        out = []
        for s in specs:
            if s.mode == "value":
                out.append(DesignVariable(s.name, s.name, s.lower[0], s.upper[0], base_scalar[s.name], _UNITS[s.name]))
            elif s.mode == "scale":
                out.append(DesignVariable(f"{s.name}_scale", s.name, s.lower[0], s.upper[0], 1.0, "-"))
            else:
                neutral = 1.0 if s.name == "chord" else 0.0
                kind = "factor" if s.name == "chord" else "offset"
                for k, (rr, lo, hi) in enumerate(zip(s.r_over_R, s.lower, s.upper)):
                    out.append(DesignVariable(f"{s.name}_{kind}_{k}@{rr:g}R", s.name, lo, hi, neutral,
                                              _POINT_UNITS[s.name]))
        return cls(variables=tuple(out), specs=tuple(specs))

    @property
    def n(self) -> int:
        """Number of design variables."""
        return len(self.variables)

    @property
    def names(self) -> tuple[str, ...]:
        """Column names of the design variables."""
        return tuple(v.name for v in self.variables)

    @property
    def bounds(self) -> list[tuple[float, float]]:
        """``(lower, upper)`` of each design variable (scipy's ``bounds``)."""
        return [(v.lower, v.upper) for v in self.variables]

    @property
    def baseline(self) -> np.ndarray:
        """Design vector of the base case."""
        return np.array([v.baseline for v in self.variables])

    def baseline_inside(self) -> bool:
        """Whether the base design lies within the bounds."""
        return all(v.lower <= v.baseline <= v.upper for v in self.variables)

    def split(self, x) -> dict:
        """Design vector -> ``{table name: values}``."""
        x = np.asarray(x, dtype=float)
        if x.shape != (self.n,):
            raise InputError(f"design vector of {self.n} values expected, got shape {x.shape}")
        out, i = {}, 0
        for s in self.specs:
            k = len(s.r_over_R) if s.mode == "points" else 1
            out[s.name] = x[i:i + k]
            i += k
        return out

    def blade(self, blade: BladeGeometry, x) -> BladeGeometry:
        """The blade of design ``x`` (before the tip-radius scaling)."""
        values = self.split(x)
        if any(s.mode == "points" for s in self.specs):
            blade = self._resampled_base(blade)
        changes = {}
        for s in self.specs:
            if s.name not in ("chord", "twist", "sweep", "height"):
                continue
            dist: Distribution = getattr(blade, s.name)
            v = values[s.name]
            if s.mode == "scale":
                changes[s.name] = Distribution(dist.r, dist.value * v[0])
                continue
            shape = _control_curve(s.r_over_R, v, dist.r / blade.r_tip)
            if s.name == "chord":
                new = dist.value * shape
            elif s.name == "twist":
                new = dist.value + np.radians(shape)
            else:
                new = dist.value + shape * blade.r_tip
            changes[s.name] = Distribution(dist.r, new)
        return replace(blade, **changes) if changes else blade

    def _resampled_base(self, blade: BladeGeometry) -> BladeGeometry:
        """:func:`resampled_blade` of ``blade``, kept for the next design (keyed by identity: blades are immutable)."""
        kept = self._resampled.get(id(blade))
        if kept is not None and kept[0] is blade:
            return kept[1]
        out = resampled_blade(blade)
        self._resampled.clear()  # one base blade per run; never grows
        self._resampled[id(blade)] = (blade, out)
        return out

    def case(self, base: Case, x) -> Case:
        """The case of design ``x``: blade distributions, then rpm, collective and tip radius.

        The narrowband resolution is moved to the nearest admissible value of the design's speed
        (:func:`rotornoise.studies.cases.admissible_resolution`).
        """
        values = self.split(x)
        blade = self.blade(base.rotor.rotor.blade, x)
        case = with_blade(base, blade) if blade is not base.rotor.rotor.blade else base
        scalars = {k: float(values[k][0]) for k in ("rpm", "collective_deg", "tip_radius") if k in values}
        if scalars:
            case = apply_variant(case, **scalars)
        return admissible_resolution(case)


def resampled_blade(blade: BladeGeometry, n: int = RESAMPLE_POINTS) -> BladeGeometry:
    """The blade with every distribution sampled from its own spline at ``n`` knots over its knot range
    (cosine-spaced, dense at root and tip where the DJI 9443 chord and sweep turn sharply), evaluated
    thereafter by cubic interpolating splines (order 3, no smoothing).

    A reshaped distribution cannot keep a rotor file's smoothing spline: FLOWUnsteady's ``spl_k = 5``,
    ``spl_s = 1e-8`` through the file's knots is tuned to those values, and FITPACK's smoothing iteration
    fails on shifted ones (it warns and returns a spline that oscillates near the root). Densely sampled and
    interpolated, the base blade is reproduced to well within the accuracy of the models and every
    PCHIP-reshaped distribution stays smooth. For the DJI 9443 blade (81 knots) the largest deviation is
    1.6e-4 of each distribution's largest value, and the thrust changes by -7e-6 relative.
    """
    changes = {}
    for name in ("chord", "twist", "sweep", "height"):
        dist: Distribution = getattr(blade, name)
        if dist.r.size < 2:
            continue
        r = dist.r[0] + (dist.r[-1] - dist.r[0]) * 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, n)))
        changes[name] = Distribution(r, blade.evaluate(name, r))
    return replace(blade, spline_order=3, spline_smoothing=0.0, **changes)


def _control_curve(r_ctrl, values, r_over_R) -> np.ndarray:
    """PCHIP curve through ``(r_ctrl, values)`` at ``r_over_R``, constant beyond the end points."""
    r_ctrl = np.asarray(r_ctrl, dtype=float)
    values = np.asarray(values, dtype=float)
    if r_ctrl.size == 1:
        return np.full(np.shape(r_over_R), values[0])
    x = np.clip(r_over_R, r_ctrl[0], r_ctrl[-1])
    return PchipInterpolator(r_ctrl, values)(x)


def evaluation_case(case: Case, settings: EvaluationSettings) -> Case:
    """``case`` with the fast evaluation settings applied (None fields keep the case's values); observers
    default to an arc every 15 deg from -90 to 90 deg at the case's observer radius."""
    ac = case.acoustics
    changes = {}
    for name, attr in (("steps_per_revolution", "steps_per_revolution"), ("thickness", "thickness"),
                       ("chordwise_panels", "chordwise_panels"), ("max_frequency_Hz", "f_max"), ("frequency_resolution_Hz", "frequency_resolution"),
                       ("broadband", "broadband")):
        value = getattr(settings, name)
        if value is not None:
            changes[attr] = value
    if settings.bpm_azimuths is not None:
        changes["broadband_model"] = replace(ac.broadband_model, n_azimuth=settings.bpm_azimuths)
    rotor = case.rotor if settings.elements is None else replace(case.rotor, elements=settings.elements)
    radius = float(np.median(np.linalg.norm(case.observers.position, axis=1)))
    observers = settings.observers or Observers.arc(radius, np.radians(DEFAULT_EVALUATION_ANGLES_DEG))
    out = replace(case, rotor=rotor, acoustics=replace(ac, **changes), observers=observers)
    return admissible_resolution(out)


def observer_values(result, settings: ObjectiveSettings) -> tuple[np.ndarray, bool]:
    """Per-observer values of the objective's quantity and whether they are linear (module docstring).

    Parameters
    ----------
    result : RunResult
        A prediction (``rotornoise.chain.periodic.predict``).
    settings : ObjectiveSettings
        Quantity, component, synthesised-signal length and seed.

    Returns
    -------
    values : ndarray, shape (n_obs,)
        Levels [dB or PNdB] (NaN: no energy) or linear values [sone, -].
    linear : bool
        True for loudness and annoyance.
    """
    q = settings.quantity
    if q in ("oaspl", "dba"):
        return np.asarray(result.levels[settings.column], dtype=float), False
    if q == "pnlt":
        from rotornoise.signal.certification import pnl_band_levels, pnlt

        parts = {"tonal": result.tonal_band_msp, "broadband": result.broadband_band_msp}
        chosen = [parts[c] for c in (("tonal", "broadband") if settings.component == "total" else (settings.component,))
                  if parts[c] is not None]
        if not chosen:
            raise ModelError(f"no {settings.component} band spectrum to take a PNLT of",
                             inputs={"objective": "choose a component the case computes"})
        msp = sum(np.nan_to_num(m) for m in chosen)
        return pnlt(pnl_band_levels(result.bands.center, msp)), False
    from rotornoise.signal.metrics import run_metrics

    groups, column = {"loudness_n": (("loudness_stationary",), "loudness_N_sone"),
                      "loudness_n5": (("loudness",), "loudness_N5_sone"),
                      "annoyance": (("loudness", "sharpness", "roughness"), "pa")}[q]
    table = run_metrics(result, duration=settings.signal_s, seed=settings.seed, psychoacoustic=groups)
    return np.asarray(table[column], dtype=float), True


def objective_value(levels, metric: str, linear: bool = False) -> float:
    """Objective of per-observer levels [dB] (NaN = no energy), thesis Eq. 5.2 and variants, or of linear values.

    Parameters
    ----------
    levels : array_like, shape (n_obs,)
        OASPL of each observer [dB].
    metric : str
        ``"eaoaspl"`` (10 log10 of the sum of 10^(L/10), Eq. 5.2), ``"energy_average"`` (the same over N)
        or ``"max"``.
    linear : bool
        ``levels`` are linear values (sone, annoyance): sum, mean or maximum of them.
    """
    lv = np.asarray(levels, dtype=float)
    if linear:
        if not np.all(np.isfinite(lv)) or np.any(lv < 0):
            raise ModelError("the objective's per-observer values must be finite and >= 0",
                             internal="levels are finite mean-square pressures by construction")
        table = {"eaoaspl": np.sum, "energy_average": np.mean, "max": np.max}
        if metric not in table:
            raise InputError(f"unknown objective metric {metric!r}")
        return float(table[metric](lv))
    energy = np.where(np.isfinite(lv), 10.0 ** (lv / 10.0), 0.0)
    if not np.any(energy > 0):
        raise ModelError("no observer receives any noise: the objective is undefined",
                         inputs={"objective": "choose other observers", "observers": "move them"})
    if metric == "eaoaspl":
        return float(10.0 * np.log10(np.sum(energy)))
    if metric == "energy_average":
        return float(10.0 * np.log10(np.mean(energy)))
    if metric == "max":
        return float(np.nanmax(lv))
    raise InputError(f"unknown objective metric {metric!r}")


@dataclass(frozen=True)
class Requirements:
    """Absolute constraint values [SI]: ``min_thrust`` [N], ``min_CT`` [-], ``max_power`` [W], and
    ``trim_thrust`` [N] (the thrust every design is trimmed to, or None)."""

    min_thrust: float | None = None
    min_CT: float | None = None
    max_power: float | None = None
    trim_thrust: float | None = None

    @classmethod
    def resolve(cls, settings: ConstraintSettings, baseline_thrust: float, baseline_power: float) -> "Requirements":
        """Absolute requirements from the settings and the baseline design's thrust [N] and power [W]."""
        thrusts = [t for t in (settings.min_thrust_N,
                               None if settings.min_thrust_ratio is None else settings.min_thrust_ratio * baseline_thrust)
                   if t is not None]
        powers = [p for p in (settings.max_power_W,
                              None if settings.max_power_ratio is None else settings.max_power_ratio * baseline_power)
                  if p is not None]
        t_min = max(thrusts) if thrusts else None
        return cls(min_thrust=t_min, min_CT=settings.min_CT, max_power=min(powers) if powers else None,
                   trim_thrust=t_min if settings.trim_collective else None)

    def violation(self, thrust: float, CT: float, power: float) -> float:
        """Summed relative violation of the constraints (0: feasible, within :data:`CONSTRAINT_TOLERANCE`)."""
        v = 0.0
        if self.min_thrust is not None:
            v += max(0.0, 1.0 - thrust / self.min_thrust)
        if self.min_CT is not None:
            v += max(0.0, 1.0 - CT / self.min_CT)
        if self.max_power is not None:
            v += max(0.0, power / self.max_power - 1.0)
        return v if v > CONSTRAINT_TOLERANCE else 0.0


@dataclass(frozen=True)
class Evaluation:
    """One evaluated design.

    Attributes
    ----------
    x : tuple of float
        Design vector (configuration units).
    status : str
        ``"ok"`` (feasible), ``"infeasible"`` (constraint violated) or ``"failed"`` (prediction raised).
    energy : float
        Value handed to differential evolution (module docstring).
    objective : float or None
        Objective [dB] (None when failed).
    violation : float
        Summed relative constraint violation [-].
    thrust, CT, power, torque, collective_deg, rpm : float or None
        Loads [N, -, W, N m], collective [deg] and speed [rev/min] of the design.
    seconds : float
        Wall time of the evaluation [s].
    message : str
        Error of a failed design.
    """

    x: tuple
    status: str
    energy: float
    objective: float | None = None
    violation: float = 0.0
    thrust: float | None = None
    CT: float | None = None
    power: float | None = None
    torque: float | None = None
    collective_deg: float | None = None
    rpm: float | None = None
    seconds: float = 0.0
    message: str = ""

    @property
    def feasible(self) -> bool:
        """The design meets every constraint."""
        return self.status == "ok"


_QUIET_LOCK = threading.Lock()
_quiet_state = {"depth": 0, "level": logging.NOTSET}


@contextmanager
def _quiet(quiet: bool):
    """Raise the package's log threshold to ERROR while designs are evaluated: model notes about one design
    among hundreds (e.g. BPM Reynolds-number ranges) would flood the terminal. Thread-safe (Dask threads
    evaluate concurrently): the first entry saves the level, the last exit restores it."""
    if not quiet:
        yield
        return
    logger = logging.getLogger("rotornoise")
    with _QUIET_LOCK:
        if _quiet_state["depth"] == 0:
            _quiet_state["level"] = logger.level
            logger.setLevel(logging.ERROR)
        _quiet_state["depth"] += 1
    try:
        yield
    finally:
        with _QUIET_LOCK:
            _quiet_state["depth"] -= 1
            if _quiet_state["depth"] == 0:
                logger.setLevel(_quiet_state["level"])


@dataclass(frozen=True, eq=False)
class NoiseObjective:
    """The objective of an optimisation: picklable, so Dask workers can evaluate it.

    Attributes
    ----------
    case : Case
        Base case with the fast evaluation settings (:func:`evaluation_case`).
    space : DesignSpace
        Design vector mapping.
    settings : ObjectiveSettings
        Metric, weighting and component.
    requirements : Requirements
        Absolute constraints.
    quiet : bool
        Silence model warnings during evaluations.
    """

    case: Case
    space: DesignSpace
    settings: ObjectiveSettings
    requirements: Requirements = field(default_factory=Requirements)
    quiet: bool = True

    def design_case(self, x) -> Case:
        """The evaluation case of design ``x`` (trimmed to the thrust requirement when asked)."""
        case = self.space.case(self.case, x)
        if self.requirements.trim_thrust is not None:
            case = replace(case, operating=replace(case.operating, target_thrust=self.requirements.trim_thrust))
        return case

    def evaluate(self, x) -> Evaluation:
        """Evaluate design ``x``; never raises for a design the models cannot handle."""
        from rotornoise.chain.periodic import predict

        x = tuple(float(v) for v in np.asarray(x, dtype=float))
        t0 = time.perf_counter()
        try:
            with _quiet(self.quiet):
                result = predict(self.design_case(x))
                values, linear = observer_values(result, self.settings)
                objective = objective_value(values, self.settings.metric, linear)
        except (ModelError, InputError) as exc:
            locate(exc, self.case.raw, self.case.path, OBJECTIVE_KEYS)
            return Evaluation(x=x, status="failed", energy=FAILED_ENERGY, seconds=time.perf_counter() - t0,
                              message=str(exc))
        loads = result.loads
        v = self.requirements.violation(loads.T, loads.CT, loads.P)
        status = "ok" if v == 0.0 else "infeasible"
        energy = objective if v == 0.0 else INFEASIBLE_ENERGY + VIOLATION_WEIGHT * v
        return Evaluation(x=x, status=status, energy=float(energy), objective=objective, violation=float(v),
                          thrust=float(loads.T), CT=float(loads.CT), power=float(loads.P), torque=float(loads.Q),
                          collective_deg=float(np.degrees(result.operating.collective)), rpm=float(result.operating.rpm),
                          seconds=time.perf_counter() - t0)

    def __call__(self, x) -> float:
        """Energy of design ``x`` (scipy's objective function)."""
        return self.evaluate(x).energy


def build_objective(case: Case, config: OptimizationConfig, quiet: bool = True) -> tuple[NoiseObjective, Evaluation]:
    """The objective of ``config`` about ``case`` and the evaluation of the base design.

    The base design is evaluated first (with the fast settings, unconstrained) to turn ratio constraints
    into absolute ones.

    Raises
    ------
    ModelError, InputError
        The base design cannot be evaluated.
    """
    space = DesignSpace.from_specs(config.variables, case)
    fast = evaluation_case(case, config.evaluation)
    free = NoiseObjective(fast, space, config.objective, Requirements(), quiet=quiet)
    baseline_x = space.baseline
    base = free.design_case(baseline_x)
    from rotornoise.chain.periodic import predict

    with naming_inputs(base.raw, base.path):
        r = predict(base)
    requirements = Requirements.resolve(config.constraints, float(r.loads.T), float(r.loads.P))
    objective = NoiseObjective(fast, space, config.objective, requirements, quiet=quiet)
    return objective, objective.evaluate(baseline_x)
