# The safe depth in the spar in the worst case (wind 12 m/s) with the random torques x10 and the model
# mismatch of configs/campaigns/mismatch.yaml: each station depth is a candidate, flown in, held 2 s, and back.
#   octospar safe-depth configs/missions/spar-worst-safe-depth.yaml --probability 0.95
name: spar-worst-safe-depth
base: {preset: octospar}
geometry: spar
scenario: worst-case
disturbance: 10
stations:
  - {depth_m: 20, hold_s: 2}
  - {depth_m: 24, hold_s: 2}
  - {depth_m: 28, hold_s: 2}
  - {depth_m: 30, hold_s: 2}
  - {depth_m: 32, hold_s: 2}
  - {depth_m: 34, hold_s: 2}
  - {depth_m: 36, hold_s: 2}
  - {depth_m: 38, hold_s: 2}
limits: {speed_m_s: 1.5, acceleration_m_s2: 1.0}
clearance_m: 0.02
seed: 23000
mismatch:
  truth.mass_scale: {uniform: [0.9, 1.1]}
  truth.inertia_scale: {uniform: [0.8, 1.2], size: 3}
  truth.rotor_gain: {uniform: [0.95, 1.05], size: 8}
