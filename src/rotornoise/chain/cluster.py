"""The Dask cluster a map or a sweep runs on (docs/maps.md): a client of an existing scheduler given by address, or a
new LocalCluster of single-threaded worker processes, closed on exit (``--workers``, ``--scheduler``,
``--memory-limit`` of ``run --map`` and ``sweep``).

Every task limits BLAS (threadpoolctl) and numba to one thread (:func:`single_threaded`): the cluster already
runs one task per core, and the numba kernels' own ``prange`` threads would otherwise oversubscribe the cores.

Local workers are started with glibc's heap trimming and mmap threshold raised (:data:`WORKER_ENVIRON`, through
``distributed.nanny.pre-spawn-environ``). Dask's default ``MALLOC_TRIM_THRESHOLD_ = 65536`` hands freed memory back
to the kernel at once, so every large temporary of the F1A and BPM stages is faulted in afresh: measured on this
machine's map benchmark, a third of the CPU time was system time and one worker took 20.0 s instead of 11.3 s for
the same 8 chunks (docs/maps.md). The cost is that a worker's resident memory stays near its peak.
"""

from __future__ import annotations

import logging
import os
from contextlib import contextmanager

from rotornoise.errors import InputError
from rotornoise.logs import captured, replay

__all__ = ["DEFAULT_MEMORY_LIMIT", "WORKER_ENVIRON", "open_client", "single_threaded", "worker_count", "logged_call",
           "gather_logged", "lost_worker_error"]

GIB = 1024**3
DEFAULT_MEMORY_LIMIT = 2 * GIB  # bytes per worker; two workers use 4 GiB of this machine's 23 GiB
WORKER_ENVIRON = {"MALLOC_TRIM_THRESHOLD_": GIB,  # keep freed heap memory in the process
                  "MALLOC_MMAP_THRESHOLD_": 32 * 1024**2}  # large arrays from the heap (glibc's maximum)


def single_threaded():
    """Context limiting BLAS (threadpoolctl) and numba to one thread."""
    from threadpoolctl import threadpool_limits

    try:
        import numba

        numba.set_num_threads(1)
    except (ImportError, ValueError):  # numba without a threading layer: nothing to limit
        pass
    return threadpool_limits(limits=1)


@contextmanager
def open_client(workers: int | None = None, scheduler: str | None = None, memory_limit: int = DEFAULT_MEMORY_LIMIT):
    """A ``distributed.Client`` of the cluster at ``scheduler`` or of a new LocalCluster of ``workers`` processes
    (None: the machine's cores), one thread each, ``memory_limit`` bytes each; yields None for ``workers = 0``
    without a scheduler (serial, in this process). A cluster started here is closed on exit, its worker processes
    included.

    Parameters
    ----------
    workers : int or None
        Local worker processes.
    scheduler : str or None
        Address of a running Dask scheduler (``tcp://host:8786``); its workers need rotornoise.
    memory_limit : int
        Memory per local worker [bytes].
    """
    if scheduler is None and workers == 0:
        yield None
        return
    from distributed import Client, LocalCluster

    if scheduler is not None:
        with Client(scheduler) as client:
            yield client
        return
    import dask

    n = workers or os.cpu_count() or 1
    environ = {**dask.config.get("distributed.nanny.pre-spawn-environ", {}), **WORKER_ENVIRON}
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, memory_limit=int(memory_limit),
                               dashboard_address=":0", silence_logs=logging.ERROR)
    with cluster, Client(cluster) as client:
        try:
            yield client
        finally:
            _quiet_shutdown(client)


def _silence_distributed_logs():
    """On a worker about to be closed: its ``distributed`` loggers above CRITICAL, so that the heartbeat it may
    still send to a scheduler already closing ("Failed to communicate with scheduler during heartbeat", a
    traceback) does not reach the command's stderr."""
    for name in ["distributed", *(n for n in logging.root.manager.loggerDict if n.startswith("distributed."))]:
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


def _quiet_shutdown(client):
    """Before a LocalCluster started here is closed: :func:`_silence_distributed_logs` on its workers (the
    shutdown race of a worker's heartbeat; a lost worker was already reported by :func:`gather_logged`)."""
    try:
        client.run(_silence_distributed_logs)
    except Exception:  # noqa: BLE001 - a worker already gone needs no silencing; closing goes on regardless
        pass


def worker_count(client) -> int:
    """Workers of a client's cluster (at least 1)."""
    return max(1, len(client.scheduler_info().get("workers", {})))


def logged_call(fn, *args):
    """Run ``fn(*args)`` (a task on a Dask worker) with its log records collected (:func:`rotornoise.logs.captured`):
    returns ``(result, records)`` for :func:`gather_logged`, which replays them in the command's process, where its
    filters apply (a notice once per command, none under ``--quiet``)."""
    with captured() as records:
        result = fn(*args)
    return result, records


def lost_worker_error(exc: Exception) -> InputError:
    """The one error line for a worker lost on the way (Dask restarts one above its memory limit; "Stream is
    closed", a cancelled or killed task), naming the options to change."""
    return InputError(f"the Dask cluster lost a worker or its connection ({type(exc).__name__}: {exc}); a worker "
                      f"above its memory limit is restarted by Dask: raise --memory-limit, or use fewer --workers "
                      f"or --chunk-observers", source="--memory-limit")


def gather_logged(client, futures) -> list:
    """The results of :func:`logged_call` futures in order, their log records replayed here; a lost worker is
    :func:`lost_worker_error`."""
    from distributed import CancelledError
    from distributed.comm import CommClosedError
    from distributed.scheduler import KilledWorker

    try:
        pairs = client.gather(futures)
    except (CommClosedError, CancelledError, KilledWorker) as exc:
        raise lost_worker_error(exc) from None
    for _, records in pairs:
        replay(records)
    return [result for result, _ in pairs]
