# A blade of your own: a square box spar that narrows from 1.2 m to 0.6 m over 30 m while its centre
# rises by 10 cm, swinging with tip deflections of 2 m out of plane and -0.5 m in plane at 0.5 Hz.
#   octospar fly normal --geometry examples/own-blade.yaml --out runs/my-blade
name: my-blade
shape: rectangle                   # or circle, with diameter_m in every section
sections:                          # or sections_csv: my-blade.csv (relative to this file)
  - {depth_m: 0, width_m: 1.2, height_m: 1.2}
  - {depth_m: 15, width_m: 0.9, height_m: 0.9, centre_z_m: 0.05}
  - {depth_m: 30, width_m: 0.6, height_m: 0.6, centre_z_m: 0.10}
motion: {deflection_x_m: 2.0, deflection_z_m: -0.5, frequency_hz: 0.5}   # optional: else the scenario's
