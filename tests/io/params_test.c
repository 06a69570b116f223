/* params_test.c -- dyn_params_read (src/io/params.c): every key of docs/formats.md#params-keys with
 * its default, booleans of docs/formats.md#booleans, file names as rest of line, inits, and each
 * malformed fixture in tests/io/bad/params_* with its status code, line and message. Run from the
 * repo root. */
#include "check.h"
#include "error_check.h"
#include "dynsim_io.h"

/* every number below is read from a short decimal token: exact to the double nearest the
 * decimal, so 1e-12 relative covers the one rounding of strtod */
#define TOL 1e-12

static void test_defaults(void) {
  dyn_params p;
  dyn_error e;
  CHECK_STATUS(dyn_params_read("tests/io/good/params_empty.txt", &p, &e), DYN_OK);
  CHECK(p.start_time_s == 0.0 && p.end_time_s == 1.0); /* docs/formats.md#params-keys defaults,
                                                          exact */
  CHECK_NEAR(p.step_size_s, 0.01, 0, TOL);
  CHECK(!p.has_start_time && !p.has_end_time && !p.has_step_size);
  CHECK(p.output_gencoord_values == 1 && p.output_muscle_activations == 1 &&
        p.output_muscle_forces == 1);
  CHECK(p.output_muscle_lengths == 0 && p.output_joint_torques == 0 && p.verbose == 0 &&
        p.output_system_energy == 0 && p.output_muscle_moment_arms == 0);
  CHECK(!p.joint_file && !p.muscle_file && !p.kinetics_file && !p.output_motion_file &&
        !p.output_kinetics_file);
  CHECK(p.integrator == NULL);
  CHECK(p.equilibrium == -1); /* unset: the run's default (model) */
  CHECK_NEAR(p.tolerance, 1e-6, 0, TOL);
  CHECK(p.ninit == 0);
  CHECK_STR_CONTAINS(p.dir, "tests/io/good");
  dyn_params_free(&p);
  dyn_params_free(&p); /* zeroed: no-op */
  dyn_params_free(NULL);
}

static void test_full(void) {
  dyn_params p;
  dyn_error e;
  CHECK_STATUS(dyn_params_read("tests/io/good/params_full.txt", &p, &e), DYN_OK);
  if (e.code != DYN_OK) fprintf(stderr, "%s:%d: %s\n", e.file, e.line, e.message);
  CHECK(p.joint_file && !strcmp(p.joint_file, "tests/io/good/kick.jnt"));
  /* rest of line: inner space kept, trailing " # comment" stripped */
  CHECK(p.muscle_file && !strcmp(p.muscle_file, "tests/io/good/kick muscles.msl"));
  CHECK(p.kinetics_file && !strcmp(p.kinetics_file, "/abs/path/inverse.ktx"));
  CHECK(p.output_motion_file && !strcmp(p.output_motion_file, "tests/io/good/kick_out.mot"));
  CHECK(p.output_kinetics_file == NULL); /* none */
  CHECK(p.verbose == 1);
  CHECK(p.has_start_time && p.has_end_time && p.has_step_size);
  CHECK_NEAR(p.end_time_s, 1.0, 0, TOL);
  CHECK_NEAR(p.step_size_s, 0.005, 0, TOL);
  CHECK(p.output_gencoord_values == 0 && p.output_muscle_activations == 0 &&
        p.output_muscle_forces == 0);
  CHECK(p.output_muscle_lengths && p.output_muscle_fiber_lengths &&
        p.output_muscle_fiber_velocities && p.output_muscle_moment_arms &&
        p.output_muscle_joint_torques && p.output_total_muscle_joint_torques);
  CHECK(p.output_joint_torques == 1); /* via output_hinge_torques */
  CHECK(p.output_corrected_joint_torques && p.output_joint_reaction_forces &&
        p.output_joint_reaction_torques && p.output_mass_center_positions &&
        p.output_mass_center_velocities && p.output_system_energy);
  CHECK(p.warnings[DYN_WARN_UNKNOWN_KEYWORD] == 1); /* output_contact_forces yes only */
  CHECK(p.integrator && !strcmp(p.integrator, "rk_merson"));
  CHECK(p.equilibrium == 1); /* equilibrium pipeline */
  CHECK_NEAR(p.tolerance, 1e-8, 0, TOL);
  CHECK(p.ninit == 5);
  if (p.ninit == 5) {
    CHECK(!strcmp(p.inits[0].name, "hip_flexion") && p.inits[0].nv == 2 &&
          p.inits[0].kind == -1 && p.inits[0].line == 38);
    CHECK_NEAR(p.inits[0].v[0], -20.0, 0, TOL);
    CHECK(!strcmp(p.inits[1].name, "knee_flexion") && p.inits[1].line == 40);
    CHECK_NEAR(p.inits[1].v[1], 15.0, 0, TOL);
    CHECK(!strcmp(p.inits[2].name, "thigh") && p.inits[2].kind == 1 && p.inits[2].nv == 1);
    CHECK_NEAR(p.inits[2].v[0], 7.5, 0, TOL);
    CHECK(!strcmp(p.inits[3].name, "shank") && p.inits[3].kind == 2 && p.inits[3].nv == 9);
    CHECK_NEAR(p.inits[3].v[8], 3.0, 0, TOL);
    CHECK(!strcmp(p.inits[4].name, "rect_fem") && p.inits[4].nv == 2 && p.inits[4].kind == -1);
  }
  dyn_params_free(&p);
}

static void test_crlf(void) {
  dyn_params p;
  dyn_error e;
  CHECK_STATUS(dyn_params_read("tests/io/good/params_crlf.txt", &p, &e), DYN_OK);
  CHECK_NEAR(p.end_time_s, 2.5, 0, TOL);
  CHECK(p.ninit == 1 && p.inits[0].nv == 2 && p.inits[0].line == 2);
  CHECK(p.muscle_file && !strcmp(p.muscle_file, "tests/io/good/a.msl")); /* CR trimmed */
  dyn_params_free(&p);
}

typedef struct bad_case {
  const char *file;
  dyn_status code;
  int line;
  const char *msg;
} bad_case;

static const bad_case bad[] = {
    {"params_obsolete.txt", DYN_ERR_UNSUPPORTED, 3, "obsolete keyword \"output_muscles\""},
    {"params_contact.txt", DYN_ERR_UNSUPPORTED, 3, "\"spring\": contact definitions"},
    {"params_badnum.txt", DYN_ERR_VALUE, 2, "expected a number after \"end_time\", found \"1.0x\""},
    {"params_badbool.txt", DYN_ERR_VALUE, 1, "expected yes or no after \"verbose\", found \"maybe\""},
    {"params_unknown.txt", DYN_ERR_PARSE, 2, "unknown string \"foo_bar\""},
    {"params_integrator.txt", DYN_ERR_VALUE, 3, "found \"euler\""},
    {"params_equilibrium.txt", DYN_ERR_VALUE, 3,
     "expected model or pipeline after \"equilibrium\", found \"file_curve\""},
    {"params_step0.txt", DYN_ERR_VALUE, 1, "expected \"step_size\" > 0, found 0"},
    {"params_order.txt", DYN_ERR_VALUE, 2, "expected end_time >= start_time"},
    {"params_nofile.txt", DYN_ERR_MISSING, 2, "expected a file name (or none) after \"muscle_file\""},
    {"params_eofnum.txt", DYN_ERR_MISSING, 2, "after \"start_time\", found end of file"},
    {"params_toomany.txt", DYN_ERR_LIMIT, 1, "\"hip\": expected at most 9 numbers"},
    {"params_barenum.txt", DYN_ERR_PARSE, 2, "expected a keyword or a name, found \"5\""},
    {"params_nan.txt", DYN_ERR_VALUE, 1, "found \"nan\""},
    {"params_inertia.txt", DYN_ERR_VALUE, 2, "after \"shank inertia\", found \"end_time\""},
    {"params_nul.txt", DYN_ERR_PARSE, 2, "found a NUL byte"},
    {"params_boolmissing.txt", DYN_ERR_MISSING, 1, "after \"output_contact_forces\""},
};

static void test_bad(void) {
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    char path[256];
    snprintf(path, sizeof path, "tests/io/bad/%s", bad[i].file);
    dyn_params p;
    dyn_error e;
    memset(&p, 0x5a, sizeof p); /* must come back zeroed */
    dyn_status st = dyn_params_read(path, &p, &e);
    check_error(path, st, &e, bad[i].code, NULL, bad[i].line, bad[i].msg);
    CHECK(!strcmp(e.file, path));
    CHECK(p.path == NULL && p.ninit == 0 && p.inits == NULL && p.muscle_file == NULL);
    dyn_params_free(&p);
  }
  dyn_params p;
  dyn_error e;
  CHECK_STATUS(dyn_params_read("tests/io/bad/does_not_exist.txt", &p, &e), DYN_ERR_IO);
  CHECK_STR_CONTAINS(e.message, "cannot open");
}

int main(void) {
  test_defaults();
  test_full();
  test_crlf();
  test_bad();
  return check_summary();
}
