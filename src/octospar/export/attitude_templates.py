"""The attitude controller's own C: AttitudeMPC.step (header fields and API, driver, example part).

Substituted like :mod:`octospar.export.templates`; the step packs the parameter vector (q flipped
towards q_ref), solves and advances the rotor model (Eq. 6.6) as
:meth:`octospar.control.attitude.AttitudeMPC.step` does.
"""

FIELDS = """\
  double m1[3], m2[3]; /* the rotor model's torques u(k-1), u(k-2) [N m] (body) */
  double u_last[3];    /* the last torque command [N m] */
  double q_ref[4];     /* reference attitude, unit quaternion (w, x, y, z) */
  double sqrt_Q_w, sqrt_Q_q, sqrt_R, sqrt_R_d; /* square roots of the weights */
  double p[OCTO_ATTITUDE_NP]; /* the parameter vector of the last step */
"""

API = """
/* Weights of the cost (Eq. 6.8): Q_w on each body rate [1/(rad/s)^2], Q_q on each quaternion error,
 * R on each torque [1/(N m)^2], R_d on each torque change [1/(N m)^2]. */
void octo_attitude_set_weights(octo_attitude_mpc *m, double Q_w, double Q_q, double R, double R_d);

/* Symmetric torque bounds |tau_i| <= bound_Nm[i] [N m]. */
void octo_attitude_set_torque_bound(octo_attitude_mpc *m, const double bound_Nm[3]);

/* Reference attitude, unit quaternion (w, x, y, z). */
void octo_attitude_set_reference(octo_attitude_mpc *m, const double q_ref[4]);

/* One controller step, every T_s: body rates w [rad/s], attitude q (w, x, y, z; either sign: the one
 * nearer q_ref is used), external torque estimate tau_ext (body) [N m] or NULL for zero. Writes the
 * torque command torque_Nm (body) [N m] and info (may be NULL), updates the rotor model; returns the status. */
int octo_attitude_step(octo_attitude_mpc *m, const double w[3], const double q[4], const double tau_ext[3],
                       double torque_Nm[3], octo_attitude_info *info);
"""

INIT = """\
  octo_attitude_set_weights(m, ${Q_w}, ${Q_q}, ${R}, ${R_d});
  m->q_ref[0] = 1.0;
"""

DRIVER = """
void octo_attitude_set_weights(octo_attitude_mpc *m, double Q_w, double Q_q, double R, double R_d) {
  m->sqrt_Q_w = sqrt(Q_w), m->sqrt_Q_q = sqrt(Q_q), m->sqrt_R = sqrt(R), m->sqrt_R_d = sqrt(R_d);
}

void octo_attitude_set_torque_bound(octo_attitude_mpc *m, const double bound_Nm[3]) {
  const double lb[3] = {-bound_Nm[0], -bound_Nm[1], -bound_Nm[2]};
  octo_attitude_set_bounds(m, lb, bound_Nm);
}

void octo_attitude_set_reference(octo_attitude_mpc *m, const double q_ref[4]) {
  memcpy(m->q_ref, q_ref, sizeof m->q_ref);
}

/* AttitudeMPC.step: pack p (q flipped towards q_ref), solve, advance the rotor model (Eq. 6.6) */
int octo_attitude_step(octo_attitude_mpc *m, const double w[3], const double q[4], const double tau_ext[3],
                       double torque_Nm[3], octo_attitude_info *info) {
  double *p = m->p, u[3];
  const double *r = m->q_ref;
  int flip = !(q[0] * r[0] + q[1] * r[1] + q[2] * r[2] + q[3] * r[3] >= 0);
  for (int i = 0; i < 4; ++i) {
    p[OCTO_ATTITUDE_P_Q + i] = flip ? -q[i] : q[i];
    p[OCTO_ATTITUDE_P_Q_REF + i] = r[i];
  }
  for (int i = 0; i < 3; ++i) {
    p[OCTO_ATTITUDE_P_W + i] = w[i];
    p[OCTO_ATTITUDE_P_M1 + i] = m->m1[i];
    p[OCTO_ATTITUDE_P_M2 + i] = m->m2[i];
    p[OCTO_ATTITUDE_P_U_LAST + i] = m->u_last[i];
    p[OCTO_ATTITUDE_P_TAU_EXT + i] = tau_ext ? tau_ext[i] : 0.0;
  }
  p[OCTO_ATTITUDE_P_SQRT_Q_W] = m->sqrt_Q_w, p[OCTO_ATTITUDE_P_SQRT_Q_Q] = m->sqrt_Q_q;
  p[OCTO_ATTITUDE_P_SQRT_R] = m->sqrt_R, p[OCTO_ATTITUDE_P_SQRT_R_D] = m->sqrt_R_d;
  int status = octo_attitude_solve(m, p, u, info);
  for (int i = 0; i < 3; ++i) {
    double next = ${b0} * u[i] + ${a1} * m->m1[i] + ${a2} * m->m2[i];
    m->m2[i] = m->m1[i], m->m1[i] = next, m->u_last[i] = u[i], torque_Nm[i] = u[i];
  }
  return status;
}
"""

EXAMPLE = """
#define N_IN 10 /* w[3] [rad/s], q[4], tau_ext[3] [N m] */
#define TILT ${tilt} /* the demo's initial tilt about x [rad] */
#define RETILT ${retilt} /* the benchmark starts tilted again every RETILT steps */

static double w[3], q[4];

static int run(const double *row, double *u, octo_attitude_info *info) {
  return octo_attitude_step(&mpc, row, row + 3, row + 7, u, info);
}

/* the demo's plant: the MPC's own prediction model, one Euler step of T_s, q normalised */
static void plant(const double tau[3]) {
  double w1[3], q1[4];
  const casadi_real *arg[${plant}_SZ_ARG + 1] = {w, q, tau};
  casadi_real *res[${plant}_SZ_RES + 1] = {w1, q1};
  casadi_int iw[${plant}_SZ_IW + 1];
  casadi_real work[${plant}_SZ_W + 1];
  ${plant}(arg, res, iw, work, 0);
  memcpy(w, w1, sizeof w), memcpy(q, q1, sizeof q);
}

static void tilt(void) {
  w[0] = w[1] = w[2] = 0.0;
  q[0] = cos(TILT / 2), q[1] = sin(TILT / 2), q[2] = q[3] = 0.0;
}

static void demo(void) {
  double u[3];
  octo_attitude_info info;
  tilt();
  printf("attitude NMPC, T_s = %g s: from %.0f deg tilted about x\\n", OCTO_ATTITUDE_TS, TILT * 180 / 3.14159265358979);
  printf("%4s %7s %10s %12s %12s %12s %6s %4s %8s\\n", "k", "t [s]", "tilt [deg]", "tau_x [Nm]", "tau_y [Nm]",
         "tau_z [Nm]", "status", "it", "us");
  for (int k = 0; k < 20; ++k) {
    double angle = 2 * acos(fmin(1.0, fabs(q[0]))) * 180 / 3.14159265358979, t0 = now_us();
    octo_attitude_step(&mpc, w, q, NULL, u, &info);
    double dt = now_us() - t0;
    printf("%4d %7.3f %10.3f %12.5f %12.5f %12.5f %6d %4d %8.1f\\n", k, k * OCTO_ATTITUDE_TS, angle, u[0], u[1], u[2],
           info.status, info.iterations, dt);
    plant(mpc.m1); /* the torque the rotor model delivers */
  }
}

static double bench_call(int k) {
  double u[3];
  if (k % RETILT == 0) tilt();
  double t0 = now_us();
  octo_attitude_step(&mpc, w, q, NULL, u, NULL);
  double dt = now_us() - t0;
  plant(mpc.m1);
  return dt;
}
"""

#: the attitude controller's values of the shared templates' slots
VALUES = {
    "fields": FIELDS,
    "api": API,
    "init_doc": ", weights, q_ref = (1, 0, 0, 0) and the rotor model at rest",
    "driver_doc": ", and `AttitudeMPC.step` (p packed with q flipped towards q_ref, the rotor-model memory m1/m2 "
    "and u_last advanced)",
    "plant_doc": ", `octo_attitude_plant` (the example's plant: the prediction model, one Euler step)",
    "api_doc": "octo_attitude_set_weights(&m, Q_w, Q_q, R, R_d);  /* runtime weights */\n"
    "octo_attitude_set_torque_bound(&m, bound_Nm);      /* |tau_i| <= bound_Nm[i] [N m] */\n"
    "octo_attitude_step(&m, w, q, tau_ext, torque_Nm, &info);  /* every T_s: packs p, solves */\n",
    "include": '#include "octo_attitude_casadi.h" /* the demo plant */\n',
    "in_doc": "w[3] q[4] tau_ext[3]",
    "out_doc": "tau[3] [N m]",
    "plant": "octo_attitude_plant",
    "p_doc": "`octo_attitude_step` packs p itself; `octo_attitude_solve` takes a packed one.",
}
