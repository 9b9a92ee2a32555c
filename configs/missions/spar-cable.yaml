# The four stations of spar-four-stations.yaml with a cable across the spar at 25 m: 0.1 m in diameter, from
# the -x wall to the centre line, 0.2 m below it (x and z are measured from the centre line at its depth, so
# it moves with the blade). A 0.5 m vehicle cannot pass a cable through the middle of the 0.89 m section
# (try `end_m: [0, 25, 0]`: no path exists); this one it passes above.
name: spar-cable
base: {preset: octospar}
geometry: spar
scenario: normal
disturbance: 10
stations:
  - {depth_m: 10, hold_s: 2}
  - {depth_m: 20, hold_s: 2}
  - {depth_m: 30, hold_s: 2}
  - {depth_m: 38, hold_s: 2}
limits: {speed_m_s: 1.5, acceleration_m_s2: 1.0}
clearance_m: 0.02
obstacles:
  - {kind: cylinder, name: cable, start_m: [-0.445, 25, -0.2], end_m: [0, 25, -0.2], radius_m: 0.05}
seed: 22000
