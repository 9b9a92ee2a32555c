# Sensor drop-outs of 0.5 s every 5 s in the worst case: with the UKF and with raw measurements, losing every
# sensor or only the external position fix (the IMU still delivering).
name: dropout
base:
  preset: octospar
  set: {sensors.dropout_period_s: 5.0, sensors.dropout_length_s: 0.5}
flight: {scenario: worst-case, disturbance: 10, geometry: spar, duration_s: 60}
axes:
  sensors.dropout_channels: [all, position]
  loop.state_estimator: [ukf, none]
  seed: [10000, 10001, 10002, 10003, 10004, 10005, 10006, 10007, 10008, 10009]   # reserved for evaluation
metrics: [distance_m, peak_pos_error_m, peak_q_error, fault_detected_rotor]
