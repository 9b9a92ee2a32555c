# Closed-loop BO of the pose NMPC's weights (the default controller) for stabilisation: the worse of
# peak |p - p_ref| and peak |q - q_ref| over their targets, in 20 s with the torques x10 and x30,
# seeds 0-2, mean + 1 std over the six flights; the first trial flies the default weights.
name: pose-stabilization
controller: pose
base: {preset: octospar}
trials: 30
objective:
  kind: peak
  scenario: stabilization
  disturbance: [10, 30]
  targets: [[0.025, 0.05], [0.05, 0.10]]   # the targets of issue 10: x10 0.025 m / 0.05, x30 0.05 m / 0.10
  duration_s: 20
  seeds: [0, 1, 2]
  k: 1
