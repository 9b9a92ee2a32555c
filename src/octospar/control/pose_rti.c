/* One Gauss-Newton real-time iteration of the pose OCP, all N moves free (octospar).
 *
 * Prepended by octospar.control.riccati: #defines N (moves = prediction steps), NP (steps with a state
 * cost), D (dead time [samples]), NR (rotors), LIN (the CasADi-generated step and Jacobians (x, w, ext) -> (x+, dx+/dx,
 * dx+/dw)), LIN_SZ_IW and LIN_SZ_W (its work sizes), TCOL (the step's exact zeros, riccati.exact_zeros), and that
 * function's code; followed by lin_lanes, the same function on vectors of stages (riccati.lanes_source), or
 * LIN_LANES_SCALAR where that cannot translate it.
 *
 * The dead time's known commands are applied before the OCP, so move j acts at prediction step j + D. One step:
 * f~ = a f + b u (the exact lag of the NR rotor forces), x+ = RK4(x, CAM f~), u_prev+ = u. The rigid body sees the
 * forces only through their wrench w = CAM f, whose lag is the same, w~ = a w + b CAM u (one lag for all rotors),
 * so the QP's state is s = [x (13), w (6), u_prev (NR)]: 27 entries for eight rotors instead of the 29 with f,
 * and exactly the same QP. The cost is octospar's residual squared: sqrt(Q) on the state error after each step
 * ([v, p, w, q[1:4]] of x less the stage's reference), sqrt(R) on u - u_ff, sqrt(R_d) on u - u_prev. The step
 * linearises at the given states (multiple shooting, the gaps in the QP; or along the
 * rollout of the guess) and solves the linear-quadratic problem by a Riccati recursion that uses the
 * structure of the step (one lag for every rotor, u_prev does not feed the dynamics), inside a primal-dual
 * active-set method for the input bounds. */

#include <string.h>

#define NX 13
#define NW 6
#define NZ (NX + NW)
#define NS (NZ + NR)
/* rows padded with zeros to whole AVX2 vectors: the products run over whole rows with no scalar remainder */
#define SP ((NS + 3) / 4 * 4)
#define ZP ((NZ + 3) / 4 * 4)
/* the active set's tolerance: a free input beyond its bound by more [N], a fixed one whose multiplier has the
 * wrong sign by more [cost/N]; rounding noise below it would make the set flip from pass to pass */
#define AS_TOL 1e-9

/* Products of a matrix and rows of whole vectors, C[i][:] (+)= or -= sum_l A(i, l) B[l][:], two rows of C held in
 * registers over all l (the row-by-row form was bound by its stores). The sums run over l in order, so every
 * entry is that of the plain loop bit for bit, in every build. A(i, l) = A[i * ai + l * al]. GCC's vector
 * extension: 4 doubles where the build has AVX, 2 (SSE2) otherwise. */
#ifdef __AVX__
#define VL 4
#else
#define VL 2
#endif
typedef double vd __attribute__((vector_size(VL * sizeof(double))));
/* lanes of a and b picked by index (b's lanes from VL on): GCC's or clang's builtin */
#ifdef __clang__
#define SHUF2(a, b, i, j) __builtin_shufflevector(a, b, i, j)
#define SHUF4(a, b, i, j, k, l) __builtin_shufflevector(a, b, i, j, k, l)
#else
typedef long long vl __attribute__((vector_size(VL * sizeof(long long))));
#define SHUF2(a, b, i, j) __builtin_shuffle(a, b, (vl){i, j})
#define SHUF4(a, b, i, j, k, l) __builtin_shuffle(a, b, (vl){i, j, k, l})
#endif
static inline vd ld(const double* p) {
  vd r;
  memcpy(&r, p, sizeof r);
  return r;
}
static inline void st(double* p, vd v) { memcpy(p, &v, sizeof v); }
/* rows of nv vectors (nv <= SP / VL); zero: C starts from zero; sub: the sum is subtracted; mask (or NULL): bit l of
 * mask[i] clear where A(i, l) is an exact zero, a term left out (it would add a zero). Always inlined with constant
 * nv, zero, sub and mask, so each call compiles to its own loops. */
static inline __attribute__((always_inline)) void row_product(int n, int nl, const double* A, int ai, int al,
                                                              const double* B, int ldb, double* C, int ldc, int nv,
                                                              int zero, int sub, const unsigned* mask) {
  int i = 0;
  for (; i + 1 < n; i += 2) {
    vd c0[SP / VL], c1[SP / VL];
    for (int v = 0; v < nv; v++) {
      c0[v] = zero ? (vd){0} : ld(C + i * ldc + VL * v);
      c1[v] = zero ? (vd){0} : ld(C + (i + 1) * ldc + VL * v);
    }
    const unsigned both = mask ? mask[i] | mask[i + 1] : ~0u;
    for (int l = 0; l < nl; l++) {
      if (!(both >> l & 1)) continue;
      const double a0 = A[i * ai + l * al], a1 = A[(i + 1) * ai + l * al];
      for (int v = 0; v < nv; v++) {
        const vd b = ld(B + l * ldb + VL * v);
        c0[v] = sub ? c0[v] - a0 * b : c0[v] + a0 * b;
        c1[v] = sub ? c1[v] - a1 * b : c1[v] + a1 * b;
      }
    }
    for (int v = 0; v < nv; v++) {
      st(C + i * ldc + VL * v, c0[v]);
      st(C + (i + 1) * ldc + VL * v, c1[v]);
    }
  }
  for (; i < n; i++) {
    vd c0[SP / VL];
    for (int v = 0; v < nv; v++) c0[v] = zero ? (vd){0} : ld(C + i * ldc + VL * v);
    for (int l = 0; l < nl; l++) {
      if (mask && !(mask[i] >> l & 1)) continue;
      for (int v = 0; v < nv; v++) {
        const vd t = A[i * ai + l * al] * ld(B + l * ldb + VL * v);
        c0[v] = sub ? c0[v] - t : c0[v] + t;
      }
    }
    for (int v = 0; v < nv; v++) st(C + i * ldc + VL * v, c0[v]);
  }
}

/* TT[k] = [dx+/dx | dx+/dw] of step k (NX x ZP, its padding zero); bit l of TCOLS[i] set where T[l][i] is not an
 * exact zero of the step (TCOL, from octospar.control.riccati) */
static const unsigned TCOLS[NZ] = TCOL;
static double Xs[N + 1][NX], Fs[N + 1][NR], TT[N][NX][ZP], GAP[N][NX];
static double KK[N][NR][SP], KF[N][NR], LO[N][NR], HI[N][NR];
static double QUU[N][NR][NR], QUS[N][NR][SP], QU[N][NR], DU[N][NR], GRAD[N][NR], DX[N + 1][NX];
/* the value function of each s_k plus s_k's state cost (1/2 s'PK s + PVK's), its padding columns zero; kept for the
 * next active-set pass: the active set changes mostly in the first stages (on recorded spar problems at most the
 * 15th), and a pass redoes only the stages up to the last change (the plans are the same bit for bit; multi-pass
 * solves took 41 % less, p99 18 % less) */
static double PK[N + 1][NS][SP], PVK[N + 1][SP];
static double lin_w[LIN_SZ_W > 0 ? LIN_SZ_W : 1];
static casadi_int lin_iw[LIN_SZ_IW > 0 ? LIN_SZ_IW : 1];

/* x+ and, if jx and jw are given, its Jacobians (column-major, as CasADi writes them). */
static int step(const double* x, const double* w, const double* ext, double* xn, double* jx, double* jw) {
  const double* arg[3] = {x, w, ext};
  double jx_local[NX * NX], jw_local[NX * 6];
  double* res[3] = {xn, jx ? jx : jx_local, jw ? jw : jw_local};
  return LIN(arg, res, lin_iw, lin_w, 0);
}

/* the step and its Jacobians on vectors of stages, lane l one stage (generated after this file from the same
 * operations as LIN, so each lane is LIN's result bit for bit) */
static void lin_lanes(const vd* x, const vd* w, const vd* ext, vd* xn, vd* jx, vd* jw);
static inline vd bc(double c) {
  vd r;
  for (int l = 0; l < VL; l++) r[l] = c;
  return r;
}
#ifdef LIN_LANES_SCALAR /* the step has operations with no vector form: each lane by the scalar function */
static void lin_lanes(const vd* x, const vd* w, const vd* ext, vd* xn, vd* jx, vd* jw) {
  for (int l = 0; l < VL; l++) {
    double xs[NX], ws[NW], es[NW], xo[NX], jxo[NX * NX], jwo[NX * NW];
    for (int i = 0; i < NX; i++) xs[i] = x[i][l];
    for (int c = 0; c < NW; c++) ws[c] = w[c][l], es[c] = ext[c][l];
    step(xs, ws, es, xo, jxo, jwo);
    for (int i = 0; i < NX; i++) xn[i][l] = xo[i];
    for (int i = 0; i < NX * NX; i++) jx[i][l] = jxo[i];
    for (int i = 0; i < NX * NW; i++) jw[i][l] = jwo[i];
  }
}
#endif
/* multiple shooting: XN[k] = the step from Xs[k] under WS[k] (the wrench of the guess's forces), and TT[k], VL
 * stages a time (the last lanes of a short group repeat its last stage) */
static double XN[N][NX], WS[N][NW];
static void linearise_lanes(const double* ext) {
  vd e[NW];
  for (int c = 0; c < NW; c++) e[c] = bc(ext[c]);
  for (int k0 = 0; k0 < N; k0 += VL) {
    vd x[NX], w[NW], xn[NX], jx[NX * NX], jw[NX * NW];
    for (int l = 0; l < VL; l++) {
      const int k = k0 + l < N ? k0 + l : N - 1;
      for (int i = 0; i < NX; i++) x[i][l] = Xs[k][i];
      for (int c = 0; c < NW; c++) w[c][l] = WS[k][c];
    }
    lin_lanes(x, w, e, xn, jx, jw);
    for (int l = 0; l < VL && k0 + l < N; l++) {
      const int k = k0 + l;
      for (int i = 0; i < NX; i++) {
        XN[k][i] = xn[i][l];
        for (int j = 0; j < NX; j++) TT[k][i][j] = jx[j * NX + i][l];
        for (int c = 0; c < NW; c++) TT[k][i][NX + c] = jw[c * NX + i][l];
      }
    }
  }
}

/* w = CAM f, the rotor forces' body wrench */
static void wrench(const double* cam, const double* f, double* w) {
  for (int c = 0; c < NW; c++) {
    w[c] = 0;
    for (int r = 0; r < NR; r++) w[c] += cam[c * NR + r] * f[r];
  }
}

/* the state entries that carry a cost, each against its stage's reference: v, p, w, q[1:4] */
static const int SEL[12] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 11, 12};

/* ref: one stage's 12 entries [v, p, w, q[1:4]] */
static double state_error(const double* x, const double* ref, int j) { return x[SEL[j]] - ref[j]; }

/* Adds the state cost of s_k, if it has one, to the quadratic 1/2 s'P s + p's (the deviation along the guess). */
static void state_cost(int k, const double* ref, const double* W, double P[NS][SP], double* p) {
  if (k + D > NP) return;
  for (int j = 0; j < 12; j++) {
    P[SEL[j]][SEL[j]] += W[j];
    p[SEL[j]] += W[j] * state_error(Xs[k], ref + 12 * (k - 1 + D), j);
  }
}

/* The upper triangle of H (ZP x ZP) set to its lower one's mirror image, a VL x VL block at a time (transposed in
 * registers), the blocks on the diagonal entry by entry: exact copies. */
static void mirror(double H[ZP][ZP]) {
  for (int I = 1; I < ZP / VL; I++)
    for (int J = 0; J < I; J++) {
      vd r[VL];
      for (int a = 0; a < VL; a++) r[a] = ld(&H[VL * I + a][VL * J]);
#if VL == 4
      const vd t0 = SHUF4(r[0], r[1], 0, 4, 2, 6), t1 = SHUF4(r[0], r[1], 1, 5, 3, 7);
      const vd t2 = SHUF4(r[2], r[3], 0, 4, 2, 6), t3 = SHUF4(r[2], r[3], 1, 5, 3, 7);
      st(&H[VL * J][VL * I], SHUF4(t0, t2, 0, 1, 4, 5));
      st(&H[VL * J + 1][VL * I], SHUF4(t1, t3, 0, 1, 4, 5));
      st(&H[VL * J + 2][VL * I], SHUF4(t0, t2, 2, 3, 6, 7));
      st(&H[VL * J + 3][VL * I], SHUF4(t1, t3, 2, 3, 6, 7));
#else
      st(&H[VL * J][VL * I], SHUF2(r[0], r[1], 0, 2));
      st(&H[VL * J + 1][VL * I], SHUF2(r[0], r[1], 1, 3));
#endif
    }
  for (int I = 0; I < ZP / VL; I++)
    for (int a = 1; a < VL; a++)
      for (int b = 0; b < a; b++) H[VL * I + b][VL * I + a] = H[VL * I + a][VL * I + b];
}

/* Cholesky of the rows/cols `idx` (m of them) of the NR x NR matrix H, stored transposed: Lt[j][i] = L(i, j), i >= j,
 * rows of whole vectors (NRP). Right-looking, each step's update of the trailing rows along whole vectors; every
 * entry is H's lower entry less the same products in the same order as the plain left-looking loop's, so L is that
 * loop's bit for bit. 0 if not positive definite. */
#define NRP ((NR + VL - 1) / VL * VL)
static int cholesky(const double H[NR][NR], const int* idx, int m, double Lt[NR][NRP]) {
  double A[NR][NRP] = {{0}};
  for (int j = 0; j < m; j++) {
    const int c = idx[j];
    for (int i = j; i < m; i++) A[j][i] = H[idx[i]][c]; /* the lower entry (i, j) */
  }
  for (int j = 0; j < m; j++) {
    const double s = A[j][j];
    if (!(s > 0)) return 0;
    const double d = sqrt(s);
    for (int v = 0; v < NRP / VL; v++) st(Lt[j] + VL * v, ld(A[j] + VL * v) / bc(d));
    Lt[j][j] = d;
    for (int l = j + 1; l < m; l++) { /* entries left of the diagonal come out as garbage, never read */
      const double t = Lt[j][l];
      for (int v = 0; v < NRP / VL; v++) st(A[l] + VL * v, ld(A[l] + VL * v) - t * ld(Lt[j] + VL * v));
    }
  }
  return 1;
}

/* y = L^-T L^-1 y in place (m entries), L stored transposed */
static void chol_solve(const double Lt[NR][NRP], int m, double* y) {
  for (int i = 0; i < m; i++) {
    for (int k = 0; k < i; k++) y[i] -= Lt[k][i] * y[k];
    y[i] /= Lt[i][i];
  }
  for (int i = m - 1; i >= 0; i--) {
    for (int k = i + 1; k < m; k++) y[i] -= Lt[i][k] * y[k];
    y[i] /= Lt[i][i];
  }
}

/* Backward Riccati recursion on V(s) = 1/2 s'Ps + p's with the inputs in `act` (-1: at lb, 1: at ub) fixed on
 * their bounds; stores the gains and each stage's Q-function (for the multipliers). 0, or 2 if a block of the
 * free inputs' Hessian is not positive definite. */
static int backward(const double* U, const double* u_last, const double* uff, const double* ref, const double* W,
                    double R, double RD, double a, const double* cam, const int* act, int kstart) {
  const double b = 1.0 - a;
  if (kstart == N - 1) {
    memset(PK[N], 0, sizeof PK[N]);
    memset(PVK[N], 0, sizeof PVK[N]);
    state_cost(N, ref, W, PK[N], PVK[N]);
  } /* else the stages after kstart are those of the last pass: start from its value function there */
  double H[ZP][ZP];
  for (int i = NZ; i < ZP; i++) /* the padding rows, read by mirror() and never written */
    for (int j = 0; j < ZP; j++) H[i][j] = 0.0;
  for (int k = kstart; k >= 0; k--) {
    double(*P)[SP] = PK[k + 1], *p = PVK[k + 1], (*Pn)[SP] = PK[k], *pn = PVK[k], pc[SP];
    /* T = [dx+/dx | dx+/dw] maps z = (x, w~) to x+; V+ as a quadratic in (z, u): H, Hzu, P's u block, hz, p's u part */
    /* the gap shifts V+'s gradient: p + P c (c in x only; P's rows for its columns, P being symmetric bit for bit) */
    double Pc[SP];
    row_product(1, NX, GAP[k], 0, 1, &P[0][0], SP, Pc, SP, SP / VL, 1, 0, 0);
    for (int v = 0; v < SP / VL; v++) st(pc + VL * v, ld(p + VL * v) + ld(Pc + VL * v));
    const double(*T)[ZP] = TT[k];
    double M[NZ][SP], Hzu[NZ][NR], hz[ZP];
    /* hz = T' pc[x] + pc[w] */
    for (int i = 0; i < ZP; i++) hz[i] = i >= NX && i < NZ ? pc[i] : 0.0;
    row_product(1, NX, pc, 0, 1, &T[0][0], ZP, hz, ZP, ZP / VL, 0, 0, 0);
    /* M = T' P[x rows] = T' [Pxx Pxw Pxu] (NZ x NS), the step's exact zeros left out */
    row_product(NZ, NX, &T[0][0], 1, ZP, &P[0][0], SP, &M[0][0], SP, SP / VL, 1, 0, TCOLS);
    /* H = T' Pxx T + T' Pxw E + E' Pwx T + E' Pww E: whole rows, then the lower triangle mirrored */
    row_product(NZ, NX, &M[0][0], SP, 1, &T[0][0], ZP, &H[0][0], ZP, ZP / VL, 1, 0, 0);
    mirror(H);
    for (int i = 0; i < NZ; i++) {
      for (int c = 0; c < NW; c++) {
        H[i][NX + c] += M[i][NX + c];
        H[NX + c][i] += M[i][NX + c];
      }
      for (int r = 0; r < NR; r++) Hzu[i][r] = M[i][NZ + r] + (i >= NX ? P[i][NZ + r] : 0.0);
    }
    for (int d = 0; d < NW; d++)
      for (int c = 0; c < NW; c++) H[NX + d][NX + c] += P[NX + d][NX + c];
    /* w~ = a w + b C u (C = CAM): HC = H[:, w] C, and the w rows of Hzu and hz through C */
    double HC[NZ][NR], CHC[NR][NR], CHzu[NR][NR], Chz[NR];
    for (int i = 0; i < NZ; i++)
      for (int r = 0; r < NR; r++) {
        double t = 0;
        for (int c = 0; c < NW; c++) t += H[i][NX + c] * cam[c * NR + r];
        HC[i][r] = t;
      }
    for (int r = 0; r < NR; r++) {
      double t = 0;
      for (int c = 0; c < NW; c++) t += cam[c * NR + r] * hz[NX + c];
      Chz[r] = t;
      for (int q = 0; q < NR; q++) {
        double h = 0, z = 0;
        for (int c = 0; c < NW; c++) {
          h += cam[c * NR + r] * HC[NX + c][q];
          z += cam[c * NR + r] * Hzu[NX + c][q];
        }
        CHC[r][q] = h;
        CHzu[r][q] = z;
      }
    }
    /* the Q-function in (s, u), plus the stage's input cost */
    const double* u = U + k * NR;
    const double* up = k ? U + (k - 1) * NR : u_last;
    double(*Quu)[NR] = QUU[k];
    double* qu = QU[k];
    double(*Qus)[SP] = QUS[k]; /* the Hessian's (u, s) block, its padding columns zero */
    double qs[SP];
    for (int c = NS; c < SP; c++) qs[c] = 0.0;
    for (int i = 0; i < NZ; i++) {
      double scale = i >= NX ? a : 1.0;
      qs[i] = scale * hz[i];
      for (int r = 0; r < NR; r++) Qus[r][i] = scale * (b * HC[i][r] + Hzu[i][r]);
    }
    for (int r = 0; r < NR; r++) {
      double du = u[r] - up[r];
      qs[NZ + r] = -RD * du;
      for (int c = 0; c < NR; c++) {
        Qus[c][NZ + r] = r == c ? -RD : 0.0;
        Quu[r][c] = b * b * CHC[r][c] + b * (CHzu[r][c] + CHzu[c][r]) + P[NZ + r][NZ + c];
      }
      Quu[r][r] += R + RD;
      qu[r] = b * Chz[r] + pc[NZ + r] + R * (u[r] - uff[k * NR + r]) + RD * du;
    }
    /* the inputs on their bounds are fixed there; the free ones: k_F = -Quu_FF^-1 (qu_F + Quu_FC k_C) and
     * K_F = -Quu_FF^-1 Qus_F = -L^-T Y with Y = L^-1 Qus_F; and V(s) = Qss - Y'Y */
    const int* ak = act + k * NR;
    double L[NR][NRP], kf[NR], inv[NR]; /* L transposed: L[j][i] = L(i, j) */
    int idx[NR], m = 0;
    for (int r = 0; r < NR; r++) {
      kf[r] = ak[r] < 0 ? LO[k][r] : ak[r] > 0 ? HI[k][r] : 0.0;
      if (!ak[r]) idx[m++] = r;
      else memset(KK[k][r], 0, sizeof KK[k][r]); /* the free inputs' rows are written below */
    }
    if (!cholesky(Quu, idx, m, L)) return 2;
    double y[NR];
    for (int i = 0; i < m; i++) {
      inv[i] = 1.0 / L[i][i];
      y[i] = qu[idx[i]];
      for (int r = 0; r < NR; r++) y[i] += Quu[idx[i]][r] * kf[r];
    }
    chol_solve(L, m, y);
    for (int i = 0; i < m; i++) kf[idx[i]] = -y[i];
    static double Y[NR][SP], Z[NR][SP];
    for (int i = 0; i < m; i++) { /* each row held in registers */
      vd row[SP / VL];
      for (int v = 0; v < SP / VL; v++) row[v] = ld(Qus[idx[i]] + VL * v);
      for (int l = 0; l < i; l++) {
        const double t = L[l][i];
        for (int v = 0; v < SP / VL; v++) row[v] -= t * ld(Y[l] + VL * v);
      }
      const double s = inv[i];
      for (int v = 0; v < SP / VL; v++) st(Y[i] + VL * v, row[v] * s);
    }
    for (int i = m - 1; i >= 0; i--) {
      vd row[SP / VL];
      for (int v = 0; v < SP / VL; v++) row[v] = ld(Y[i] + VL * v);
      for (int l = i + 1; l < m; l++) {
        const double t = L[i][l];
        for (int v = 0; v < SP / VL; v++) row[v] -= t * ld(Z[l] + VL * v);
      }
      const double s = inv[i];
      for (int v = 0; v < SP / VL; v++) {
        row[v] *= s;
        st(Z[i] + VL * v, row[v]);
        st(KK[k][idx[i]] + VL * v, -row[v]);
      }
    }
    /* p = qs + Qus' k + K'(Quu k + qu) */
    double g[NR];
    for (int r = 0; r < NR; r++) {
      KF[k][r] = kf[r];
      g[r] = qu[r];
      for (int c = 0; c < NR; c++) g[r] += Quu[r][c] * kf[c];
    }
    for (int v = 0; v < SP / VL; v++) {
      vd s = ld(qs + VL * v);
      for (int r = 0; r < NR; r++) {
        const double kr = kf[r], gr = g[r];
        s += ld(Qus[r] + VL * v) * kr + ld(KK[k][r] + VL * v) * gr;
      }
      st(pn + VL * v, s);
    }
    /* P = Qss - Y'Y, Qss: H with w~ = a w on (x, w), R_d on the u_prev diagonal. Qss is symmetric and each
     * entry's products are summed in the same order as its mirror's, so P is symmetric bit for bit. */
    const double aa = a * a;
    for (int i = 0; i < NZ; i++) {
      for (int j = 0; j < NX; j++) Pn[i][j] = i < NX ? H[i][j] : a * H[i][j];
      for (int j = NX; j < NZ; j++) Pn[i][j] = i < NX ? a * H[i][j] : aa * H[i][j];
      for (int j = NZ; j < SP; j++) Pn[i][j] = 0.0; /* the padding too: it stays zero whatever came before */
    }
    for (int i = NZ; i < NS; i++)
      for (int j = 0; j < SP; j++) Pn[i][j] = i == j ? RD : 0.0;
    row_product(NS, m, &Y[0][0], 1, SP, &Y[0][0], SP, &Pn[0][0], SP, SP / VL, 0, 1, 0);
    if (k) state_cost(k, ref, W, Pn, pn);
  }
  return 0;
}

/* Forward pass on the linearised dynamics: the steps DU and, for the inputs fixed on a bound (act), the cost's
 * gradient in them, GRAD (the bound's multiplier). */
static void forward(double a, const double* cam, const int* act) {
  const double b = 1.0 - a;
  double ds[NS];
  for (int i = 0; i < NS; i++) ds[i] = 0;
  for (int k = 0; k < N; k++) {
    double wt[NW], xn[NX];
    for (int r = 0; r < NR; r++) {
      double s = KF[k][r];
      for (int c = 0; c < NS; c++) s += KK[k][r][c] * ds[c];
      DU[k][r] = s;
    }
    for (int r = 0; r < NR; r++) {
      if (!act[k * NR + r]) continue; /* a free input's gradient is zero up to rounding, and never read */
      double g = QU[k][r];
      for (int c = 0; c < NR; c++) g += QUU[k][r][c] * DU[k][c];
      for (int c = 0; c < NS; c++) g += QUS[k][r][c] * ds[c];
      GRAD[k][r] = g;
    }
    for (int c = 0; c < NW; c++) {
      double s = 0;
      for (int r = 0; r < NR; r++) s += cam[c * NR + r] * DU[k][r];
      wt[c] = a * ds[NX + c] + b * s;
    }
    for (int i = 0; i < NX; i++) {
      double s = 0;
      for (int j = 0; j < NX; j++) s += TT[k][i][j] * ds[j];
      for (int c = 0; c < NW; c++) s += TT[k][i][NX + c] * wt[c];
      xn[i] = s + GAP[k][i];
    }
    for (int i = 0; i < NX; i++) {
      ds[i] = xn[i];
      DX[k + 1][i] = xn[i];
    }
    for (int c = 0; c < NW; c++) ds[NX + c] = wt[c];
    for (int r = 0; r < NR; r++) ds[NZ + r] = DU[k][r];
  }
}

/* Inputs: x0 (13), f0 (NR), pending (D x NR), u_last (NR), ext (6), ref (NP x 12: each stage's v, p, w and
 * q[1:4], that in x0's hemisphere), uff (N x NR), sqrt_q (12), sqrt_r, sqrt_rd, lb, ub (NR), cam (6 x NR,
 * row-major), a (lag factor exp(-T/tau)); U (N x NR): the guess in, the new plan out; X ((N + 1) x 13): the
 * states to linearise at in (multiple shooting; NaN: the rollout of U, single shooting), the new plan's
 * predicted states out; act (N x NR): the active set to start from in (-1 at lb, 0 free, 1 at ub), the
 * solution's out. The box-constrained QP is solved by a primal-dual active-set method (Hintermueller, Ito and
 * Kunisch 2002), each pass one Riccati recursion, at most max_pass of them. info: [cost at the linearisation
 * point (the residual squared), passes, status (0 ok, 1 a non-finite number, 2 a Hessian not positive
 * definite, 3 the active set still changed after max_pass: the plan is clamped into the bounds)]. */
int pose_rti(const double* x0, const double* f0, const double* pending, const double* u_last, const double* ext,
             const double* ref, const double* uff, const double* sqrt_q, double sqrt_r, double sqrt_rd,
             const double* lb, const double* ub, const double* cam, double a, int max_pass, double* U, double* X,
             int* act, double* info) {
  const double b = 1.0 - a, R = sqrt_r * sqrt_r, RD = sqrt_rd * sqrt_rd;
  double W[12], cost = 0.0;
  for (int j = 0; j < 12; j++) W[j] = sqrt_q[j] * sqrt_q[j];
  double x[NX], f[NR], w[6];
  for (int i = 0; i < NX; i++) x[i] = x0[i];
  for (int r = 0; r < NR; r++) f[r] = f0[r];
  info[0] = NAN;
  info[1] = 0;
  info[2] = 0;
  /* the dead time: commands already issued */
  for (int k = 0; k < D; k++) {
    for (int r = 0; r < NR; r++) f[r] = a * f[r] + b * pending[k * NR + r];
    wrench(cam, f, w);
    double xn[NX];
    if (step(x, w, ext, xn, 0, 0)) return -1;
    for (int i = 0; i < NX; i++) x[i] = xn[i];
    if (k < NP)
      for (int j = 0; j < 12; j++) cost += W[j] * pow(state_error(x, ref + 12 * k, j), 2);
  }
  /* linearisation along the guess: the rollout of U (single shooting), or the states X (multiple shooting) */
  const int shoot = isfinite(X[NX]);
  for (int i = 0; i < NX; i++) Xs[0][i] = x[i];
  for (int r = 0; r < NR; r++) Fs[0][r] = f[r];
  for (int k = 0; k < N; k++) { /* the rotor forces along the guess, and their wrench over each step */
    for (int r = 0; r < NR; r++) Fs[k + 1][r] = a * Fs[k][r] + b * U[k * NR + r];
    wrench(cam, Fs[k + 1], WS[k]);
  }
  if (shoot) { /* the nodes are the guess (each quaternion normalised): every stage's step is known at once */
    for (int k = 0; k < N; k++) {
      double qn = 0;
      for (int i = 0; i < NX; i++) Xs[k + 1][i] = X[(k + 1) * NX + i];
      for (int i = 9; i < 13; i++) qn += Xs[k + 1][i] * Xs[k + 1][i];
      for (int i = 9; i < 13; i++) Xs[k + 1][i] /= sqrt(qn);
    }
    linearise_lanes(ext);
  }
  for (int k = 0; k < N; k++) {
    const double* u = U + k * NR;
    const double* up = k ? U + (k - 1) * NR : u_last;
    for (int r = 0; r < NR; r++) {
      LO[k][r] = lb[r] - u[r];
      HI[k][r] = ub[r] - u[r];
      cost += R * pow(u[r] - uff[k * NR + r], 2) + RD * pow(u[r] - up[r], 2);
    }
    if (shoot) { /* the gap is the step's miss of the next node */
      for (int i = 0; i < NX; i++) GAP[k][i] = XN[k][i] - Xs[k + 1][i];
    } else {
      double jx[NX * NX], jw[NX * 6], xn[NX];
      if (step(Xs[k], WS[k], ext, xn, jx, jw)) return -1;
      for (int i = 0; i < NX; i++) {
        Xs[k + 1][i] = xn[i];
        GAP[k][i] = xn[i] - Xs[k + 1][i];
        for (int j = 0; j < NX; j++) TT[k][i][j] = jx[j * NX + i];
        for (int c = 0; c < NW; c++) TT[k][i][NX + c] = jw[c * NX + i];
      }
    }
    if (k + D < NP)
      for (int j = 0; j < 12; j++) cost += W[j] * pow(state_error(Xs[k + 1], ref + 12 * (k + D), j), 2);
  }
  info[0] = cost;
  if (!isfinite(cost)) {
    info[2] = 1;
    return 0;
  }
  /* active-set passes: a free input beyond a bound is fixed on it, a fixed one whose multiplier has the wrong
   * sign is freed */
  int changed = 1, pass = 0, kstart = N - 1;
  while (changed && pass < max_pass) {
    pass++;
    if (backward(U, u_last, uff, ref, W, R, RD, a, cam, act, kstart)) {
      info[1] = pass;
      info[2] = 2;
      return 0;
    }
    forward(a, cam, act);
    changed = 0;
    int last = -1;
    for (int k = 0; k < N; k++)
      for (int r = 0; r < NR; r++) {
        int* s = act + k * NR + r;
        int next = *s;
        if (HI[k][r] - LO[k][r] <= 0) next = -1; /* lb = ub (a lost rotor): fixed, never freed */
        else if (*s == 0) next = DU[k][r] < LO[k][r] - AS_TOL ? -1 : DU[k][r] > HI[k][r] + AS_TOL ? 1 : 0;
        else if (*s < 0 && GRAD[k][r] < -AS_TOL) next = 0;
        else if (*s > 0 && GRAD[k][r] > AS_TOL) next = 0;
        if (next != *s) {
          changed = 1;
          last = k;
        }
        *s = next;
      }
    kstart = last; /* the next pass redoes the stages up to the last change */
  }
  info[1] = pass;
  if (changed) info[2] = 3;
  for (int k = 0; k <= N; k++) /* the predicted states of the new plan (linearised): the next guess */
    for (int i = 0; i < NX; i++) X[k * NX + i] = Xs[k][i] + (k ? DX[k][i] : 0.0);
  for (int k = 0; k < N; k++)
    for (int r = 0; r < NR; r++) {
      double d = DU[k][r], v = d <= LO[k][r] ? lb[r] : d >= HI[k][r] ? ub[r] : U[k * NR + r] + d; /* exact bounds */
      U[k * NR + r] = v;
      if (!isfinite(v)) info[2] = 1;
    }
  return 0;
}

/* pose_rti as one solve of a receding horizon: with `warm`, first the last solve's predicted states X and active
 * set act (its outputs, in place) shifted by one move, the last repeated, the states' quaternions flipped where
 * x0 changed hemisphere (q and -q), and the guess U clipped into [lb, ub]. A failed iteration (status 1 or 2, or
 * an error) leaves U and act as they were before it (after the warm start) and X NaN, so the next solve starts
 * from the rollout of its guess. */
int pose_rti_solve(const double* x0, const double* f0, const double* pending, const double* u_last,
                   const double* ext, const double* ref, const double* uff, const double* sqrt_q, double sqrt_r,
                   double sqrt_rd, const double* lb, const double* ub, const double* cam, double a, int max_pass,
                   double* U, double* X, int* act, double* info, int warm) {
  static double U0[N * NR];
  static int act0[N * NR];
  if (warm) {
    memmove(X, X + NX, N * NX * sizeof(double));
    memmove(act, act + NR, (N - 1) * NR * sizeof(int));
    double dot = 0;
    for (int i = 9; i < 13; i++) dot += X[i] * x0[i];
    if (dot < 0)
      for (int k = 0; k <= N; k++)
        for (int i = 9; i < 13; i++) X[k * NX + i] = -X[k * NX + i];
    for (int j = 0; j < N * NR; j++) {
      const double u = U[j] < lb[j % NR] ? lb[j % NR] : U[j];
      U[j] = u > ub[j % NR] ? ub[j % NR] : u; /* NaN stays NaN, as in numpy's clip */
    }
  }
  memcpy(U0, U, sizeof U0);
  memcpy(act0, act, sizeof act0);
  const int rc = pose_rti(x0, f0, pending, u_last, ext, ref, uff, sqrt_q, sqrt_r, sqrt_rd, lb, ub, cam, a, max_pass, U,
                          X, act, info);
  if (rc || info[2] == 1 || info[2] == 2) {
    memcpy(U, U0, sizeof U0);
    memcpy(act, act0, sizeof act0);
    for (int i = 0; i < (N + 1) * NX; i++) X[i] = NAN;
  }
  return rc;
}
