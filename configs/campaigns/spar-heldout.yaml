# The default preset's figures of docs/spar.md on reserved seeds (>= 10,000: none of them chose a weight):
# every scenario in the tube and the spar, the torques x10 and x30, 60 s.
name: spar-heldout
base: {preset: octospar}
flight: {scenario: worst-case, disturbance: 10, geometry: spar, duration_s: 60}
axes:
  geometry: [spar, thesis]
  scenario: [worst-case, normal, stabilization]
  disturbance: [10, 30]
  seed: [10000, 10001, 10002]
metrics: [distance_m, collision_time_s, peak_pos_error_m, peak_q_error, mpc_pose, fault_detected_rotor]
