"""What two processes get from this machine at all: the ceiling on any 2-worker speed-up."""

from __future__ import annotations

import multiprocessing
import statistics
import time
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


def machine_case(n: int = 20_000_000, repeats: int = 3) -> dict[str, Any]:
    """Speed-up of two processes running the same loop at once over one running it alone.

    Returns
    -------
    dict
        ``interpreted_speedup`` and ``compiled_speedup`` [-]: 2 x (time alone) / (time of each of two
        at once), medians over ``repeats``; 2.0 would be two independent cores. Python-heavy work
        (our flights, trials, runs) is bounded by the interpreted figure.
    """
    ctx = multiprocessing.get_context("spawn")
    out: dict[str, Any] = {"iterations": n, "repeats": repeats}
    with ctx.Pool(2) as pool:
        for name, fn in (("interpreted", _interpreted), ("compiled", _compiled)):
            ratios = []
            for _ in range(repeats):
                alone = pool.apply(fn, (n,))
                both = max(pool.starmap(fn, [(n,), (n,)], chunksize=1))
                ratios.append(2 * alone / both)
            out[f"{name}_speedup"] = statistics.median(ratios)
    return out
