"""A controller of your own: a PD law on the body wrench, flown in place of the configured NMPC.

Run it from the project folder::

    .venv/bin/python examples/own_controller.py                    # 10 s of hover, torques x10
    .venv/bin/python examples/own_controller.py --duration 3

The loop allocates the wrench to the rotors with the config's allocator and runs the estimators as
usual; only the controller is yours.
"""

from __future__ import annotations

import argparse

import numpy as np

import octospar
from octospar import WrenchController


class PDHover(WrenchController):
    """Hold the reference position with a PD law on the inertial force, and the attitude level.

    Parameters
    ----------
    config, vehicle, tick_s
        What the loop passes every controller factory (see :class:`octospar.WrenchController`).
    """

    stiffness_N_m = 4.0  #: force per metre of position error [N/m]
    damping_N_s_m = 2.0  #: force per m/s of velocity error [N s/m]

    def wrench(self, t, estimate, trajectory):
        """The body wrench [F_b (N), tau_b (N m)] for this sample.

        Parameters
        ----------
        t
            Time [s].
        estimate
            The loop's state estimate (p [m], v [m/s], q, w [rad/s]).
        trajectory
            The reference; ``preview(t, 1, step)[0]`` is [v_ref, p_ref] one sample ahead.
        """
        ref = trajectory.preview(t, 1, self.sample_time_s)[0]
        force = (self.weight_N * np.array([0.0, 0.0, 1.0]) + self.stiffness_N_m * (ref[3:] - estimate.p)
                 + self.damping_N_s_m * (ref[:3] - estimate.v))  # fmt: skip
        return self.body_wrench(estimate, force, self.level_torque(estimate))


def main(argv: list[str] | None = None) -> dict:
    """Fly the stabilisation scenario with :class:`PDHover`; returns the flight's metrics.

    Parameters
    ----------
    argv
        Command-line arguments (default: ``sys.argv[1:]``): ``--duration`` [s].
    """
    parser = argparse.ArgumentParser(description="Fly a controller of your own.")
    parser.add_argument("--duration", type=float, default=10.0, help="flight time [s] (default 10)")
    args = parser.parse_args(argv)

    flight = octospar.fly("octospar", "stabilization", duration_s=args.duration, controller=PDHover)
    m = flight.metrics
    print(f"PDHover: {m['end_reason']} after {args.duration:g} s, peak position error "
          f"{m['peak_pos_error_m']:.3f} m, peak quaternion error {m['peak_q_error']:.3f}")  # fmt: skip
    return m


if __name__ == "__main__":
    main()
