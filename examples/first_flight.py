"""A first flight: hover in the thesis's tube with the torques x10, saved to a folder, then its 3D replay.

Run it from the project folder (after ``make test`` or ``make run`` has set up ``.venv``)::

    .venv/bin/python examples/first_flight.py                 # 10 s, into runs/first-flight
    .venv/bin/python examples/first_flight.py --duration 3 --out /tmp/first

Open ``runs/first-flight/replay.html`` in a browser: it needs no network. The same folder can be
flown again with ``octospar refly runs/first-flight``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from octospar.design import vehicle_of
from octospar.params import preset
from octospar.report.replay import write_replay
from octospar.studies.flights import fly, save_flight


def main(argv: list[str] | None = None) -> Path:
    """Fly, save and replay; returns the replay's HTML file.

    Parameters
    ----------
    argv
        Command-line arguments (default: ``sys.argv[1:]``): ``--duration`` [s] and ``--out`` (a folder).
    """
    parser = argparse.ArgumentParser(description="A first flight and its replay.")
    parser.add_argument("--duration", type=float, default=10.0, help="flight time [s] (default 10)")
    parser.add_argument("--out", type=Path, default=Path("runs/first-flight"), help="flight folder to write")
    args = parser.parse_args(argv)

    config = preset("octospar")  # the default preset: one NMPC on the eight rotor forces
    vehicle = vehicle_of(config)  # the design stage: the rotor orientations this config asks for
    flight = fly(config, "stabilization", disturbance=10, seed=0, duration_s=args.duration, vehicle=vehicle)

    m = flight.metrics
    print(f"{m['end_reason']} after {args.duration:g} s: peak position error {m['peak_pos_error_m']:.3f} m, "
          f"peak quaternion error {m['peak_q_error']:.3f}")  # fmt: skip

    save_flight(flight, args.out, config, vehicle, duration_s=args.duration)  # config, vehicle, time series
    page = write_replay(args.out)  # one self-contained HTML file
    print(f"replay written to {page}")
    return page


if __name__ == "__main__":
    main()
