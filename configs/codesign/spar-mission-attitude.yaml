# The mission study (spar-mission.yaml) with the camera's pointing in the mission objective: a mission run
# passes only if its peak attitude error stays within 22.5 deg, a quarter of the camera's 90 deg field of
# view (the target in the central half of the image). spar-mission's deepest designs reach 44 m by tilting,
# and held out they failed missions that tilted them 42-51 deg. Started from spar-mission's front.
# Trial 0 is the base's own design (the thesis: D_max 0.5 m, c 1/4, b 1/2, HQ 5045).
# Every seed here chooses a design, so none is reserved for evaluation (>= 10,000).
name: spar-mission-attitude
base: {preset: octospar, set: {blade.hull: casings}}   # the walls meet the casings, not the D_max sphere
space:
  D_max_m: [0.40, 0.50]          # the vehicle's largest diameter [m]; L_rod follows Eq. 2.27's slope (E6)
  D_max_step_m: 0.01             # on a 1 cm grid: each size compiles its own pose solver once
  c_top: [0.0, 0.6]              # vertical coefficient of the pairs above the centre of mass
  c_bottom: [0.0, 0.6]           # ... and below
  b_frac: [0.0, 1.0]             # b as a share of its span sqrt(1 - c^2) (Table 2.2)
  rotors: [HQ Prop 5045, HQ Prop 5050, Gemfan 5050BN]
reach: {seeds: [1, 2, 3], duration_s: 60, disturbance: 10, geometry: spar}
survival: {seeds: [1], duration_s: 15, fault_time_s: 5, disturbance: 10, geometry: thesis}
screens: {condition_max: 40, casing_clearance_m: 0.0}
mission: {spec: ../missions/spar-worst-codesign-search.yaml, seed: 1, runs: 2, depths: [34, 40], max_attitude_deg: 22.5}
start:
  - {D_max_m: 0.46, c_top: 0.3552, c_bottom: 0.3434, b_frac: 0.2231, rotor: HQ Prop 5045}  # spar-mission's trial 16
  - {D_max_m: 0.43, c_top: 0.3608, c_bottom: 0.2985, b_frac: 0.1571, rotor: HQ Prop 5045}  # spar-mission's trial 31
  - {D_max_m: 0.45, c_top: 0.3683, c_bottom: 0.503, b_frac: 0.2956, rotor: HQ Prop 5045}  # spar-mission's trial 33
  - {D_max_m: 0.5, c_top: 0.4499, c_bottom: 0.2671, b_frac: 0.1593, rotor: HQ Prop 5045}  # spar-mission's trial 40
  - {D_max_m: 0.42, c_top: 0.258, c_bottom: 0.5862, b_frac: 0.1166, rotor: HQ Prop 5045}  # spar-mission's trial 41
  - {D_max_m: 0.5, c_top: 0.478, c_bottom: 0.4199, b_frac: 0.3104, rotor: HQ Prop 5045}  # spar-mission's trial 42
  - {D_max_m: 0.43, c_top: 0.2872, c_bottom: 0.5151, b_frac: 0.0982, rotor: HQ Prop 5050}  # spar-mission's trial 51
  - {D_max_m: 0.44, c_top: 0.4191, c_bottom: 0.5461, b_frac: 0.2274, rotor: HQ Prop 5050}  # spar-mission's trial 54
  - {D_max_m: 0.5, c_top: 0.3258, c_bottom: 0.5773, b_frac: 0.2924, rotor: HQ Prop 5045}  # spar-mission's trial 55
sampler: tpe
trials: 50
seed: 0
# --evaluate SEEDS (held-out seeds, from 10,000 up; never in this file) flies the front and trial 0 again, with these hulls
evaluation: {hulls: [casings]}
