# The mission a co-design study flies as its fourth objective (configs/codesign/spar-mission.yaml): in the
# spar in the worst case with the random torques x10 and the model mismatch of spar-worst-safe-depth.yaml,
# to a station, held 2 s, and back. The study replaces its base, vehicle and seed with the candidate's and
# its own search seed; the rotor check may tilt the vehicle by up to 40 degrees, so that the flights decide.
name: spar-worst-codesign-search
base: {preset: octospar}
geometry: spar
scenario: worst-case
disturbance: 10
stations:
  - {depth_m: 34, hold_s: 2}
  - {depth_m: 38, hold_s: 2}
  - {depth_m: 42, hold_s: 2}
limits: {speed_m_s: 1.5, acceleration_m_s2: 1.0, tilt_deg: 40}
clearance_m: 0.02
seed: 100
mismatch:
  truth.mass_scale: {uniform: [0.9, 1.1]}
  truth.inertia_scale: {uniform: [0.8, 1.2], size: 3}
  truth.rotor_gain: {uniform: [0.95, 1.05], size: 8}
