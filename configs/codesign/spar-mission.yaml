# The casings study (spar-casings.yaml) with a fourth objective: the inspection mission's depth. Each candidate
# flies the mission of ../missions/spar-worst-codesign-search.yaml (worst case x10, model mismatch, in, hold
# 2 s, back) to 34 and 40 m, twice each; its mission depth is the deepest depth that every run, and every run
# to each shallower depth, completed. The reach flight alone chose a design that gave up its y authority.
# Trial 0 is the base's own design (the thesis: D_max 0.5 m, c 1/4, b 1/2, HQ 5045).
# Every seed here chooses a design, so none is reserved for evaluation (>= 10,000).
name: spar-mission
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
screens: {condition_max: 40, casing_clearance_m: 0.0}  # the thesis's 7.5 (Eq. 2.14) keeps out the designs that trade y for x
sampler: tpe
trials: 60
seed: 0
# --evaluate SEEDS (held-out seeds, from 10,000 up; never in this file) flies the front and trial 0 again, with these hulls
evaluation: {hulls: [casings]}
mission: {spec: ../missions/spar-worst-codesign-search.yaml, seed: 1, runs: 2, depths: [34, 40]}
