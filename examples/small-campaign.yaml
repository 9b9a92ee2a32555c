# A small campaign: rotor 1 or rotor 4 fails 2 s into a hover with the torques x10, two seeds each.
# Success means the flight completed and the fault detector named the rotor that failed.
name: small-rotor-failure
base:
  preset: octospar
  set: {faults.time_s: 2.0, faults.kind: failure}
flight: {scenario: stabilization, disturbance: 10, geometry: thesis, duration_s: 4}
axes:
  faults.rotor: [1, 4]
  seed: [10000, 10001]   # seeds from 10,000 are reserved for evaluation: nothing was tuned on them
metrics: [fault_detected_rotor, fault_detection_time_s, peak_pos_error_after_fault_m]
outcome: named
