"""A co-design study's flights on Dask: one task per flight, a trial told when its last flight is back."""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from typing import Any

from octospar.codesign.objectives import fly_part
from octospar.studies.campaign.runner import describe


def on_dask(client: Any, todo: int, slots: int, ask: Callable[[], list[dict[str, Any]] | None],
             told: Callable[[int, list[dict[str, Any]]], None]) -> None:  # fmt: skip
    """Ask ``todo`` trials, one Dask task per flight, one flight queued beyond ``slots`` busy workers."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    logging.getLogger("distributed").setLevel(logging.ERROR)
    owner: dict[str, tuple[int, int]] = {}
    waiting: dict[int, list[dict[str, Any] | None]] = {}
    queue = as_completed()
    asked = pending = 0

    def top_up() -> None:
        nonlocal asked, pending
        while asked < todo and pending <= slots:
            asked += 1
            flights = ask()
            if flights is None:
                continue
            number = flights[0]["trial"]
            waiting[number] = [None] * len(flights)
            for i, part in enumerate(flights):
                future = client.submit(fly_part, part, pure=False)
                owner[future.key] = (number, i)
                queue.add(future)
            pending += len(flights)

    top_up()
    for future in queue:
        number, i = owner.pop(future.key)
        try:
            result = future.result()
        except Exception as exc:  # KilledWorker: the worker died (after Dask's retries)
            reason = "worker died" if isinstance(exc, KilledWorker) else describe(exc)
            result = {"kind": "error", "rotor": None, "seed": None, "value": math.nan, "end_reason": reason,
                      "wall_s": 0.0}  # fmt: skip
        future.release()
        pending -= 1
        waiting[number][i] = result
        if all(r is not None for r in waiting[number]):
            told(number, [r for r in waiting.pop(number) if r is not None])
        top_up()
