/* thread_test.c -- the thread-safety promise of dynsim.h (STYLE A7, T7): one dyn_model shared
 * read-only by several threads, each running its own dyn_sim of the nominal kick and its own
 * model-level calls; every result equals the serial result bit for bit (== on doubles is the
 * point here: determinism, not accuracy). The inverse-dynamics calls alternate gravity on and
 * off and a reaction joint, so the threads contend for the one System the model lends
 * (dyn_model_borrow_inverse) while others build their own, and a lent System's previous use
 * must not show. Run under ThreadSanitizer in CI (scripts/test.sh). */
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "dynsim.h"

#define NTHREAD 4
#define NSTEP 40
#define NFRAME 5

typedef struct job {
  const dyn_model *m;
  int integrator;
  double q[NSTEP][2];
  double lmt[16];
  double tau[4][NFRAME * 2];
  dyn_reaction reac[2][NFRAME];
  int ok;
} job;

static int joint_index(const dyn_model *m, const char *name) {
  for (int i = 0; i < dyn_model_njoint(m); i++) {
    if (!strcmp(dyn_model_joint_name(m, i), name)) return i;
  }
  return -1;
}

/* four inverse-dynamics calls over NFRAME frames of a made-up motion: gravity on, off, on with
 * the knee's reaction, off with the hip's */
static void inverse_calls(job *j) {
  double q[NFRAME * 2], u[NFRAME * 2], a[NFRAME * 2];
  for (int k = 0; k < NFRAME * 2; k++) {
    q[k] = 0.3 + 0.1 * k;
    u[k] = 2.0 - 0.5 * k;
    a[k] = 10.0 * (k % 3) - 7.0;
  }
  for (int c = 0; c < 4; c++) {
    dyn_error err;
    dyn_inverse_def d = dyn_inverse_def_default();
    d.include_gravity = c % 2 == 0;
    if (c >= 2) {
      d.reaction_joint = joint_index(j->m, c == 2 ? "knee" : "hip");
      d.reactions = j->reac[c - 2];
      if (d.reaction_joint < 0) j->ok = 0;
    }
    if (dyn_model_calc_inverse_dynamics(j->m, &d, NFRAME, q, u, a, 2, j->tau[c], &err)) j->ok = 0;
  }
}

static void *run(void *arg) {
  job *j = arg;
  dyn_error err;
  double q0[2] = {-25 / 57.29577951308232, 100 / 57.29577951308232};
  dyn_sim_def d = dyn_sim_def_default();
  d.integrator = (dyn_integrator)j->integrator;
  d.q0 = q0;
  dyn_sim *s = dyn_sim_create(j->m, &d, &err);
  j->ok = s != NULL;
  for (int k = 0; s && k < NSTEP; k++) {
    if (dyn_sim_step(s, 0.01) != DYN_OK) j->ok = 0;
    dyn_sim_get_q(s, j->q[k], 2);
  }
  dyn_sim_destroy(s);
  if (dyn_model_calc_muscle_geometry(j->m, q0, 2, j->lmt, dyn_model_nmuscle(j->m), NULL, &err)) j->ok = 0;
  inverse_calls(j);
  return NULL;
}

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load("models/kick/kick.jnt", "data/kick_nominal.msl", &err);
  if (!m) {
    fprintf(stderr, "%s\n", err.message);
    return 1;
  }
  job serial[2], par[NTHREAD];
  for (int i = 0; i < 2; i++) {
    memset(&serial[i], 0, sizeof serial[i]);
    serial[i].m = m;
    serial[i].integrator = i; /* CVODE and RK-Merson: both paths must be re-entrant */
    run(&serial[i]);
    CHECK(serial[i].ok);
  }
  pthread_t th[NTHREAD];
  for (int i = 0; i < NTHREAD; i++) {
    memset(&par[i], 0, sizeof par[i]);
    par[i].m = m;
    par[i].integrator = i % 2;
    pthread_create(&th[i], NULL, run, &par[i]);
  }
  for (int i = 0; i < NTHREAD; i++) pthread_join(th[i], NULL);
  for (int i = 0; i < NTHREAD; i++) {
    CHECK(par[i].ok);
    CHECK(memcmp(par[i].q, serial[i % 2].q, sizeof par[i].q) == 0);
    CHECK(memcmp(par[i].lmt, serial[i % 2].lmt, sizeof par[i].lmt) == 0);
    CHECK(memcmp(par[i].tau, serial[0].tau, sizeof par[i].tau) == 0);
    CHECK(memcmp(par[i].reac, serial[0].reac, sizeof par[i].reac) == 0);
  }
  /* gravity off differs from on (the calls did what they were told), and a call after others
   * equals the first call: the lent System keeps nothing of its last use */
  CHECK(memcmp(serial[0].tau[0], serial[0].tau[1], sizeof serial[0].tau[0]) != 0);
  CHECK(memcmp(serial[0].tau[0], serial[1].tau[0], sizeof serial[0].tau[0]) == 0);
  CHECK(memcmp(serial[0].tau[0], serial[0].tau[2], sizeof serial[0].tau[0]) == 0);
  dyn_model_destroy(m);
  return check_summary();
}
