/* reaction_test.c -- hip (and knee) reaction loads of the kick model.
 * 1. Static: the leg hanging at rest (hip 0, knee 0, held by its inverse-dynamics torques):
 *    the hip force on the femur from the pelvis is the leg's weight, upward, zero horizontal:
 *    F = -(m_thigh + m_shank) g. Tolerance 1e-9 relative (issue 6); both are exact up to
 *    round-off. Checked through inverse dynamics and through a sim with a holding torque.
 * 2. Newton-Euler on the distal leg, at every frame of a muscle-driven forward kick:
 *    F_contact + sum(muscle forces on the leg from across the hip) + sum m g = sum m a_com.
 *    The contact load comes from Simbody's mobilizer reaction (articulated-body recursion),
 *    the muscle forces from our path spreading; their sum must match the mass-weighted
 *    accelerations to 1e-8 relative (issue 6). The COM accelerations themselves are checked
 *    against central second differences of the COM position along q(t) = q + u t + udot t^2/2
 *    (1e-4 relative: truncation h^2 |p''''| with h = 1e-4 s).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "dynsim.h"

typedef struct hold {
  double tau[2];
} hold;

static int holding(double t, int nq, const double *q, const double *u, double *tau, void *ud) {
  for (int i = 0; i < nq; i++) tau[i] = ((hold *)ud)->tau[i];
  return 0;
}

/* rectus femoris + vasti + iliopsoas on from 0.05 s: a kick-like knee extension and hip flexion */
static int kick_exc(double t, int nm, double *e, void *ud) {
  const int *on = ud;
  for (int i = 0; i < nm; i++) e[i] = (on[i] && t >= 0.05) ? 0.8 : 0.02;
  return 0;
}

static void com_of_leg(const dyn_model *m, const double *q, double com[3], double *mass) {
  int ns = dyn_model_nsegment(m);
  double pos[3 * 16], R[9 * 16];
  dyn_error err;
  dyn_model_calc_segment_poses(m, q, dyn_model_nq(m), pos, R, ns, &err);
  com[0] = com[1] = com[2] = 0;
  *mass = 0;
  const char *leg[] = {"femur", "tibia", "patella"};
  for (int k = 0; k < 3; k++) {
    int s = dyn_model_find_segment(m, leg[k]);
    if (s < 0) continue;
    dyn_segment_info si;
    dyn_model_get_segment_info(m, s, &si);
    for (int i = 0; i < 3; i++) {
      double c = pos[3 * s + i];
      for (int j = 0; j < 3; j++) c += R[9 * s + 3 * i + j] * si.com_m[j];
      com[i] += si.mass_kg * c;
    }
    *mass += si.mass_kg;
  }
  for (int i = 0; i < 3; i++) com[i] /= *mass;
}

int main(void) {
  dyn_error err;
  dyn_model *m = dyn_model_load("models/kick/kick.jnt", "models/kick/kick.msl", &err);
  if (!m) {
    fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.message);
    return 1;
  }
  const int nq = dyn_model_nq(m), nm = dyn_model_nmuscle(m);
  int hip = -1;
  for (int j = 0; j < dyn_model_njoint(m); j++) {
    if (!strcmp(dyn_model_joint_name(m, j), "hip")) hip = j;
  }
  CHECK(hip >= 0 && nq == 2);
  double g[3];
  dyn_model_get_gravity(m, g);
  double mleg = 0;
  const char *leg[] = {"femur", "tibia", "patella"};
  for (int k = 0; k < 3; k++) {
    int s = dyn_model_find_segment(m, leg[k]);
    dyn_segment_info si;
    if (s >= 0 && dyn_model_get_segment_info(m, s, &si) == DYN_OK) mleg += si.mass_kg;
  }
  const double W = mleg * fabs(g[1]);

  /* 1a. static, through inverse dynamics */
  double q0[2] = {0, 0}, z[2] = {0, 0}, tau[2];
  dyn_reaction r;
  dyn_inverse_def def = dyn_inverse_def_default();
  def.reaction_joint = hip;
  def.reactions = &r;
  CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, &def, 1, q0, z, z, nq, tau, &err), DYN_OK);
  CHECK_NEAR(r.contact_force_N[1], W, 0, 1e-9);
  CHECK_NEAR(r.contact_force_N[0], 0, 1e-9 * W, 0);
  CHECK_NEAR(r.contact_force_N[2], 0, 1e-9 * W, 0);
  CHECK_NEAR(r.gravity_part_N[1], W, 0, 1e-9);

  /* 1a'. the same at a pose where the knee restraint acts (knee 5 deg past its 0 deg stop, hip
     17 deg): the joints' torques change, the hip still carries exactly the leg's weight */
  {
    double qr[2], zr[2] = {0, 0}, taur[2];
    qr[dyn_model_find_q(m, "hip_flexion")] = 17 / 57.29577951308232;
    qr[dyn_model_find_q(m, "knee_flexion")] = -5 / 57.29577951308232;
    CHECK_STATUS(dyn_model_calc_inverse_dynamics(m, &def, 1, qr, zr, zr, nq, taur, &err), DYN_OK);
    CHECK_NEAR(r.contact_force_N[1], W, 0, 1e-9);
    CHECK_NEAR(r.contact_force_N[0], 0, 1e-9 * W, 0);
  }

  /* 1b. static, through a sim holding the leg with those torques (muscles off) */
  hold h = {{tau[0], tau[1]}};
  dyn_sim_def sd = dyn_sim_def_default();
  sd.muscles = 0;
  sd.torque = holding;
  sd.user_data = &h;
  sd.q0 = q0;
  dyn_sim *s = dyn_sim_create(m, &sd, &err);
  CHECK(s != NULL);
  if (s) {
    CHECK_STATUS(dyn_sim_calc_reaction(s, hip, &r, NULL, 0), DYN_OK);
    CHECK_NEAR(r.contact_force_N[1], W, 0, 1e-9);
    CHECK_NEAR(r.contact_force_N[0], 0, 1e-9 * W, 0);
    double ud[2];
    dyn_sim_get_udot(s, ud, 2);
    CHECK_NEAR(ud[0], 0, 1e-9, 0); /* rad/s^2: the holding torques balance gravity */
    CHECK_NEAR(ud[1], 0, 1e-9, 0);
    dyn_sim_destroy(s);
  }

  /* 2. Newton-Euler along a muscle-driven kick */
  int *on = calloc((size_t)nm, sizeof(int));
  const char *kickers[] = {"rect_fem", "vasti", "iliopsoas"};
  for (int k = 0; k < 3; k++) {
    int im = dyn_model_find_muscle(m, kickers[k]);
    if (im >= 0) on[im] = 1;
  }
  double qs[2];
  qs[dyn_model_find_q(m, "hip_flexion")] = -10 / 57.29577951308232;
  qs[dyn_model_find_q(m, "knee_flexion")] = 80 / 57.29577951308232;
  sd = dyn_sim_def_default();
  sd.excitation = kick_exc;
  sd.user_data = on;
  sd.q0 = qs;
  sd.accuracy = 1e-7;
  s = dyn_sim_create(m, &sd, &err);
  CHECK(s != NULL);
  double *part = malloc(sizeof(double) * 3 * nm);
  double worst = 0, worst_fd = 0;
  int frames = 0;
  for (int f = 0; s && f < 40; f++) {
    if (f > 0 && dyn_sim_step(s, 0.005) != DYN_OK) {
      fprintf(stderr, "step failed: %s\n", dyn_sim_error(s)->message);
      CHECK(0);
      break;
    }
    CHECK_STATUS(dyn_sim_calc_reaction(s, hip, &r, part, nm), DYN_OK);
    double sum[3], scale = W;
    for (int i = 0; i < 3; i++) {
      sum[i] = r.inertial_part_N[i] + r.gravity_part_N[i];
      for (int im = 0; im < nm; im++) sum[i] += part[3 * im + i];
      scale = fmax(scale, fabs(r.contact_force_N[i]));
    }
    for (int i = 0; i < 3; i++) {
      CHECK_NEAR(sum[i], r.contact_force_N[i], 0, 1e-8 * scale / (fabs(r.contact_force_N[i]) + 1e-300));
      worst = fmax(worst, fabs(sum[i] - r.contact_force_N[i]) / scale);
    }
    /* the inertial part = m_leg * a_com by finite differences of the COM (pelvis frame =
       ground in the kick model) */
    double q[2], u[2], ud[2];
    dyn_sim_get_q(s, q, 2);
    dyn_sim_get_u(s, u, 2);
    dyn_sim_get_udot(s, ud, 2);
    const double hh = 1e-4;
    double qp[2], qm[2], cp[3], cm[3], c0[3], mass;
    for (int i = 0; i < 2; i++) {
      qp[i] = q[i] + u[i] * hh + 0.5 * ud[i] * hh * hh;
      qm[i] = q[i] - u[i] * hh + 0.5 * ud[i] * hh * hh;
    }
    com_of_leg(m, qp, cp, &mass);
    com_of_leg(m, qm, cm, &mass);
    com_of_leg(m, q, c0, &mass);
    for (int i = 0; i < 2; i++) {
      double a_fd = (cp[i] - 2 * c0[i] + cm[i]) / (hh * hh);
      double ref = mass * a_fd;
      CHECK_NEAR(r.inertial_part_N[i], ref, 1e-4 * (W + fabs(ref)), 0);
      worst_fd = fmax(worst_fd, fabs(r.inertial_part_N[i] - ref) / (W + fabs(ref)));
    }
    frames++;
  }
  printf("Newton-Euler sum vs contact over %d frames: worst %.3g (relative); inertial part vs "
         "finite-difference COM: worst %.3g\n", frames, worst, worst_fd);
  dyn_sim_destroy(s);
  free(part);
  free(on);
  dyn_model_destroy(m);
  return check_summary();
}
