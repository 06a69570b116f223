/* cmd_geometry.c -- 'dynsim geometry JNT MSL --at q=deg,... [--json]' (issue 3): musculotendon
 * length L (m) of every muscle and its moment arm r = -dL/dq (m per rad, i.e. m) about every
 * gencoord, at one pose. The pose is given in file units (degrees for rotational gencoords, m
 * for translational ones); gencoords left out take their default value from the joint file.
 * Exit codes: 0 ok, 1 usage (bad --at), 2 the model did not load, 4 internal. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static void help(FILE *out) {
  fprintf(out,
          "usage: dynsim geometry JNT MSL [--at NAME=VALUE[,NAME=VALUE...]] [--json]\n\n"
          "Muscle-tendon length L (m) and moment arm r = -dL/dq (m, q in radians) of every\n"
          "muscle about every gencoord, at one pose. r > 0 means the muscle pulls the joint in\n"
          "the positive (flexion) direction, e.g. rect_fem has r < 0 about knee_flexion.\n\n"
          "  --at LIST    the pose: comma-separated NAME=VALUE, VALUE in degrees for rotational\n"
          "               gencoords (m for translational); --at may be repeated. Gencoords\n"
          "               not given take their default_value from the joint file.\n"
          "  --json       print {\"pose\": {NAME: deg, ...}, \"muscles\": {MUSCLE:\n"
          "               {\"length\": m, \"moment_arm\": {NAME: m, ...}}, ...}}\n"
          "  -h, --help   this text\n\n"
          "exit codes: 0 ok, 1 usage error (unknown gencoord, bad number), 2 the model did not\n"
          "load (file:line on stderr), 4 internal error.\n");
}



/* parse one --at list into q_user (file units); returns EXIT_OK or EXIT_USAGE */
static int parse_at(const dyn_model *m, const char *list, double *q_user) {
  char buf[1024];
  if (strlen(list) >= sizeof buf) {
    cli_errorf("geometry: --at: list too long");
    return EXIT_USAGE;
  }
  strcpy(buf, list);
  int n = 0;
  for (char *tok = buf, *next; tok; tok = next) {
    /* split at the next comma (strtok_r is not C99) */
    next = strchr(tok, ',');
    if (next) *next++ = '\0';
    if (!*tok) {
      cli_errorf("geometry: --at: empty entry in '%s'", list);
      return EXIT_USAGE;
    }
    n++;
    char *eq = strchr(tok, '=');
    if (!eq || eq == tok) {
      cli_errorf("geometry: --at: expected NAME=VALUE, found '%s'", tok);
      return EXIT_USAGE;
    }
    *eq = '\0';
    const char *name = tok, *val = eq + 1;
    int iq = dyn_model_find_q(m, name);
    if (iq < 0) {
      char names[512] = "";
      size_t len = 0;
      for (int i = 0; i < dyn_model_nq(m) && len < sizeof names - 1; i++) {
        len += (size_t)snprintf(names + len, sizeof names - len, "%s%s", i ? ", " : "",
                                dyn_model_q_name(m, i));
      }
      cli_errorf("geometry: --at: unknown gencoord '%s' (the model has: %s)", name, names);
      return EXIT_USAGE;
    }
    char *end = NULL;
    double v = strtod(val, &end);
    if (!*val || *end || !isfinite(v)) {
      cli_errorf("geometry: --at: %s: expected a number, found '%s'", name, val);
      return EXIT_USAGE;
    }
    q_user[iq] = v;
  }
  if (n == 0) {
    cli_errorf("geometry: --at: expected NAME=VALUE[,NAME=VALUE...], found '%s'", list);
    return EXIT_USAGE;
  }
  return EXIT_OK;
}

int cmd_geometry(int argc, char **argv) {
  const char *files[2] = {NULL, NULL};
  const char *at[32];
  int nfile = 0, nat = 0, json = 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      help(stdout);
      return EXIT_OK;
    } else if (!strcmp(a, "--json")) {
      json = 1;
    } else if (!strcmp(a, "--at") || !strncmp(a, "--at=", 5)) {
      const char *v = a[4] == '=' ? a + 5 : (i + 1 < argc ? argv[++i] : NULL);
      if (!v || !*v) {
        cli_errorf("geometry: --at needs NAME=VALUE[,NAME=VALUE...] (see dynsim geometry --help)");
        return EXIT_USAGE;
      }
      if (nat == 32) {
        cli_errorf("geometry: too many --at options");
        return EXIT_USAGE;
      }
      at[nat++] = v;
    } else if (a[0] == '-' && a[1]) {
      cli_errorf("geometry: unknown option '%s' (see dynsim geometry --help)", a);
      return EXIT_USAGE;
    } else if (nfile < 2) {
      files[nfile++] = a;
    } else {
      cli_errorf("geometry: expected JNT MSL, found also '%s' (see dynsim geometry --help)", a);
      return EXIT_USAGE;
    }
  }
  if (nfile < 2) {
    cli_errorf("geometry: expected a joint file and a muscle file (see dynsim geometry --help)");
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
  const int nq = dyn_model_nq(m), nm = dyn_model_nmuscle(m);
  double *qu = calloc((size_t)nq + 1, sizeof(double)), *q = calloc((size_t)nq + 1, sizeof(double));
  double *lmt = calloc((size_t)nm + 1, sizeof(double));
  double *r = calloc((size_t)nm * nq + 1, sizeof(double));
  int rc = EXIT_OK;
  if (!qu || !q || !lmt || !r) {
    cli_errorf("geometry: out of memory");
    rc = EXIT_INTERNAL;
    goto done;
  }
  /* defaults, then the --at values, then file units -> SI */
  for (int i = 0; i < nq; i++) {
    dyn_q_info qi;
    dyn_model_get_q_info(m, i, &qi);
    qu[i] = qi.default_value * qi.user_per_si;
  }
  for (int k = 0; k < nat; k++) {
    if ((rc = parse_at(m, at[k], qu)) != EXIT_OK) goto done;
  }
  for (int i = 0; i < nq; i++) {
    dyn_q_info qi;
    dyn_model_get_q_info(m, i, &qi);
    q[i] = qu[i] / qi.user_per_si;
  }
  dyn_status st = dyn_model_calc_muscle_geometry(m, q, nq, lmt, nm, r, &err);
  if (st != DYN_OK) {
    cli_print_error(&err);
    rc = cli_exit_code(st);
    goto done;
  }
  /* coincident path points give 0/0 moment arms: meaningless, so an input error, not a table
     of nan with exit 0 */
  for (int im = 0; im < nm; im++) {
    int bad = !isfinite(lmt[im]);
    for (int i = 0; i < nq; i++) bad |= !isfinite(r[(size_t)im * nq + i]);
    if (bad) {
      cli_errorf("%s: muscle %s: expected a finite length and moment arms at this pose, found "
                 "nan (coincident path points?)", files[1], dyn_model_muscle_name(m, im));
      rc = EXIT_INPUT;
    }
  }
  if (rc != EXIT_OK) goto done;
  if (json) {
    printf("{\"pose\": {");
    for (int i = 0; i < nq; i++) {
      printf("%s", i ? ", " : "");
      cli_json_str(dyn_model_q_name(m, i));
      printf(": ");
      cli_json_num(qu[i]);
    }
    printf("},\n \"muscles\": {");
    for (int im = 0; im < nm; im++) {
      printf("%s\n  ", im ? "," : "");
      cli_json_str(dyn_model_muscle_name(m, im));
      printf(": {\"length\": ");
      cli_json_num(lmt[im]);
      printf(", \"moment_arm\": {");
      for (int i = 0; i < nq; i++) {
        printf("%s", i ? ", " : "");
        cli_json_str(dyn_model_q_name(m, i));
        printf(": ");
        cli_json_num(r[im * nq + i]);
      }
      printf("}}");
    }
    printf("\n}}\n");
  } else {
    printf("pose:");
    for (int i = 0; i < nq; i++) {
      dyn_q_info qi;
      dyn_model_get_q_info(m, i, &qi);
      printf("%s %s %.10g %s", i ? "," : "", dyn_model_q_name(m, i), qu[i],
             qi.rotational ? "deg" : "m");
    }
    printf("\n\n%-14s %12s", "muscle", "length (m)");
    for (int i = 0; i < nq; i++) printf("  r %s (m)", dyn_model_q_name(m, i));
    printf("\n");
    for (int im = 0; im < nm; im++) {
      printf("%-14s %12.6f", dyn_model_muscle_name(m, im), lmt[im]);
      for (int i = 0; i < nq; i++) {
        int w = (int)strlen(dyn_model_q_name(m, i)) + 8;
        double v = r[im * nq + i];
        printf("  %*.6f", w, fabs(v) < 5e-7 ? 0.0 : v); /* no "-0.000000" */
      }
      printf("\n");
    }
  }
done:
  free(qu);
  free(q);
  free(lmt);
  free(r);
  dyn_model_destroy(m);
  return rc;
}
