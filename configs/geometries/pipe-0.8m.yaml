# A straight circular pipe of 0.8 m inner diameter and 20 m length, standing still: a lab set-up
# (the thesis's future work asks for "rectangular, cylindrical or other types of pipes").
#   octospar fly normal --geometry configs/geometries/pipe-0.8m.yaml
name: lab-pipe
shape: circle
sections:
  - {depth_m: 0, diameter_m: 0.8}
  - {depth_m: 20, diameter_m: 0.8}
motion: {deflection_x_m: 0.0, deflection_z_m: 0.0}   # still: the scenario's blade motion is not applied
