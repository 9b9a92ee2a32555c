"""What two processes get from this machine at all: the ceiling on any 2-worker speed-up."""

from __future__ import annotations

import multiprocessing
import statistics
import time
from collections.abc import Callable
from typing import Any


def _interpreted(n: int) -> float:
    """Wall time [s] of an interpreted Python loop of ``n`` additions."""
    t0, total = time.perf_counter(), 0
    for i in range(n):
        total += i
    return time.perf_counter() - t0


def _compiled(n: int) -> float:
    """Wall time [s] of the same additions in one C call (``sum(range(n))``)."""
    t0 = time.perf_counter()
    sum(range(n))
    return time.perf_counter() - t0


def pair_speedup(fn: Callable[..., float], args: tuple, warm: tuple | None = None) -> float:
    """2 x (time alone) / (time of each of two at once) of ``fn(*args)``, which returns its own wall time [s],
    in two fresh processes (``warm``: arguments of a first call in each, to import and build)."""
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        if warm is not None:
            pool.starmap(fn, [warm, warm], chunksize=1)
        alone = pool.apply(fn, args)
        both = max(pool.starmap(fn, [args, args], chunksize=1))
    return 2 * alone / both


def machine_case(n: int = 20_000_000, repeats: int = 3) -> dict[str, Any]:
    """Speed-up of two processes running the same loop at once over one running it alone.

    Returns
    -------
    dict
        ``interpreted_speedup`` and ``compiled_speedup`` [-]: :func:`pair_speedup` of each loop, medians
        over ``repeats``; 2.0 would be two independent cores. Python-heavy work (our flights, trials,
        runs) is bounded by the interpreted figure.
    """
    out: dict[str, Any] = {"iterations": n, "repeats": repeats}
    for name, fn in (("interpreted", _interpreted), ("compiled", _compiled)):
        out[f"{name}_speedup"] = statistics.median(pair_speedup(fn, (n,)) for _ in range(repeats))
    return out
