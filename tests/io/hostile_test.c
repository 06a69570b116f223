/* hostile_test.c -- issue 17: what a careless or hostile input does to the five readers and to
 * the output guard. One number grammar (no hex floats, in all five), a UTF-8 BOM skipped in all
 * five, a NUL byte an error at its line in all five, values that would only fail late (muscle
 * constants of 0, function and data values of 1e300, params tolerance 10, a 1e9 s run) refused
 * at their line, the params size cap, and the output guard: inputs, special files, devices,
 * duplicate outputs in one batch, all-or-nothing batches, temporaries removed on request.
 * Each input is a small text written to a temporary directory. Run from the repo root. */
#define _DEFAULT_SOURCE
#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"
#include "common/dyn_internal.h"
#include "dynsim.h"
#include "dynsim_io.h"
#include "error_check.h"

static char dir[256];

static const char *put(const char *name, const char *text, size_t len) {
  static char path[512];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE *f = fopen(path, "wb");
  CHECK(f != NULL);
  if (f) {
    fwrite(text, 1, len, f);
    fclose(f);
  }
  return path;
}

/* read `text` as the format of `name`'s suffix; returns the status, err filled */
static dyn_status read_as(const char *name, const char *text, size_t len, dyn_error *err) {
  const char *path = put(name, text, len);
  const char *dot = strrchr(name, '.');
  dyn_status st;
  if (!strcmp(dot, ".jnt")) {
    dyn_jnt_file j;
    st = dyn_jnt_read(path, &j, err);
    dyn_jnt_free(&j);
  } else if (!strcmp(dot, ".msl")) {
    dyn_msl_file m;
    st = dyn_msl_read(path, &m, err);
    dyn_msl_free(&m);
  } else if (!strcmp(dot, ".mot")) {
    dyn_motion m;
    st = dyn_motion_read(path, &m, err);
    dyn_motion_free(&m);
  } else if (!strcmp(dot, ".ktx")) {
    dyn_ktx k;
    st = dyn_ktx_read(path, NULL, 0, &k, err);
    dyn_ktx_free(&k);
  } else {
    dyn_params p;
    st = dyn_params_read(path, &p, err);
    dyn_params_free(&p);
  }
  return st;
}

/* a valid file of each format, with one "@" where the test puts a number token */
static const char *const base_jnt =
    "name t\nbeginsegment ground\nendsegment\nbeginsegment a\nmass @\nmasscenter 0 0 0\n"
    "inertia 1 0 0 0 1 0 0 0 1\nendsegment\nbeginjoint j\nsegments ground a\norder t r1 r2 r3\n"
    "axis1 1 0 0\naxis2 0 1 0\naxis3 0 0 1\ntx constant 0\nty constant 0\ntz constant 0\n"
    "r1 constant 0\nr2 constant 0\nr3 function f1(q)\nendjoint\nbegingencoord q\nrange -90 90\n"
    "endgencoord\nbeginfunction f1\n(-90, -90)\n(90, 90)\nendfunction\n";
static const char *const base_msl =
    "beginmuscle m\nbeginpoints\n0 0 0 segment a\n1 0 0 segment b\nendpoints\nmax_force @\n"
    "optimal_fiber_length 0.1\ntendon_slack_length 0.2\nendmuscle\n";
static const char *const base_mot =
    "datacolumns 2\ndatarows 2\nrange 0 1\nendheader\ntime q\n0 @\n1 2\n";
static const char *const base_ktx =
    "numelements 2\notherdata 0\nnumframes 2\ntime q\n0 @\n1 2\n";
static const char *const base_params = "start_time 0\nend_time @\nstep_size 0.01\n";

/* line of "@" in each base: jnt 5, msl 6, mot 6, ktx 5, params 2 */
static const struct {
  const char *name, *base;
  int line;
} formats[] = {{"f.jnt", NULL, 5}, {"f.msl", NULL, 6}, {"f.mot", NULL, 6}, {"f.ktx", NULL, 5},
               {"f.txt", NULL, 2}};

static const char *base_of(int i) {
  const char *b[] = {base_jnt, base_msl, base_mot, base_ktx, base_params};
  return b[i];
}

/* base with @ replaced by tok (tok may hold a NUL: tlen bytes), optional BOM in front */
static size_t make(char *buf, size_t n, int i, const char *tok, size_t tlen, int bom) {
  const char *b = base_of(i), *at = strchr(b, '@');
  size_t k = 0;
  if (bom) memcpy(buf, "\xEF\xBB\xBF", 3), k = 3;
  memcpy(buf + k, b, (size_t)(at - b));
  k += (size_t)(at - b);
  memcpy(buf + k, tok, tlen);
  k += tlen;
  size_t rest = strlen(at + 1);
  CHECK(k + rest < n);
  memcpy(buf + k, at + 1, rest);
  return k + rest;
}

static void test_grammar(void) {
  char buf[4096], what[128];
  dyn_error e;
  for (int i = 0; i < 5; i++) {
    const char *nm = formats[i].name;
    /* the base reads, with and without a BOM */
    size_t n = make(buf, sizeof buf, i, "2.5", 3, 0);
    CHECK_STATUS(read_as(nm, buf, n, &e), DYN_OK);
    n = make(buf, sizeof buf, i, "2.5", 3, 1);
    snprintf(what, sizeof what, "%s with a BOM", nm);
    if (read_as(nm, buf, n, &e) != DYN_OK) {
      CHECK(0);
      fprintf(stderr, "  %s: %s:%d: %s\n", what, e.file, e.line, e.message);
    }
    /* decimal forms every reader takes */
    const char *ok[] = {"+2", "2.", ".5", "2e0", "2.5E+1"};
    for (int k = 0; k < 5; k++) {
      n = make(buf, sizeof buf, i, ok[k], strlen(ok[k]), 0);
      snprintf(what, sizeof what, "%s: %s", nm, ok[k]);
      if (read_as(nm, buf, n, &e) != DYN_OK) {
        CHECK(0);
        fprintf(stderr, "  %s: %s:%d: %s\n", what, e.file, e.line, e.message);
      }
    }
    /* not numbers anywhere: hex floats, inf, nan, a bare exponent */
    const char *bad[] = {"0x1p1", "0x10", "inf", "nan", "1e", "e5"};
    for (int k = 0; k < 6; k++) {
      n = make(buf, sizeof buf, i, bad[k], strlen(bad[k]), 0);
      snprintf(what, sizeof what, "%s: %s", nm, bad[k]);
      dyn_status st = read_as(nm, buf, n, &e);
      CHECK(st != DYN_OK);
      CHECK(e.line == formats[i].line);
      if (st == DYN_OK || e.line != formats[i].line) {
        fprintf(stderr, "  %s: got %s line %d (expected an error at line %d)\n", what,
                dyn_status_name(st), e.line, formats[i].line);
      }
    }
    /* a NUL inside a number ("9\0.3014" must not read as 9) */
    n = make(buf, sizeof buf, i, "9\0.3014", 7, 0);
    snprintf(what, sizeof what, "%s: NUL", nm);
    check_error(what, read_as(nm, buf, n, &e), &e, DYN_ERR_PARSE, nm, formats[i].line,
                "expected text, found a NUL byte");
  }
}

/* values that used to pass check and fail late without a line (issue 17 items 2, 4, 12) */
static void test_late_errors(void) {
  static const struct {
    const char *name, *text;
    dyn_status code;
    int line;
    const char *msg;
  } cases[] = {
      {"m0.msl", "beginmuscle m\nmax_force 0\nendmuscle\n", DYN_ERR_VALUE, 2, "max_force 0"},
      {"t0.msl", "beginmuscle m\ntendon_slack_length 0\nendmuscle\n", DYN_ERR_VALUE, 2,
       "tendon_slack_length 0"},
      {"a0.msl", "beginmuscle m\nactivation2 0\nendmuscle\n", DYN_ERR_VALUE, 2, "activation2 0"},
      {"d0.msl", "beginmuscle m\ndamping 0\nendmuscle\n", DYN_ERR_VALUE, 2, "damping 0"},
      {"f.msl", "beginmuscle m\nbegintendonforcelengthcurve\n(0, 0)\n(1, 1e300)\n"
                "endtendonforcelengthcurve\nendmuscle\n", DYN_ERR_VALUE, 4, "magnitude at most"},
      {"big.ktx", "numelements 2\notherdata 0\nnumframes 2\ntime q\n0 1e300\n1 2\n",
       DYN_ERR_DATA, 5, "magnitude of at most"},
      {"big.mot", "datacolumns 2\ndatarows 2\nrange 0 1\nendheader\ntime q\n0 1\n1 -1e300\n",
       DYN_ERR_DATA, 7, "magnitude of at most"},
      {"tol.txt", "tolerance 10\n", DYN_ERR_VALUE, 1, "expected \"tolerance\" in (0, 1)"},
      {"rows.txt", "end_time 1e9\nstep_size 0.01\n", DYN_ERR_LIMIT, 2,
       "expected at most 1000000 output rows"},
      {"rows2.txt", "step_size 1e-9\nend_time 1\n", DYN_ERR_LIMIT, 2,
       "expected at most 1000000 output rows"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    dyn_error e;
    dyn_status st = read_as(cases[i].name, cases[i].text, strlen(cases[i].text), &e);
    check_error(cases[i].name, st, &e, cases[i].code, cases[i].name, cases[i].line,
                cases[i].msg);
  }
  /* 1e6 rows exactly is fine: (1e4 - 0) / 0.01 = 1e6 intervals is over, 9999 s is under */
  dyn_error e;
  const char *ok = "end_time 9999\nstep_size 0.01\n";
  CHECK_STATUS(read_as("rows_ok.txt", ok, strlen(ok), &e), DYN_OK);
}

/* the params reader has the other readers' size cap (a link to /dev/zero stops at 64 MB) */
static void test_params_cap(void) {
  char link[512];
  snprintf(link, sizeof link, "%s/zero.txt", dir);
  CHECK(symlink("/dev/zero", link) == 0);
  dyn_params p;
  dyn_error e;
  check_error("params -> /dev/zero", dyn_params_read(link, &p, &e), &e, DYN_ERR_LIMIT, "zero.txt",
              0, "file larger than");
  unlink(link);
}

static int count_files(void) {
  char cmd[600];
  snprintf(cmd, sizeof cmd, "ls -A '%s' | wc -l", dir);
  FILE *f = popen(cmd, "r");
  int n = -1;
  if (f) {
    if (fscanf(f, "%d", &n) != 1) n = -1;
    pclose(f);
  }
  return n;
}

static void clear_dir(void) {
  char cmd[600];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'/*", dir);
  CHECK(system(cmd) == 0);
}

static void small_motion(dyn_motion *m, double *data, char **names) {
  memset(m, 0, sizeof *m);
  m->ncol = 2;
  m->nrow = 2;
  m->colnames = names;
  m->data = data;
}

static void test_output_guard(void) {
  clear_dir();
  dyn_error e;
  char in[512], out[512], sub[512];
  snprintf(in, sizeof in, "%s", put("in.jnt", "x\n", 2));
  const char *inputs[] = {NULL, in};
  /* an input is never an output, also through a hard link */
  snprintf(out, sizeof out, "%s/hard.mot", dir);
  CHECK(link(in, out) == 0);
  check_error("output = input (hard link)", dyn_output_check(out, inputs, 2, &e), &e,
              DYN_ERR_BAD_ARG, "hard.mot", 0, "refusing to overwrite an input");
  unlink(out);
  CHECK_STATUS(dyn_output_check(out, inputs, 2, &e), DYN_OK); /* new file */
  /* special files other than character devices are never replaced */
  snprintf(sub, sizeof sub, "%s/sub", dir);
  CHECK(mkdir(sub, 0755) == 0);
  check_error("output = directory", dyn_output_check(sub, inputs, 2, &e), &e, DYN_ERR_IO, "sub",
              0, "found a directory");
  snprintf(out, sizeof out, "%s/fifo.mot", dir);
  CHECK(mkfifo(out, 0644) == 0);
  double data[4] = {0, 1, 1, 2};
  char *names[2] = {"time", "q"};
  dyn_motion m;
  small_motion(&m, data, names);
  check_error("output = FIFO", dyn_motion_write(out, &m, 0.01, &e), &e, DYN_ERR_IO, "fifo.mot", 0,
              "found a FIFO");
  struct stat sb;
  CHECK(lstat(out, &sb) == 0 && S_ISFIFO(sb.st_mode)); /* still the FIFO */
  unlink(out);
  /* a character device is written directly, never renamed over */
  CHECK_STATUS(dyn_motion_write("/dev/null", &m, 0.01, &e), DYN_OK);
  CHECK(stat("/dev/null", &sb) == 0 && S_ISCHR(sb.st_mode));
  /* a link to a regular file is written through; the link stays a link */
  char target[512];
  snprintf(target, sizeof target, "%s/target.mot", dir);
  snprintf(out, sizeof out, "%s/link.mot", dir);
  put("target.mot", "old\n", 4);
  CHECK(symlink(target, out) == 0);
  CHECK_STATUS(dyn_motion_write(out, &m, 0.01, &e), DYN_OK);
  CHECK(lstat(out, &sb) == 0 && S_ISLNK(sb.st_mode));
  CHECK(stat(target, &sb) == 0 && sb.st_size > 4);
  unlink(out);
  unlink(target);
  /* two outputs that are one file */
  char a[512], b[512];
  snprintf(a, sizeof a, "%s/o.mot", dir);
  snprintf(b, sizeof b, "%s/sub/../o.mot", dir);
  const char *outs[] = {a, NULL, b};
  check_error("outputs a, ../a", dyn_output_check_distinct(outs, 3, &e), &e, DYN_ERR_DUPLICATE,
              "o.mot", 0, "two outputs are the same file");
  /* a batch: same path twice refused; on failure nothing is left, on success all appear */
  int before = count_files();
  dyn_output_batch_begin();
  CHECK_STATUS(dyn_motion_write(a, &m, 0.01, &e), DYN_OK);
  CHECK(access(a, F_OK) != 0); /* not renamed before the batch ends */
  check_error("batch: same path twice", dyn_motion_write(b, &m, 0.01, &e), &e, DYN_ERR_DUPLICATE,
              "o.mot", 0, "two outputs of this run are the same file");
  CHECK_STATUS(dyn_output_batch_end(0, &e), DYN_OK);
  CHECK(count_files() == before); /* no temporary, no o.mot */
  dyn_output_batch_begin();
  snprintf(b, sizeof b, "%s/p.mot", dir);
  CHECK_STATUS(dyn_motion_write(a, &m, 0.01, &e), DYN_OK);
  CHECK_STATUS(dyn_motion_write(b, &m, 0.01, &e), DYN_OK);
  CHECK_STATUS(dyn_output_batch_end(1, &e), DYN_OK);
  CHECK(access(a, F_OK) == 0 && access(b, F_OK) == 0);
  CHECK(count_files() == before + 2);
  /* temporaries of open outputs are removed on request (the signal handler's call) */
  dyn_atomic_file af;
  snprintf(out, sizeof out, "%s/open.mot", dir);
  CHECK_STATUS(dyn_atomic_open(&af, out, &e), DYN_OK);
  CHECK(count_files() == before + 3);
  dyn_output_remove_temporaries();
  CHECK(count_files() == before + 2);
  dyn_atomic_abort(&af);
  /* the mode of a new output is 0666 less the umask, as for any new file */
  mode_t um = umask(022);
  CHECK_STATUS(dyn_motion_write(out, &m, 0.01, &e), DYN_OK);
  CHECK(stat(out, &sb) == 0 && (sb.st_mode & 0777) == 0644);
  umask(um);
}

/* our own outputs read back: a .mot larger than the 64 MB model-file cap */
static void test_big_motion_reads_back(void) {
  clear_dir();
  dyn_motion m;
  memset(&m, 0, sizeof m);
  m.ncol = 20;
  m.nrow = 260000; /* about 20 * 260000 * 14 bytes = 73 MB */
  char *names[20];
  char nb[20][8];
  for (int c = 0; c < 20; c++) {
    snprintf(nb[c], sizeof nb[c], c ? "c%d" : "time", c);
    names[c] = nb[c];
  }
  m.colnames = names;
  m.data = malloc(sizeof(double) * 20 * 260000);
  CHECK(m.data != NULL);
  if (!m.data) return;
  for (long k = 0; k < 20L * 260000; k++) {
    m.data[k] = k % 20 ? 1.0 / 3.0 + (double)k : (double)(k / 20) * 0.001;
  }
  char path[512];
  snprintf(path, sizeof path, "%s/big.mot", dir);
  dyn_error e;
  CHECK_STATUS(dyn_motion_write(path, &m, 0.001, &e), DYN_OK);
  struct stat sb;
  CHECK(stat(path, &sb) == 0 && sb.st_size > 64L * 1024 * 1024);
  dyn_motion r;
  CHECK_STATUS(dyn_motion_read(path, &r, &e), DYN_OK);
  if (r.nrow == 0) fprintf(stderr, "  big.mot: %s:%d: %s\n", e.file, e.line, e.message);
  CHECK(r.nrow == 260000 && r.ncol == 20);
  /* the writer prints round-trip digits: values come back exactly */
  if (r.nrow == 260000 && r.ncol == 20) CHECK(r.data[20L * 259999 + 19] == m.data[20L * 259999 + 19]);
  dyn_motion_free(&r);
  free(m.data);
  unlink(path);
}

/* issue 13 item 6: the model exposes its files' warnings with file:line and text */
static void test_model_warnings(void) {
  char buf[4096];
  size_t n = make(buf, sizeof buf, 0, "2.5", 3, 0);
  char *r = strstr(buf, "range -90 90\n");
  CHECK(r != NULL);
  if (!r) return;
  const char *dv = "range -90 90\ndefault_value 120\n";
  char out[4200];
  size_t pre = (size_t)(r - buf);
  memcpy(out, buf, pre);
  strcpy(out + pre, dv);
  strcat(out, r + strlen("range -90 90\n"));
  (void)n;
  const char *path = put("dv.jnt", out, strlen(out));
  dyn_error e;
  dyn_model *m = dyn_model_load(path, NULL, &e);
  CHECK(m != NULL);
  if (!m) return;
  CHECK(dyn_model_warning_count(m) == 1);
  const char *file = NULL, *text = NULL;
  int line = 0;
  CHECK_STATUS(dyn_model_warning(m, 0, &file, &line, &text), DYN_OK);
  CHECK(line == 24); /* the default_value line of the base .jnt with it inserted */
  CHECK_STR_CONTAINS(file ? file : "", "dv.jnt");
  CHECK_STR_CONTAINS(text ? text : "", "default_value 120 is outside its range [-90, 90]");
  CHECK_STATUS(dyn_model_warning(m, 1, &file, &line, &text), DYN_ERR_BAD_ARG);
  CHECK(dyn_model_warning_count(NULL) == 0);
  dyn_model_destroy(m);
}

int main(void) {
  const char *t = getenv("TMPDIR");
  snprintf(dir, sizeof dir, "%s/dynsim_hostile_XXXXXX", t && t[0] ? t : "/tmp");
  CHECK(mkdtemp(dir) != NULL);
  test_grammar();
  test_late_errors();
  test_params_cap();
  test_model_warnings();
  test_output_guard();
  test_big_motion_reads_back();
  clear_dir();
  rmdir(dir);
  return check_summary();
}
