/* cmd_check.c -- 'dynsim check [--model JNT] FILE...': parse each file with the reader of its
 * format and print one summary line per file (stdout), or the reader's error as
 * "dynsim: file:line: message" (stderr). Exit 0 if every file parsed, 2 if any did not (4 for
 * out of memory / internal errors), 1 for usage errors.
 *
 * Format detection: by suffix (.jnt .msl .mot .ktx; .txt or a name starting with "params" is a
 * params file); otherwise by sniffing the first keyword at the start of a line (a detection
 * aid only -- the readers do the parsing). */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

typedef enum file_kind { K_UNKNOWN, K_JNT, K_MSL, K_MOT, K_KTX, K_PARAMS } file_kind;

static void check_usage(FILE *out) {
  fprintf(out,
          "usage: dynsim check [--model JNT] [--strict] FILE...\n\n"
          "Parse each FILE with the reader of its format and print one line per file:\n"
          "  joint file (.jnt), muscle file (.msl), motion (.mot), kinetics (.ktx),\n"
          "  params file (.txt or a name starting with \"params\").\n"
          "Other names are recognised by their first keyword.\n\n"
          "options:\n"
          "  --model JNT   take segment names from this joint file, so that kinetics\n"
          "                elements <segment>_force / <segment>_torque count 6 / 3 numbers;\n"
          "                without it no segments are known and every element is 1 number\n"
          "  --strict      every warning is an error (exit 2)\n"
          "  -h, --help    this text\n\n"
          "Errors are printed as 'dynsim: file:line: message' on stderr, warnings as\n"
          "'dynsim: warning: file:line: text'.\n"
          "exit codes: 0 every file parsed, 1 usage error, 2 a file did not parse,\n"
          "            4 internal error (out of memory).\n");
}

static int has_suffix(const char *s, const char *suf) {
  size_t n = strlen(s), m = strlen(suf);
  if (n < m) return 0;
  for (size_t i = 0; i < m; i++) {
    if (tolower((unsigned char)s[n - m + i]) != suf[i]) return 0;
  }
  return 1;
}

static file_kind kind_of_keyword(const char *w) {
  static const char *const jnt[] = {"beginsegment", "beginjoint", "begingencoord", "gravity",
                                    "beginwrapobject", "length_units"};
  static const char *const mot[] = {"datacolumns", "datarows", "range", "endheader", "keys",
                                    "calc_derivatives"};
  static const char *const ktx[] = {"frames", "numframes", "elements", "numelements"};
  static const char *const par[] = {"joint_file", "muscle_file", "kinetics_file",
                                    "output_motion_file", "output_kinetics_file", "start_time",
                                    "end_time", "step_size", "verbose"};
  if (!strcmp(w, "beginmuscle") || !strcmp(w, "begindynamicparameters")) return K_MSL;
  for (size_t i = 0; i < sizeof jnt / sizeof jnt[0]; i++) {
    if (!strcmp(w, jnt[i])) return K_JNT;
  }
  if (!strncmp(w, "beginfunction", 13)) return K_JNT;
  for (size_t i = 0; i < sizeof mot / sizeof mot[0]; i++) {
    if (!strcmp(w, mot[i])) return K_MOT;
  }
  for (size_t i = 0; i < sizeof ktx / sizeof ktx[0]; i++) {
    if (!strcmp(w, ktx[i])) return K_KTX;
  }
  for (size_t i = 0; i < sizeof par / sizeof par[0]; i++) {
    if (!strcmp(w, par[i])) return K_PARAMS;
  }
  if (!strncmp(w, "output_", 7)) return K_PARAMS;
  return K_UNKNOWN;
}

/* first decisive keyword at the start of a line within the first 64 KiB */
static file_kind sniff(const char *path) {
  FILE *fp = fopen(path, "rb");
  if (!fp) return K_UNKNOWN;
  char line[512];
  file_kind k = K_UNKNOWN;
  long bytes = 0;
  int in_comment = 0;
  while (k == K_UNKNOWN && bytes < 65536 && fgets(line, sizeof line, fp)) {
    bytes += (long)strlen(line);
    char *p = line;
    while (*p == ' ' || *p == '\t') p++;
    if (in_comment) {
      char *e = strstr(p, "*/");
      if (!e) continue;
      in_comment = 0;
      p = e + 2;
      while (*p == ' ' || *p == '\t') p++;
    }
    if (!strncmp(p, "/*", 2)) {
      if (!strstr(p + 2, "*/")) in_comment = 1;
      continue;
    }
    if (*p == '#' || (p[0] == '/' && p[1] == '/')) continue;
    char word[64];
    size_t n = 0;
    while (p[n] && !isspace((unsigned char)p[n]) && n + 1 < sizeof word) {
      word[n] = p[n];
      n++;
    }
    word[n] = '\0';
    if (n) k = kind_of_keyword(word);
  }
  fclose(fp);
  return k;
}

static file_kind detect(const char *path) {
  const char *base = strrchr(path, '/');
  base = base ? base + 1 : path;
  if (has_suffix(path, ".jnt")) return K_JNT;
  if (has_suffix(path, ".msl")) return K_MSL;
  if (has_suffix(path, ".mot")) return K_MOT;
  if (has_suffix(path, ".ktx")) return K_KTX;
  if (has_suffix(path, ".txt") || !strncmp(base, "params", 6)) return K_PARAMS;
  return sniff(path);
}

static int nwarn_total; /* warnings printed by this command */

/* the count of a file's warnings: its counters, or its list when that is longer (warnings
   such as a repaired inertia are listed without a counter of their own) */
static int warning_count(const int *w, int nlisted) {
  int n = 0;
  for (int i = 0; i < DYN_WARN_COUNT; i++) n += w[i];
  return n > nlisted ? n : nlisted;
}

static void print_warnings(const int *w, int nlisted) {
  int n = warning_count(w, nlisted);
  if (n) printf(", %d warning%s", n, n == 1 ? "" : "s");
}

/* each warning with its file:line and text, on stderr */
static void list_warnings(const dyn_read_warning *w, int n) {
  fflush(stdout);
  for (int i = 0; i < n; i++) cli_print_warning(w[i].file, w[i].line, w[i].text);
  nwarn_total += n;
}

static dyn_status check_one(const char *path, file_kind kind, const char *const *seg, int nseg,
                            dyn_error *err) {
  dyn_status st = DYN_OK;
  switch (kind) {
    case K_JNT: {
      dyn_jnt_file j;
      if ((st = dyn_jnt_read(path, &j, err)) != DYN_OK) return st;
      printf("%s: joint file: %d segments, %d joints, %d gencoords, %d functions", path,
             j.nsegment, j.njoint, j.ngencoord, j.nfunction);
      print_warnings(j.warnings, j.nwarning);
      printf("\n");
      list_warnings(j.warning_list, j.nwarning);
      nwarn_total += warning_count(j.warnings, j.nwarning) - j.nwarning;
      dyn_jnt_free(&j);
      break;
    }
    case K_MSL: {
      dyn_msl_file m;
      if ((st = dyn_msl_read(path, &m, err)) != DYN_OK) return st;
      printf("%s: muscle file: %d muscles, %d dynamic parameters, %d functions", path, m.nmuscle,
             m.ndynamic, m.nfunction);
      print_warnings(m.warnings, m.nwarning);
      printf("\n");
      list_warnings(m.warning_list, m.nwarning);
      nwarn_total += warning_count(m.warnings, m.nwarning) - m.nwarning;
      dyn_msl_free(&m);
      break;
    }
    case K_MOT: {
      dyn_motion m;
      if ((st = dyn_motion_read(path, &m, err)) != DYN_OK) return st;
      printf("%s: motion: %d rows, %d columns (", path, m.nrow, m.ncol);
      for (int c = 0; c < m.ncol && c < 10; c++) printf(c ? " %s" : "%s", m.colnames[c]);
      if (m.ncol > 10) printf(" ...");
      printf(")%s", m.in_degrees ? "" : ", radians");
      if (m.nwarning) printf(", %d warning%s", m.nwarning, m.nwarning == 1 ? "" : "s");
      printf("\n");
      list_warnings(m.warning_list, m.nwarning);
      dyn_motion_free(&m);
      break;
    }
    case K_KTX: {
      dyn_ktx k;
      if ((st = dyn_ktx_read(path, seg, nseg, &k, err)) != DYN_OK) return st;
      printf("%s: kinetics: %d frames, %d elements, otherdata %d", path, k.nframes,
             k.nelements, k.otherdata);
      if (k.nwarning) printf(", %d warning%s", k.nwarning, k.nwarning == 1 ? "" : "s");
      printf("\n");
      list_warnings(k.warning_list, k.nwarning);
      dyn_ktx_free(&k);
      break;
    }
    case K_PARAMS: {
      dyn_params p;
      if ((st = dyn_params_read(path, &p, err)) != DYN_OK) return st;
      printf("%s: params: %g to %g s, step %g s, joint_file %s, muscle_file %s, kinetics_file %s, "
             "%d initial values",
             path, p.start_time_s, p.end_time_s, p.step_size_s,
             p.joint_file ? p.joint_file : "none", p.muscle_file ? p.muscle_file : "none",
             p.kinetics_file ? p.kinetics_file : "none", p.ninit);
      print_warnings(p.warnings, p.nwarning);
      printf("\n");
      list_warnings(p.warning_list, p.nwarning);
      nwarn_total += warning_count(p.warnings, p.nwarning) - p.nwarning;
      dyn_params_free(&p);
      break;
    }
    default:
      st = DYN_ERR_UNSUPPORTED;
      dyn_error_clear(err);
      err->code = st;
      snprintf(err->file, sizeof err->file, "%s", path);
      snprintf(err->message, sizeof err->message,
               "cannot tell the format: expected a .jnt, .msl, .mot, .ktx or params file");
      break;
  }
  return st;
}

int cmd_check(int argc, char **argv) {
  const char *model = NULL;
  int strict = cli_strict; /* main.c takes --strict out of argv */
  int first = 1;
  for (; first < argc; first++) {
    const char *a = argv[first];
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
      check_usage(stdout);
      return EXIT_OK;
    } else if (!strcmp(a, "--model")) {
      if (first + 1 >= argc) {
        cli_errorf("check: --model needs a joint file (see dynsim check --help)");
        return EXIT_USAGE;
      }
      model = argv[++first];
    } else if (!strcmp(a, "--strict")) {
      strict = 1;
    } else if (!strcmp(a, "--")) {
      first++;
      break;
    } else if (a[0] == '-' && a[1]) {
      cli_errorf("check: unknown option '%s' (see dynsim check --help)", a);
      return EXIT_USAGE;
    } else {
      break;
    }
  }
  if (first >= argc) {
    cli_errorf("check: expected at least one FILE (see dynsim check --help)");
    return EXIT_USAGE;
  }

  /* segment names of the --model joint file, for .ktx element widths */
  dyn_error err;
  dyn_jnt_file jnt;
  memset(&jnt, 0, sizeof jnt);
  const char **seg = NULL;
  if (model) {
    if (dyn_jnt_read(model, &jnt, &err) != DYN_OK) {
      cli_print_error(&err);
      return cli_exit_code(err.code) == EXIT_INTERNAL ? EXIT_INTERNAL : EXIT_INPUT;
    }
    seg = calloc((size_t)jnt.nsegment + 1, sizeof *seg);
    if (!seg) {
      dyn_jnt_free(&jnt);
      cli_errorf("out of memory");
      return EXIT_INTERNAL;
    }
    for (int i = 0; i < jnt.nsegment; i++) seg[i] = jnt.segments[i].name;
  }

  int rc = EXIT_OK;
  for (int i = first; i < argc; i++) {
    dyn_status st = check_one(argv[i], detect(argv[i]), seg, model ? jnt.nsegment : 0, &err);
    fflush(stdout);
    if (st != DYN_OK) {
      cli_print_error(&err);
      int code = cli_exit_code(st) == EXIT_INTERNAL ? EXIT_INTERNAL : EXIT_INPUT;
      if (code > rc) rc = code;
    }
  }
  if (strict && nwarn_total > 0) {
    cli_errorf("check: --strict: %d warning%s counted as error%s", nwarn_total,
               nwarn_total == 1 ? "" : "s", nwarn_total == 1 ? "" : "s");
    if (rc < EXIT_INPUT) rc = EXIT_INPUT;
  }
  free(seg);
  dyn_jnt_free(&jnt);
  return rc;
}
