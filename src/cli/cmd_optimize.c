/* cmd_optimize.c -- 'dynsim optimize PARAMS --target MOT': find the onset/offset/level of the
 * chosen muscles that make the forward run reproduce a target motion (dynsim_optimize.h), then
 * write the muscle file, a params copy and the forward run of the result, and print how the
 * result compares with the target (kinematics, and muscle moments r*F against the target's
 * inverse-dynamics torques). */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <errno.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "dynsim_optimize.h"
#include "dynsim_tools.h"

static void help(FILE *out) {
  dyn_optimize_def d = dyn_optimize_def_default();
  fprintf(out,
          "usage: dynsim optimize PARAMS --target TARGET.mot [--muscles a,b,c] [--threads N]\n"
          "                       [--seed S] [--max-evals N] [-o OUT.msl] [options]\n\n"
          "Finds one rectangular excitation pulse (onset s, offset s, level 0-1; muscle model 8,\n"
          "spec §4.7) per chosen muscle so that the forward run of PARAMS (its model, initial\n"
          "state and time step) reproduces the target's hip_flexion and knee_flexion (deg) at the\n"
          "target's rows. Objective: RMS error (deg) + W * velocity RMS (deg/s) + E * effort.\n"
          "Search: seeded Latin-hypercube sampling + NLopt local runs (Subplex), in horizon\n"
          "stages, on all cores; the result is the same for any --threads with one --seed.\n"
          "Failed simulations are penalized and counted, never fatal.\n\n"
          "  --target FILE.mot    motion to reproduce (needs time and the compared columns)\n"
          "  --muscles LIST       muscles to optimize (default rect_fem,glut_max2,med_gas)\n"
          "  --coords LIST        gencoords compared (default hip_flexion,knee_flexion)\n"
          "  --threads N          worker threads (default 0 = all cores)\n"
          "  --seed S             seed of the global sample (default %lu)\n"
          "  --max-evals N        evaluation budget (default %ld)\n"
          "  --stages N           horizon stages (default %d)\n"
          "  --starts N           local runs per stage (default %d)\n"
          "  --weight-vel W       weight of the velocity RMS, deg per deg/s (default 0)\n"
          "  --effort E           weight of the effort sum level^2 duration/span, deg (default 0)\n"
          "  --tolerance X        integrator accuracy during the search (default %g; the final\n"
          "                       run uses the params' tolerance)\n"
          "  -o OUT.msl           muscle file to write (default optimized.msl next to PARAMS);\n"
          "                       also written next to it: optimized.mot (the forward run, with\n"
          "                       <muscle>_torque_<q> = r*F and <q>_musc_torque columns, N m)\n"
          "                       and optimized_params.txt (the params copy that made it).\n"
          "                       Outputs never replace an input file.\n"
          "  --quiet              no progress on stderr, no tables on stdout\n\n"
          "exit codes: 0 ok, 1 usage error, 2 input error (also: an output would overwrite an\n"
          "            input), 3 simulation failure, 4 internal error.\n",
          d.seed, d.max_evals, d.stages, d.starts, d.tolerance);
}

/* split a comma list in place into at most max names */
static int split_list(char *s, const char **names, int max) {
  int n = 0;
  for (char *tok = strtok(s, ","); tok && n < max + 1; tok = strtok(NULL, ",")) {
    if (n < max) names[n] = tok;
    n++;
  }
  return n;
}

typedef struct progress_ctx {
  int tty;
  double last_s;
} progress_ctx;

static int progress(const dyn_optimize_progress *p, void *ud) {
  progress_ctx *c = ud;
  static const char *const phase[] = {"", "sampling", "refining", "final"};
  const char *ph = p->phase >= 1 && p->phase <= 3 ? phase[p->phase] : "";
  double frac = p->max_evaluations > 0 ? (double)p->evaluations / p->max_evaluations : 0;
  if (frac > 1) frac = 1;
  if (c->tty) {
    char bar[31];
    int nfill = (int)(frac * 30 + 0.5);
    for (int i = 0; i < 30; i++) bar[i] = i < nfill ? '#' : '.';
    bar[30] = 0;
    fprintf(stderr, "\r[%s] %5ld/%ld evals  stage %d/%d to %.2f s: best RMS %8.3f deg  "
            "failures %ld  %6.1f s  %-8s", bar, p->evaluations, p->max_evaluations, p->stage,
            p->nstage, p->horizon_s, isfinite(p->best_rms_deg) ? p->best_rms_deg : 0.0,
            p->failures, p->elapsed_s, ph);
    if (p->phase == 3) fputc('\n', stderr);
  } else if (p->phase == 3 || p->elapsed_s - c->last_s >= 2.0) {
    c->last_s = p->elapsed_s;
    fprintf(stderr, "dynsim optimize: %ld/%ld evaluations, stage %d/%d (to %.2f s) best RMS %.3f "
            "deg, %ld failures, %.1f s (%s)\n", p->evaluations, p->max_evaluations, p->stage,
            p->nstage, p->horizon_s, isfinite(p->best_rms_deg) ? p->best_rms_deg : 0.0,
            p->failures, p->elapsed_s, ph);
  }
  fflush(stderr);
  return 0;
}

/* directory part of path ("." if none), into buf */
static void dir_of(const char *path, char *buf, size_t n) {
  const char *slash = strrchr(path, '/');
  if (!slash) {
    snprintf(buf, n, ".");
  } else {
    snprintf(buf, n, "%.*s", (int)(slash - path), path);
    if (!buf[0]) snprintf(buf, n, "/");
  }
}

/* the lab's questions: kinematics against the target, r*F against inverse dynamics */
static void print_report(const dyn_optimizer *o, const dyn_optimize_result *r,
                         const dyn_run_result *run) {
  const int nm = r->nmuscle, nc = dyn_optimizer_ncoord(o);
  printf("\nexcitations found (one pulse per muscle)\n");
  printf("  %-12s %9s %9s %7s\n", "muscle", "onset s", "offset s", "level");
  for (int j = 0; j < nm; j++) {
    printf("  %-12s %9.4f %9.4f %7.4f\n", dyn_optimizer_muscle_name(o, j), r->x[3 * j],
           r->x[3 * j + 1], r->x[3 * j + 2]);
  }
  printf("\nsimulated vs target kinematics (params tolerance)%s\n",
         r->best.failed ? "  ** the final simulation FAILED **" : "");
  printf("  %-14s %9s\n", "gencoord", "RMS deg");
  for (int c = 0; c < nc; c++) {
    printf("  %-14s %9.4f\n", dyn_optimizer_coord_name(o, c), r->best.rms_coord_deg[c]);
  }
  printf("  %-14s %9.4f\n", "all", r->best.rms_deg);
  printf("  peak error %.4f deg (%s at t = %.3f s); velocity RMS %.3f deg/s; effort %.4f\n",
         r->best.peak_deg, dyn_optimizer_coord_name(o, r->best.peak_coord), r->best.peak_time_s,
         r->best.rms_vel_deg_s, r->best.effort);
  printf("\nsearch: %ld evaluations (%ld sampling, %ld local), %ld failed simulations, %d threads, "
         "%.2f s wall\n",
         r->evaluations, r->global_evaluations, r->local_evaluations, r->failures, r->threads,
         r->wall_s);

  /* moments: r*F per muscle (forward run of the result) against the target's inverse dynamics */
  const dyn_motion *mot = &run->motion;
  const dyn_model *m = dyn_optimizer_model(o);
  const int nq = dyn_optimizer_nq(o), nmus = dyn_model_nmuscle(m);
  double t0, t1;
  dyn_optimizer_get_span(o, &t0, &t1);
  enum { NT = 6 };
  double ts[NT], tau[NT * 64];
  for (int k = 0; k < NT; k++) ts[k] = t0 + (t1 - t0) * (k + 0.5) / NT;
  dyn_error err;
  if (nq > 64 || dyn_optimizer_calc_target_torques(o, ts, NT, tau, nq, &err) != DYN_OK) return;
  int tcol = dyn_motion_find_column(mot, "time");
  for (int c = 0; c < nc; c++) {
    const char *qn = dyn_optimizer_coord_name(o, c);
    int iq = dyn_model_find_q(m, qn);
    printf("\n%s moments, N m: r*F per muscle and their sum (forward run of the result) vs the\n"
           "inverse-dynamics torque of the target motion\n  %7s", qn, "t s");
    int cols[256], ncols = 0;
    for (int im = 0; im < nmus && ncols < 256; im++) {
      char name[300];
      snprintf(name, sizeof name, "%s_torque_%s", dyn_model_muscle_name(m, im), qn);
      int col = dyn_motion_find_column(mot, name);
      if (col < 0) continue;
      /* only muscles that act on this gencoord somewhere */
      int any = 0;
      for (int row = 0; row < mot->nrow && !any; row++) any = mot->data[(size_t)row * mot->ncol + col] != 0;
      if (!any) continue;
      cols[ncols++] = col;
      printf(" %10.10s", dyn_model_muscle_name(m, im));
    }
    char sname[300];
    snprintf(sname, sizeof sname, "%s_musc_torque", qn);
    int scol = dyn_motion_find_column(mot, sname);
    printf(" %10s %10s\n", "sum r*F", "inv.dyn.");
    for (int k = 0; k < NT; k++) {
      /* the run's row nearest ts[k] */
      int best = 0;
      for (int row = 1; row < mot->nrow && tcol >= 0; row++) {
        if (fabs(mot->data[(size_t)row * mot->ncol + tcol] - ts[k]) <
            fabs(mot->data[(size_t)best * mot->ncol + tcol] - ts[k])) {
          best = row;
        }
      }
      const double *row = mot->data + (size_t)best * mot->ncol;
      printf("  %7.3f", tcol >= 0 ? row[tcol] : ts[k]);
      for (int j = 0; j < ncols; j++) printf(" %10.2f", row[cols[j]]);
      printf(" %10.2f %10.2f\n", scol >= 0 ? row[scol] : NAN, tau[k * nq + iq]);
    }
  }
  printf("  (inverse dynamics at the listed target times, splined target angles; restraint\n"
         "   torques at the joint limits are part of inverse dynamics, not of r*F)\n");
}

int cmd_optimize(int argc, char **argv) {
  dyn_optimize_def def = dyn_optimize_def_default();
  const char *params = NULL, *target = NULL, *out_msl = NULL;
  const char *mnames[DYN_OPTIMIZE_MAX_MUSCLES], *cnames[DYN_OPTIMIZE_MAX_COORDS];
  int quiet = 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    char *end = NULL;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      help(stdout);
      return EXIT_OK;
    } else if (!strcmp(a, "--quiet")) {
      quiet = 1;
      continue;
    } else if (a[0] == '-' && !v) {
      cli_errorf("optimize: option '%s' needs a value (see dynsim optimize --help)", a);
      return EXIT_USAGE;
    }
    if (!strcmp(a, "--target")) {
      target = v;
    } else if (!strcmp(a, "-o")) {
      out_msl = v;
    } else if (!strcmp(a, "--muscles") || !strcmp(a, "--coords")) {
      int is_m = a[2] == 'm';
      int max = is_m ? DYN_OPTIMIZE_MAX_MUSCLES : DYN_OPTIMIZE_MAX_COORDS;
      int n = split_list(argv[i + 1], is_m ? mnames : cnames, max);
      if (n < 1 || n > max) {
        cli_errorf("optimize: %s expects 1 to %d comma-separated names", a, max);
        return EXIT_USAGE;
      }
      if (is_m) {
        def.muscles = mnames;
        def.nmuscle = n;
      } else {
        def.coords = cnames;
        def.ncoord = n;
      }
    } else if (!strcmp(a, "--threads") || !strcmp(a, "--max-evals") || !strcmp(a, "--stages") ||
               !strcmp(a, "--starts") || !strcmp(a, "--seed")) {
      long n = strtol(v, &end, 10);
      int ok = *end == 0 && n >= (strcmp(a, "--max-evals") && strcmp(a, "--stages") ? 0 : 1);
      if (!ok) {
        cli_errorf("optimize: %s expects a non-negative integer, found '%s'", a, v);
        return EXIT_USAGE;
      }
      if (!strcmp(a, "--threads")) def.threads = (int)n;
      else if (!strcmp(a, "--max-evals")) def.max_evals = n;
      else if (!strcmp(a, "--stages")) def.stages = (int)n;
      else if (!strcmp(a, "--starts")) def.starts = (int)n;
      else def.seed = (unsigned long)n;
    } else if (!strcmp(a, "--weight-vel") || !strcmp(a, "--effort") || !strcmp(a, "--tolerance")) {
      double x = strtod(v, &end);
      if (*end || !(x >= 0) || !isfinite(x)) {
        cli_errorf("optimize: %s expects a number >= 0, found '%s'", a, v);
        return EXIT_USAGE;
      }
      if (!strcmp(a, "--weight-vel")) def.weight_vel = x;
      else if (!strcmp(a, "--effort")) def.effort = x;
      else def.tolerance = x;
    } else if (a[0] == '-') {
      cli_errorf("optimize: unknown option '%s' (see dynsim optimize --help)", a);
      return EXIT_USAGE;
    } else if (!params) {
      params = a;
      continue;
    } else {
      cli_errorf("optimize: one params file expected, found also '%s'", a);
      return EXIT_USAGE;
    }
    i++;
  }
  if (!params || !target) {
    cli_errorf("optimize: expected PARAMS and --target TARGET.mot (see dynsim optimize --help)");
    return EXIT_USAGE;
  }

  /* output names: OUT.msl (default next to the params), optimized.mot and the params copy
     next to it */
  char dir[2048], msl_path[4096], mot_path[4200], copy_path[4096];
  if (out_msl) {
    snprintf(msl_path, sizeof msl_path, "%s", out_msl);
  } else {
    dir_of(params, dir, sizeof dir);
    snprintf(msl_path, sizeof msl_path, "%s/optimized.msl", dir);
  }
  dir_of(msl_path, dir, sizeof dir);
  /* the params copy names optimized.mot relative to itself: give it the absolute path, or
     -o sub/opt.msl would put the motion in sub/sub/ */
  char absdir[4096];
  if (!realpath(dir, absdir)) {
    cli_errorf("%s: cannot write: %s", msl_path, strerror(errno));
    return EXIT_INPUT;
  }
  snprintf(mot_path, sizeof mot_path, "%s/optimized.mot", absdir);
  snprintf(copy_path, sizeof copy_path, "%s/optimized_params.txt", dir);
  /* all or nothing: outputs this command creates are removed again if a later one fails */
  const char *outs[] = {msl_path, copy_path, mot_path};
  int existed[3];
  for (int i = 0; i < 3; i++) existed[i] = access(outs[i], F_OK) == 0;

  progress_ctx pc = {isatty(2), -1e9};
  if (!quiet) {
    def.progress = progress;
    def.user_data = &pc;
  }
  dyn_error err;
  dyn_optimizer *o = dyn_optimizer_create(params, target, &def, &err);
  if (!o) {
    cli_print_error(&err);
    return cli_exit_code(err.code);
  }
  /* refuse early (before minutes of work) if an output would replace an input */
  dyn_run_result run;
  dyn_status st = dyn_optimizer_check_outputs(o, msl_path, mot_path, copy_path, &err);
  dyn_optimize_result res;
  if (st == DYN_OK) st = dyn_optimizer_run(o, NULL, &res, &err);
  if (st == DYN_OK) {
    st = dyn_optimizer_save(o, res.x, dyn_optimizer_nx(o), msl_path, mot_path, copy_path, &run,
                            &err);
  }
  if (st == DYN_OK) {
    if (!quiet) {
      print_report(o, &res, &run);
      printf("\nwrote %s\nwrote %s\nwrote %s\n", msl_path, copy_path, mot_path);
    }
    dyn_run_result_free(&run);
  } else {
    for (int i = 0; i < 3; i++) {
      struct stat sb;
      if (!existed[i] && stat(outs[i], &sb) == 0 && S_ISREG(sb.st_mode)) unlink(outs[i]);
    }
    if (err.code != DYN_OK) cli_print_error(&err);
  }
  dyn_optimizer_destroy(o);
  return cli_exit_code(st);
}
