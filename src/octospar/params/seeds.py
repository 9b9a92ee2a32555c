"""The evaluation protocol: seeds from :data:`EVALUATION_SEED_MIN` up are reserved for evaluation.

A seed that helped choose anything (a weight, a threshold, a tuning, a design) is never again held
out. So every path that chooses — ``octospar tune`` and its spec's ``objective.seeds``, the UKF grid
search (``tune-ukf --seed``) and any later calibration or co-design spec — refuses the reserved seeds,
and the held-out tables of ``docs/`` are flown on them. Flights, campaigns and ``tune --validate``
take any seed.
"""

from __future__ import annotations

from collections.abc import Iterable

#: the first seed reserved for evaluation
EVALUATION_SEED_MIN = 10_000


def is_reserved(seed: int) -> bool:
    """Whether ``seed`` is reserved for evaluation (``seed >= EVALUATION_SEED_MIN``)."""
    return seed >= EVALUATION_SEED_MIN


def reserved_message(seeds: Iterable[int]) -> str | None:
    """Why these seeds may not choose anything (None if none is reserved).

    Parameters
    ----------
    seeds
        Flight seeds that a tuning, calibration or search would fly.
    """
    bad = sorted({int(s) for s in seeds if is_reserved(int(s))})
    if not bad:
        return None
    shown = ", ".join(map(str, bad[:5])) + (", ..." if len(bad) > 5 else "")
    return (f"seed {shown} is reserved for evaluation (seeds >= {EVALUATION_SEED_MIN:,} are never used to choose "
            f"anything); tune on seeds below {EVALUATION_SEED_MIN:,}")  # fmt: skip
