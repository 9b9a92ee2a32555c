"""A small tuning study: closed-loop Bayesian optimisation of two pose-NMPC weights, then ``best.yaml``.

Run it from the project folder::

    .venv/bin/python examples/small_tuning.py                          # 6 trials, into runs/tune-small
    .venv/bin/python examples/small_tuning.py --trials 3 --duration 2 --out /tmp/tune

``octospar tune pose --spec examples/small-tuning.yaml`` runs the same study and writes its plots and
``report.html`` too; ``--resume`` continues it after an interrupt.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from octospar.studies.tuning import load_tuning_spec, tune

SPEC = Path(__file__).with_name("small-tuning.yaml")


def main(argv: list[str] | None = None) -> dict:
    """Run the study in ``examples/small-tuning.yaml`` and print the best trial.

    Parameters
    ----------
    argv
        Command-line arguments (default: ``sys.argv[1:]``): ``--trials``, ``--duration`` (each flight
        [s]) and ``--out`` (the tuning folder, which must not hold a study yet).

    Returns
    -------
    dict
        The study's summary (counts, the best trial, the path of ``best.yaml``).
    """
    parser = argparse.ArgumentParser(description="A small tuning study.")
    parser.add_argument("--trials", type=int, default=None, help="trials to fly (default: the spec's)")
    parser.add_argument("--duration", type=float, default=None, help="flight time of every trial [s]")
    parser.add_argument("--out", type=Path, default=Path("runs/tune-small"), help="tuning folder")
    args = parser.parse_args(argv)

    overrides: dict = {}  # the same keys as the command line's options
    if args.trials is not None:
        overrides["trials"] = args.trials
    if args.duration is not None:
        overrides["objective.duration_s"] = args.duration
    spec = load_tuning_spec(SPEC, overrides)
    args.out.mkdir(parents=True, exist_ok=True)
    summary = tune(spec, args.out)  # storage: args.out/study.sqlite3; writes best.yaml there

    best = summary["best"]
    weights = ", ".join(f"{name} = {value:.4g}" for name, value in best["params"].items())
    print(f"best of {summary['complete']} trials: {best['value']:.3f} with {weights}")
    print(f"fly it with: octospar fly stabilization --config {summary['best_config']}")
    return summary


if __name__ == "__main__":
    main()
