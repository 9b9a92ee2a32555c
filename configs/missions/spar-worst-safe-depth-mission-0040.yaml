# The safe depth of trial 40 of configs/codesign/spar-mission.yaml (the mission depth among its objectives),
# its walls meeting its casings, in the worst case with the random torques x10 and the model mismatch of
# spar-worst-safe-depth.yaml; seeds from 26,000 (reserved: they chose nothing). Its rotor check may tilt it
# by up to 40 degrees, as in the search's mission. spar-worst-safe-depth-casings.yaml flies the thesis's
# design the same way.
#   octospar safe-depth configs/missions/spar-worst-safe-depth-mission-0040.yaml --probability 0.9
name: spar-worst-safe-depth-mission-0040
base: {config: ../codesign/results/spar-mission-0040/config.yaml}
vehicle: ../codesign/results/spar-mission-0040/vehicle.json
geometry: spar
scenario: worst-case
disturbance: 10
stations:
  - {depth_m: 34, hold_s: 2}
  - {depth_m: 36, hold_s: 2}
  - {depth_m: 38, hold_s: 2}
  - {depth_m: 40, hold_s: 2}
  - {depth_m: 42, hold_s: 2}
  - {depth_m: 44, hold_s: 2}
limits: {speed_m_s: 1.5, acceleration_m_s2: 1.0, tilt_deg: 40}
clearance_m: 0.02
seed: 26000
mismatch:
  truth.mass_scale: {uniform: [0.9, 1.1]}
  truth.inertia_scale: {uniform: [0.8, 1.2], size: 3}
  truth.rotor_gain: {uniform: [0.95, 1.05], size: 8}
