# The thesis's tube (Eq. 3.41-3.42: walls in z only, a point vehicle) in the normal scenario, x10.
name: tube
base: {preset: octospar}
geometry: thesis
scenario: normal
disturbance: 10
stations:
  - {depth_m: 15, hold_s: 2}
  - {depth_m: 30, hold_s: 2}
  - {depth_m: 45, hold_s: 2}
limits: {speed_m_s: 1.5, acceleration_m_s2: 1.0}
clearance_m: 0.02
seed: 24000
