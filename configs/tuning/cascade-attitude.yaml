# Closed-loop BO of the cascade's attitude MPC on the default preset flown with loop.controller: cascade.
# Table 7.2's space, with the weight spans widened to take in the default's own weights (10^5.5 on q,
# 10^2.5 on w), which the first trial flies. Objective: the worse of peak |p - p_ref| and peak
# |q - q_ref| over their targets, in 20 s of stabilisation with the torques x10 and x30, seeds 0-2,
# mean + 1 std over the six flights; a collision is infeasible.
name: cascade-attitude
controller: attitude
base: {preset: octospar, set: {loop.controller: cascade}}
trials: 30
parameters:
  Q_q: {low: 1.0e+3, high: 1.0e+7}
  Q_w: {low: 1.0, high: 1.0e+4}
  R: {low: 1.0e+2, high: 1.0e+5}
  R_d: {low: 1.0e+3, high: 1.0e+6}
objective:
  kind: peak
  scenario: stabilization
  disturbance: [10, 30]
  targets: [[0.025, 0.05], [0.05, 0.10]]   # the targets of issue 10: x10 0.025 m / 0.05, x30 0.05 m / 0.10
  duration_s: 20
  seeds: [0, 1, 2]
  k: 1
