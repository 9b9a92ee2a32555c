# A drop-out of every sensor (0.1-1 s, every 5 s) in stabilisation x10 (the thesis's tube): the loop flown on
# its model through it (loop.dropout_mode: predict, the default) against holding the last measured rates and
# velocity (hold, the behaviour before 2026-12-17). The table is in docs/faults.md.
name: dropout-modes
base:
  preset: octospar
  set: {sensors.dropout_period_s: 5.0, sensors.dropout_channels: all}
flight: {scenario: stabilization, disturbance: 10, geometry: thesis, duration_s: 60}
axes:
  sensors.dropout_length_s: [0.1, 0.2, 0.5, 1.0]
  loop.dropout_mode: [predict, hold]
  seed: [10003, 10004, 10005]   # reserved for evaluation: the mode was chosen on seeds 20-22 (and 10000-10002)
metrics: [distance_m, peak_pos_error_m, peak_q_error]
outcome: completed
