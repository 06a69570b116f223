/* cmd_run.c -- 'dynsim run PARAMS': the Pipeline's simulation.exe (inverse or forward dynamics
 * as the params file says). */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "dynsim_tools.h"

static void help(FILE *out) {
  fprintf(out,
          "usage: dynsim run PARAMS [--model FILE.jnt] [--muscles FILE.msl]\n"
          "                  [--integrator cvode|rk_merson|cpodes] [--tolerance X]\n"
          "                  [--lowpass gcv|butterworth]\n"
          "                  [--muscle-law simm4|thelen2003|thelen2003-gait2392]\n"
          "                  [--equilibrium model|pipeline]\n"
          "                  [--apply-torques FILE.mot] [--out-dir DIR] [--quiet] [--strict]\n\n"
          "Runs the simulation a Dynamics Pipeline params file describes (docs/formats.md):\n"
          "  inverse dynamics when the kinetics_file prescribes every gencoord (e.g. the lab's\n"
          "  inverse.ktx with _gcv_10 columns: GCV smoothing spline, 10 Hz cut-off), writing\n"
          "  time, <q>, <q>_vel, <q>_acc (deg, deg/s, deg/s^2) and <q>_torque (N m);\n"
          "  otherwise a forward simulation from the '<gencoord> <deg> <deg/s>' lines, driven\n"
          "  by the muscle file's excitations and any <q>_torque kinetics columns.\n"
          "With output_joint_reaction_forces yes, per joint with coordinates (hip, knee), in\n"
          "the parent segment frame (hip: pelvis x horizontal, y vertical), N:\n"
          "  <joint>_reaction_x/y/z/net   contact (bone-on-bone) load on the child from the\n"
          "                               parent, muscles applied at their attachments\n"
          "  <joint>_resultant_x/y/net    muscles lumped as joint torques (inverse-dynamics view)\n"
          "  <joint>_reaction_gravity_x/y, _inertial_x/y, _muscles_x/y, _<muscle>_x/y\n"
          "                               the contact load's parts; they sum to it exactly\n"
          "Outputs: output_motion_file (.mot) and output_kinetics_file (.ktx; docs/formats.md),\n"
          "relative to the params file (or --out-dir); they are written atomically (both or\n"
          "neither) and never replace an input file.\n\n"
          "  --model FILE.jnt     joint file (overrides the params' joint_file)\n"
          "  --muscles FILE.msl   muscle file (overrides muscle_file); 'none' = no muscles\n"
          "  --integrator NAME    forward integrator (default: params 'integrator', else cvode)\n"
          "  --tolerance X        integrator relative accuracy (default: params, else 1e-6)\n"
          "  --lowpass KIND       _gcv_N columns: gcv (default, GCV spline) or butterworth (zero-lag\n"
          "                       3rd order at N Hz, then an interpolating spline; as OpenSim)\n"
          "  --muscle-law LAW     contraction dynamics of every muscle: simm4 (default: SIMM\n"
          "                       muscle model 4/8 with the file's curves), thelen2003\n"
          "                       (Thelen 2003 with the paper's / OpenSim class constants)\n"
          "                       or thelen2003-gait2392 (the gait2392 model files' values);\n"
          "                       see docs/muscle-laws.md\n"
          "  --equilibrium RULE   initial fibre lengths of model-4 muscles: model (default: the\n"
          "                       dynamics' own passive force, a rest point of the fibre) or\n"
          "                       pipeline (the muscle file's passive curve, as the Pipeline;\n"
          "                       a muscle with no clean root there uses model, with a\n"
          "                       warning); default: params 'equilibrium', else model\n"
          "  --apply-torques F    the lab's check: a forward run driven by the <q>_torque columns\n"
          "                       of F (e.g. an inverse run's inverse.mot; untagged columns are\n"
          "                       quintic-interpolated), from F's first q and q_vel, over F's\n"
          "                       time span; use with --muscles none for torques alone\n"
          "  --out-dir DIR        write the outputs into DIR instead\n"
          "  --quiet              no summary line on stdout, no progress on stderr\n"
          "  --progress           report progress on stderr from the start, terminal or not\n"
          "  --strict             every warning of the params, model and kinetics files is an\n"
          "                       error (exit 2, nothing is run or written)\n"
          "Warnings ('dynsim: warning: file:line: text') go to stderr. A run longer than about\n"
          "2 s reports its progress on stderr when stderr is a terminal (not with --quiet);\n"
          "--progress reports it from the start, to a terminal or a file.\n");
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* progress on a terminal's stderr, for runs longer than 2 s, at most 5 times a second */
typedef struct run_progress {
  double t0, last;
  int shown, always; /* always: --progress, from the start and to any stderr */
} run_progress;

static int on_progress(double fraction, const char *phase, void *data) {
  run_progress *p = data;
  double t = now_s();
  if ((!p->always && t - p->t0 < 2.0) || (t - p->last < 0.2 && fraction < 1.0)) return 0;
  p->last = t;
  p->shown = 1;
  fprintf(stderr, "\rdynsim run: %-8s %5.1f %%  %6.1f s", phase, 100.0 * fraction, t - p->t0);
  fflush(stderr);
  return 0;
}

/* a warning of the input files, on its own line (never inside a progress line) */
static void on_warning(const dyn_read_warning *w, void *data) {
  run_progress *p = data;
  if (p->shown) fputc('\n', stderr);
  p->shown = 0;
  cli_print_warning(w->file, w->line, w->text);
}

int cmd_run(int argc, char **argv) {
  dyn_run_def def = dyn_run_def_default();
  const char *params = NULL;
  int quiet = 0, prog_always = 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      help(stdout);
      return EXIT_OK;
    } else if (!strcmp(a, "--model") && v) {
      def.model_jnt = v;
      i++;
    } else if (!strcmp(a, "--muscles") && v) {
      if (!strcmp(v, "none")) def.no_muscles = 1;
      else def.muscle_file = v;
      i++;
    } else if (!strcmp(a, "--apply-torques") && v) {
      def.torque_file = v;
      i++;
    } else if (!strcmp(a, "--out-dir") && v) {
      def.output_dir = v;
      i++;
    } else if (!strcmp(a, "--equilibrium") && v) {
      if (strcmp(v, "model") && strcmp(v, "pipeline")) {
        cli_errorf("--equilibrium expects model or pipeline, found '%s'", v);
        return EXIT_USAGE;
      }
      def.equilibrium = strcmp(v, "model") ? DYN_EQUILIBRIUM_PIPELINE : DYN_EQUILIBRIUM_MODEL;
      i++;
    } else if (!strcmp(a, "--integrator") && v) {
      def.integrator = dyn_integrator_from_name(v);
      if (def.integrator < 0) {
        cli_errorf("unknown integrator '%s' (cvode, rk_merson, cpodes)", v);
        return EXIT_USAGE;
      }
      i++;
    } else if (!strcmp(a, "--tolerance") && v) {
      char *end;
      def.tolerance = strtod(v, &end);
      if (*end || !(def.tolerance > 0 && def.tolerance < 1)) {
        cli_errorf("--tolerance expects a number in (0, 1), found '%s'", v);
        return EXIT_USAGE;
      }
      i++;
    } else if (!strcmp(a, "--lowpass") && v) {
      if (!strcmp(v, "gcv")) def.lowpass = 0;
      else if (!strcmp(v, "butterworth")) def.lowpass = 1;
      else {
        cli_errorf("--lowpass expects gcv or butterworth, found '%s'", v);
        return EXIT_USAGE;
      }
      i++;
    } else if (!strcmp(a, "--muscle-law") && v) {
      def.muscle_law = dyn_muscle_law_from_name(v);
      if (def.muscle_law < 0) {
        cli_errorf("--muscle-law expects simm4, thelen2003 or thelen2003-gait2392, found '%s'", v);
        return EXIT_USAGE;
      }
      i++;
    } else if (!strcmp(a, "--quiet")) {
      quiet = 1;
    } else if (!strcmp(a, "--progress")) {
      prog_always = 1;
    } else if (a[0] == '-') {
      cli_errorf("run: unknown or incomplete option '%s' (see dynsim run --help)", a);
      return EXIT_USAGE;
    } else if (!params) {
      params = a;
    } else {
      cli_errorf("run: one params file expected, found also '%s'", a);
      return EXIT_USAGE;
    }
  }
  if (!params) {
    help(stderr);
    return EXIT_USAGE;
  }
  dyn_error err;
  dyn_run_result res;
  def.strict = cli_strict;
  run_progress prog = {now_s(), -1.0, 0, prog_always};
  if (!quiet && (isatty(2) || prog_always)) {
    def.progress = on_progress;
    def.progress_data = &prog;
  }
  /* every warning of the params, joint, muscle and kinetics files (a short .ktx row that
     ended the data, a repaired inertia, ...) as it is found, so a run that then fails shows
     them too */
  def.warning = on_warning;
  def.warning_data = &prog;
  dyn_status st = dyn_run_params(params, &def, &res, &err);
  if (prog.shown) fputc('\n', stderr);
  if (st != DYN_OK) {
    cli_print_error(&err);
    return cli_exit_code(st);
  }
  /* say which mode was chosen and why: a kinetics file that prescribes nothing makes a
     forward run, which must not pass for an inverse one unnoticed */
  dyn_params pr;
  dyn_error perr;
  if (dyn_params_read(params, &pr, &perr) == DYN_OK) {
    if (pr.kinetics_file && !def.torque_file) {
      if (res.inverse) {
        if (!quiet) printf("inverse dynamics: every gencoord prescribed by %s\n", pr.kinetics_file);
      } else {
        fprintf(stderr, "dynsim: warning: %s: no column prescribes a gencoord (<gencoord> or "
                        "<gencoord>_gcv_N); this is a forward run\n", pr.kinetics_file);
      }
    }
    dyn_params_free(&pr);
  }
  if (!quiet) {
    printf("dynsim run: %s dynamics, %d rows, %.3f s", res.inverse ? "inverse" : "forward", res.nrow,
           res.wall_s);
    if (!res.inverse) printf(", %ld right-hand-side evaluations", res.rhs_evaluations);
    printf("\n");
    if (res.output_motion[0]) printf("  wrote %s\n", res.output_motion);
    if (res.output_kinetics[0]) printf("  wrote %s\n", res.output_kinetics);
  }
  dyn_run_result_free(&res);
  return EXIT_OK;
}
