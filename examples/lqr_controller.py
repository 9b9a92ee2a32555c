"""A controller written outside octospar: an LQR on the linearised hover model, with the pinv allocator.

The rigid-body model linearised at hover (the same model the plant and the MPCs use) has 13 states;
the quaternion's scalar part is second order at hover, so the LQR acts on the other 12:
[v, p, w, q1, q2, q3]. The vehicle is fully actuated, so the tilt of the hover thrust is left out of
the design model: translation is flown with the body forces, attitude with the torques (with the
tilt in, the LQR translates by tilting, like a quadrotor, and the rotors' lag, which the model lacks,
makes that loop oscillate). Its body wrench is allocated to the rotors by the Moore-Penrose pseudo-inverse
of the CAM (§4.4). Run it::

    python examples/lqr_controller.py            # 10 s of stabilisation with the torques x10
    python examples/lqr_controller.py 2          # 2 s
"""

import sys

import numpy as np
from scipy.linalg import solve_continuous_are

import octospar
from octospar.analysis.bandwidth import linearise

KEEP = [0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 11, 12]  # drop q0


class LQR(octospar.WrenchController):
    """u = u_hover - K (x - x_ref), K from the continuous Riccati equation of the hover model."""

    def __init__(self, config, vehicle, tick_s):
        super().__init__(config, vehicle, tick_s, sample_time_s=0.01)
        A, B, _ = linearise(config)
        A, B = A[np.ix_(KEEP, KEEP)], B[KEEP]
        A[0:3, 9:12] = 0.0  # fully actuated: translate with the forces, not by tilting the hover thrust
        # weights on velocity, position, rates, attitude; forces [N], torques [N m]: closed-loop poles at
        # 3.5-5.5 rad/s (translation) and 7.5-8 rad/s (attitude), below what the rotors' 85 ms lag and
        # 20 ms dead time allow (the model has neither: with 10x the weights, 11-24 rad/s, it tumbles)
        Q = np.diag([1e1] * 3 + [1e2] * 3 + [1e-2] * 3 + [1e2] * 3)
        R = np.diag([1.0] * 3 + [1e3] * 3)
        self.K = np.linalg.solve(R, B.T @ solve_continuous_are(A, B, Q, R))

    def wrench(self, t, estimate, trajectory):
        v_ref, p_ref = np.split(trajectory.preview(t, 1, self.sample_time_s)[0], 2)
        q = estimate.q if estimate.q[0] >= 0 else -estimate.q
        x = np.concatenate([estimate.v - v_ref, estimate.p - p_ref, estimate.w, q[1:]])
        return np.array([0.0, 0.0, self.weight_N, 0.0, 0.0, 0.0]) - self.K @ x


def main(duration_s: float = 10.0) -> dict:
    config = octospar.load_config({"loop": {"allocator": "pinv"}})  # the octospar preset, the thesis's allocation
    flight = octospar.fly(config, "stabilization", disturbance=10, duration_s=duration_s, seed=1, controller=LQR)
    m = flight.metrics
    print(
        f"LQR, stabilisation x10, {duration_s:g} s: {m['end_reason']}, peak position error "
        f"{m['peak_pos_error_m']:.3f} m, peak quaternion error {m['peak_q_error']:.3f}"
    )
    return m


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 10.0)
