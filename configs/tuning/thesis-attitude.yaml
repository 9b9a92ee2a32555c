# The thesis's method on the attitude MPC (§7.1-7.2, App. G.6.2): random training flights drawn as
# Eq. 7.4-7.5 over Table 7.2 (App. G.6.2's weight spans, E13), outliers removed, a squared-exponential
# GP, then EI-plus BO on the GP's prediction. 10 s of stabilisation with the torques x10, Eq. 7.6.
# Table 7.3 used 10 and 100 training flights: `octospar tune attitude --spec THIS --training 10`.
name: thesis-attitude
controller: attitude
base: {preset: thesis}
mode: surrogate
training: 100
iterations: 30
objective: {kind: eq7.6, scenario: stabilization, disturbance: 10, duration_s: 10, seeds: [0]}
