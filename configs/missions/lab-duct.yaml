# A geometry from a file: the lab duct of configs/geometries/duct.yaml (it narrows and steps up), with a
# sensor box on its floor; the camera looks at the +x wall at the second station.
name: lab-duct
base: {preset: octospar}
geometry: ../geometries/duct.yaml
scenario: normal
disturbance: 10
stations:
  - {depth_m: 8, hold_s: 2}
  - {depth_m: 16, hold_s: 3, look: [1, 0, 0]}
limits: {speed_m_s: 1.0, acceleration_m_s2: 1.0}
clearance_m: 0.02
obstacles:
  - {kind: box, name: sensor, min_m: [-0.2, 4.8, -0.4], max_m: [0.2, 5.2, -0.25]}
seed: 25000
