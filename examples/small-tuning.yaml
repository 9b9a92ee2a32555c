# A small closed-loop Bayesian tuning study of the pose NMPC's position and attitude weights:
# hover with the torques x10, two seeds per trial, the worse of the peak position and attitude
# errors over their targets as the objective; a collision makes a trial infeasible.
name: small-pose
controller: pose
base: {preset: octospar}
objective:
  kind: peak
  scenario: stabilization
  disturbance: [10]
  duration_s: 5
  seeds: [0, 1]            # tuning seeds must stay below 10,000 (those are reserved for evaluation)
parameters:              # two of the pose space's weights; the others are dropped (null)
  Q_px: null
  Q_py: null
  Q_pz: null
  Q_v: null
  R: null
  R_d: null
  Q_q: {low: 1.0e+3, high: 1.0e+5}
  Q_w: {low: 1.0, high: 1.0e+3}
sampler: eiplus
trials: 6
startup_trials: 3
