"""Running a campaign: each run flies and writes its own result; Dask (or a plain loop) runs them.

A run's result is in ``results.sqlite`` the moment it finishes, written by the worker that flew
it, so killing the campaign loses nothing finished and running it again flies only the runs
without a result. The run function records the flight's exceptions as failed runs; a worker that
dies is retried by Dask on another, and after ``KilledWorker`` the client records "worker died".
"""

from __future__ import annotations

import logging
import os
import socket
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from octospar.errors import InputError
from octospar.params import from_dict
from octospar.studies.campaign import store
from octospar.studies.campaign.outcome import judge
from octospar.studies.campaign.runs import Run
from octospar.studies.flights import fly

#: metrics every run keeps besides the spec's own
ALWAYS_KEPT = ("end_reason", "collided", "collision_time_s", "distance_m", "sim_time_s", "wall_time_s",
               "fault_time_s", "fault_detection_time_s", "fault_detected_rotor", "fault_detected_at_s")  # fmt: skip
RESULTS = "results.sqlite"
#: how long ``--scheduler`` waits for the scheduler [s]
CONNECT_TIMEOUT_S = 5.0

RunFunction = Callable[[Run, str, Sequence[str]], dict[str, Any]]


def describe(exc: BaseException) -> str:
    """One line naming an exception: its type and message."""
    return f"{type(exc).__name__}: {' '.join(str(exc).split())}"[:500]


def result_row(run: Run, *, metrics: dict[str, Any] | None = None, error: str | None = None,
               wall_s: float = 0.0) -> dict[str, Any]:  # fmt: skip
    """The ``results`` row of a run; success as the run's outcome rule judges it (:func:`~.outcome.judge`)."""
    success = judge(run.config, run.outcome, metrics, error).success
    return {"key": run.key, "run_index": run.index, "cell": run.cell, "draws": run.draws, "seed": run.seed,
            "success": int(success), "error": error, "metrics": metrics, "wall_s": wall_s,
            "worker": f"{socket.gethostname()}:{os.getpid()}", "finished_at": time.time()}  # fmt: skip


def execute_run(run: Run, db: str, metrics: Sequence[str] = ()) -> dict[str, Any]:
    """Fly one run and store its result in ``db``; the flight's exceptions become a failed run.

    Parameters
    ----------
    db
        Path of ``results.sqlite`` (reachable from the worker).
    metrics
        Metric keys kept besides :data:`ALWAYS_KEPT`; a key the flight lacks is kept as null.

    Returns
    -------
    dict
        The row (as :func:`result_row`).
    """
    t0 = time.perf_counter()
    try:
        f = run.flight
        m = fly(from_dict(run.config), f["scenario"], disturbance=f["disturbance"], geometry=f["geometry"],
                seed=run.seed, duration_s=f["duration_s"]).metrics  # fmt: skip
        kept = {k: m.get(k) for k in dict.fromkeys((*ALWAYS_KEPT, *metrics))}
        row = result_row(run, metrics=kept, wall_s=time.perf_counter() - t0)
    except Exception as exc:
        row = result_row(run, error=describe(exc), wall_s=time.perf_counter() - t0)
    store.record(db, row)
    return row


@dataclass
class CampaignRun:
    """What one invocation did: the spec's runs, their stored results, and timings [s]."""

    folder: Path
    runs: list[Run]
    results: dict[str, dict[str, Any]]
    skipped: int
    executed: int
    wall_time_s: float
    startup_s: float

    @property
    def runs_per_minute(self) -> float | None:
        """Runs flown by this invocation per minute of its wall time [1/min]."""
        return 60.0 * self.executed / self.wall_time_s if self.executed and self.wall_time_s > 0 else None


#: set it (``spawn``, ``forkserver``) to choose how local workers start; by default they are forked on Linux
MP_METHOD_ENV = "DASK_DISTRIBUTED__WORKER__MULTIPROCESSING_METHOD"


@contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None) -> Iterator[Any]:
    """A ``distributed.Client``: of a new local cluster of ``workers`` processes, or of ``scheduler``.

    Raises
    ------
    InputError
        The scheduler cannot be reached within :data:`CONNECT_TIMEOUT_S`.
    """
    os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "warning")  # the workers' log level, inherited
    from distributed import Client, LocalCluster

    logging.getLogger("distributed").setLevel(logging.WARNING)
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot connect to {scheduler} ({describe(exc)})", "scheduler") from None
        with client:
            yield client
        return
    import dask

    n = workers if workers is not None else os.cpu_count() or 1
    # one task at a time on each worker: a worker that dies takes no queued run with it
    settings: dict[str, Any] = {"distributed.scheduler.worker-saturation": 1.0,
                                # a worker's statistical profiler samples every thread's stack each 10 ms and its
                                # event loop wakes each 20 ms: both take the GIL from the flight, which ran 12 %
                                # slower on one worker than in this process and 48 % slower on each of two
                                "distributed.worker.profile.enabled": False,
                                "distributed.admin.tick.interval": "1s",
                                # the nannies' and workers' memory checks (10 a second each) and their system
                                # monitors (for dashboards; we start none) took 0.4 s of CPU from the
                                # flights in a 21 s two-worker study; a runaway worker is still stopped
                                "distributed.worker.memory.monitor-interval": "1s",
                                "distributed.admin.system-monitor.interval": "5s"}  # fmt: skip
    if sys.platform == "linux" and MP_METHOD_ENV not in os.environ:
        # forked workers start with octospar imported and its functions built: a spawned one spends its
        # first second importing, which was a fifth of a short campaign's time on two workers
        settings["distributed.worker.multiprocessing-method"] = "fork"
    with dask.config.set(settings):
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
            with Client(cluster) as client:
                yield client


def run_campaign(runs: list[Run], folder: Path, *, metrics: Sequence[str] = (), workers: int | None = None,
                 scheduler: str | None = None, max_runs: int | None = None,
                 on_start: Callable[[int], None] | None = None, on_result: Callable[[dict[str, Any]], None] | None = None,
                 run_fn: RunFunction = execute_run) -> CampaignRun:  # fmt: skip
    """Fly the runs without a result in ``folder/results.sqlite``.

    Parameters
    ----------
    workers
        Local Dask worker processes (default: one per CPU); 0 flies the runs here, one after another.
    scheduler
        Address of a running Dask scheduler (``tcp://host:port``) to use instead of a local cluster;
        its workers must see ``folder``.
    max_runs
        Fly at most this many of the runs still to do.
    on_start, on_result
        Called with the number of runs to fly, and with each result row as it comes in.
    run_fn
        The run function (:func:`execute_run`); it must store its row itself.
    """
    folder.mkdir(parents=True, exist_ok=True)
    db = (folder / RESULTS).resolve()
    store.init(db)
    done = store.keys(db)
    pending = [r for r in runs if r.key not in done]
    skipped = len(runs) - len(pending)
    pending = pending[:max_runs] if max_runs is not None else pending
    notify = on_result or (lambda row: None)
    if on_start is not None:
        on_start(len(pending))
    t0 = time.perf_counter()
    startup = 0.0
    if pending and workers == 0 and scheduler is None:
        for run in pending:
            notify(run_fn(run, str(db), metrics))
    elif pending:
        with dask_client(workers, scheduler) as client:
            startup = time.perf_counter() - t0
            _on_dask(client, pending, str(db), metrics, run_fn, notify)
    wall = time.perf_counter() - t0
    stored = store.load(db)
    results = {r.key: stored[r.key] for r in runs if r.key in stored}
    return CampaignRun(folder, runs, results, skipped, len(pending), wall, startup)


def _on_dask(client: Any, pending: list[Run], db: str, metrics: Sequence[str], run_fn: RunFunction,
             notify: Callable[[dict[str, Any]], None]) -> None:  # fmt: skip
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    futures = client.map(run_fn, pending, db=db, metrics=list(metrics), pure=False)
    run_of = {f.key: run for f, run in zip(futures, pending)}
    for future in as_completed(futures):
        run = run_of[future.key]
        try:
            row = future.result()
        except KilledWorker:
            row = result_row(run, error="worker died")
            store.record(db, row)
        except Exception as exc:  # the run function itself failed (it records the flight's errors)
            row = result_row(run, error=describe(exc))
            store.record(db, row)
        future.release()
        notify(row)
