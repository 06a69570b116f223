/* coupled_spine_test.c -- issue 13 item 3: gencoords spread over several joints, the identity
 * DOF of none (tests/io/compat/coupled_spine.jnt: lumbar_roll and lumbar_bend turn each of
 * five vertebrae by a fraction of their value; the lowest also slides by a spline of the
 * bend). dynsim gives each such gencoord to the first joint it drives and couples the others
 * to it by constraints (docs/model.md#coupled-coordinates). Checks, each against an
 * independent route:
 *  1. power balance: for inverse-dynamics torques tau at (q, u, a), u . tau = dE/dt along
 *     q(t) = q + u t + a t^2/2 with E = kinetic + gravitational energy
 *     (dyn_model_calc_energy: Simbody's kinetic energy of all bodies and -sum m g . c). dE/dt
 *     by the fourth-order central difference, h = 2e-4 s: truncation ~h^4 |E^(5)| plus round-off
 *     ~1e-16 E/h measure about 1e-11 of sum |u_i tau_i| (1e-3 s gave 5e-10, truncation); the
 *     check is 1e-9 relative (issue);
 *  2. moment arms through the coupled joints = -dL/dq by central differences (h = 1e-6 rad:
 *     error ~h^2 L''' + 1e-16 L/h, below 1e-9 m; checked to 1e-8 m);
 *  3. mass-centre velocities (every segment and the whole body) = d/dt of the positions by
 *     central differences along q + u t (h = 1e-6 s: below 1e-8 m/s; checked to 1e-7);
 *  4. a passive forward run (CVODE, accuracy 1e-8) conserves E within 1e-5 of its kinetic-
 *     energy scale (integration error only). */
#include <math.h>
#include <stdlib.h>

#include "check.h"
#include "dynsim.h"

#define JNT "tests/io/compat/coupled_spine.jnt"
#define MSL "tests/io/compat/coupled_spine.msl"
#define NQ 3

static double urand(unsigned *s, double lo, double hi) {
  *s = *s * 1103515245u + 12345u;
  return lo + (hi - lo) * ((*s >> 8) & 0xffffff) / (double)0xffffff;
}

static double energy_at(const dyn_model *m, const double *q, const double *u, const double *a,
                        double t) {
  double qt[NQ], ut[NQ], e[4];
  dyn_error err;
  for (int i = 0; i < NQ; i++) {
    qt[i] = q[i] + u[i] * t + 0.5 * a[i] * t * t;
    ut[i] = u[i] + a[i] * t;
  }
  if (dyn_model_calc_energy(m, qt, ut, NQ, e, &err) != DYN_OK) return NAN;
  return e[0] + e[1];
}

static void power_balance(const dyn_model *m) {
  dyn_error err;
  dyn_inverse_def def = dyn_inverse_def_default();
  def.include_restraints = 0;
  unsigned seed = 777;
  double worst = 0;
  for (int trial = 0; trial < 50; trial++) {
    double q[NQ], u[NQ], a[NQ], tau[NQ];
    for (int i = 0; i < NQ; i++) {
      q[i] = urand(&seed, -0.6, 0.6);
      u[i] = urand(&seed, -2, 2);
      a[i] = urand(&seed, -20, 20);
    }
    CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, &def, 1, q, u, a, NQ, tau, &err), DYN_OK);
    double P = 0, Ps = 0;
    for (int i = 0; i < NQ; i++) {
      P += u[i] * tau[i];
      Ps += fabs(u[i] * tau[i]);
    }
    const double h = 2e-4;
    const double dE = (-energy_at(m, q, u, a, 2 * h) + 8 * energy_at(m, q, u, a, h) -
                       8 * energy_at(m, q, u, a, -h) + energy_at(m, q, u, a, -2 * h)) / (12 * h);
    worst = fmax(worst, fabs(P - dE) / Ps);
  }
  printf("coupled spine: power balance |u.tau - dE/dt| / sum|u_i tau_i| = %.2e\n", worst);
  CHECK(worst < 1e-9);
}

static void moment_arms(const dyn_model *m) {
  dyn_error err;
  const double q[NQ] = {0.1, 0.4, -0.3};
  double L, r[NQ], worst = 0;
  CHECK_STATUS(dyn_model_calc_muscle_geometry(m, q, NQ, &L, 1, r, &err), DYN_OK);
  for (int j = 0; j < NQ; j++) {
    double qp[NQ] = {q[0], q[1], q[2]}, qm[NQ] = {q[0], q[1], q[2]}, Lp, Lm;
    qp[j] += 1e-6;
    qm[j] -= 1e-6;
    dyn_model_calc_muscle_geometry(m, qp, NQ, &Lp, 1, NULL, &err);
    dyn_model_calc_muscle_geometry(m, qm, NQ, &Lm, 1, NULL, &err);
    worst = fmax(worst, fabs(r[j] + (Lp - Lm) / 2e-6));
  }
  printf("coupled spine: moment arms vs -dL/dq %.2e m (r = %.4f %.4f %.4f)\n", worst, r[0], r[1],
         r[2]);
  CHECK(fabs(r[1]) > 1e-3 && fabs(r[2]) > 1e-3);  /* the coupled coordinates do move it */
  CHECK(worst < 1e-8);
}

static void mass_centres(const dyn_model *m) {
  dyn_error err;
  const int ns = dyn_model_nsegment(m);
  const double q[NQ] = {-0.2, 0.3, 0.5}, u[NQ] = {1.5, -2.0, 0.7}, h = 1e-6;
  double *p = calloc(6 * (size_t)(ns + 1), sizeof *p), *v = calloc(3 * (size_t)(ns + 1), sizeof *v);
  double *pm = p + 3 * (ns + 1), qp[NQ], qm[NQ], worst = 0;
  for (int i = 0; i < NQ; i++) qp[i] = q[i] + u[i] * h, qm[i] = q[i] - u[i] * h;
  CHECK_STATUS(dyn_model_calc_mass_centers(m, q, u, NQ, p, v, ns, &err), DYN_OK);
  CHECK_STATUS(dyn_model_calc_mass_centers(m, qp, NULL, NQ, p, NULL, ns, &err), DYN_OK);
  CHECK_STATUS(dyn_model_calc_mass_centers(m, qm, NULL, NQ, pm, NULL, ns, &err), DYN_OK);
  for (int k = 0; k < 3 * (ns + 1); k++) worst = fmax(worst, fabs(v[k] - (p[k] - pm[k]) / (2 * h)));
  printf("coupled spine: mass-centre velocities vs d/dt positions %.2e m/s\n", worst);
  CHECK(worst < 1e-7);
  free(p);
  free(v);
}

static void passive(const dyn_model *m) {
  double q0[NQ] = {0.3, 0.5, -0.4}, q[NQ], u[NQ], z[NQ] = {0, 0, 0}, e[4], e0[4];
  dyn_sim_def d = dyn_sim_def_default();
  d.muscles = 0;
  d.accuracy = 1e-8;
  d.q0 = q0;
  d.enforce_ranges = 0;
  dyn_error err;
  dyn_sim *s = dyn_sim_create(m, &d, &err);
  CHECK(s != NULL);
  if (!s) return;
  CHECK_STATUS(dyn_model_calc_energy(m, q0, z, NQ, e0, &err), DYN_OK);
  double worst = 0, kemax = 0;
  for (int k = 0; k < 50; k++) {
    if (dyn_sim_step(s, 0.01) != DYN_OK) {
      fprintf(stderr, "%s\n", dyn_sim_error(s)->message);
      CHECK(0);
      break;
    }
    dyn_sim_get_q(s, q, NQ);
    dyn_sim_get_u(s, u, NQ);
    dyn_model_calc_energy(m, q, u, NQ, e, &err);
    worst = fmax(worst, fabs(e[0] + e[1] - e0[0] - e0[1]));
    kemax = fmax(kemax, e[0]);
  }
  dyn_sim_destroy(s);
  printf("coupled spine passive: energy drift %.2e J of kinetic %.3f J\n", worst, kemax);
  CHECK(kemax > 1.0);
  CHECK(worst < 1e-5 * kemax);
}

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load(JNT, MSL, &err);
  CHECK(m != NULL);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return check_summary();
  }
  CHECK(dyn_model_nq(m) == NQ && dyn_model_find_q(m, "lumbar_roll") >= 0 &&
        dyn_model_find_q(m, "lumbar_bend") >= 0);
  power_balance(m);
  moment_arms(m);
  mass_centres(m);
  passive(m);
  dyn_model_destroy(m);
  return check_summary();
}
