# Model mismatch: the plant's mass +-10 %, inertia +-20 % per axis, K_F +-5 % per rotor, drawn at random
# (50 draws per cell), for the default preset and for `matched`, in the thesis's tube and in the spar.
name: mismatch
base: {preset: octospar}
flight: {scenario: worst-case, disturbance: 10, geometry: thesis, duration_s: 60}
axes:
  preset: [octospar, matched]
  geometry: [thesis, spar]
  truth.mass_scale: {uniform: [0.9, 1.1]}
  truth.inertia_scale: {uniform: [0.8, 1.2], size: 3}
  truth.rotor_gain: {uniform: [0.95, 1.05], size: 8}
samples: 50
seed: 2026
metrics: [distance_m, peak_pos_error_m, peak_q_error, fault_detected_rotor]
