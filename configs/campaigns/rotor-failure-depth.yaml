# The worst case in the spar, a rotor failing at 21 s, when the vehicle is 20 m deep (1 m/s after 1 s):
# how far does it get without it?
name: rotor-failure-depth
base:
  preset: octospar
  set: {faults.time_s: 21.0, faults.kind: failure}
flight: {scenario: worst-case, disturbance: 10, geometry: spar, duration_s: 60}
axes:
  faults.rotor: [1, 2, 3, 4, 5, 6, 7, 8]
  seed: [10000, 10001, 10002, 10003, 10004]   # reserved for evaluation: no seed >= 10000 chose anything
metrics: [distance_m, peak_pos_error_after_fault_m, fault_detection_time_s, fault_detected_rotor]
outcome: named   # success: the flight completed and the failed rotor was named (at or after the fault)
