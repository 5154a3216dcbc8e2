"""Cost model of noise maps (docs/maps.md): time per observer-second of flight, its scaling with observers and
duration, 1 vs 2 workers, peak memory per worker, for the quadcopter of examples/footprint (4 DJI 9443 rotors,
32 steps per revolution, 0.5 s windows, hard ground) flying shortened versions of the footprint pass.

    PYTHONPATH=src python benchmarks/bench_maps.py [--durations 1.5 3] [--observers 4 16] [--workers 2]
        [--speedup-observers 32] [--skip-fit] [--spheres N [--direct-observers 2] [--cli]]

Fits ``t = a T + b n T`` (``T`` flight seconds, ``n`` observers): ``a`` the per-second cost of building the
sources (shared by the observers of a chunk), ``b`` the cost per observer-second. Prints one JSON line per
measurement and the fit.

The speed-up compares 1 and N workers on the same map in the same run, each on a LocalCluster that is started and
warmed before the clock starts (every worker imports rotornoise and loads the numba kernels from their disk
cache: 3-8 s per worker process here, a fixed cost of a cluster, not of a map), with at least 4 chunks per
worker so that the last chunks do not leave a worker idle. It reports the workers' busy fraction (sum of the
chunks' task times over workers x wall time) and the round trip of an empty task (the per-task overhead), and
the load average, since this machine is shared.

``--spheres N`` (issue 27) times the sphere path (:func:`rotornoise.chain.sphere_maps.sphere_map`) of
examples/footprint/footprint.toml (the 60 s pass with climb-out) on an N x N grid over its 400 m x 400 m, the whole
process from the flight on (cluster start, spheres, propagation, files), and in the same run the direct path's
cost per observer-second on ``--direct-observers`` observers of the same flight (one process), so the two costs per
observer-second are compared on the same machine at the same moment; ``--cli`` first times the shipped example's
whole process, ``rotornoise run examples/footprint/footprint.toml --map`` (40 000 observers, its plots and report).
"""

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from rotornoise.acoustics.observers import Observers
from rotornoise.case import load_case
from rotornoise.chain.manoeuvre import fly_case
from rotornoise.chain.maps import MapSettings, flight_map, observer_bytes, record_window

CASE = Path(__file__).resolve().parents[1] / "examples" / "footprint" / "footprint_small.toml"
FOOTPRINT = CASE.with_name("footprint.toml")


def _case(duration):
    base = load_case(CASE)
    return base.replace(manoeuvre={"duration_s": duration, "position_m": [-5.0 * duration, 0.0, 20.0],
                                   "velocity": {"t_s": [0.0, duration], "m_s": [[10.0, 0.0, 0.0], [10.0, 0.0, 0.0]]},
                                   "attitude": {"t_s": [0.0, duration], "deg": [[0.0, 8.0, 0.0], [0.0, 8.0, 0.0]]}})


def _grid(n):
    k = int(round(np.sqrt(n)))
    return Observers.grid([-30.0, -30.0, 1.2], [60.0 / (k - 1), 0, 0], [0, 60.0 / (k - 1), 0], k, k)


def _warm(case_path, duration):
    """On a worker: import the chain and run one tiny map chunk (loads the numba kernels)."""
    from rotornoise.chain.maps import compute_chunk

    case = _case(duration)
    flight = fly_case(case, noise=False).flight
    obs = _grid(4)
    layout = record_window(flight, obs, case.atmosphere, case.acoustics)
    from dataclasses import replace

    acoustics = replace(case.acoustics, t_start=layout.t_start, t_end=layout.t_end)
    compute_chunk(flight, obs.position[:1], np.arange(1), case.atmosphere, acoustics)
    return os.getpid()


def _round_trip(client, n=20):
    t0 = time.perf_counter()
    for _ in range(n):
        client.submit(os.getpid, pure=False).result()
    return (time.perf_counter() - t0) / n


def speedup(case, flight, obs, workers, tmp):
    """Wall time of the same map on 1 and ``workers`` warmed LocalCluster workers."""
    from rotornoise.chain.cluster import open_client

    per_chunk = max(1, obs.n // (4 * workers))
    timing = {}
    for w in (1, workers):
        with open_client(workers=w) as client:
            client.run(_warm, str(CASE), 1.0)
            overhead = _round_trip(client)
            load0 = os.getloadavg()[0]
            t0 = time.perf_counter()
            m = flight_map(case, flight, tmp / f"w{w}", MapSettings(scheduler=client.scheduler.address,
                                                                    chunk_observers=per_chunk), observers=obs)
            timing[w] = time.perf_counter() - t0
            busy = sum(c["wall_s"] for c in m.stats["chunks"])
            peak = max(c["peak_rss_bytes"] for c in m.stats["chunks"])
            print(json.dumps({"workers": w, "chunks": len(m.stats["chunks"]), "chunk_observers": per_chunk,
                              "wall_s": round(timing[w], 3), "busy_fraction": round(busy / (w * timing[w]), 3),
                              "task_round_trip_ms": round(1e3 * overhead, 2),
                              "peak_rss_per_worker_MiB": round(peak / 2**20, 1),
                              "load_avg_1min": [load0, os.getloadavg()[0]]}), flush=True)
    print(json.dumps({"speedup": round(timing[1] / timing[workers], 3), "load_avg": os.getloadavg(),
                      "cpus": os.cpu_count()}), flush=True)


def whole_process(tmp):
    """``rotornoise run examples/footprint/footprint.toml --map`` in a fresh process, timed from its start to its
    exit (import, flight, cluster, spheres, propagation, files, plots, report), and the CPU time of it and its
    worker processes."""
    import resource
    import subprocess
    import sys

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "from rotornoise.cli.main import console; console()", "run", str(FOOTPRINT),
                    "--map", "--out", str(tmp / "cli")], check=True, capture_output=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    stats = json.loads((tmp / "cli" / "noise_map_stats.json").read_text())
    print(json.dumps({"path": "whole process (rotornoise run footprint.toml --map)", "wall_s": round(wall, 2),
                      "cpu_s": round(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime, 1),
                      "map_s": round(stats["wall_s"], 2), "spheres_s": round(stats["spheres_s"], 2),
                      "propagation_s": round(stats["propagation_s"], 2), "observers": stats["observers"],
                      "load_avg_1min": os.getloadavg()[0]}), flush=True)


def spheres(n, workers, direct_observers, tmp, cli: bool = False):
    """The sphere path on the footprint's N x N grid against the direct path's cost per observer-second (with
    ``cli``, first the shipped example's whole process, :func:`whole_process`)."""
    from rotornoise.chain.sphere_maps import sphere_map

    if cli:
        whole_process(tmp)
    t0 = time.perf_counter()
    case = load_case(FOOTPRINT)
    flight = fly_case(case, noise=False).flight
    t_flight = time.perf_counter() - t0
    grid = Observers.grid([-200.0, -200.0, 1.2], [400.0 / (n - 1), 0, 0], [0, 400.0 / (n - 1), 0], n, n)
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    m = sphere_map(case, flight, tmp / "spheres", MapSettings(workers=workers), observers=grid)
    wall = time.perf_counter() - t0
    obs_s = grid.n * m.stats["record_s"]
    print(json.dumps({"path": "spheres", "observers": grid.n, "record_s": round(m.stats["record_s"], 2),
                      "flight_s": round(t_flight, 2), "map_wall_s": round(wall, 2),
                      "spheres_s": round(m.stats["spheres_s"], 2), "propagation_s": round(m.stats["propagation_s"], 2),
                      "s_per_observer_second": float(f"{wall / obs_s:.3g}"), "workers": workers,
                      "load_avg_1min": [load0, os.getloadavg()[0]]}), flush=True)
    few = Observers.points(grid.position[np.linspace(0, grid.n - 1, direct_observers).astype(int)])
    flight_map(case, flight, tmp / "warm", MapSettings(workers=0), observers=Observers.points(few.position[:1]))
    t0 = time.perf_counter()
    d = flight_map(case, flight, tmp / "direct", MapSettings(workers=0), observers=few)
    dwall = time.perf_counter() - t0
    per = dwall / (few.n * d.stats["record_s"])
    print(json.dumps({"path": "direct", "observers": few.n, "wall_s": round(dwall, 2),
                      "s_per_observer_second": float(f"{per:.3g}"),
                      "direct_estimate_for_the_grid_core_h": round(per * obs_s / 3600, 1),
                      "ratio_direct_over_spheres_per_observer_second": round(per / (wall * workers / obs_s), 0),
                      "load_avg_1min": os.getloadavg()[0]}), flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--durations", type=float, nargs="+", default=[1.5, 3.0])
    ap.add_argument("--observers", type=int, nargs="+", default=[4, 16])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--speedup-observers", type=int, default=16)
    ap.add_argument("--skip-fit", action="store_true")
    ap.add_argument("--spheres", type=int, metavar="N", help="time the sphere path on the footprint's N x N grid")
    ap.add_argument("--cli", action="store_true",
                    help="with --spheres: first time the whole 'rotornoise run footprint.toml --map' process")
    ap.add_argument("--direct-observers", type=int, default=2)
    args = ap.parse_args()
    rows = []
    tmp = Path(tempfile.mkdtemp(prefix="bench_maps_"))
    if args.spheres:
        spheres(args.spheres, args.workers, args.direct_observers, tmp, args.cli)
        return
    flights = {}
    for T in args.durations:
        case = _case(T)
        flights[T] = (case, fly_case(case, noise=False).flight)
    if not args.skip_fit:
        warm_case, warm_flight = flights[args.durations[0]]
        flight_map(warm_case, warm_flight, tmp / "warm", MapSettings(workers=0), observers=_grid(4))  # numba
        for T, (case, flight) in flights.items():
            for n in args.observers:
                obs = _grid(n)
                layout = record_window(flight, obs, case.atmosphere, case.acoustics)
                t0 = time.perf_counter()
                m = flight_map(case, flight, tmp / f"s{T}_{n}", MapSettings(workers=0), observers=obs)
                wall = time.perf_counter() - t0
                row = {"duration_s": T, "observers": obs.n, "record_s": m.stats["record_s"],
                       "wall_s": round(wall, 3),
                       "s_per_observer_second": round(wall / (obs.n * m.stats["record_s"]), 4),
                       "observer_bytes_model": observer_bytes(layout), "load_avg_1min": os.getloadavg()[0]}
                rows.append(row)
                print(json.dumps(row), flush=True)
        A = np.array([[r["record_s"], r["record_s"] * r["observers"]] for r in rows])
        (a, b), *_ = np.linalg.lstsq(A, np.array([r["wall_s"] for r in rows]), rcond=None)
        print(json.dumps({"fit_source_s_per_flight_s": round(float(a), 4),
                          "fit_s_per_observer_second": round(float(b), 4)}), flush=True)
    case, flight = flights[max(args.durations)]
    speedup(case, flight, _grid(args.speedup_observers), args.workers, tmp)


if __name__ == "__main__":
    main()
