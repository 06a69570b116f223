/* params.c -- reader of the Dynamics Pipeline parameters file params.txt
 * (docs/formats.md#params-file).
 *
 * Dialect accepted (F4):
 * - NOT preprocessed (docs/formats.md#preprocessing). Tokens are separated by white space (space,
 *   tab, CR, LF, VT, FF); CRLF and LF line ends both work. A token that starts with `#` skips the
 *   rest of its line; that is the only comment form. A NUL byte is an error (DYN_ERR_PARSE).
 * - Keywords are case-sensitive (the Pipeline compares with strcmp). `<key> <value>`:
 *   * filename keys (joint_file, muscle_file, kinetics_file, output_motion_file,
 *     output_kinetics_file, bone_path): the value is the rest of the line, trimmed, with a
 *     trailing `<white space>#...` comment removed (dynsim extension,
 *     docs/formats.md#params-grammar). `none` (any case) means no file. A relative name is resolved
 *     against the directory of the params file when the params path contains a '/', else kept as
 *     written. bone_path is ignored. An empty value is DYN_ERR_MISSING.
 *   * numbers (start_time, end_time, step_size, tolerance, num_output_spring_forces) are one
 *     token each, parsed locale-independently; a token that is not entirely a finite number is
 *     DYN_ERR_VALUE. step_size > 0, tolerance in (0, 1), end_time >= start_time, and at most
 *     DYN_IO_MAX_OUTPUT_ROWS output rows (DYN_ERR_LIMIT). A UTF-8 BOM is skipped.
 *   * booleans (verbose, output_*): yes/no, true/false, on/off, any case
 *     (docs/formats.md#booleans).
 *   * output_hinge_torques is a synonym of output_joint_torques (docs/formats.md#params-keys).
 *   * output_muscles is obsolete: DYN_ERR_UNSUPPORTED naming the split keys.
 *   * output_contact_forces, output_spring_forces, output_optimized_muscle_activations: read;
 *     `yes` counts a DYN_WARN_UNKNOWN_KEYWORD warning ("not supported"), the flag is ignored.
 *   * contact definitions (spring, spring_floor, force_matte, object, begin_group, end_group,
 *     contact_pair): DYN_ERR_UNSUPPORTED.
 *   * dynsim extensions: `integrator cvode|rk_merson|cpodes` (else DYN_ERR_VALUE),
 *     `tolerance <x>` (default 1e-6), `joint_file` (docs/formats.md#params-joint-file; checked by
 *     the run, not here), `equilibrium model|pipeline` (docs/muscle-laws.md; else DYN_ERR_VALUE).
 * - Any other token is a name (segment, gencoord or muscle; looked up by the engine):
 *   `<name> mass <kg>` -> kind 1 (one number), `<name> inertia <9 numbers>` -> kind 2, else
 *   `<name> <numbers...>` (all following tokens that are numbers, at least one, at most 9) ->
 *   kind -1 = "gencoord (0) or muscle (3), decided by the engine" (lookup order of
 *   docs/formats.md#params-keys). A name followed by no number is DYN_ERR_PARSE ("unknown string");
 *   a bare number where a keyword or name is expected is DYN_ERR_PARSE.
 * - A repeated key overrides the earlier value (as in the Pipeline).
 */
#include <ctype.h>
#include <errno.h>
#include <stddef.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "dynsim_io.h"
#include "io/io_internal.h"

#define MAX_INIT_VALUES 9

/* scanner state over the whole file held in memory */
typedef struct scan {
  const char *path;
  const char *buf;
  size_t len, pos;
  int line;
  int truncated; /* the last token was longer than the caller's buffer */
  int time_line; /* line of the last start_time / end_time key, for the order check */
  int step_line; /* line of the last step_size key (0: default) */
  dyn_error *err;
} scan;

static int is_ws(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

/* skip white space and `#` comments; stop at the next token (or EOF) */
static void skip_space(scan *s) {
  while (s->pos < s->len) {
    char c = s->buf[s->pos];
    if (c == '\n') {
      s->line++;
      s->pos++;
    } else if (is_ws(c)) {
      s->pos++;
    } else if (c == '#') {
      while (s->pos < s->len && s->buf[s->pos] != '\n') s->pos++;
    } else {
      break;
    }
  }
}

/* next token into tok (copy truncated to cap - 1 chars) and its line; 0 at EOF */
static int next_token(scan *s, char *tok, size_t cap, int *line) {
  skip_space(s);
  if (s->pos >= s->len) return 0;
  size_t b = s->pos;
  while (s->pos < s->len && !is_ws(s->buf[s->pos])) s->pos++;
  size_t n = s->pos - b;
  s->truncated = n >= cap;
  if (n >= cap) n = cap - 1;
  memcpy(tok, s->buf + b, n);
  tok[n] = '\0';
  *line = s->line;
  return 1;
}

/* tok is entirely one finite number */
static int parse_number(const char *tok, double *v) {
  double x;
  if (!dyn_parse_number(tok, &x) || !isfinite(x)) return 0;
  *v = x;
  return 1;
}

/* is the next token a number? (does not consume) */
static int peek_number(scan *s, double *v) {
  scan save = *s;
  char tok[128];
  int line;
  int ok = next_token(s, tok, sizeof tok, &line) && parse_number(tok, v);
  *s = save;
  return ok;
}

static int strcaseeq(const char *a, const char *b) {
  for (; *a && *b; a++, b++) {
    if (tolower((unsigned char)*a) != tolower((unsigned char)*b)) return 0;
  }
  return *a == *b;
}

/* booleans of docs/formats.md#booleans; -1 if not a boolean */
static int parse_bool(const char *t) {
  if (strcaseeq(t, "yes") || strcaseeq(t, "true") || strcaseeq(t, "on")) return 1;
  if (strcaseeq(t, "no") || strcaseeq(t, "false") || strcaseeq(t, "off")) return 0;
  return -1;
}

static dyn_status read_number(scan *s, const char *key, double *v) {
  char tok[128];
  int key_line = s->line, line = s->line;
  if (!next_token(s, tok, sizeof tok, &line)) {
    return dyn_error_set(s->err, DYN_ERR_MISSING, s->path, key_line,
                         "expected a number after \"%s\", found end of file", key);
  }
  if (!parse_number(tok, v)) {
    return dyn_error_set(s->err, DYN_ERR_VALUE, s->path, line,
                         "expected a number after \"%s\", found \"%s\"", key, tok);
  }
  return DYN_OK;
}

static dyn_status read_bool(scan *s, const char *key, int *v) {
  char tok[128];
  int key_line = s->line, line = s->line;
  if (!next_token(s, tok, sizeof tok, &line)) {
    return dyn_error_set(s->err, DYN_ERR_MISSING, s->path, key_line,
                         "expected yes or no after \"%s\", found end of file", key);
  }
  int b = parse_bool(tok);
  if (b < 0) {
    return dyn_error_set(s->err, DYN_ERR_VALUE, s->path, line,
                         "expected yes or no after \"%s\", found \"%s\"", key, tok);
  }
  *v = b;
  return DYN_OK;
}

/* rest of the current line after the key, trimmed, trailing " #..." removed; malloc'd */
static char *rest_of_line(scan *s) {
  size_t b = s->pos;
  while (s->pos < s->len && s->buf[s->pos] != '\n') s->pos++;
  size_t e = s->pos;
  while (b < e && is_ws(s->buf[b])) b++;
  /* a value that starts with '#' is a comment: no value */
  if (b < e && s->buf[b] == '#') e = b;
  for (size_t i = b; i + 1 < e; i++) {
    if (is_ws(s->buf[i]) && s->buf[i + 1] == '#') {
      e = i;
      break;
    }
  }
  while (e > b && is_ws(s->buf[e - 1])) e--;
  char *v = malloc(e - b + 1);
  if (!v) return NULL;
  memcpy(v, s->buf + b, e - b);
  v[e - b] = '\0';
  return v;
}

/* join dir and a relative name; absolute names and dir "" are kept as written */
static char *resolve(const char *dir, const char *name) {
  if (name[0] == '/' || !dir[0]) return dyn_strdup(name);
  size_t n = strlen(dir) + strlen(name) + 2;
  char *r = malloc(n);
  if (r) snprintf(r, n, "%s/%s", dir, name);
  return r;
}

static dyn_status read_filename(scan *s, const char *key, const char *dir, char **dst) {
  int line = s->line;
  char *v = rest_of_line(s);
  if (!v) return dyn_error_set(s->err, DYN_ERR_NOMEM, s->path, line, "out of memory");
  if (!v[0]) {
    free(v);
    return dyn_error_set(s->err, DYN_ERR_MISSING, s->path, line,
                         "expected a file name (or none) after \"%s\", found end of line", key);
  }
  free(*dst);
  *dst = NULL;
  if (!strcaseeq(v, "none")) {
    *dst = resolve(dir, v);
    if (!*dst) {
      free(v);
      return dyn_error_set(s->err, DYN_ERR_NOMEM, s->path, line, "out of memory");
    }
  }
  free(v);
  return DYN_OK;
}

/* the boolean output flags, by key */
typedef struct flag_key {
  const char *key;
  size_t offset;
} flag_key;

#define FLAG_(name) {#name, offsetof(dyn_params, name)}
static const flag_key flag_keys[] = {
    FLAG_(verbose),
    FLAG_(output_gencoord_values),
    FLAG_(output_muscle_activations),
    FLAG_(output_muscle_lengths),
    FLAG_(output_muscle_fiber_lengths),
    FLAG_(output_muscle_fiber_velocities),
    FLAG_(output_muscle_forces),
    FLAG_(output_muscle_moment_arms),
    FLAG_(output_muscle_joint_torques),
    FLAG_(output_total_muscle_joint_torques),
    FLAG_(output_joint_torques),
    {"output_hinge_torques", offsetof(dyn_params, output_joint_torques)}, /* docs/formats.md#params-keys */
    FLAG_(output_corrected_joint_torques),
    FLAG_(output_joint_reaction_forces),
    FLAG_(output_joint_reaction_torques),
    FLAG_(output_mass_center_positions),
    FLAG_(output_mass_center_velocities),
    FLAG_(output_system_energy),
};
#undef FLAG_

static const char *const unsupported_flags[] = {
    "output_contact_forces", "output_spring_forces", "output_optimized_muscle_activations"};
static const char *const contact_keys[] = {"spring", "spring_floor", "force_matte", "object",
                                           "begin_group", "end_group", "contact_pair"};

static void set_defaults(dyn_params *p) {
  p->start_time_s = 0.0;
  p->end_time_s = 1.0;
  p->step_size_s = 0.01;
  p->output_gencoord_values = 1;
  p->output_muscle_activations = 1;
  p->output_muscle_forces = 1;
  p->tolerance = 1e-6;
  p->equilibrium = -1;
}

/* `<name> ...` line: mass, inertia or a list of numbers */
static dyn_status read_init(scan *s, dyn_params *p, const char *name, int line) {
  dyn_params_init in;
  memset(&in, 0, sizeof in);
  in.kind = -1;
  in.line = line;
  scan save = *s;
  char tok[128];
  int tline;
  dyn_status st;
  if (next_token(s, tok, sizeof tok, &tline) && (!strcmp(tok, "mass") || !strcmp(tok, "inertia"))) {
    in.kind = !strcmp(tok, "mass") ? 1 : 2;
    in.nv = in.kind == 1 ? 1 : 9;
    for (int i = 0; i < in.nv; i++) {
      char key[400];
      snprintf(key, sizeof key, "%s %s", name, tok);
      if ((st = read_number(s, key, &in.v[i])) != DYN_OK) return st;
    }
  } else {
    *s = save;
    double v;
    while (peek_number(s, &v)) {
      if (in.nv == MAX_INIT_VALUES) {
        return dyn_error_set(s->err, DYN_ERR_LIMIT, s->path, s->line,
                             "\"%s\": expected at most %d numbers, found more", name,
                             MAX_INIT_VALUES);
      }
      next_token(s, tok, sizeof tok, &tline);
      in.v[in.nv++] = v;
    }
    if (in.nv == 0) {
      return dyn_error_set(s->err, DYN_ERR_PARSE, s->path, line,
                           "expected a keyword, or a segment, gencoord or muscle name followed "
                           "by numbers, found unknown string \"%s\"",
                           name);
    }
  }
  in.name = dyn_strdup(name);
  dyn_params_init *g = realloc(p->inits, (size_t)(p->ninit + 1) * sizeof *g);
  if (!in.name || !g) {
    free(in.name);
    if (g) p->inits = g;
    return dyn_error_set(s->err, DYN_ERR_NOMEM, s->path, line, "out of memory");
  }
  p->inits = g;
  p->inits[p->ninit++] = in;
  return DYN_OK;
}

static dyn_status read_key(scan *s, dyn_params *p, const char *tok, int line) {
  double v;
  dyn_status st;
  char **file_dst = NULL;
  int *line_dst = NULL; /* the input files remember their key's line for later messages */
  if (!strcmp(tok, "joint_file")) {
    file_dst = &p->joint_file;
    line_dst = &p->joint_file_line;
  } else if (!strcmp(tok, "muscle_file")) {
    file_dst = &p->muscle_file;
    line_dst = &p->muscle_file_line;
  } else if (!strcmp(tok, "kinetics_file")) {
    file_dst = &p->kinetics_file;
    line_dst = &p->kinetics_file_line;
  } else if (!strcmp(tok, "output_motion_file")) {
    file_dst = &p->output_motion_file;
  } else if (!strcmp(tok, "output_kinetics_file")) {
    file_dst = &p->output_kinetics_file;
  }
  if (file_dst) {
    if (line_dst) *line_dst = line; /* the last one wins, as the file's value does */
    return read_filename(s, tok, p->dir, file_dst);
  }
  if (!strcmp(tok, "bone_path")) {
    char *ignored = NULL;
    st = read_filename(s, tok, "", &ignored);
    free(ignored);
    return st;
  }
  for (size_t i = 0; i < sizeof flag_keys / sizeof flag_keys[0]; i++) {
    if (!strcmp(tok, flag_keys[i].key)) {
      return read_bool(s, tok, (int *)((char *)p + flag_keys[i].offset));
    }
  }
  if (!strcmp(tok, "start_time") || !strcmp(tok, "end_time") || !strcmp(tok, "step_size") ||
      !strcmp(tok, "tolerance")) {
    if ((st = read_number(s, tok, &v)) != DYN_OK) return st;
    if (!strcmp(tok, "start_time") || !strcmp(tok, "end_time")) s->time_line = line;
    if (!strcmp(tok, "start_time")) {
      p->start_time_s = v;
      p->has_start_time = 1;
    } else if (!strcmp(tok, "end_time")) {
      p->end_time_s = v;
      p->has_end_time = 1;
    } else if (v <= 0) {
      return dyn_error_set(s->err, DYN_ERR_VALUE, s->path, line,
                           "expected \"%s\" > 0, found %.10g", tok, v);
    } else if (!strcmp(tok, "step_size")) {
      p->step_size_s = v;
      p->has_step_size = 1;
      s->step_line = line;
    } else if (v >= 1) {
      return dyn_error_set(s->err, DYN_ERR_VALUE, s->path, line,
                           "expected \"tolerance\" in (0, 1) (a relative accuracy), found %.10g",
                           v);
    } else {
      p->tolerance = v;
    }
    return DYN_OK;
  }
  if (!strcmp(tok, "num_output_spring_forces")) return read_number(s, tok, &v);
  if (!strcmp(tok, "equilibrium")) {
    char name[128];
    int l;
    if (!next_token(s, name, sizeof name, &l)) {
      return dyn_error_set(s->err, DYN_ERR_MISSING, s->path, line,
                           "expected model or pipeline after \"equilibrium\", found end of file");
    }
    if (strcmp(name, "model") && strcmp(name, "pipeline")) {
      return dyn_error_set(s->err, DYN_ERR_VALUE, s->path, l,
                           "expected model or pipeline after \"equilibrium\", found \"%s\"",
                           name);
    }
    p->equilibrium = strcmp(name, "model") ? 1 : 0;
    return DYN_OK;
  }
  if (!strcmp(tok, "integrator")) {
    char name[128];
    int l;
    if (!next_token(s, name, sizeof name, &l)) {
      return dyn_error_set(s->err, DYN_ERR_MISSING, s->path, line,
                           "expected cvode, rk_merson or cpodes after \"integrator\", found end "
                           "of file");
    }
    if (strcmp(name, "cvode") && strcmp(name, "rk_merson") && strcmp(name, "cpodes")) {
      return dyn_error_set(s->err, DYN_ERR_VALUE, s->path, l,
                           "expected cvode, rk_merson or cpodes after \"integrator\", found "
                           "\"%s\"",
                           name);
    }
    free(p->integrator);
    p->integrator = dyn_strdup(name);
    if (!p->integrator) return dyn_error_set(s->err, DYN_ERR_NOMEM, s->path, l, "out of memory");
    return DYN_OK;
  }
  if (!strcmp(tok, "output_muscles")) {
    return dyn_error_set(s->err, DYN_ERR_UNSUPPORTED, s->path, line,
                         "obsolete keyword \"output_muscles\": use output_muscle_activations, "
                         "output_muscle_lengths, output_muscle_forces, ... instead");
  }
  for (size_t i = 0; i < sizeof unsupported_flags / sizeof unsupported_flags[0]; i++) {
    if (!strcmp(tok, unsupported_flags[i])) {
      int b = 0;
      if ((st = read_bool(s, tok, &b)) != DYN_OK) return st;
      if (b) { /* "not supported", flag ignored */
        p->warnings[DYN_WARN_UNKNOWN_KEYWORD]++;
        dyn_io_warn(&p->warning_list, &p->nwarning, s->path, line,
                    "\"%s yes\" is not supported by dynsim and is ignored", tok);
      }
      return DYN_OK;
    }
  }
  for (size_t i = 0; i < sizeof contact_keys / sizeof contact_keys[0]; i++) {
    if (!strcmp(tok, contact_keys[i])) {
      return dyn_error_set(s->err, DYN_ERR_UNSUPPORTED, s->path, line,
                           "\"%s\": contact definitions are not supported by dynsim", tok);
    }
  }
  if (parse_number(tok, &v) || tok[0] == '-' || tok[0] == '+' || tok[0] == '.' ||
      isdigit((unsigned char)tok[0])) {
    return dyn_error_set(s->err, DYN_ERR_PARSE, s->path, line,
                         "expected a keyword or a name, found \"%s\"", tok);
  }
  return read_init(s, p, tok, line);
}

static char *dir_of(const char *path) {
  const char *slash = strrchr(path, '/');
  if (!slash) return dyn_strdup("");
  size_t n = (size_t)(slash - path);
  if (n == 0) n = 1; /* "/params.txt" -> "/" */
  char *d = malloc(n + 1);
  if (d) {
    memcpy(d, path, n);
    d[n] = '\0';
  }
  return d;
}

dyn_status dyn_params_read(const char *path, dyn_params *out, dyn_error *err) {
  dyn_error_clear(err);
  if (!out) return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "out is NULL");
  memset(out, 0, sizeof *out);
  if (!path) return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "path is NULL");
  size_t len = 0;
  char *buf = NULL;
  dyn_status rst = dyn_io_read_file(path, &buf, &len, err); /* the readers' size cap */
  if (rst != DYN_OK) return rst;
  size_t bom = len >= 3 && !memcmp(buf, "\xEF\xBB\xBF", 3) ? 3 : 0; /* UTF-8 BOM: skipped */
  dyn_params p;
  memset(&p, 0, sizeof p);
  set_defaults(&p);
  p.path = dyn_strdup(path);
  p.dir = dir_of(path);
  dyn_status st = DYN_OK;
  if (!p.path || !p.dir) st = dyn_error_set(err, DYN_ERR_NOMEM, path, 0, "out of memory");

  /* a NUL byte means this is not a text file */
  const char *nul = st == DYN_OK ? memchr(buf, '\0', len) : NULL;
  if (nul) {
    int line = 1;
    for (const char *c = buf; c < nul; c++) line += *c == '\n';
    st = dyn_error_set(err, DYN_ERR_PARSE, path, line, "expected text, found a NUL byte");
  }

  scan s = {path, buf, len, bom, 1, 0, 0, 0, err};
  char tok[256];
  int line;
  while (st == DYN_OK && next_token(&s, tok, sizeof tok, &line)) {
    if (s.truncated) {
      st = dyn_error_set(err, DYN_ERR_LIMIT, path, line,
                         "expected a keyword or name of at most %d characters, found \"%.40s...\"",
                         (int)sizeof tok - 1, tok);
    } else {
      st = read_key(&s, &p, tok, line);
    }
  }
  if (st == DYN_OK && p.end_time_s < p.start_time_s) {
    st = dyn_error_set(err, DYN_ERR_VALUE, path, s.time_line,
                       "expected end_time >= start_time, found end_time %.10g < start_time "
                       "%.10g",
                       p.end_time_s, p.start_time_s);
  }
  /* output rows are bounded, so that a run's memory is bounded and its outputs read back */
  double rows = st == DYN_OK ? (p.end_time_s - p.start_time_s) / p.step_size_s + 2 : 0;
  if (st == DYN_OK && !(rows <= DYN_IO_MAX_OUTPUT_ROWS)) {
    st = dyn_error_set(err, DYN_ERR_LIMIT, path, s.step_line > s.time_line ? s.step_line
                                                                         : s.time_line,
                       "expected at most %d output rows ((end_time - start_time) / step_size), "
                       "found %.6g", DYN_IO_MAX_OUTPUT_ROWS, rows - 2);
  }
  free(buf);
  if (st != DYN_OK) {
    dyn_params_free(&p);
    return st;
  }
  *out = p;
  return DYN_OK;
}

void dyn_params_free(dyn_params *p) {
  if (!p) return;
  free(p->path);
  free(p->dir);
  free(p->joint_file);
  free(p->muscle_file);
  free(p->kinetics_file);
  free(p->output_motion_file);
  free(p->output_kinetics_file);
  free(p->integrator);
  for (int i = 0; i < p->ninit; i++) free(p->inits[i].name);
  free(p->inits);
  free(p->warning_list);
  memset(p, 0, sizeof *p);
}
