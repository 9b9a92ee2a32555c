# BO of the pose NMPC's weights for the 40 free moves: reach in the spar, worst case x10 and x30, 60 s,
# tuning seeds 0-2 (never >= 10000), peak quaternion error above 0.15 infeasible.
name: spar-reach-free
controller: pose
base: {preset: octospar}
trials: 30
objective:
  kind: reach
  scenario: worst-case
  disturbance: [10, 30]
  duration_s: 60
  geometry: spar
  seeds: [0, 1, 2]
  constraint: none
  max_q_error: 0.15
