# Closed-loop BO of the pose NMPC's weights for reach in the spar: the worst case with the torques x10,
# 60 s, seeds 0-2, objective -(distance flown) averaged over the seeds. A flight ends where it meets
# a wall, so a collision is the measure here, not a constraint. A trial whose peak quaternion error
# exceeds 0.15 (three times the default's) is infeasible: without that bound the best reach flips the
# vehicle over (peak error 0.999).
name: spar-reach
controller: pose
base: {preset: octospar}
trials: 30
objective:
  kind: reach
  scenario: worst-case
  disturbance: [10]
  duration_s: 60
  geometry: spar
  seeds: [0, 1, 2]
  constraint: none
  max_q_error: 0.15
