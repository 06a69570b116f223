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
          "docs/formats.md) per chosen muscle so that the forward run of PARAMS (its model, initial\n"
          "state and time step) reproduces the target's hip_flexion and knee_flexion (deg) at the\n"
          "target's rows. Objective: RMS error (deg) + W * velocity RMS (deg/s) + E * effort.\n\n"
          "Method, in order:\n"
          "  1. static optimization (no simulation): inverse-dynamics torques of the target;\n"
          "     per row, min sum a^2 subject to sum r F(a) = torque, 0 <= a <= 1 (NLopt SLSQP,\n"
          "     each muscle's own force-length-velocity curves along the target kinematics,\n"
          "     tendon in static equilibrium with the fibre, rigid-tendon fibre speed), the\n"
          "     torque the muscles cannot make reported as a residual; activation dynamics\n"
          "     inverted to excitations; one pulse per muscle fitted to the activations.\n"
          "  2. Levenberg-Marquardt polish of that guess on the angle residuals (all threads,\n"
          "     integrator accuracy 1e-7, as the whole search: at 1e-5 the objective is\n"
          "     jagged in the pulse times);\n"
          "     if above 0.01 deg, horizon continuation from the guess: the polish on the\n"
          "     first half of the target's rows, then on all; then the same in thirds.\n"
          "  3. while the polished RMS is above %g deg: a CMA-ES run (pagmo) around the guess,\n"
          "     each generation scored on all threads, IPOP restarts (population doubled, wider\n"
          "     step), handing over to another LM polish once below %g deg.\n"
          "  4. the best point rerun at the params' tolerance and written out.\n"
          "The result is the same for any --threads with one --seed. Failed simulations are\n"
          "penalized and counted, never fatal.\n\n"
          "  --target FILE.mot    motion to reproduce (needs time and the compared columns)\n"
          "  --muscles LIST|all   muscles to optimize (default rect_fem,glut_max2,med_gas;\n"
          "                       all = every muscle of the model)\n"
          "  --coords LIST        gencoords compared (default hip_flexion,knee_flexion)\n"
          "  --excitation E       pulse (default: onset, offset, level per muscle) or nodes:N\n"
          "                       (N >= 2 excitation values per muscle at equally spaced\n"
          "                       times over the target's span, linear between, best no\n"
          "                       finer than the target's rows; the guess is the least-\n"
          "                       squares curve through the static excitations; the .msl\n"
          "                       gets a linear_function excitation of time; cmaes only)\n"
          "  --threads N          worker threads (default 0 = all cores)\n"
          "  --seed S             seed of CMA-ES (default %lu)\n"
          "  --max-evals N        evaluation budget, simulations (default %ld)\n"
          "  --time-limit S       stop the search after S s of wall time; the best so far is\n"
          "                       written (default none)\n"
          "  --restarts K         run the whole search K times (seeds S .. S+K-1), keep the\n"
          "                       best, and report per parameter the spread among the runs\n"
          "                       within 0.1 deg RMS of the best (default 1)\n"
          "  --static-only        only step 1: write OUT_DIR/static.mot (activations <m>_act,\n"
          "                       excitations <m>_exc, fitted pulse <m>_pulse_exc,\n"
          "                       <q>_torque = inverse dynamics, <q>_musc_torque = sum r F,\n"
          "                       <q>_resid_torque, N m; `dynsim plot --columns` draws them)\n"
          "                       and print the guess and its RMS\n"
          "  --method M           cmaes (default) or sampling (the first session's search:\n"
          "                       Latin hypercube + Subplex in --stages %d horizon stages,\n"
          "                       --starts %d local runs each)\n"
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
          d.done_deg, d.handover_deg, d.seed, d.max_evals, d.stages, d.starts, d.tolerance);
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
  static const char *const phase[] = {"", "global", "polish", "final"};
  const char *ph = p->phase >= 1 && p->phase <= 3 ? phase[p->phase] : "";
  double frac = p->max_evaluations > 0 ? (double)p->evaluations / p->max_evaluations : 0;
  if (frac > 1) frac = 1;
  /* where the search is: the horizon stage (sampling), or the step of the default method */
  char where[64];
  if (p->nstage > 0) {
    snprintf(where, sizeof where, "stage %d/%d to %.2f s", p->stage, p->nstage, p->horizon_s);
  } else if (p->phase == 3) {
    snprintf(where, sizeof where, "final run");
  } else if (p->stage == 0) {
    snprintf(where, sizeof where, "%s", p->phase == 2 ? "guess polish" : "static guess");
  } else {
    snprintf(where, sizeof where, "CMA-ES run %d%s", p->stage, p->phase == 2 ? " polish" : "");
  }
  if (c->tty) {
    char bar[31];
    int nfill = (int)(frac * 30 + 0.5);
    for (int i = 0; i < 30; i++) bar[i] = i < nfill ? '#' : '.';
    bar[30] = 0;
    fprintf(stderr, "\r[%s] %5ld/%ld evals  %-22s best RMS %8.3f deg  "
            "failures %ld  %6.1f s  %-8s", bar, p->evaluations, p->max_evaluations, where,
            isfinite(p->best_rms_deg) ? p->best_rms_deg : 0.0, p->failures, p->elapsed_s, ph);
    if (p->phase == 3) fputc('\n', stderr);
  } else if (p->phase == 3 || p->elapsed_s - c->last_s >= 2.0) {
    c->last_s = p->elapsed_s;
    fprintf(stderr, "dynsim optimize: %ld/%ld evaluations, %s, best RMS %.3f deg, %ld failures, "
            "%.1f s (%s)\n", p->evaluations, p->max_evaluations, where,
            isfinite(p->best_rms_deg) ? p->best_rms_deg : 0.0, p->failures, p->elapsed_s, ph);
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
/* x per muscle: a pulse (onset, offset, level) or the node values */
static void print_x(const dyn_optimizer *o, int nm, int nodes, const double *x) {
  if (!nodes) {
    for (int j = 0; j < nm; j++) {
      printf("  %-12s %9.4f %9.4f %7.4f\n", dyn_optimizer_muscle_name(o, j), x[3 * j],
             x[3 * j + 1], x[3 * j + 2]);
    }
    return;
  }
  for (int j = 0; j < nm; j++) {
    printf("  %-12s", dyn_optimizer_muscle_name(o, j));
    for (int k = 0; k < nodes; k++) printf(" %6.3f", x[nodes * j + k]);
    printf("\n");
  }
}

static void print_x_header(const dyn_optimizer *o, int nodes) {
  if (!nodes) {
    printf("  %-12s %9s %9s %7s\n", "muscle", "onset s", "offset s", "level");
    return;
  }
  double t0, t1;
  dyn_optimizer_get_span(o, &t0, &t1);
  printf("  %-12s excitation at %d nodes, t = %.4f .. %.4f s every %.4f s (linear between)\n",
         "muscle", nodes, t0, t1, (t1 - t0) / (nodes - 1));
}

static void print_report(const dyn_optimizer *o, const dyn_optimize_result *r,
                         const dyn_run_result *run, int nodes) {
  const int nm = r->nmuscle, nc = dyn_optimizer_ncoord(o);
  printf("\nexcitations found (%s)\n", nodes ? "piecewise-linear nodes" : "one pulse per muscle");
  print_x_header(o, nodes);
  print_x(o, nm, nodes, r->x);
  printf("\nsimulated vs target kinematics (params tolerance)%s\n",
         r->best.failed ? "  ** the final simulation FAILED **" : "");
  printf("  %-14s %9s\n", "gencoord", "RMS deg");
  for (int c = 0; c < nc; c++) {
    printf("  %-14s %9.4f\n", dyn_optimizer_coord_name(o, c), r->rms_coord_deg[c]);
  }
  printf("  %-14s %9.4f\n", "all", r->best.rms_deg);
  printf("  peak error %.4f deg (%s at t = %.3f s); velocity RMS %.3f deg/s; effort %.4f\n",
         r->best.peak_deg, dyn_optimizer_coord_name(o, r->best.peak_coord), r->best.peak_time_s,
         r->best.rms_vel_deg_s, r->best.effort);
  if (r->has_static) {
    printf("\nfirst guess (static optimization, %d of %d rows feasible, largest torque residual "
           "%.2f N m): RMS %.4f deg\n", r->static_nfeasible, r->static_nframe,
           r->static_max_residual_Nm, r->static_eval.rms_deg);
    print_x(o, nm, nodes, r->static_x);
  }
  printf("\nsearch: %ld evaluations (%ld global, %ld LM polish; %d CMA-ES runs), %ld failed "
         "simulations, %d threads, %.2f s wall%s\n",
         r->evaluations, r->global_evaluations, r->local_evaluations, r->cmaes_runs, r->failures,
         r->threads, r->wall_s, r->time_limited ? " (stopped by the time limit)" : "");

  /* moments: r*F per muscle (forward run of the result) against the target's inverse dynamics */
  const dyn_motion *mot = &run->motion;
  const dyn_model *m = dyn_optimizer_model(o);
  const int nq = dyn_optimizer_nq(o), nmus = dyn_model_nmuscle(m);
  double t0, t1;
  dyn_optimizer_get_span(o, &t0, &t1);
  enum { NT = 6 };
  double ts[NT];
  for (int k = 0; k < NT; k++) ts[k] = t0 + (t1 - t0) * (k + 0.5) / NT;
  dyn_error err;
  double *tau = malloc(sizeof(double) * NT * (size_t)nq);
  int *cols = malloc(sizeof(int) * ((size_t)nmus + 1));
  if (!tau || !cols || dyn_optimizer_calc_target_torques(o, ts, NT, tau, nq, &err) != DYN_OK) {
    free(tau);
    free(cols);
    return;
  }
  int tcol = dyn_motion_find_column(mot, "time");
  for (int c = 0; c < nc; c++) {
    const char *qn = dyn_optimizer_coord_name(o, c);
    int iq = dyn_model_find_q(m, qn);
    printf("\n%s moments, N m: r*F per muscle and their sum (forward run of the result) vs the\n"
           "inverse-dynamics torque of the target motion\n  %7s", qn, "t s");
    int ncols = 0;
    for (int im = 0; im < nmus; im++) {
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
  free(tau);
  free(cols);
}

/* --static-only: the first guess alone, written as a .mot for `dynsim plot` */
static dyn_status static_report(const dyn_optimizer *o, const char *path, int quiet, int nodes,
                                dyn_error *err) {
  dyn_optimize_static so;
  dyn_status st = dyn_optimizer_static(o, &so, err);
  if (st) return st;
  const int n = so.nframe, nm = so.nmuscle, nc = so.ncoord;
  dyn_motion mot;
  memset(&mot, 0, sizeof mot);
  mot.ncol = 1 + 3 * nm + 3 * nc;
  mot.nrow = n;
  mot.in_degrees = 1;
  mot.otherdata = -1;
  mot.colnames = calloc((size_t)mot.ncol, sizeof(char *));
  mot.data = calloc((size_t)mot.ncol * n, sizeof(double));
  if (!mot.colnames || !mot.data) {
    free(mot.colnames);
    free(mot.data);
    dyn_optimize_static_free(&so);
    return DYN_ERR_NOMEM;
  }
  char name[300];
  int c = 0;
  mot.colnames[c++] = strdup("time");
  /* three columns per muscle, then three per coordinate, in the order the rows fill them */
  const char *const msuf[3] = {"_act", "_exc", nodes ? "_nodes_exc" : "_pulse_exc"};
  static const char *const qsuf[3] = {"_torque", "_musc_torque", "_resid_torque"};
  for (int j = 0; j < nm; j++) {
    for (int i = 0; i < 3; i++) {
      snprintf(name, sizeof name, "%s%s", dyn_optimizer_muscle_name(o, j), msuf[i]);
      mot.colnames[c++] = strdup(name);
    }
  }
  for (int k = 0; k < nc; k++) {
    for (int i = 0; i < 3; i++) {
      snprintf(name, sizeof name, "%s%s", dyn_optimizer_coord_name(o, k), qsuf[i]);
      mot.colnames[c++] = strdup(name);
    }
  }
  for (int r = 0; r < n; r++) {
    double *row = mot.data + (size_t)r * mot.ncol, t = so.t_s[r];
    c = 0;
    row[c++] = t;
    for (int j = 0; j < nm; j++) {
      const double *x = so.x + (nodes ? nodes : 3) * j;
      row[c++] = so.activation[(size_t)r * nm + j];
      row[c++] = so.excitation[(size_t)r * nm + j];
      if (nodes) { /* the fitted curve, linear between the node times */
        double t0, t1;
        dyn_optimizer_get_span(o, &t0, &t1);
        double sx = (t - t0) / ((t1 - t0) / (nodes - 1));
        int k = sx <= 0 ? 0 : sx >= nodes - 1 ? nodes - 2 : (int)sx;
        double w = sx <= 0 ? 0 : sx >= nodes - 1 ? 1 : sx - k;
        row[c++] = (1 - w) * x[k] + w * x[k + 1];
      } else {
        row[c++] = (t >= x[0] && t < x[1]) ? x[2] : 0.0;
      }
    }
    for (int k = 0; k < nc; k++) {
      row[c++] = so.tau_Nm[(size_t)r * nc + k];
      row[c++] = so.musc_Nm[(size_t)r * nc + k] + so.other_Nm[(size_t)r * nc + k];
      row[c++] = so.residual_Nm[(size_t)r * nc + k];
    }
  }
  double step = n > 1 ? so.t_s[1] - so.t_s[0] : 0.01;
  st = dyn_motion_write(path, &mot, step, err);
  dyn_optimize_eval ev;
  if (st == DYN_OK) st = dyn_optimizer_evaluate(o, so.x, dyn_optimizer_nx(o), 1, &ev, NULL, 0, err);
  if (st == DYN_OK && !quiet) {
    printf("static optimization along the target (tendon in static equilibrium), %d rows: %d feasible, largest\n"
           "torque residual %.3f N m (tau - sum r F)\n", n, so.nfeasible, so.max_residual_Nm);
    printf("\nfirst guess (%s fitted to the excitations)\n",
           nodes ? "piecewise-linear nodes" : "one pulse per muscle");
    print_x_header(o, nodes);
    print_x(o, nm, nodes, so.x);
    printf("\nforward run of the guess vs target: RMS %.4f deg%s\n", ev.rms_deg,
           ev.failed ? " (the simulation FAILED)" : "");
    printf("\nwrote %s\n", path);
  }
  dyn_motion_free(&mot);
  dyn_optimize_static_free(&so);
  return st;
}

/* --restarts K: K searches with seeds seed .. seed+K-1; the best (lowest objective, ties to
   the lower seed) is the result; spread per parameter among runs within 0.1 deg of the best */
static dyn_status run_restarts(dyn_optimizer *o, const dyn_optimize_def *def, int k, int quiet,
                               dyn_optimize_result *best, dyn_error *err) {
  dyn_optimize_result *r = calloc((size_t)k, sizeof *r);
  if (!r) return DYN_ERR_NOMEM;
  dyn_status st = DYN_OK;
  int ib = -1;
  for (int i = 0; i < k && st == DYN_OK; i++) {
    dyn_optimize_def d = *def;
    d.seed = def->seed + (unsigned long)i;
    st = dyn_optimizer_run(o, &d, &r[i], err);
    if (st == DYN_OK && (ib < 0 || r[i].best.objective < r[ib].best.objective)) ib = i;
    if (st == DYN_OK && k > 1 && !quiet) {
      fprintf(stderr, "dynsim optimize: run %d/%d (seed %lu): RMS %.4f deg\n", i + 1, k, d.seed,
              r[i].best.rms_deg);
    }
  }
  if (st == DYN_OK) {
    *best = r[ib];
    if (k > 1 && !quiet) {
      const int nx = dyn_optimizer_nx(o), per = def->nodes ? def->nodes : 3;
      int nnear = 0;
      double *lo = malloc(sizeof(double) * 2 * (size_t)nx), *hi = lo + nx;
      if (!lo) {
        for (int i = 0; i < k; i++) dyn_optimize_result_free(&r[i]);
        free(r);
        return DYN_ERR_NOMEM;
      }
      for (int j = 0; j < nx; j++) lo[j] = hi[j] = r[ib].x[j];
      for (int i = 0; i < k; i++) {
        if (r[i].best.rms_deg > r[ib].best.rms_deg + 0.1) continue;
        nnear++;
        for (int j = 0; j < nx; j++) {
          lo[j] = fmin(lo[j], r[i].x[j]);
          hi[j] = fmax(hi[j], r[i].x[j]);
        }
      }
      static const char *const pn[] = {"onset s", "offset s", "level"};
      printf("\nuniqueness: %d of %d runs within 0.1 deg RMS of the best (%.4f deg, seed %lu);\n"
             "spread (max - min) of each parameter among them\n", nnear, k, r[ib].best.rms_deg,
             def->seed + (unsigned long)ib);
      printf("  %-12s %-9s %9s %9s %9s\n", "muscle", "parameter", "best", "min", "spread");
      for (int j = 0; j < nx; j++) {
        char node[32];
        snprintf(node, sizeof node, "node %d", j % per);
        printf("  %-12s %-9s %9.4f %9.4f %9.4f\n", dyn_optimizer_muscle_name(o, j / per),
               def->nodes ? node : pn[j % 3], r[ib].x[j], lo[j], hi[j] - lo[j]);
      }
      free(lo);
    }
  }
  /* the best result goes to the caller (who frees it), the others are freed here */
  for (int i = 0; i < k; i++) {
    if (st != DYN_OK || i != ib) dyn_optimize_result_free(&r[i]);
  }
  free(r);
  return st;
}

/* cmd_optimize with the name lists of --muscles and --coords (maxnames entries each) */
static int optimize_main(int argc, char **argv, const char **mnames, const char **cnames,
                         int maxnames) {
  dyn_optimize_def def = dyn_optimize_def_default();
  const char *params = NULL, *target = NULL, *out_msl = NULL;
  int quiet = 0, static_only = 0, restarts = 1;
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
    } else if (!strcmp(a, "--static-only")) {
      static_only = 1;
      continue;
    } else if (a[0] == '-' && !v) {
      cli_errorf("optimize: option '%s' needs a value (see dynsim optimize --help)", a);
      return EXIT_USAGE;
    }
    if (!strcmp(a, "--target")) {
      target = v;
    } else if (!strcmp(a, "-o")) {
      out_msl = v;
    } else if (!strcmp(a, "--muscles") && !strcmp(v, "all")) {
      def.muscles = NULL;
      def.nmuscle = -1; /* every muscle of the model */
    } else if (!strcmp(a, "--method")) {
      if (!strcmp(v, "cmaes")) def.method = DYN_OPT_METHOD_CMAES;
      else if (!strcmp(v, "sampling")) def.method = DYN_OPT_METHOD_SAMPLING;
      else {
        cli_errorf("optimize: --method expects cmaes or sampling, found '%s'", v);
        return EXIT_USAGE;
      }
    } else if (!strcmp(a, "--restarts")) {
      long n = strtol(v, &end, 10);
      if (*end || n < 1 || n > 1000) {
        cli_errorf("optimize: --restarts expects an integer 1 .. 1000, found '%s'", v);
        return EXIT_USAGE;
      }
      restarts = (int)n;
    } else if (!strcmp(a, "--excitation")) {
      long n = 0;
      if (!strncmp(v, "nodes:", 6)) n = strtol(v + 6, &end, 10);
      if (strcmp(v, "pulse") && (strncmp(v, "nodes:", 6) || end == v + 6 || *end || n < 2 ||
                                 n > 1000000)) {
        cli_errorf("optimize: --excitation expects pulse or nodes:N with N >= 2, found '%s'", v);
        return EXIT_USAGE;
      }
      def.nodes = (int)n;
    } else if (!strcmp(a, "--muscles") || !strcmp(a, "--coords")) {
      int is_m = a[2] == 'm';
      int n = split_list(argv[i + 1], is_m ? mnames : cnames, maxnames);
      if (n < 1) {
        cli_errorf("optimize: %s expects comma-separated names", a);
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
    } else if (!strcmp(a, "--weight-vel") || !strcmp(a, "--effort") || !strcmp(a, "--tolerance") ||
               !strcmp(a, "--time-limit")) {
      double x = strtod(v, &end);
      if (*end || !(x >= 0) || !isfinite(x)) {
        cli_errorf("optimize: %s expects a number >= 0, found '%s'", a, v);
        return EXIT_USAGE;
      }
      if (!strcmp(a, "--weight-vel")) def.weight_vel = x;
      else if (!strcmp(a, "--effort")) def.effort = x;
      else if (!strcmp(a, "--time-limit")) def.time_limit_s = x;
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
  if (cli_strict_params(params) != EXIT_OK) return EXIT_INPUT; /* --strict (main.c) */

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
  if (static_only) {
    char static_path[4096];
    snprintf(static_path, sizeof static_path, "%s/static.mot", dir);
    dyn_status st = dyn_optimizer_check_outputs(o, msl_path, static_path, copy_path, &err);
    if (st == DYN_OK) st = static_report(o, static_path, quiet, def.nodes, &err);
    if (st != DYN_OK && err.code != DYN_OK) cli_print_error(&err);
    dyn_optimizer_destroy(o);
    return cli_exit_code(st);
  }
  /* refuse early (before minutes of work) if an output would replace an input */
  dyn_run_result run;
  dyn_status st = dyn_optimizer_check_outputs(o, msl_path, mot_path, copy_path, &err);
  dyn_optimize_result res;
  memset(&res, 0, sizeof res);
  if (st == DYN_OK) st = run_restarts(o, &def, restarts, quiet, &res, &err);
  if (st == DYN_OK) {
    st = dyn_optimizer_save(o, res.x, dyn_optimizer_nx(o), msl_path, mot_path, copy_path, &run,
                            &err);
  }
  if (st == DYN_OK) {
    if (!quiet) {
      print_report(o, &res, &run, def.nodes);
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
  dyn_optimize_result_free(&res);
  dyn_optimizer_destroy(o);
  return cli_exit_code(st);
}

int cmd_optimize(int argc, char **argv) {
  /* the name lists, sized by the command line: at most one name per comma-separated piece */
  size_t maxnames = 1;
  for (int i = 1; i < argc; i++) {
    for (const char *c = argv[i]; *c; c++) maxnames += *c == ',';
    maxnames++;
  }
  const char **names = malloc(sizeof *names * 2 * maxnames);
  if (!names || maxnames > 0x7fffffff) {
    free(names);
    cli_errorf("optimize: out of memory");
    return EXIT_INTERNAL;
  }
  int rc = optimize_main(argc, argv, names, names + maxnames, (int)maxnames);
  free(names);
  return rc;
}
