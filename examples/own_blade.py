"""A blade of your own: a wider, longer tube than the thesis's, swinging with a motion of your own.

Run it from the project folder::

    .venv/bin/python examples/own_blade.py                  # 20 s into the blade
    .venv/bin/python examples/own_blade.py --duration 4

The tube's walls (``blade.wall_offset_m``, ``blade.wall_slope``) and the blade's length are config;
the blade's motion and the speed into it belong to the scenario, so a motion of your own is a new
scenario.
"""

from __future__ import annotations

import argparse
import dataclasses

from octospar.params import preset
from octospar.studies.flights import SCENARIOS, Scenario, fly

#: tip deflections 2 m out of plane and -0.5 m in plane at 0.5 Hz; 0.8 m/s into the blade
SCENARIOS.setdefault("gentle-gust", Scenario(deflection_x_m=2.0, deflection_z_m=-0.5, frequency_hz=0.5,
                                             speed_y_m_s=0.8, thesis={}))  # fmt: skip


def main(argv: list[str] | None = None) -> dict:
    """Fly the ``gentle-gust`` scenario in a tube of your own; returns the flight's metrics.

    Parameters
    ----------
    argv
        Command-line arguments (default: ``sys.argv[1:]``): ``--duration`` [s].
    """
    parser = argparse.ArgumentParser(description="Fly a blade of your own.")
    parser.add_argument("--duration", type=float, default=20.0, help="flight time [s] (default 20)")
    args = parser.parse_args(argv)

    config = preset("octospar")
    blade = dataclasses.replace(config.blade, geometry="thesis", length_m=80.0, wall_offset_m=0.8, wall_slope=0.01)
    config = dataclasses.replace(config, blade=blade)  # validated again: a bad value names its field
    flight = fly(config, "gentle-gust", disturbance=10, duration_s=args.duration)

    m = flight.metrics
    print(f"{m['end_reason']}: reached {m['distance_m']:.1f} m into an {blade.length_m:g} m blade; "
          f"peak position error {m['peak_pos_error_m']:.3f} m")  # fmt: skip
    return m


if __name__ == "__main__":
    main()
