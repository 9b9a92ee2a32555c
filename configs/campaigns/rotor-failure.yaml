# Each of the 8 rotors fails in turn, 5 s into stabilisation with the torques x10 (5 seeds each):
# does the default preset detect it, name the right rotor and keep flying without it?
name: rotor-failure
base:
  preset: octospar
  set: {faults.time_s: 5.0, faults.kind: failure}
flight: {scenario: stabilization, disturbance: 10, geometry: thesis, duration_s: 15}
axes:
  faults.rotor: [1, 2, 3, 4, 5, 6, 7, 8]
  seed: [10000, 10001, 10002, 10003, 10004]   # reserved for evaluation: no seed >= 10000 chose anything
metrics: [peak_pos_error_after_fault_m, fault_detection_time_s, fault_detected_rotor, peak_q_error, distance_m]
outcome: named   # success: the flight completed and the failed rotor was named (at or after the fault)
