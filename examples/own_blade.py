"""A blade of your own: the geometry file ``examples/own-blade.yaml`` flown in the normal scenario, saved
and replayed.

Run it from the project folder::

    .venv/bin/python examples/own_blade.py                          # 20 s, into runs/own-blade
    .venv/bin/python examples/own_blade.py --duration 4 --out /tmp/own-blade

The flight folder carries the geometry in its ``config.yaml``: ``octospar refly`` and ``octospar
replay`` need the folder alone, not the geometry file.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import octospar

GEOMETRY = Path(__file__).with_name("own-blade.yaml")


def main(argv: list[str] | None = None) -> dict:
    """Fly the normal scenario in the geometry of ``examples/own-blade.yaml``; returns the flight's metrics.

    Parameters
    ----------
    argv
        Command-line arguments (default: ``sys.argv[1:]``): ``--duration`` [s] and ``--out`` (a folder).
    """
    parser = argparse.ArgumentParser(description="Fly a blade of your own.")
    parser.add_argument("--duration", type=float, default=20.0, help="flight time [s] (default 20)")
    parser.add_argument("--out", type=Path, default=Path("runs/own-blade"), help="flight folder to write")
    args = parser.parse_args(argv)

    # the scenario sets the speed into the blade (1.5 m/s after 1 s); the file, the walls and the motion
    flight = octospar.fly("octospar", "normal", geometry=GEOMETRY, disturbance=10, duration_s=args.duration)
    m = flight.metrics
    print(f"{m['end_reason']}: reached {m['distance_m']:.1f} m into {m['geometry']}; "
          f"peak position error {m['peak_pos_error_m']:.3f} m")  # fmt: skip

    flight.save(args.out)
    print(f"replay written to {octospar.replay(args.out)}")
    return m


if __name__ == "__main__":
    main()
