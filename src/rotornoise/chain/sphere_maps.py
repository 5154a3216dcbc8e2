"""Noise maps by source spheres (issue 27, docs/maps.md): the default path of ``rotornoise run CASE --map``
(``--direct`` keeps the time-domain chain of :mod:`rotornoise.chain.maps`).

The flight conditions' spheres (:mod:`rotornoise.chain.spheres`, full F1A and BPM once per condition) are carried to
every observer (:func:`rotornoise.vehicle.sphere_propagation.receive`) at :data:`SUBSAMPLES` reception times per
half window, and the band histories become the map's window levels with the direct chain's own windows: window
``w`` of the map's record (:func:`rotornoise.chain.maps.record_window`) covers half windows ``w - 1`` and ``w``,
weighted by the sine window squared (the weights of a half window's samples and of the next sum to one, so the
window energies add up to the record's exposure), then LAmax, SEL and EPNL by the levels stage
(:func:`rotornoise.chain.levels.window_levels`, :func:`~rotornoise.chain.levels.observer_levels`). The observers go
in chunks (at least :data:`CHUNKS_PER_WORKER` per worker) as Dask tasks. Where the flight and its spheres are mirror
symmetric about a vertical plane (:func:`mirror_plane`: a flight in the plane with its body x-z plane in it, spheres
symmetric to 1e-9; the footprint quadcopter on a straight track), only the observers on one side of it and on it
are computed, and each observer whose image about the plane is an observer of the map takes its levels
(:func:`mirror_representatives`; ``noise_map.nc`` attribute ``mirror_plane_y_m``, ``SphereSettings.mirror``
False turns it off).

From the same band histories, ISO 532-1 loudness of every sample's band spectrum, its maximum and N5, DIN 45692
sharpness and Zwicker and Fastl's annoyance with R = F = 0, a lower bound (:func:`_psychoacoustic_variables`,
:func:`rotornoise.signal.annoyance_map.band_annoyance`; written when the map's bands hold 25 Hz - 12.5 kHz).

Each observer's ``sphere_limits`` flags (bit sum) say where the method's assumptions fail: 1, its closest distance
to the path is below the sphere radius (near field: the far-field sphere is extrapolated inwards); 2, an
emission time of its LAmax window lies between two states whose source levels differ by more than the state
tolerance (the cap on states was reached, or the levels jump within one manoeuvre step:
:func:`rotornoise.chain.spheres.plan_states`).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from rotornoise.acoustics.observers import Observers
from rotornoise.acoustics.settings import AcousticSettings
from rotornoise.atmosphere import Atmosphere
from rotornoise.case.fingerprint import case_fingerprint
from rotornoise.chain.cluster import gather_logged, logged_call, open_client, single_threaded, worker_count
from rotornoise.chain.levels import observer_levels, window_levels
from rotornoise.chain.manoeuvre import FlightNoise
from rotornoise.chain.maps import (
    MapLayout,
    MapSettings,
    NoiseMap,
    check_worker_memory,
    chunk_dataset,
    closest_distance,
    emission_windows,
    record_window,
    window_indices,
    write_noise_map,
)
from rotornoise.chain.spheres import SPHERES_FILE, SphereSettings, compute_spheres, spheres_dataset
from rotornoise.errors import InputError
from rotornoise.io.anp import anp_npd_rows, write_anp_npd
from rotornoise.io.outputs import safe_file_name, write_netcdf, write_table
from rotornoise.signal.bands import fractional_octave_bands
from rotornoise.vehicle.path import FlightPath, max_mach, source_step
from rotornoise.vehicle.propagation import tone_bands
from rotornoise.vehicle.sphere_propagation import (
    FOOT,
    SourceSpheres,
    npd_levels,
    npd_reference_atmosphere,
    receive,
)

__all__ = ["SUBSAMPLES", "CHUNKS_PER_WORKER", "NPD_FILE", "NPD_ANP_FILE", "sphere_chunk", "npd_table", "npd_anp_rows",
           "op_mode", "sphere_map", "noise_map"]

NPD_FILE = "npd.csv"
NPD_ANP_FILE = "npd_anp.csv"  # the same in the EUROCONTROL ANP / AEDT layout (rotornoise.io.anp)
LEVEL_ANGLE = math.radians(1.0)  # flight-path angles below this either way are a level flyover (op mode X)

log = logging.getLogger(__name__)

SUBSAMPLES = 2  # reception times per half window (midpoints; 4 changes the test maps by < 0.05 dB)
CHUNKS_PER_WORKER = 4
MAX_PAIRS = 200_000  # observer x reception-time pairs per chunk (about 60 MB of band arrays)
NEAR_FIELD, UNSTEADY = 1, 2


def _tonal_f_max(flight, atmosphere: Atmosphere, settings: AcousticSettings) -> float:
    """flight_noise's highest tone: the case's, or a quarter of the source rate over (1 + max Mach)."""
    if settings.tonal_f_max is not None:
        return float(settings.tonal_f_max)
    dtau = source_step(flight, settings.steps_per_revolution)
    return 1.0 / (4.0 * dtau * (1.0 + max_mach(flight, float(atmosphere.speed_of_sound))))


_PSYCHOACOUSTIC_VARIABLES = {  # noise_map.nc name -> (band_annoyance column, units, long name)
    "loudness_Nmax": ("loudness_Nmax_sone", "sone", "ISO 532-1 loudness (stationary, of each sample's 1/3-octave "
                                                    "band spectrum, free field), largest sample"),
    "loudness_N5": ("loudness_N5_sone", "sone", "ISO 532-1 loudness (stationary, of each sample's 1/3-octave "
                                                "band spectrum, free field), exceeded 5 % of the record"),
    "sharpness_S": ("sharpness_acum", "acum", "DIN 45692 sharpness of the mean band spectrum of the loudest part "
                                              "(A level within 3 dB of its maximum, 1-3 s)"),
    "annoyance_PA": ("pa", "-", "Zwicker and Fastl psychoacoustic annoyance from N5 and S with roughness and "
                                "fluctuation strength 0 (not resolved by band histories): a lower bound"),
}


def _psychoacoustic_variables(band_msp, bands, step: float) -> dict:
    """The noise_map.nc variables of :data:`_PSYCHOACOUSTIC_VARIABLES` (name -> (dims, values, attributes)) from the
    observers' band histories ``band_msp`` (n, n_t, n_b) [Pa^2] sampled ``step`` seconds apart
    (:func:`rotornoise.signal.annoyance_map.band_annoyance`); empty when ``bands`` do not hold 25 Hz - 12.5 kHz in
    thirds of an octave."""
    from rotornoise.signal.annoyance_map import band_annoyance
    from rotornoise.signal.psychoacoustics import iso532_band_index

    try:
        iso532_band_index(bands)
    except InputError:
        return {}
    cols = band_annoyance(band_msp, bands, step)
    note = (f"from band histories sampled every {step:.3g} s (reception times), tones Doppler-shifted into their "
            "bands; roughness and fluctuation strength not resolved (docs/maps.md)")
    return {name: ("observer", cols[col], {"units": units, "long_name": long_name, "comment": note})
            for name, (col, units, long_name) in _PSYCHOACOUSTIC_VARIABLES.items()}


def sphere_chunk(spheres: SourceSpheres, flight, positions, index, layout: MapLayout, atmosphere: Atmosphere,
                 settings: AcousticSettings, tonal_f_max: float, flow_resistivity=None, windows=None):
    """One task: the map levels at ``positions`` (n, 3) [m] (map indices ``index``) from the spheres (module
    docstring); returns ``(dataset, stats)`` like :func:`rotornoise.chain.maps.compute_chunk`, the dataset with the
    ``sphere_limits`` flags. ``windows = (w_lo, w_hi)``: each observer's own full windows
    (:func:`rotornoise.chain.maps.window_indices`)."""
    t0 = time.perf_counter()
    path = FlightPath.of(flight)
    bands = fractional_octave_bands(settings.band_fraction, settings.f_min, settings.f_max)
    hop_s = layout.hop * layout.dt
    record = layout.n_samples * layout.dt
    n_hops = int(math.ceil(layout.n_samples / layout.hop))
    step = hop_s / SUBSAMPLES
    offset = (np.arange(n_hops * SUBSAMPLES) + 0.5) * step  # from the record start
    inside = offset < record
    times = layout.t_start + offset[inside]
    with single_threaded():
        rec = receive(spheres, path, positions, times, atmosphere, bands, tonal_f_max,
                      ground_height=settings.ground_height if settings.ground_reflection else None,
                      flow_resistivity=flow_resistivity, absorption=settings.absorption,
                      analyser=tone_bands(bands, 2 * layout.hop, layout.dt, tonal_f_max))
    n_w = n_hops + 1
    window_s = 2.0 * hop_s
    half = 0.5 * window_s
    # sine window squared at the samples of each half window: rising in window k + 1 (its first half), falling in
    # window k (its second half); they sum to one, and to SUBSAMPLES over a full window (midpoint rule)
    rise = np.sin(0.5 * np.pi * (np.arange(SUBSAMPLES) + 0.5) / SUBSAMPLES) ** 2 * step
    fall = step - rise

    def windows_of(x):
        """Window energies (n, n_w, ...) of sample histories x (n, n_t, ...) [Pa^2 -> Pa^2 s]."""
        padded = np.zeros((x.shape[0], n_hops * SUBSAMPLES) + x.shape[2:])
        padded[:, :x.shape[1]] = x
        hops = padded.reshape((x.shape[0], n_hops, SUBSAMPLES) + x.shape[2:])
        out = np.zeros((x.shape[0], n_w) + x.shape[2:])
        out[:, 1:] += np.einsum("okq...,q->ok...", hops, rise)
        out[:, :-1] += np.einsum("okq...,q->ok...", hops, fall)
        return out

    coverage = windows_of(np.ones((1, times.size)))[0] / hop_s
    tonal_energy = windows_of(rec.tonal)
    tonal_energy_a = windows_of(rec.tonal_a)
    bb_energy = windows_of(rec.broadband)
    tonal_band_energy = windows_of(rec.tonal_band)
    cover = np.maximum(coverage, 1e-300)[None, :, None]
    full = np.zeros(n_w, dtype=bool)
    full[1:layout.last_window + 1] = True
    msp, msp_a, lamax, sel = window_levels(tonal_energy, tonal_energy_a, bb_energy / (half * cover), coverage,
                                           window_s, bands, full)
    centres = layout.window_centre(np.arange(n_w))
    distance = np.zeros((len(index), n_w))
    names = tuple(f"m{int(i)}" for i in index)
    noise = FlightNoise(
        observers=Observers(np.asarray(positions, dtype=float), None, names), time=None, pressure=None,
        thickness=None, loading=None, window_time=centres[full], window_length=window_s, distance=distance[:, full],
        bands=bands, tonal_band_msp=(tonal_band_energy / (half * cover))[:, full],
        broadband_band_msp=(bb_energy / (half * cover))[:, full], msp=msp, msp_a=msp_a, lamax=lamax, sel=sel,
        tonal_f_max=float(tonal_f_max), timings={})
    levels = None
    g = np.nonzero(full)[0]
    own = None
    if windows is not None:
        w_lo, w_hi = (np.asarray(w, dtype=np.int64) for w in windows)
        own = (g[None, :] >= w_lo[:, None]) & (g[None, :] <= w_hi[:, None])
        levels = observer_levels(noise, own, centres[full])
    ds = chunk_dataset(noise, index, False, levels)
    # limits: the LAmax window's emission times between states that differ by more than the state tolerance
    gap = spheres.unresolved_at(rec.tau)  # (n, n_t)
    k_max = np.argmax(msp_a if own is None else np.where(own, msp_a, -1.0), axis=1)
    hop_of = np.arange(times.size) // SUBSAMPLES
    in_window = (hop_of[None, :] == g[k_max][:, None]) | (hop_of[None, :] == g[k_max][:, None] - 1)  # (n, n_t)
    unsteady = np.any(in_window & gap, axis=1)
    near = closest_distance(flight, np.asarray(positions, dtype=float)) < spheres.radius
    flags = NEAR_FIELD * near.astype(np.int8) + UNSTEADY * unsteady.astype(np.int8)
    for name, var in _psychoacoustic_variables(rec.tonal_band + rec.broadband, bands, step).items():
        ds[name] = var
    ds["sphere_limits"] = ("observer", flags.astype(np.int8), {
        "units": "1", "long_name": "sphere method limits: 1 near field (closer than the sphere radius), "
                                   "2 LAmax heard where consecutive states differ by more than the "
                                   "state tolerance (bit sum)"})
    return ds, {"wall_s": time.perf_counter() - t0, "observers": len(index),
                "observer_seconds": float(record) * len(index)}


NPD_MIN_SPEED = 1e-3  # [m/s] a hover's velocity from the path spline is round-off (1e-15 m/s), not forward speed


def _npd_states(spheres: SourceSpheres, atmosphere: Atmosphere, settings: AcousticSettings, tonal_f_max: float,
                absorption: bool) -> dict:
    """:func:`rotornoise.vehicle.sphere_propagation.npd_levels` of every steady flight condition with forward speed
    (the quasi-steady states of a transition are no NPD condition)."""
    bands = fractional_octave_bands(settings.band_fraction, settings.f_min, settings.f_max)
    steady = spheres.span[:, 1] > spheres.span[:, 0]
    return {s: npd_levels(spheres, s, atmosphere, bands, tonal_f_max, absorption=absorption)
            for s in range(spheres.state_time.size)
            if steady[s] and np.linalg.norm(spheres.velocity[s]) > NPD_MIN_SPEED}


def op_mode(velocity) -> str:
    """The NPD op mode of a flight condition of ``velocity`` (3,) [m/s]: ``"D"`` (departure, climbing) or ``"A"``
    (approach, descending) when its flight-path angle exceeds :data:`LEVEL_ANGLE` either way, else ``"X"`` (level
    flyover, AEDT's helicopter op mode)."""
    v = np.asarray(velocity, dtype=float)
    gamma = math.atan2(float(v[2]), float(np.hypot(v[0], v[1])))
    return "X" if abs(gamma) < LEVEL_ANGLE else ("D" if gamma > 0 else "A")


def npd_anp_rows(spheres: SourceSpheres, case_npd: dict, atmosphere: Atmosphere, settings: AcousticSettings,
                 tonal_f_max: float, name: str) -> list[list]:
    """The rows of ``npd_anp.csv`` (:func:`rotornoise.io.anp.anp_npd_rows`): every flight condition with forward
    speed at the SAE AIR 1845 reference atmosphere (:func:`rotornoise.vehicle.sphere_propagation
    .npd_reference_atmosphere`, ISO 9613-1 absorption; NPD ID suffix ``_AIR1845``) and, from ``case_npd``
    (:func:`_npd_states` in the case's atmosphere), in the case's (``_CASE``); power setting: the rotor speed
    [rpm]."""
    reference = _npd_states(spheres, npd_reference_atmosphere(atmosphere), settings, tonal_f_max, absorption=True)
    conditions = []
    for label, table in (("AIR1845", reference), ("CASE", case_npd)):
        for s, npd in table.items():
            conditions.append({"atmosphere": label, "op_mode": op_mode(spheres.velocity[s]),
                               "power_setting": 60.0 * float(spheres.rotation_frequency[s]),
                               "levels": {k: v for k, v in npd.items() if k != "distance"}})
    return anp_npd_rows(safe_file_name(name), conditions)


def npd_table(spheres: SourceSpheres, atmosphere: Atmosphere, settings: AcousticSettings, tonal_f_max: float,
              states: dict | None = None) -> dict:
    """Noise-power-distance table of every flight condition with forward speed
    (:func:`rotornoise.vehicle.sphere_propagation.npd_levels`: SEL and LAmax against distance, left / centre /
    right), as columns for ``npd.csv``; ``states``: those levels already computed (:func:`_npd_states`)."""
    if states is None:
        states = _npd_states(spheres, atmosphere, settings, tonal_f_max, settings.absorption)
    rows: dict = {}
    for s, npd in states.items():
        n = npd["distance"].size
        columns = {"state": np.full(n, s), "speed_m_s": np.full(n, float(np.linalg.norm(spheres.velocity[s]))),
                   "climb_m_s": np.full(n, float(spheres.velocity[s][2])), "distance_ft": npd["distance"] / FOOT,
                   "distance_m": npd["distance"]}
        columns.update({f"{k}_dBA": v for k, v in npd.items() if k != "distance"})
        for k, v in columns.items():
            rows.setdefault(k, []).extend(np.asarray(v).tolist())
    return rows


MIRROR_RTOL = 1e-9  # spheres symmetric about the body x-z plane to this share of their largest value
MIRROR_ABS_M = 1e-6  # [m] a flight in the plane y = y0, and observers paired by their mirror image, to this


def mirror_plane(flight, spheres: SourceSpheres) -> float | None:
    """The plane ``y = y0`` [m] (earth frame) about which the map's source is mirror symmetric, or None: the
    centre of mass stays in it (position y within :data:`MIRROR_ABS_M`, no sideways velocity), the body x-z plane
    lies in it (roll and yaw, roll and yaw rates, the states' attitudes: none, to 1e-12), and every state's sphere is
    symmetric about the body x-z plane (``X(theta, -phi) = X(theta, phi)`` for the tones, ``B`` for the broadband, to
    :data:`MIRROR_RTOL` of the state's largest value: for a vehicle whose rotors mirror each other, cw opposite ccw,
    as the footprint quadcopter's). Then an observer at ``(x, 2 y0 - y, z)`` hears what one at ``(x, y, z)`` hears,
    to round-off."""
    traj = flight.trajectory
    y = np.asarray(traj.position, dtype=float)[:, 1]
    flat = (np.ptp(y) <= MIRROR_ABS_M and np.all(np.abs(np.asarray(traj.velocity_earth)[:, 1]) <= 1e-12)
            and np.all(np.abs(np.asarray(traj.euler)[:, [0, 2]]) <= 1e-12)
            and np.all(np.abs(np.asarray(traj.rates)[:, [0, 2]]) <= 1e-12)
            and np.all(np.abs(spheres.attitude[:, [0, 1, 1, 2], [1, 0, 2, 1]]) <= 1e-12))
    if not flat:
        return None
    mirror = (-np.arange(spheres.azimuth.size)) % spheres.azimuth.size  # the azimuth index of -phi
    for values in (spheres.tonal, spheres.broadband):
        if values is None:
            continue
        scale = np.max(np.abs(values), axis=(1, 2, 3), keepdims=True)
        if np.any(np.abs(values - values[:, :, mirror]) > MIRROR_RTOL * np.maximum(scale, 1e-300)):
            return None
    return float(np.mean(y))


def mirror_representatives(positions, y0: float) -> np.ndarray:
    """For each observer, the observer whose levels it takes: its mirror image about ``y = y0`` [m] when that is
    an observer of the map (to :data:`MIRROR_ABS_M`) on the side ``y > y0``, else itself (the side ``y >= y0``,
    observers without an image)."""
    pos = np.asarray(positions, dtype=float)
    image = pos * np.array([1.0, -1.0, 1.0]) + np.array([0.0, 2.0 * y0, 0.0])
    keys = np.round(np.vstack([pos, image]) / MIRROR_ABS_M).astype(np.int64)  # both on one 1e-6 m lattice
    ids = np.unique(keys, axis=0, return_inverse=True)[1].ravel()
    owner = np.full(ids.max() + 1, -1)
    owner[ids[:pos.shape[0]]] = np.arange(pos.shape[0])  # the observer at each lattice point
    found = owner[ids[pos.shape[0]:]]  # the observer at each observer's image, -1 where there is none
    rep = np.arange(pos.shape[0])
    take = (pos[:, 1] < y0 - MIRROR_ABS_M) & (found >= 0)
    rep[take] = found[take]
    return rep


def _chunks(n: int, n_workers: int, n_times: int, per: int | None = None) -> list[np.ndarray]:
    """Observer chunks: ``per`` observers, or at least CHUNKS_PER_WORKER per worker and at most MAX_PAIRS
    observer-times each."""
    if per is None:
        per = max(1, min(int(math.ceil(n / (CHUNKS_PER_WORKER * n_workers))), MAX_PAIRS // max(n_times, 1)))
    return [np.arange(a, min(a + per, n)) for a in range(0, n, per)]


def sphere_map(case, flight, out: str | Path, settings: MapSettings | None = None,
               spheres: SphereSettings | None = None, observers: Observers | None = None) -> NoiseMap:
    """The noise map of a flown case at its observers by source spheres (module docstring): writes
    ``spheres.nc``, ``npd.csv`` (:func:`npd_table`), ``npd_anp.csv`` (:func:`npd_anp_rows`), ``noise_map.nc`` (the variables of :func:`rotornoise.chain.maps.flight_map` and
    ``sphere_limits``) and ``noise_map_stats.json`` into ``out``.

    Parameters
    ----------
    case : VehicleCase
        The case (atmosphere, acoustics).
    flight : ManoeuvreResult
        Its flight.
    out : str or Path
        Output folder.
    settings : MapSettings, optional
        Workers, scheduler, memory limit, ``chunk_observers``, ``window_db`` (``resume``, ``skip_below_db`` and
        ``pressure`` belong to the direct path and are refused).
    spheres : SphereSettings, optional
        Radius and resolution (the ground: ``case.acoustics``, hard or Delany-Bazley).
    observers : Observers, optional
        Stationary observers [m] (default: the case's).
    """
    import xarray as xr

    settings = MapSettings() if settings is None else settings
    spheres = SphereSettings() if spheres is None else spheres
    for key, flag in (("resume", "--resume"), ("skip_below_db", "--skip-below"), ("pressure", "--pressure")):
        if getattr(settings, key):
            raise InputError(f"{flag} belongs to the direct path of noise maps: add --direct", source=flag)
    observers = case.observers if observers is None else observers
    if observers.kind != "stationary":
        raise InputError("a noise map is computed at stationary observers (a ground grid)", source="[observers]")
    out = Path(out)
    t_total = time.perf_counter()
    atmosphere, acoustics = case.atmosphere, case.acoustics
    layout = record_window(flight, observers, atmosphere, acoustics)
    positions = observers.position
    n = observers.n
    windows = None
    if settings.window_db is not None:
        windows = window_indices(layout, *emission_windows(flight, positions, atmosphere, settings.window_db))
    f_top = _tonal_f_max(flight, atmosphere, acoustics)
    from rotornoise.signal.psychoacoustics import iso532_band_index

    try:
        iso532_band_index(fractional_octave_bands(acoustics.band_fraction, acoustics.f_min, acoustics.f_max))
    except InputError as exc:
        log.warning("%s: the map has no loudness, sharpness or annoyance: %s", case.name, exc)
    stats = {"method": "spheres", "observers": n, "record_s": layout.t_end - layout.t_start, "chunks": [],
             "reused_chunks": 0}
    check_worker_memory(settings, layout, flight)  # before a cluster starts (rotornoise.chain.maps)
    with open_client(settings.workers, settings.scheduler, settings.memory_limit) as client:
        n_workers = 1 if client is None else worker_count(client)
        stats["workers"] = n_workers
        t0 = time.perf_counter()
        src = compute_spheres(flight, atmosphere, acoustics, spheres, client)
        stats["spheres_s"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        n_times = int(math.ceil(layout.n_samples / layout.hop)) * SUBSAMPLES
        y0 = mirror_plane(flight, src) if spheres.mirror else None
        rep = np.arange(n) if y0 is None else mirror_representatives(positions, y0)
        computed = np.unique(rep)
        stats["mirrored_observers"] = int(n - computed.size)
        if y0 is not None:
            log.info("%s: the flight and its spheres are mirror symmetric about y = %.6g m: %d of %d observers take "
                     "the levels of their mirror image", case.name, y0, n - computed.size, n)
        groups = [computed[g] for g in _chunks(computed.size, n_workers, n_times, settings.chunk_observers)]
        acoustic = replace(acoustics, t_start=layout.t_start, t_end=layout.t_end)

        def args(g):
            own = None if windows is None else (windows[0][g], windows[1][g])
            return (positions[g], g, layout, atmosphere, acoustic, f_top, acoustics.ground_flow_resistivity, own)

        def sphere_files():
            """spheres.nc and the NPD tables (on a cluster, written here while the workers propagate)."""
            start = time.perf_counter()
            write_netcdf(out / SPHERES_FILE, spheres_dataset(src, case.name))
            npd_states = _npd_states(src, atmosphere, acoustics, f_top, acoustics.absorption)
            if npd_states:
                write_table(out / NPD_FILE, npd_table(src, atmosphere, acoustics, f_top, npd_states))
                write_anp_npd(out / NPD_ANP_FILE,
                              npd_anp_rows(src, npd_states, atmosphere, acoustics, f_top, case.name))
            stats["npd_s"] = time.perf_counter() - start

        if client is None:
            sphere_files()
            t0 = time.perf_counter()
            results = [sphere_chunk(src, flight, *args(g)) for g in groups]
        else:
            # the propagation reads the total broadband, not its mechanisms (a third of the spheres' bytes)
            remote_src, remote_flight = client.scatter([replace(src, mechanisms={}), flight], broadcast=True)
            futures = [client.submit(logged_call, sphere_chunk, remote_src, remote_flight, *args(g), pure=False)
                       for g in groups]
            sphere_files()
            results = gather_logged(client, futures)
        stats["propagation_s"] = time.perf_counter() - t0
    stats["chunks"] = [r[1] for r in results]
    levels = xr.concat([r[0] for r in results], dim="observer").sortby("observer")
    if computed.size < n:  # the mirrored observers take their images' levels
        levels = levels.sel(observer=rep).assign_coords(observer=np.arange(n))
    sigma = acoustics.ground_flow_resistivity
    fingerprint = case_fingerprint(case, {"method": "spheres", "radius": spheres.radius, "step": spheres.step,
                                          "azimuth_step": spheres.azimuth_step, "mirror": spheres.mirror,
                                          "state_tolerance_db": spheres.state_tolerance_db,
                                          "refine_tolerance_db": spheres.refine_tolerance_db,
                                          "window_db": settings.window_db, "observers": n, "ground": sigma})
    variables = {k: (levels[k].dims, levels[k].values, dict(levels[k].attrs))
                 for k in ("LAmax", "SEL", "t_LAmax", "EPNL", "LA", "SPL", "sphere_limits", *_PSYCHOACOUSTIC_VARIABLES)
                 if k in levels}
    attrs = {"case": case.name, "fingerprint": fingerprint, "method": "spheres", "sphere_radius_m": spheres.radius,
             "record_start_s": layout.t_start, "record_end_s": layout.t_end, "skip_below_db": -1.0,
             "window_db": -1.0 if settings.window_db is None else float(settings.window_db),
             "ground": ("none" if not acoustics.ground_reflection else "hard" if sigma is None else
                        f"Delany-Bazley, flow resistivity {sigma:g} Pa s/m^2")}
    if computed.size < n:
        attrs["mirror_plane_y_m"] = y0  # the observers beyond it took their images' levels (mirror_plane)
    return write_noise_map(out, variables, np.ones(n, dtype=np.int8), positions, levels["window"], attrs,
                           "rotornoise: noise map (source spheres)", stats, t_total)


def noise_map(case, out: str | Path, settings: MapSettings | None = None, spheres: SphereSettings | None = None,
              direct: bool = False, progress: bool = False):
    """Fly a vehicle case once and compute its noise map, by source spheres (:func:`sphere_map`, steady and
    quasi-steady flight conditions) or, with ``direct``, the case's ``[acoustics] map_method = "direct"``, or a
    flight whose rotors do not all turn at one speed (logged), by the time-domain chain at every observer
    (:func:`rotornoise.chain.maps.flight_map`); returns ``(FlightRun, NoiseMap)``."""
    from rotornoise.chain.manoeuvre import fly_case
    from rotornoise.chain.maps import flight_map
    from rotornoise.chain.spheres import one_speed

    run = fly_case(case, noise=False, progress=progress)
    if not (direct or case.acoustics.map_method == "direct"):
        if one_speed(run.flight):
            return run, sphere_map(case, run.flight, out, settings, spheres)
        log.warning("%s: the rotors do not all turn at one speed (one period of the vehicle's tones, which source "
                    "spheres need): the map is computed by the direct time-domain chain", case.name)
    return run, flight_map(case, run.flight, out, settings)
