# Closed-loop BO of the cascade's position MPC (Table 7.5's space), after the attitude MPC: pass the
# attitude study's result as the base, `--config runs/tune-cascade-attitude/best.yaml`.
name: cascade-position
controller: position
base: {preset: octospar, set: {loop.controller: cascade}}
trials: 30
objective:
  kind: peak
  scenario: stabilization
  disturbance: [10, 30]
  targets: [[0.025, 0.05], [0.05, 0.10]]   # the targets of issue 10: x10 0.025 m / 0.05, x30 0.05 m / 0.10
  duration_s: 20
  seeds: [0, 1, 2]
  k: 1
