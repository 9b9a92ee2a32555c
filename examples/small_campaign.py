"""A small Monte Carlo campaign: the spec ``examples/small-campaign.yaml``, flown here, then its statistics.

Run it from the project folder::

    .venv/bin/python examples/small_campaign.py                       # into runs/campaign-small
    .venv/bin/python examples/small_campaign.py --duration 3 --out /tmp/campaign

Run it again and it flies nothing: every run's result is already in the folder's ``results.sqlite``.
``octospar campaign examples/small-campaign.yaml`` does the same on a Dask cluster and writes figures
and ``report.html`` too.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import yaml

from octospar.studies.campaign import expand, parse_spec, run_campaign, summarize

SPEC = Path(__file__).with_name("small-campaign.yaml")


def main(argv: list[str] | None = None) -> dict:
    """Expand the spec into runs, fly those not yet in the folder, and print the statistics.

    Parameters
    ----------
    argv
        Command-line arguments (default: ``sys.argv[1:]``): ``--duration`` (each flight [s], default
        the spec's) and ``--out`` (the campaign folder).

    Returns
    -------
    dict
        The campaign's statistics (:func:`octospar.studies.campaign.summarize`).
    """
    parser = argparse.ArgumentParser(description="A small campaign.")
    parser.add_argument("--duration", type=float, default=None, help="flight time of every run [s]")
    parser.add_argument("--out", type=Path, default=Path("runs/campaign-small"), help="campaign folder")
    args = parser.parse_args(argv)

    data = yaml.safe_load(SPEC.read_text(encoding="utf-8"))
    if args.duration is not None:
        data["flight"]["duration_s"] = args.duration
    spec = parse_spec(data, str(SPEC))  # strict: an unknown key or a bad value is one line naming it
    runs = expand(spec, SPEC.parent)  # the grid's product, each run keyed by what determines it
    done = run_campaign(runs, args.out, metrics=spec.metrics, workers=0)  # 0: here, one after another
    stats = summarize(runs, done.results, spec.metrics)

    print(f"{done.executed} flown, {done.skipped} already in {args.out}")
    print(f"success ({stats['outcome']}): {stats['successes']}/{stats['finished']}, "
          f"95 % interval {stats['ci95'][0]:.2f}-{stats['ci95'][1]:.2f}")  # fmt: skip
    for cell in stats["cells"]:
        print(f"  {cell['params']}: {cell['successes']}/{cell['runs']} named and survived")
    return stats


if __name__ == "__main__":
    main()
