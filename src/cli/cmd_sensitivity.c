/* cmd_sensitivity.c -- 'dynsim sensitivity PARAMS [options]' (issue 4, the lab's first
 * objective): how the peak and RMS joint moments of the inverse-dynamics run change when the
 * task kinematics are perturbed. Parses argv into cases (degrees -> radians with the model's
 * gencoord factors), calls dyn_sensitivity_run (c_api/dynsim_sensitivity.h), prints the table
 * and optionally writes CSV. Exit codes: 0 ok, 1 usage, 2 input error, 3/4 as dynsim run. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "dynsim_sensitivity.h"

#define MAX_CASES 256

static void help(FILE *out) {
  fprintf(out,
          "usage: dynsim sensitivity PARAMS [--offset Q=DEG]... [--noise [Q=]DEG]...\n"
          "                          [--trials N] [--seed S] [--cutoff HZ]... [--time-scale K]...\n"
          "                          [--lowpass gcv|butterworth] [--model FILE.jnt]\n"
          "                          [--csv FILE]\n\n"
          "Sensitivity of the joint moments of an inverse-dynamics run (PARAMS as for 'dynsim\n"
          "run', e.g. data/params_inverse.txt) to perturbations of its kinematics. Each case\n"
          "perturbs the angle samples of the kinetics file, smooths them again as the run does\n"
          "and computes the joint torques; the table gives per case and gencoord the peak |tau|\n"
          "(N m), the time of that peak (s), the RMS of tau over the frames (N m) and their\n"
          "change against the unperturbed run (%%). Noise cases give mean +- sd over the\n"
          "trials.\n\n"
          "  --offset Q=DEG      add DEG degrees to every sample of gencoord Q (Q = all: every\n"
          "                      gencoord); m for a translational gencoord\n"
          "  --noise [Q=]DEG     add Gaussian noise of sd DEG degrees to every sample (of Q, or\n"
          "                      of every gencoord), over --trials seeded trials\n"
          "  --trials N          trials per noise case (default 20)\n"
          "  --seed S            noise seed, a non-negative integer (default 1); same seed, same\n"
          "                      numbers\n"
          "  --cutoff HZ         smooth every position column at HZ Hz instead of its _gcv_N tag\n"
          "  --time-scale K      the same motion K times faster (K > 1) or slower: frame times\n"
          "                      t0 + (t - t0)/K, cut-offs K f_c (the smoothed motion is exactly\n"
          "                      time-scaled; velocities x K, accelerations x K^2)\n"
          "  --lowpass KIND      gcv (default, GCV spline) or butterworth, as 'dynsim run'\n"
          "  --model FILE.jnt    joint file overriding the params' joint_file\n"
          "  --csv FILE          also write the table as CSV (file units: deg, Hz, s, N m)\n"
          "  -h, --help          this text\n\n"
          "Without perturbation options: the standard sweep, offsets +-2 deg per gencoord,\n"
          "noise 0.5 and 1 deg on every gencoord x 20 trials, cut-offs 6, 8, 12, 15 Hz, time\n"
          "scales 0.9 and 1.1.\n\n"
          "exit codes: 0 ok, 1 usage error, 2 input error (file:line on stderr), 3 simulation\n"
          "failure, 4 internal error.\n");
}

static int parse_num(const char *opt, const char *s, double *v) {
  char *end = NULL;
  *v = strtod(s, &end);
  if (!*s || *end || !isfinite(*v)) {
    cli_errorf("sensitivity: %s expects a number, found '%s'", opt, s);
    return 0;
  }
  return 1;
}

/* Q=DEG (or DEG alone when allowed: every gencoord) -> name (static copy) and value */
static int parse_q_value(const char *opt, const char *s, int allow_bare, char *name, size_t nn,
                         double *v) {
  const char *eq = strchr(s, '=');
  if (!eq) {
    if (!allow_bare) {
      cli_errorf("sensitivity: %s expects GENCOORD=DEG, found '%s'", opt, s);
      return 0;
    }
    snprintf(name, nn, "all");
    return parse_num(opt, s, v);
  }
  if (eq == s || (size_t)(eq - s) >= nn) {
    cli_errorf("sensitivity: %s expects GENCOORD=DEG, found '%s'", opt, s);
    return 0;
  }
  memcpy(name, s, (size_t)(eq - s));
  name[eq - s] = '\0';
  return parse_num(opt, eq + 1, v);
}

typedef struct raw_case {
  dyn_sens_kind kind;
  char q[128];      /* "all" or a gencoord name */
  double value;     /* as typed: deg (m), Hz, factor */
} raw_case;

/* degrees -> SI with the model's gencoord factors; unknown names are usage errors */
static int convert_cases(const char *params, const char *model_jnt, const raw_case *raw, int n,
                         dyn_sens_case *cases, int *rc) {
  int need_model = 0;
  for (int i = 0; i < n; i++) {
    need_model |= raw[i].kind == DYN_SENS_OFFSET || raw[i].kind == DYN_SENS_NOISE;
  }
  for (int i = 0; i < n; i++) {
    cases[i].kind = raw[i].kind;
    cases[i].q_name = NULL;
    cases[i].value = raw[i].value;
  }
  if (!need_model) return 1;
  dyn_error err;
  dyn_params p;
  dyn_status st = dyn_params_read(params, &p, &err);
  if (st) {
    cli_print_error(&err);
    *rc = cli_exit_code(st);
    return 0;
  }
  const char *jnt = model_jnt ? model_jnt : p.joint_file;
  if (!jnt) {
    cli_errorf("%s: the params file names no joint_file and no --model was given",
               params);
    dyn_params_free(&p);
    *rc = EXIT_INPUT;
    return 0;
  }
  dyn_model *m = dyn_model_load(jnt, NULL, &err);
  dyn_params_free(&p);
  if (!m) {
    cli_print_error(&err);
    *rc = cli_exit_code(err.code ? err.code : DYN_ERR_MODEL);
    return 0;
  }
  int ok = 1;
  for (int i = 0; i < n && ok; i++) {
    if (raw[i].kind != DYN_SENS_OFFSET && raw[i].kind != DYN_SENS_NOISE) continue;
    double f = 180.0 / 3.14159265358979323846; /* "all": degrees for the angles */
    if (strcmp(raw[i].q, "all")) {
      int iq = dyn_model_find_q(m, raw[i].q);
      if (iq < 0) {
        cli_errorf("sensitivity: unknown gencoord '%s' (the model has %s%s%s)", raw[i].q,
                   dyn_model_q_name(m, 0) ? dyn_model_q_name(m, 0) : "none",
                   dyn_model_nq(m) > 1 ? ", " : "",
                   dyn_model_nq(m) > 1 ? dyn_model_q_name(m, 1) : "");
        *rc = EXIT_USAGE;
        ok = 0;
        break;
      }
      dyn_q_info qi;
      dyn_model_get_q_info(m, iq, &qi);
      f = raw[i].kind == DYN_SENS_NOISE ? fabs(qi.user_per_si) : qi.user_per_si;
      cases[i].q_name = raw[i].q;
    }
    cases[i].value = raw[i].value / f;
  }
  dyn_model_destroy(m);
  return ok;
}

static void print_table(const char *params, const dyn_sensitivity_def *d,
                        const dyn_sensitivity_result *r) {
  printf("sensitivity of the joint moments: %s (%d frames; %s smoothing; %d noise trials, seed "
         "%lu)\n", params, r->nframe, d->lowpass ? "Butterworth" : "GCV spline", d->trials,
         d->seed);
  printf("peak = max |tau| over the frames, t_peak = its time, RMS over the frames; torques in N m"
         "\n(N for translational gencoords); change against the nominal run in %%; noise cases: "
         "mean +- sd\n\n");
  printf("%-30s %-14s %22s %18s %22s %9s %9s\n", "case", "gencoord", "peak (N m)", "t_peak (s)",
         "RMS (N m)", "peak %", "RMS %");
  for (int ic = 0; ic < r->ncase; ic++) {
    for (int i = 0; i < r->nq; i++) {
      const dyn_sens_stat *s = &r->stat[(size_t)ic * r->nq + i];
      char pk[64], tp[64], rm[64];
      if (r->ntrial[ic] > 1) {
        snprintf(pk, sizeof pk, "%.3f +- %.3f", s->peak, s->peak_sd);
        snprintf(tp, sizeof tp, "%.3f +- %.3f", s->t_peak_s, s->t_peak_sd_s);
        snprintf(rm, sizeof rm, "%.3f +- %.3f", s->rms, s->rms_sd);
      } else {
        snprintf(pk, sizeof pk, "%.3f", s->peak);
        snprintf(tp, sizeof tp, "%.3f", s->t_peak_s);
        snprintf(rm, sizeof rm, "%.3f", s->rms);
      }
      printf("%-30s %-14s %22s %18s %22s %+9.2f %+9.2f\n", i == 0 ? r->labels[ic] : "",
             r->q_names[i], pk, tp, rm, s->d_peak_pct, s->d_rms_pct);
    }
  }
}

int cmd_sensitivity(int argc, char **argv) {
  static raw_case raw[MAX_CASES];
  static dyn_sens_case cases[MAX_CASES];
  int nraw = 0;
  dyn_sensitivity_def def = dyn_sensitivity_def_default();
  const char *params = NULL, *csv = NULL;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    int is_case = !strcmp(a, "--offset") || !strcmp(a, "--noise") || !strcmp(a, "--cutoff") ||
                  !strcmp(a, "--time-scale");
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      help(stdout);
      return EXIT_OK;
    } else if (is_case && v) {
      if (nraw == MAX_CASES) {
        cli_errorf("sensitivity: at most %d cases", MAX_CASES);
        return EXIT_USAGE;
      }
      raw_case *c = &raw[nraw];
      snprintf(c->q, sizeof c->q, "all");
      int ok;
      if (!strcmp(a, "--offset")) {
        c->kind = DYN_SENS_OFFSET;
        ok = parse_q_value(a, v, 0, c->q, sizeof c->q, &c->value);
      } else if (!strcmp(a, "--noise")) {
        c->kind = DYN_SENS_NOISE;
        ok = parse_q_value(a, v, 1, c->q, sizeof c->q, &c->value);
        if (ok && !(c->value > 0)) {
          cli_errorf("sensitivity: --noise expects a sd > 0 (degrees), found '%s'", v);
          ok = 0;
        }
      } else {
        c->kind = !strcmp(a, "--cutoff") ? DYN_SENS_CUTOFF : DYN_SENS_TIME_SCALE;
        ok = parse_num(a, v, &c->value);
        if (ok && !(c->value > 0)) {
          cli_errorf("sensitivity: %s expects a number > 0, found '%s'", a, v);
          ok = 0;
        }
      }
      if (!ok) return EXIT_USAGE;
      nraw++;
      i++;
    } else if (!strcmp(a, "--trials") && v) {
      char *end;
      long n = strtol(v, &end, 10);
      if (!*v || *end || n < 1 || n > 100000) {
        cli_errorf("sensitivity: --trials expects an integer 1..100000, found '%s'", v);
        return EXIT_USAGE;
      }
      def.trials = (int)n;
      i++;
    } else if (!strcmp(a, "--seed") && v) {
      char *end;
      unsigned long s = strtoul(v, &end, 10);
      if (!*v || *end || v[0] == '-') {
        cli_errorf("sensitivity: --seed expects a non-negative integer, found '%s'", v);
        return EXIT_USAGE;
      }
      def.seed = s;
      i++;
    } else if (!strcmp(a, "--lowpass") && v) {
      if (!strcmp(v, "gcv")) def.lowpass = 0;
      else if (!strcmp(v, "butterworth")) def.lowpass = 1;
      else {
        cli_errorf("sensitivity: --lowpass expects gcv or butterworth, found '%s'", v);
        return EXIT_USAGE;
      }
      i++;
    } else if (!strcmp(a, "--model") && v) {
      def.model_jnt = v;
      i++;
    } else if (!strcmp(a, "--csv") && v) {
      csv = v;
      i++;
    } else if (a[0] == '-' && a[1]) {
      cli_errorf("sensitivity: unknown or incomplete option '%s' (see dynsim sensitivity --help)",
                 a);
      return EXIT_USAGE;
    } else if (!params) {
      params = a;
    } else {
      cli_errorf("sensitivity: one params file expected, found also '%s'", a);
      return EXIT_USAGE;
    }
  }
  if (!params) {
    cli_errorf("sensitivity: expected a params file (see dynsim sensitivity --help)");
    return EXIT_USAGE;
  }
  int rc = EXIT_OK;
  if (csv) { /* refuse before the work, never replace an input */
    const char *in[] = {def.model_jnt};
    if ((rc = cli_guard_output(csv, params, in, 1)) != EXIT_OK) return rc;
  }
  if (!convert_cases(params, def.model_jnt, raw, nraw, cases, &rc)) return rc;
  def.cases = nraw ? cases : NULL;
  def.ncase = nraw;
  if ((rc = cli_strict_params(params)) != EXIT_OK) return rc;
  dyn_error err;
  dyn_sensitivity_result res;
  dyn_status st = dyn_sensitivity_run(params, &def, &res, &err);
  if (st != DYN_OK) {
    cli_print_error(&err);
    return cli_exit_code(st);
  }
  print_table(params, &def, &res);
  if (csv) {
    st = dyn_sensitivity_write_csv(csv, &res, &err);
    if (st != DYN_OK) {
      cli_print_error(&err);
      rc = cli_exit_code(st);
    } else {
      printf("\nwrote %s\n", csv);
    }
  }
  dyn_sensitivity_result_free(&res);
  return rc;
}
