# Four stations in the NREL 5-MW spar and back, in the normal scenario's blade motion (wind 5 m/s) with the
# random torques x10. Run k of `inspect --runs` flies seed 20000 + k (reserved seeds: nothing was chosen on them).
name: spar-four-stations
base: {preset: octospar}
geometry: spar
scenario: normal
disturbance: 10
stations:
  - {depth_m: 10, hold_s: 2}
  - {depth_m: 20, hold_s: 2, look: [1, 0, 0]}
  - {depth_m: 30, hold_s: 2}
  - {depth_m: 38, hold_s: 2}
limits: {speed_m_s: 1.5, acceleration_m_s2: 1.0}
clearance_m: 0.02
return: direct
camera: {direction: [0, 1, 0], fov_deg: 90, range_m: 1.5}
seed: 20000
