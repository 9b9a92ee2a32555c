# No fault at all: how often does the fault detector name a rotor that did not fail (a false alarm)?
# Stabilisation and the worst case in the spar, torques x10 and x30, 20 reserved seeds each.
name: fault-free
base: {preset: octospar}
flight: {scenario: stabilization, disturbance: 10, geometry: spar, duration_s: 20}
axes:
  scenario: [stabilization, worst-case]
  disturbance: [10, 30]
  seed: [10000, 10001, 10002, 10003, 10004, 10005, 10006, 10007, 10008, 10009,
         10010, 10011, 10012, 10013, 10014, 10015, 10016, 10017, 10018, 10019]
metrics: [distance_m, peak_pos_error_m, peak_q_error, fault_detected_rotor, fault_detected_at_s]
outcome: completed
