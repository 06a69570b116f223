/* cmd_describe.c -- 'dynsim describe JNT [MSL] [--json]': model summary (issue 3).
 *
 * Segments with mass, COM and inertia (SI, segment frame), joints with the mobilizer the model
 * uses for them, gencoords with ranges and defaults (degrees for rotational gencoords, m for
 * translational ones: file units, said in the output), muscles with their parameters (SI;
 * pennation in degrees). Text by default; --json prints one JSON object (same content, field
 * names carry the unit). Exit codes: 0 ok, 1 usage, 2 the model did not load. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static void help(FILE *out) {
  fprintf(out,
          "usage: dynsim describe JNT [MSL] [--json]\n\n"
          "Load a SIMM joint file (and muscle file) and print a summary of the model:\n"
          "  segments: mass (kg), centre of mass (m, segment frame), inertia about the COM\n"
          "            (kg m^2, segment axes), the joint they hang from;\n"
          "  joints:   parent and child segment, mobilizer kind (weld, pin, slider, custom,\n"
          "            kinematic) and the gencoords it owns; a custom joint owning none\n"
          "            whose motion copies other joints' gencoords says which (copies ...);\n"
          "  gencoords: range and default value in degrees (rotational) or m (translational),\n"
          "            as in the joint file; locked / clamped flags;\n"
          "  muscles:  max force (N), optimal fiber length (m), tendon slack length (m),\n"
          "            pennation (deg), max contraction velocity (L0/s), muscle model,\n"
          "            path points, excitation pulse (onset/offset s, level), wrap objects and\n"
          "            whether each wraps the path at the default pose.\n\n"
          "  --json       print one JSON object instead of text\n"
          "  -h, --help   this text\n\n"
          "exit codes: 0 ok, 1 usage error, 2 the model did not load (file:line on stderr).\n");
}



/* the model's default pose (SI) into q (nq + 1) */
static void default_pose(const dyn_model *m, double *q) {
  for (int i = 0; i < dyn_model_nq(m); i++) {
    dyn_q_info qi;
    dyn_model_get_q_info(m, i, &qi);
    q[i] = qi.default_value;
  }
}

/* which of muscle im's wrap objects wrap its path at the default pose (wrapping: nwrap) */
static void wraps_at_default(const dyn_model *m, int im, int nwrap, int *wrapping) {
  double q[64];
  dyn_error err;
  for (int k = 0; k < nwrap; k++) wrapping[k] = 0;
  if (dyn_model_nq(m) >= 64) return;
  default_pose(m, q);
  dyn_model_calc_muscle_wraps(m, q, dyn_model_nq(m), im, wrapping, NULL, nwrap, &err);
}

static void json_vec(const double *v, int n) {
  putchar('[');
  for (int i = 0; i < n; i++) {
    if (i) printf(", ");
    cli_json_num(v[i]);
  }
  putchar(']');
}

/* range and default in file units (deg or m); user_per_si may be negative: keep low <= high */
static void q_user(const dyn_q_info *qi, double *lo, double *hi, double *def) {
  double a = qi->range[0] * qi->user_per_si, b = qi->range[1] * qi->user_per_si;
  *lo = a < b ? a : b;
  *hi = a < b ? b : a;
  *def = qi->default_value * qi->user_per_si;
}

static const char *law_name(dyn_muscle_law law) {
  return law == DYN_MUSCLE_THELEN2003 ? "thelen2003" : "simm4";
}

/* The gencoords that joint ij copies when it is a custom joint owning none: its DOFs are
 * functions of gencoords whose identity DOF is in another joint (coupled copies,
 * docs/formats.md#jnt-joints). The model does not keep the couplings, so they come from the joint
 * file itself (jf, Nullable when it did not read). Distinct names into out[], count returned. */
static int copied_coords(const dyn_jnt_file *jf, const dyn_model *m, int ij, const char **out,
                         int cap) {
  dyn_joint_info ji;
  if (!jf || dyn_model_get_joint_info(m, ij, &ji) != DYN_OK || ji.kind != DYN_JOINT_CUSTOM ||
      ji.nmobility > 0) {
    return 0;
  }
  const char *name = dyn_model_joint_name(m, ij);
  int n = 0;
  for (int j = 0; j < jf->njoint; j++) {
    if (!name || strcmp(jf->joints[j].name, name)) continue;
    for (int d = 0; d < 6; d++) {
      const dyn_jnt_dof *dof = &jf->joints[j].dof[d];
      if (dof->kind != DYN_DOF_FUNCTION || dof->gencoord < 0 || dof->gencoord >= jf->ngencoord) {
        continue;
      }
      const char *g = jf->gencoords[dof->gencoord].name;
      int seen = 0;
      for (int k = 0; k < n; k++) seen |= !strcmp(out[k], g);
      if (!seen && n < cap) out[n++] = g;
    }
  }
  return n;
}

static void print_json(const dyn_model *m, const dyn_jnt_file *jf, const char *jnt,
                       const char *msl) {
  double g[3] = {0, 0, 0};
  dyn_model_get_gravity(m, g);
  printf("{\n  \"joint_file\": ");
  cli_json_str(jnt);
  printf(",\n  \"muscle_file\": ");
  if (msl) cli_json_str(msl);
  else printf("null");
  printf(",\n  \"units\": {\"angles\": \"deg\", \"lengths\": \"m\", \"mass\": \"kg\", "
         "\"inertia\": \"kg m^2\", \"force\": \"N\"},\n");
  printf("  \"gravity_m_s2\": ");
  json_vec(g, 3);
  printf(",\n  \"segments\": [");
  for (int is = 0; is < dyn_model_nsegment(m); is++) {
    dyn_segment_info si;
    dyn_model_get_segment_info(m, is, &si);
    printf("%s\n    {\"name\": ", is ? "," : "");
    cli_json_str(dyn_model_segment_name(m, is));
    printf(", \"mass_kg\": ");
    cli_json_num(si.mass_kg);
    printf(", \"com_m\": ");
    json_vec(si.com_m, 3);
    printf(", \"inertia_kg_m2\": ");
    json_vec(si.inertia, 9);
    printf(", \"parent_joint\": ");
    if (si.parent_joint >= 0) cli_json_str(dyn_model_joint_name(m, si.parent_joint));
    else printf("null");
    printf(", \"kinematic\": %s}", si.kinematic ? "true" : "false");
  }
  printf("\n  ],\n  \"joints\": [");
  for (int ij = 0; ij < dyn_model_njoint(m); ij++) {
    dyn_joint_info ji;
    dyn_model_get_joint_info(m, ij, &ji);
    printf("%s\n    {\"name\": ", ij ? "," : "");
    cli_json_str(dyn_model_joint_name(m, ij));
    printf(", \"parent\": ");
    cli_json_str(dyn_model_segment_name(m, ji.parent));
    printf(", \"child\": ");
    cli_json_str(dyn_model_segment_name(m, ji.child));
    printf(", \"mobilizer\": ");
    cli_json_str(dyn_joint_kind_name(ji.kind));
    printf(", \"gencoords\": [");
    int k = 0;
    for (int iq = 0; iq < dyn_model_nq(m); iq++) {
      dyn_q_info qi;
      dyn_model_get_q_info(m, iq, &qi);
      if (qi.joint != ij) continue;
      printf("%s", k++ ? ", " : "");
      cli_json_str(dyn_model_q_name(m, iq));
    }
    printf("]");
    const char *cp[6];
    const int ncp = copied_coords(jf, m, ij, cp, 6);
    if (ncp > 0) {
      printf(", \"copies\": [");
      for (int k2 = 0; k2 < ncp; k2++) {
        printf("%s", k2 ? ", " : "");
        cli_json_str(cp[k2]);
      }
      printf("]");
    }
    printf("}");
  }
  printf("\n  ],\n  \"gencoords\": [");
  for (int iq = 0; iq < dyn_model_nq(m); iq++) {
    dyn_q_info qi;
    dyn_model_get_q_info(m, iq, &qi);
    double lo, hi, def;
    q_user(&qi, &lo, &hi, &def);
    const char *u = qi.rotational ? "deg" : "m";
    printf("%s\n    {\"name\": ", iq ? "," : "");
    cli_json_str(dyn_model_q_name(m, iq));
    printf(", \"rotational\": %s, \"range_%s\": ", qi.rotational ? "true" : "false", u);
    double r[2] = {lo, hi};
    json_vec(r, 2);
    printf(", \"default_%s\": ", u);
    cli_json_num(def);
    printf(", \"joint\": ");
    cli_json_str(dyn_model_joint_name(m, qi.joint));
    printf(", \"locked\": %s, \"clamped\": %s}", qi.locked ? "true" : "false",
           qi.clamped ? "true" : "false");
  }
  printf("\n  ],\n  \"muscles\": [");
  for (int im = 0; im < dyn_model_nmuscle(m); im++) {
    dyn_muscle_info mi;
    dyn_model_get_muscle_info(m, im, &mi);
    printf("%s\n    {\"name\": ", im ? "," : "");
    cli_json_str(dyn_model_muscle_name(m, im));
    printf(", \"max_force_N\": ");
    cli_json_num(mi.max_force_N);
    printf(", \"opt_fiber_length_m\": ");
    cli_json_num(mi.opt_fiber_length_m);
    printf(", \"tendon_slack_length_m\": ");
    cli_json_num(mi.tendon_slack_length_m);
    printf(", \"pennation_deg\": ");
    cli_json_num(mi.pennation_rad * 180.0 / M_PI);
    printf(", \"max_contraction_velocity_L0_per_s\": ");
    cli_json_num(mi.max_contraction_velocity);
    printf(", \"muscle_model\": %d, \"law\": ", mi.model);
    cli_json_str(law_name(mi.law));
    printf(", \"timescale_s\": ");
    cli_json_num(mi.timescale_s);
    printf(", \"activation1\": ");
    cli_json_num(mi.activation1);
    printf(", \"activation2\": ");
    cli_json_num(mi.activation2);
    printf(", \"damping\": ");
    cli_json_num(mi.damping);
    printf(", \"path_points\": %d, \"excitation\": ", mi.npoint);
    if (mi.has_pulse) {
      printf("{\"onset_s\": ");
      cli_json_num(mi.onset_s);
      printf(", \"offset_s\": ");
      cli_json_num(mi.offset_s);
      printf(", \"level\": ");
      cli_json_num(mi.level);
      printf("}");
    } else {
      printf("null");
    }
    if (mi.nwrap > 0) {  /* docs/formats.md#wrap-objects: at the default pose */
      int w[64];
      const int nw = mi.nwrap < 64 ? mi.nwrap : 64;
      wraps_at_default(m, im, nw, w);
      printf(", \"wraps\": [");
      for (int k = 0; k < nw; k++) {
        printf("%s{\"object\": ", k ? ", " : "");
        cli_json_str(dyn_model_muscle_wrap_name(m, im, k));
        printf(", \"wrapping_at_default_pose\": %s}", w[k] ? "true" : "false");
      }
      printf("]");
    }
    printf("}");
  }
  printf("\n  ]\n}\n");
}

static void print_text(const dyn_model *m, const dyn_jnt_file *jf, const char *jnt,
                       const char *msl) {
  double g[3] = {0, 0, 0};
  dyn_model_get_gravity(m, g);
  printf("model: %s%s%s\n", jnt, msl ? " + " : "", msl ? msl : "");
  printf("gravity: %g %g %g m/s^2\n", g[0], g[1], g[2]);

  printf("\nsegments (%d): mass kg, COM m (segment frame), inertia about COM kg m^2\n",
         dyn_model_nsegment(m));
  printf("  %-12s %10s  %-32s %-44s %s\n", "name", "mass", "com x y z", "Ixx Iyy Izz Ixy Ixz Iyz",
         "joint");
  for (int is = 0; is < dyn_model_nsegment(m); is++) {
    dyn_segment_info si;
    dyn_model_get_segment_info(m, is, &si);
    const double *I = si.inertia;
    char com[64], in[96];
    snprintf(com, sizeof com, "%.6g %.6g %.6g", si.com_m[0], si.com_m[1], si.com_m[2]);
    snprintf(in, sizeof in, "%.6g %.6g %.6g %.3g %.3g %.3g", I[0], I[4], I[8], I[1], I[2], I[5]);
    printf("  %-12s %10.6g  %-32s %-44s %s%s\n", dyn_model_segment_name(m, is), si.mass_kg, com,
           in, si.parent_joint >= 0 ? dyn_model_joint_name(m, si.parent_joint) : "-",
           si.kinematic ? " (kinematic)" : "");
  }

  printf("\njoints (%d):\n", dyn_model_njoint(m));
  printf("  %-14s %-12s %-12s %-10s %s\n", "name", "parent", "child", "mobilizer", "gencoords");
  for (int ij = 0; ij < dyn_model_njoint(m); ij++) {
    dyn_joint_info ji;
    dyn_model_get_joint_info(m, ij, &ji);
    char qs[512] = "-";
    size_t len = 0;
    for (int iq = 0; iq < dyn_model_nq(m); iq++) {
      dyn_q_info qi;
      dyn_model_get_q_info(m, iq, &qi);
      if (qi.joint != ij || len >= sizeof qs - 1) continue;
      len += (size_t)snprintf(qs + len, sizeof qs - len, "%s%s", len ? " " : "",
                              dyn_model_q_name(m, iq));
    }
    const char *cp[6];
    const int ncp = len ? 0 : copied_coords(jf, m, ij, cp, 6);
    for (int k = 0; k < ncp && len < sizeof qs - 1; k++) {
      len += (size_t)snprintf(qs + len, sizeof qs - len, "%s%s", k ? " " : "- (copies ",
                              cp[k]);
    }
    if (ncp > 0 && len < sizeof qs - 1) snprintf(qs + len, sizeof qs - len, ")");
    printf("  %-14s %-12s %-12s %-10s %s\n", dyn_model_joint_name(m, ij),
           dyn_model_segment_name(m, ji.parent), dyn_model_segment_name(m, ji.child),
           dyn_joint_kind_name(ji.kind), qs);
  }

  printf("\ngencoords (%d): range and default in degrees (rotational) or m (translational)\n",
         dyn_model_nq(m));
  printf("  %-14s %-5s %-22s %10s  %-14s %s\n", "name", "unit", "range", "default", "joint",
         "flags");
  for (int iq = 0; iq < dyn_model_nq(m); iq++) {
    dyn_q_info qi;
    dyn_model_get_q_info(m, iq, &qi);
    double lo, hi, def;
    q_user(&qi, &lo, &hi, &def);
    char range[64];
    snprintf(range, sizeof range, "%.6g .. %.6g", lo, hi);
    printf("  %-14s %-5s %-22s %10.6g  %-14s %s%s\n", dyn_model_q_name(m, iq),
           qi.rotational ? "deg" : "m", range, def, dyn_model_joint_name(m, qi.joint),
           qi.locked ? "locked " : "", qi.clamped ? "clamped" : "");
  }

  if (!msl) return;
  printf("\nmuscles (%d): F0 N, L0 m (optimal fiber), Ls m (tendon slack), pennation deg,"
         " vmax L0/s\n", dyn_model_nmuscle(m));
  printf("  %-12s %9s %9s %9s %9s %6s  %-5s %-10s %6s  %s\n", "name", "F0", "L0", "Ls",
         "pennation", "vmax", "model", "law", "points", "excitation (onset s, offset s, level)");
  for (int im = 0; im < dyn_model_nmuscle(m); im++) {
    dyn_muscle_info mi;
    dyn_model_get_muscle_info(m, im, &mi);
    char exc[96] = "-"; /* no onset/offset pulse: the file's excitation, if any */
    if (mi.has_pulse) {
      snprintf(exc, sizeof exc, "pulse %g %g %g", mi.onset_s, mi.offset_s, mi.level);
    }
    printf("  %-12s %9.6g %9.6g %9.6g %9.4g %6.4g  %-5d %-10s %6d  %s\n",
           dyn_model_muscle_name(m, im), mi.max_force_N, mi.opt_fiber_length_m,
           mi.tendon_slack_length_m, mi.pennation_rad * 180.0 / M_PI, mi.max_contraction_velocity,
           mi.model, law_name(mi.law), mi.npoint, exc);
  }
  int any = 0;
  for (int im = 0; im < dyn_model_nmuscle(m); im++) {
    dyn_muscle_info mi;
    dyn_model_get_muscle_info(m, im, &mi);
    if (mi.nwrap <= 0) continue;
    if (!any++) printf("\nwrap objects per muscle (* = wrapping at the default pose):\n");
    int w[64];
    const int nw = mi.nwrap < 64 ? mi.nwrap : 64;
    wraps_at_default(m, im, nw, w);
    printf("  %-12s", dyn_model_muscle_name(m, im));
    for (int k = 0; k < nw; k++) {
      printf(" %s%s", dyn_model_muscle_wrap_name(m, im, k), w[k] ? "*" : "");
    }
    printf("\n");
  }
}

int cmd_describe(int argc, char **argv) {
  const char *files[2] = {NULL, NULL};
  int nfile = 0, json = 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      help(stdout);
      return EXIT_OK;
    } else if (!strcmp(a, "--json")) {
      json = 1;
    } else if (a[0] == '-' && a[1]) {
      cli_errorf("describe: unknown option '%s' (see dynsim describe --help)", a);
      return EXIT_USAGE;
    } else if (nfile < 2) {
      files[nfile++] = a;
    } else {
      cli_errorf("describe: expected JNT [MSL], found also '%s' (see dynsim describe --help)", a);
      return EXIT_USAGE;
    }
  }
  if (nfile == 0) {
    cli_errorf("describe: expected a joint file (see dynsim describe --help)");
    return EXIT_USAGE;
  }
  dyn_error err;
  dyn_model *m = dyn_model_load(files[0], files[1], &err);
  if (!m) {
    cli_print_error(&err);
    return cli_exit_code(err.code ? err.code : DYN_ERR_MODEL);
  }
  if (cli_model_warnings(m) != EXIT_OK) {
    cli_errorf("--strict: the model's warnings are errors");
    dyn_model_destroy(m);
    return EXIT_INPUT;
  }
  /* the joint file once more, raw, for what the model does not keep (coupled copies) */
  dyn_jnt_file jf;
  memset(&jf, 0, sizeof jf);
  const int have_jf = dyn_jnt_read(files[0], &jf, &err) == DYN_OK;
  if (json) print_json(m, have_jf ? &jf : NULL, files[0], files[1]);
  else print_text(m, have_jf ? &jf : NULL, files[0], files[1]);
  if (have_jf) dyn_jnt_free(&jf);
  dyn_model_destroy(m);
  return EXIT_OK;
}
