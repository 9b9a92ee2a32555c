# spar.yaml with screens.as_constraints: a screened trial is told to the sampler as infeasible, not failed
# (docs/codesign.md, the samplers). Trial 0 is the base's own design (the thesis: D_max 0.5 m, c 1/4, b 1/2, HQ 5045).
# Every seed here chooses a design, so none is reserved for evaluation (>= 10,000).
name: spar-constraints
base: {preset: octospar}
space:
  D_max_m: [0.40, 0.50]          # the vehicle's largest diameter [m]; L_rod follows Eq. 2.27's slope (E6)
  D_max_step_m: 0.01             # on a 1 cm grid: each size compiles its own pose solver once
  c_top: [0.0, 0.6]              # vertical coefficient of the pairs above the centre of mass
  c_bottom: [0.0, 0.6]           # ... and below
  b_frac: [0.0, 1.0]             # b as a share of its span sqrt(1 - c^2) (Table 2.2)
  rotors: [HQ Prop 5045, HQ Prop 5050, Gemfan 5050BN]
reach: {seeds: [1, 2, 3], duration_s: 60, disturbance: 10, geometry: spar}
survival: {seeds: [1], duration_s: 15, fault_time_s: 5, disturbance: 10, geometry: thesis}
screens: {condition_max: 7.5, casing_clearance_m: 0.0, as_constraints: true}
sampler: nsga2                 # as measured in docs/codesign.md; the default is tpe
population: 20
trials: 100
seed: 0
# --evaluate SEEDS (held-out seeds, from 10,000 up; never in this file) flies the front and trial 0 again, with these hulls
evaluation: {hulls: [sphere, casings]}
