/* run_errors_test.c -- dyn_run_params on bad data (issue 4 "bad data"): every
 * tests/io/bad/run_* fixture gives its own status, the offending file and line, and a message
 * that names what was expected and what was found (STYLE F2, T6); a failed run leaves no
 * output file behind; unknown gencoord columns of a kinetics file are other data
 * (docs/formats.md#ktx-layout, docs/formats.md#ktx-element-names) and change nothing. The fixtures
 * are ours: run_good.ktx is 20 frames at 100 Hz of hip = 10 sin(2 pi t) deg, knee = 30 + 10 cos(2
 * pi t) deg; each bad one breaks one thing (its first line says what). */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "error_check.h"
#include "dynsim.h"
#include "dynsim_io.h"
#include "dynsim_tools.h"

#define B "tests/io/bad/"

static char tmpdir[256];

static int exists(const char *name) {
  char p[512];
  snprintf(p, sizeof p, "%s/%s", tmpdir, name);
  return access(p, F_OK) == 0;
}

typedef struct bad_case {
  const char *params;
  dyn_status code;
  const char *file; /* the file the error names */
  int line;         /* its line (0: the whole file) */
  const char *msg;  /* a part of the message */
  const char *out;  /* output that must not exist afterwards */
} bad_case;

/* column counts, time axis and values are DYN_ERR_DATA ("bad data: column count, time axis or
 * values"), whichever reader finds them */
static const bad_case cases[] = {
    /* a kinetics row with more numbers than elements (frame 5 on line 10) */
    {B "run_colcount.txt", DYN_ERR_DATA, B "run_colcount.ktx", 10,
     "frame 5: expected 3 numbers on the line, found more (\"1.0\")", "run_colcount.mot"},
    /* a .mot kinetics file whose rows run short: the count is found at end of file */
    /* the rows run as a stream, so "0.02 2" takes 0.03 from the next line and row 4 is cut by
       the end of the file: a warning (3 rows used), then too few samples for the GCV spline;
       the error names the column and the line that names it (the header, line 5) */
    {B "run_motcols.txt", DYN_ERR_DATA, B "run_motcols.mot", 5,
     "column \"hip_flexion_gcv_10\": a GCV spline needs at least 6 samples, got 3",
     "run_motcols_out.mot"},
    /* a .mot naming hip_flexion_gcv_10 twice: the header line (5) that names the columns */
    {B "run_dupcol.txt", DYN_ERR_DUPLICATE, B "run_dupcol.mot", 5,
     "element \"hip_flexion_gcv_10\" duplicates an earlier column", "run_dupcol_out.mot"},
    /* kinetics excitation columns with a muscle whose excitation is a function of a gencoord:
       refused at the muscle file's beginexcitation of that muscle (line 19) */
    {B "run_excq.txt", DYN_ERR_UNSUPPORTED, B "run_excq.msl", 19,
     "muscle \"m_q\": its excitation is a function of a gencoord", "run_excq_out.mot"},
    /* a kinetics file prescribing hip_flexion but not knee_flexion: its header line (5) */
    {B "run_partial.txt", DYN_ERR_UNSUPPORTED, B "run_partial.mot", 5,
     "the kinetics file prescribes 1 of the model's 2 coordinates", "run_partial_out.mot"},
    /* time going back at frame 8 (line 13) */
    {B "run_time.txt", DYN_ERR_DATA, B "run_time.ktx", 13,
     "frame 8: expected time > 0.06 (strictly increasing), found 0.05", "run_time.mot"},
    /* NaN in frame 3 (line 8) */
    {B "run_nan.txt", DYN_ERR_DATA, B "run_nan.ktx", 8,
     "element \"knee_flexion_gcv_10\"): expected a finite number, found \"nan\"", "run_nan.mot"},
    /* an init line naming a gencoord the model lacks (line 6 of the params file) */
    {B "run_unknown_init.txt", DYN_ERR_UNDEFINED, B "run_unknown_init.txt", 6,
     "Unknown string (ankle_angle) found in params file", "run_unknown_init.mot"},
    /* the same in an inverse run (line 6): names are checked whatever the run mode */
    {B "run_unknown_init_inv.txt", DYN_ERR_UNDEFINED, B "run_unknown_init_inv.txt", 6,
     "Unknown string (ankle_angle) found in params file", "run_unknown_init_inv.mot"},
    /* an inverse run that names a muscle file: the params file's muscle_file line (5) */
    {B "run_inv_muscles.txt", DYN_ERR_UNSUPPORTED, B "run_inv_muscles.txt", 5,
     "inverse dynamics with a muscle file", "run_inv_muscles.mot"},
    /* no joint_file (docs/formats.md#params-joint-file): the params file, no line */
    {B "run_nojoint.txt", DYN_ERR_MISSING, B "run_nojoint.txt", 0,
     "the params file names no joint_file", "run_nojoint.mot"},
    /* a kinetics file that does not exist */
    {B "run_nokin.txt", DYN_ERR_IO, B "run_missing.ktx", 0, "cannot open file", "run_nokin.mot"},
    /* a forward run whose q1 leaves its range where it has no restraint
       (docs/formats.md#jnt-gencoords): the sim's error (a time, not a file line); 85 deg + 600
       deg/s * 0.01 s = 91 deg > 90 in step 1 (gravity on the two links changes that by well under 1
       deg in 0.01 s) */
    {B "run_range.txt", DYN_ERR_STEP, NULL, 0,
     "t = 0.01 s: q1 = 91.", "run_range.mot"},
};

typedef struct warn_seen {
  int n, line;
} warn_seen;

static void count_warning(const dyn_read_warning *w, void *data) {
  warn_seen *s = data;
  s->n++;
  s->line = w->line;
  printf("warning: %s:%d: %s\n", w->file, w->line, w->text);
}

int main(void) {
  snprintf(tmpdir, sizeof tmpdir, "/tmp/dynsim_runerr_XXXXXX");
  if (!mkdtemp(tmpdir)) {
    perror("mkdtemp");
    return 1;
  }
  dyn_run_def def = dyn_run_def_default();
  def.output_dir = tmpdir;

  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    const bad_case *c = &cases[i];
    dyn_error err;
    dyn_run_result res;
    dyn_status st = dyn_run_params(c->params, &def, &res, &err);
    printf("%s -> %s %s:%d: %s\n", c->params, dyn_status_name(st), err.file, err.line, err.message);
    check_error(c->params, st, &err, c->code, c->file, c->line, c->msg);
    /* no output file, not even a temporary one, is left behind */
    CHECK(!exists(c->out));
    if (st == DYN_OK) dyn_run_result_free(&res);
  }

  /* the good base runs, and a column for an unknown gencoord (ankle_angle_gcv_10) is other
   * data: the run succeeds with bit-identical torques (same data, same code path) */
  dyn_error err;
  dyn_run_result good, extra;
  CHECK_STATUS(dyn_run_params(B "run_good.txt", &def, &good, &err), DYN_OK);
  CHECK_STATUS(dyn_run_params(B "run_unknown_col.txt", &def, &extra, &err), DYN_OK);
  CHECK(good.inverse && extra.inverse);
  CHECK(exists("run_good.mot") && exists("run_unknown_col.mot"));
  CHECK(good.motion.nrow == 20 && extra.motion.nrow == 20);
  CHECK(good.motion.ncol == extra.motion.ncol);
  int th = dyn_motion_find_column(&good.motion, "hip_flexion_torque");
  int tk = dyn_motion_find_column(&good.motion, "knee_flexion_torque");
  CHECK(th >= 0 && tk >= 0);
  CHECK(dyn_motion_find_column(&extra.motion, "ankle_angle") < 0);
  int same = good.motion.nrow == extra.motion.nrow && good.motion.ncol == extra.motion.ncol;
  for (int k = 0; same && k < good.motion.nrow * good.motion.ncol; k++) {
    same = good.motion.data[k] == extra.motion.data[k]; /* determinism: == on purpose */
  }
  CHECK(same);
  dyn_run_result_free(&good);
  dyn_run_result_free(&extra);

  /* err, result (and the sim error copied into err) are Nullable: the same failing runs with
   * neither give the same status and leave nothing behind */
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    CHECK_STATUS(dyn_run_params(cases[i].params, &def, NULL, NULL), cases[i].code);
    CHECK(!exists(cases[i].out));
  }

  /* the warning callback sees the input files' warnings even when the run then fails: the
   * triangle-repaired pelvis (tests/io/compat/pelvis_triangle.jnt:13) with pelvis_tilt starting
   * at 2000 deg/s, which leaves its [-90, 90] deg range without a restraint (DYN_ERR_STEP) */
  {
    char cwd[1024], pp[600];
    CHECK(getcwd(cwd, sizeof cwd) != NULL);
    snprintf(pp, sizeof pp, "%s/warn_fail.txt", tmpdir);
    FILE *f = fopen(pp, "w");
    CHECK(f != NULL);
    if (f) {
      fprintf(f, "joint_file %s/tests/io/compat/pelvis_triangle.jnt\nend_time 1\n"
                 "output_motion_file warn_fail.mot\npelvis_tilt 0 2000\n", cwd);
      fclose(f);
    }
    warn_seen seen = {0, 0};
    dyn_run_def wd = def;
    wd.warning = count_warning;
    wd.warning_data = &seen;
    CHECK_STATUS(dyn_run_params(pp, &wd, NULL, &err), DYN_ERR_STEP);
    CHECK(seen.n == 1 && seen.line == 13);
    CHECK(!exists("warn_fail.mot"));
    remove(pp);
  }

  /* an uninitialised def is refused */
  dyn_run_def raw;
  memset(&raw, 0, sizeof raw);
  CHECK_STATUS(dyn_run_params(B "run_good.txt", &raw, NULL, &err), DYN_ERR_BAD_ARG);

  /* clean up */
  const char *outs[] = {"run_good.mot", "run_unknown_col.mot"};
  for (int i = 0; i < 2; i++) {
    char p[512];
    snprintf(p, sizeof p, "%s/%s", tmpdir, outs[i]);
    remove(p);
  }
  CHECK(rmdir(tmpdir) == 0); /* empty: nothing else was written */
  return check_summary();
}
