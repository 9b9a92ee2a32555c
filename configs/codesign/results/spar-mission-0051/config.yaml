vehicle:
  mass_kg: 0.7951203539823009
  gravity_m_s2: 9.8
  drag_N_s_m: 0.5
  inertia_kg_m2:
  - 0.0012595284555128607
  - 0.0012595284555128607
  - 0.0012595284555128607
  rod_length_m: 0.07800000000000003
  sign_pattern:
  - - 1
    - -1
    - 1
    - -1
    - 1
    - -1
    - 1
    - -1
  - - 1
    - 1
    - 1
    - 1
    - -1
    - -1
    - -1
    - -1
  - - 1
    - 1
    - -1
    - -1
    - -1
    - -1
    - 1
    - 1
rotor:
  K_F_N: 10.481882887302891
  K_tau_Nm: 0.11477791621681557
  time_constant_s: 0.085
  dead_time_s: 0.02
  reversal_time_constant_s: 5.0
  reversal_duration_s: 0.18
  damping: 1.0
  natural_frequency_rad_s: 19.0
design:
  levels: 5
  condition_max: 7.5
  min_abs_vx: 0.1
  min_abs_vy: 0.0
  min_abs_vz: 0.0
  hover_setpoint_frac: 0.5
  hover_margin_N: 2.5
  pair_signs:
  - - 1
    - 1
  - - -1
    - 1
  - - -1
    - -1
  - - 1
    - -1
  prefilter: true
  chunk_size: 250000
  refine: true
  refine_min_abs_row: 0.1
feasibility:
  angle_min_deg: -90.0
  angle_max_deg: 90.0
  angle_step_deg: 10.0
rotor_selection:
  hover_force_N: null
  weights:
    motor_efficiency: 1.0
    total_efficiency: 1.0
    max_force: 1.0
    max_torque: 1.0
sizing:
  D_max_m: 0.43000000000000005
  D_rotor_m: 0.127
  L_slack_m: 0.01
  L_cube_m: 0.06
  inspection_depth_m: 40.29
  cuboid_m: null
  components:
  - name: Motor
    units: 8
    unit_mass_kg: 0.0455
    listed_mass_kg: 0.36
  - name: Propeller
    units: 8
    unit_mass_kg: 0.0105
    listed_mass_kg: 0.084
  - name: ESC
    units: 8
    unit_mass_kg: 0.002
    listed_mass_kg: 0.016
  - name: Battery
    units: 1
    unit_mass_kg: 0.196
    listed_mass_kg: 0.196
  - name: Frame
    units: 1
    unit_mass_kg: 0.152
    listed_mass_kg: 0.152
  - name: Wiring
    units: 1
    unit_mass_kg: 0.02
    listed_mass_kg: 0.02
  - name: Others
    units: 1
    unit_mass_kg: 0.02
    listed_mass_kg: 0.02
  - name: Depth camera
    units: 1
    unit_mass_kg: 0.0756
    listed_mass_kg: 0.0756
  - name: Tracking camera
    units: 1
    unit_mass_kg: 0.055
    listed_mass_kg: 0.055
  - name: RGB camera and LED light source
    units: 1
    unit_mass_kg: 0.04
    listed_mass_kg: 0.04
blade:
  geometry: thesis
  length_m: 61.5
  deflection_x_m: 6.0
  deflection_z_m: -0.8
  frequency_hz: 0.699
  trajectory: code
  phase_time_s: 1.0
  wall_offset_m: 0.615
  wall_slope: 0.012
  vehicle_radius_m: 0.21500000000000002
  hull: casings
ground_effect:
  enabled: true
  model: auto
  rotor_radius_m: 0.0635
  rho: 1.0
  a1: 0.9
  a2: 0.5
  active_radii: 5.0
  max_factor: null
disturbance:
  multiplier: 1.0
  torque_variance_Nm2:
  - 1.87e-05
  - 0.000118
  - 4.28e-05
  hold_rate_hz: 100.0
sensors:
  rate_hz: 100.0
  var_position_m2: 0.0004
  var_velocity_m2_s2: 0.001
  var_acceleration_m2_s4: 0.01
  var_rate_rad2_s2: 0.0004
  var_quaternion: 0.0004
  dropout: null
  dropout_period_s: null
  dropout_length_s: 0.5
  dropout_channels: all
  outlier_probability: 0.0
  outlier_sigma: 20.0
  position_bias_m:
  - 0.0
  - 0.0
  - 0.0
  position_drift_m_s:
  - 0.0
  - 0.0
  - 0.0
simulation:
  dt_s: 0.001
  compiled: true
  ideal_rotors: false
  collisions: true
truth:
  mass_kg: null
  inertia_kg_m2: null
  drag_N_s_m: null
  time_constant_s: null
  dead_time_s: null
  mass_scale: null
  inertia_scale: null
  rotor_gain: null
ukf:
  alpha: 0.0001
  beta: 2.0
  kappa: 0.0
  Q_T: 1.0e-07
  Q_R: 1.0e-08
  R_T: 0.0004
  R_R: 0.0004
  P0: 0.0001
akf:
  M:
  - 0.0001
  - 1.0e-06
  - 0.001
  N:
  - 0.001
  - 0.0004
  variant: full
  P0: 1.0
wrench_observer:
  q_velocity: 1.0e-06
  q_force: 0.01
  r_velocity: 0.001
  q_rate: 1.0e-06
  q_torque: 1.0e-05
  r_rate: 0.0004
  p0_force: 0.1
  p0_torque: 0.0001
ukf_tuning:
  parameters:
  - Q_T
  - Q_R
  - R_T
  - R_R
  levels: 5
  resolutions:
  - 1.0
  - 0.25
  - 0.05
  centre_log10: 0.0
  duration_s: 5.0
  workers: 2
attitude_mpc:
  sample_time_s: 0.015
  Np: 10
  Nc: 4
  Q_q: 316227.7660168379
  Q_w: 316.22776601683796
  R: 1230.268770812381
  R_d: 100000.0
  du: previous
  torque_bound_Nm: null
  max_iter: 4
  use_disturbance_estimate: false
position_mpc:
  sample_time_s: 0.12
  Np: 10
  Nc: 4
  Q_pos:
  - 43651.58322401656
  - 32359.36569296281
  - 74131.02413009177
  Q_vel:
  - 53703179.63702533
  - 48977881.93684466
  - 64565422.903465495
  weights_as_flown: true
  R:
  - 9120.108393559098
  - 5495.408738576249
  - 8128.305161640996
  R_d:
  - 53.703179637025265
  - 5495.408738576249
  - 79.43282347242813
  du: previous
  use_disturbance_estimate: true
  rotor_model_time_unit: s
  hold: world
  integrator: zoh
  input_penalty: feedforward
  max_iter: 4
reference:
  start_time_s: 1.0
  follow: centre_line
  velocity: trajectory
pose_mpc:
  sample_time_s: 0.01
  Np: 40
  Nc: 40
  move_steps: 1
  solver: riccati
  Q_p:
  - 1000000.0
  - 10000.0
  - 1000000.0
  Q_p_unwalled: 1000.0
  Q_v: 100.0
  Q_q: 30000.0
  Q_w: 10.0
  R: 0.987089518920786
  R_d: 296.1268556762358
  max_iter: 1
  Q_p_after_fault:
  - 100000.0
  - 10000.0
  - 100000.0
  Q_v_after_fault: 3000.0
  Q_q_after_fault: 100.0
  R_after_fault: 0.09870895189207861
  R_d_after_fault: 9.870895189207861
loop:
  state_estimator: ukf
  disturbance_estimator: wrench
  torque_share: 0.5
  controller: pose
  allocator: constrained
  bounds: attainable
  computation_delay_s: 0.0
  dropout_mode: predict
  dropout_stop_s: 1.0
allocator:
  min_force_N: 0.3
  allow_reversal: false
  priority_weights:
  - 10.0
  - 1.0
  - 100.0
  - 100000.0
  - 100000.0
  - 100000.0
  rho: 1000.0
  attainable_tol: 1.0e-06
  torque_reserve_Nm:
  - 0.04
  - 0.1
  - 0.06
  attitude_torque_Nm:
  - 0.17
  - 0.17
  - 0.17
  box_margin: 1.0
faults:
  rotor: null
  kind: failure
  time_s: 5.0
  effectiveness: 0.5
fault_detection:
  enabled: true
  reconfigure: true
  threshold: 8.0
  min_explained: 0.8
  separation: 3.0
  persistence_s: 0.01
  window_s: 0.02
  baseline_s: 2.0
  arm_after_s: 1.0
