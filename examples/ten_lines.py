import sys, octospar  # a PD controller of your own flies the spar's worst case x10 for 20 s; then: octospar replay run-pd

class PD(octospar.WrenchController):  # PD on position with the reference's acceleration fed forward, 0.1 s ahead (rotor lag)
    def wrench(self, t, est, ref):
        acc = ref.acceleration(t + 0.1) + 30 * (ref.preview(t, 1, 0.01)[0, 3:] - est.p) + 10 * (ref.velocity(t + 0.1) - est.v)
        return self.body_wrench(est, self.mass_kg * acc + [0, 0, self.weight_N] - est.wrench_ext[:3], self.level_torque(est))

flight = octospar.fly("octospar", "worst-case", geometry="spar", disturbance=10, duration_s=float((sys.argv[1:] or [20])[0]), controller=PD)
flight.save("run-pd")
print(flight.metrics["end_reason"], f"{flight.metrics['distance_m']:.2f} m")
