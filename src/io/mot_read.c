/* mot_read.c -- reader of SIMM / Pipeline / OpenSim motion files .mot
 * (docs/formats.md#motion-file).
 *
 * Dialect accepted (F4):
 * - The file is C-preprocessed (docs/formats.md#preprocessing, src/io/preproc.c): / * * / and //
 *   comments, #define, #if..., #include; a token starting with '#' skips the rest of its line.
 *   Tokens are white-space separated; CRLF and LF both work. Keywords are case-sensitive.
 * - Header until the token `endheader`, in either form (and any mix of them):
 *   form 1 (SIMM, docs/formats.md#mot-simm-header): `name <rest of line>`, `datacolumns n`,
 *     `datarows n`, `range r0 r1`, `otherdata n`, `keys <rest of line>`, `wrap`, `units <rest of
 *     line>`, `x_column k`, `enforce_loops <bool>`, `enforce_constraints <bool>`, `cursor r g b`,
 *     `event <rest of line>`, `event_color <rest of line>`, `calc_derivatives dt`,
 *     `accept_realtime_motion`, `sliding_time_scale` (rest of line ignored);
 *   form 2 (OpenSim, docs/formats.md#mot-opensim-header): the first line, when it does not start
 *     with a form-1 keyword or a `key=value`, is the name; `key=value` lines (no blanks around '=',
 *     or `key value` for the form-2 keys): version, nRows|nr|datarows, nColumns|nc|datacolumns,
 *     inDegrees=yes|no; the legacy line
 *     "Angles are in degrees." / "...radians."; any other line is ignored.
 *   Any other form-1 line is skipped (the struct has no warning counter; see the report).
 * - datacolumns (or nColumns) is required, >= 1 and <= MAX_COLUMNS; datarows (or nRows) >= 0;
 *   when absent, rows are read to the end of the data.
 * - After endheader: exactly datacolumns names (white-space separated, may span lines; the
 *   first value may follow the last name on the same line). A name may repeat (the Pipeline's
 *   two ground_force_* sets); a number where a name is expected is DYN_ERR_DATA.
 * - Then rows of datacolumns numbers, read as a token stream (a row may span lines). Each of
 *   these loads with a file:line warning in warning_list: fewer complete rows than datarows
 *   (the rows present are used, as the Pipeline did with its warning); a row cut by the end of
 *   file (the complete rows before it are used); values after datarows rows (SIMM read
 *   datarows rows and ignored the rest). A value that is not a finite number (text, nan, inf)
 *   is DYN_ERR_DATA naming its file:line, row and column.
 * - A column named `time` must be strictly increasing (DYN_ERR_DATA at the offending row).
 * - Values are stored as written (file units); in_degrees = 0 only for inDegrees=no or the
 *   legacy "radians" line (docs/formats.md#mot-opensim-header).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "io_internal.h"

#define MAX_COLUMNS 10000

static const char *const form1_keys[] = {
    "name",      "datacolumns", "datarows",         "range",   "otherdata",
    "keys",      "wrap",        "units",            "x_column", "enforce_loops",
    "enforce_constraints",      "cursor",           "event",   "event_color",
    "calc_derivatives",         "accept_realtime_motion",      "sliding_time_scale",
    "endheader"};

static int is_form1_key(const char *t) {
  for (size_t i = 0; i < sizeof form1_keys / sizeof form1_keys[0]; i++) {
    if (!strcmp(t, form1_keys[i])) return 1;
  }
  return 0;
}

static int is_form2_key(const char *t) {
  return !strcmp(t, "nRows") || !strcmp(t, "nr") || !strcmp(t, "nColumns") || !strcmp(t, "nc") ||
         !strcmp(t, "inDegrees") || !strcmp(t, "version");
}

static int whole_number(const char *t, double *v) { return dyn_parse_number(t, v); }

/* header state collected before the data */
typedef struct header {
  int ncol, nrow; /* -1 when not given */
  int ncol_line, nrow_line;
} header;

/* `key=value` of form 2; returns DYN_OK also for keys it ignores */
static dyn_status read_keyvalue(dyn_lexer *lx, const char *tok, dyn_motion *m, header *h,
                                dyn_error *err) {
  const char *eq = strchr(tok, '=');
  size_t klen = (size_t)(eq - tok);
  const char *val = eq + 1;
  char key[32];
  if (klen >= sizeof key) return DYN_OK; /* not a key we know */
  memcpy(key, tok, klen);
  key[klen] = '\0';
  m->opensim_header = 1;
  int is_rows = !strcmp(key, "nRows") || !strcmp(key, "nr") || !strcmp(key, "datarows");
  int is_cols = !strcmp(key, "nColumns") || !strcmp(key, "nc") || !strcmp(key, "datacolumns");
  if (is_rows || is_cols) {
    double v;
    if (!whole_number(val, &v) || v != floor(v) || v < (is_cols ? 1 : 0) || v > 2e9) {
      return dyn_lex_error(lx, err, DYN_ERR_VALUE, "expected %s=<integer >= %d>, found \"%s\"",
                           key, is_cols ? 1 : 0, tok);
    }
    if (is_rows) {
      h->nrow = (int)v;
      h->nrow_line = dyn_lex_line(lx);
    } else {
      h->ncol = (int)v;
      h->ncol_line = dyn_lex_line(lx);
    }
  } else if (!strcmp(key, "inDegrees")) {
    int b;
    if (!dyn_parse_bool(val, &b)) {
      return dyn_lex_error(lx, err, DYN_ERR_VALUE, "expected inDegrees=yes|no, found \"%s\"",
                           tok);
    }
    m->in_degrees = b;
  }
  dyn_lex_skip_line(lx);
  return DYN_OK;
}

static dyn_status read_count(dyn_lexer *lx, const char *key, int min, int *v, dyn_error *err) {
  dyn_status st = dyn_lex_read_int(lx, key, v, err);
  if (st != DYN_OK) return st;
  if (*v < min) {
    return dyn_lex_error(lx, err, DYN_ERR_VALUE, "expected \"%s\" >= %d, found %d", key, min, *v);
  }
  return DYN_OK;
}

/* header up to and including endheader */
static dyn_status read_header(dyn_lexer *lx, dyn_motion *m, header *h, dyn_error *err) {
  dyn_status st = DYN_OK;
  int first = 1;
  const char *tok;
  while ((tok = dyn_lex_next(lx)) != NULL) {
    if (!strcmp(tok, "endheader")) return DYN_OK;
    if (!is_form1_key(tok) && strchr(tok, '=') && tok[0] != '=') {
      st = read_keyvalue(lx, tok, m, h, err);
    } else if (is_form2_key(tok) && dyn_lex_more_on_line(lx)) {
      /* form 2 key separated from its value by blanks: "nRows 101" */
      char kv[64];
      snprintf(kv, sizeof kv, "%s=", tok);
      const char *val = dyn_lex_next(lx);
      size_t n = strlen(kv) + strlen(val) + 1;
      char *joined = malloc(n);
      if (!joined) return dyn_lex_error(lx, err, DYN_ERR_NOMEM, "out of memory");
      snprintf(joined, n, "%s%s", kv, val);
      st = read_keyvalue(lx, joined, m, h, err);
      free(joined);
    } else if (first && !is_form1_key(tok)) {
      /* form 2: the first line is the name */
      char *rest = NULL;
      char *t0 = dyn_strdup(tok);
      if (!t0) return dyn_lex_error(lx, err, DYN_ERR_NOMEM, "out of memory");
      st = dyn_lex_rest_of_line(lx, &rest, err);
      if (st == DYN_OK) {
        size_t n = strlen(t0) + strlen(rest) + 2;
        m->name = malloc(n);
        if (!m->name) st = dyn_lex_error(lx, err, DYN_ERR_NOMEM, "out of memory");
        else snprintf(m->name, n, rest[0] ? "%s %s" : "%s", t0, rest);
      }
      free(t0);
      free(rest);
      m->opensim_header = 1;
    } else if (!strcmp(tok, "name")) {
      free(m->name);
      m->name = NULL;
      st = dyn_lex_rest_of_line(lx, &m->name, err);
    } else if (!strcmp(tok, "datacolumns")) {
      st = read_count(lx, "datacolumns", 1, &h->ncol, err);
      h->ncol_line = dyn_lex_line(lx);
    } else if (!strcmp(tok, "datarows")) {
      st = read_count(lx, "datarows", 0, &h->nrow, err);
      h->nrow_line = dyn_lex_line(lx);
    } else if (!strcmp(tok, "otherdata")) {
      st = read_count(lx, "otherdata", 0, &m->otherdata, err);
    } else if (!strcmp(tok, "range")) {
      st = dyn_lex_read_double(lx, "range", &m->range[0], err);
      if (st == DYN_OK) st = dyn_lex_read_double(lx, "range", &m->range[1], err);
      m->has_range = st == DYN_OK;
    } else if (!strcmp(tok, "calc_derivatives")) {
      st = dyn_lex_read_double(lx, "calc_derivatives", &m->calc_derivatives, err);
    } else if (!strcmp(tok, "x_column")) {
      int k;
      st = read_count(lx, "x_column", 1, &k, err);
    } else if (!strcmp(tok, "wrap")) {
      /* no argument */
    } else if (!strcmp(tok, "Angles")) {
      /* legacy OpenSim line "Angles are in degrees." / "... radians." */
      char *rest = NULL;
      st = dyn_lex_rest_of_line(lx, &rest, err);
      if (st == DYN_OK && strstr(rest, "radians")) m->in_degrees = 0;
      free(rest);
    } else {
      /* keys, units, event, event_color, cursor, enforce_*, other: rest of line ignored */
      dyn_lex_skip_line(lx);
    }
    if (st != DYN_OK) return st;
    first = 0;
  }
  return dyn_error_set(err, DYN_ERR_MISSING, dyn_lex_file(lx), dyn_lex_line(lx),
                       "expected \"endheader\", found end of file");
}

/* datacolumns names after endheader */
static dyn_status read_names(dyn_lexer *lx, dyn_motion *m, int ncol, dyn_error *err) {
  m->colnames = calloc((size_t)ncol, sizeof *m->colnames);
  if (!m->colnames) return dyn_lex_error(lx, err, DYN_ERR_NOMEM, "out of memory");
  m->ncol = ncol;
  for (int c = 0; c < ncol; c++) {
    const char *tok = dyn_lex_next(lx);
    if (!tok) {
      return dyn_error_set(err, DYN_ERR_DATA, dyn_lex_file(lx), dyn_lex_line(lx),
                           "expected %d column names (datacolumns), found end of file after %d",
                           ncol, c);
    }
    double v;
    if (whole_number(tok, &v)) {
      return dyn_lex_error(lx, err, DYN_ERR_DATA,
                           "expected %d column names (datacolumns), found the number \"%s\" "
                           "after %d names",
                           ncol, tok, c);
    }
    /* a repeated name is legal (the Pipeline writes one ground_force_* set per force plate,
       docs/formats.md#mot-data-and-range); consumers that look a column up by name report
       the ambiguity (dyn_motion_find_column, name#k) */
    if (c == 0) m->line_of_names = dyn_lex_line(lx);
    m->colnames[c] = dyn_strdup(tok);
    if (!m->colnames[c]) return dyn_lex_error(lx, err, DYN_ERR_NOMEM, "out of memory");
  }
  return DYN_OK;
}

/* rows of ncol numbers until nrow rows (nrow < 0: until the end) */
static dyn_status read_rows(dyn_lexer *lx, dyn_motion *m, int nrow, int nrow_line,
                           dyn_error *err) {
  int ncol = m->ncol, cap = 0, tcol = dyn_motion_find_column(m, "time");
  double prev_t = 0;
  const char *tok;
  while (nrow < 0 || m->nrow < nrow) {
    if (dyn_lex_peek(lx, NULL) == NULL) break; /* fewer rows than datarows: warned below */
    long need = (long)(m->nrow + 1) * ncol;
    if (need > 0x7fffffffL || dyn_grow((void **)&m->data, &cap, (int)need, sizeof(double)) != 0) {
      return dyn_lex_error(lx, err, DYN_ERR_LIMIT, "too many values (%d rows of %d)",
                           m->nrow + 1, ncol);
    }
    int row_line = 0;
    for (int c = 0; c < ncol; c++) {
      int pline = 0;
      if (dyn_lex_peek(lx, &pline) == NULL) {
        /* a row cut by the end of the file: the complete rows are used, with a warning */
        dyn_io_warn(&m->warning_list, &m->nwarning, dyn_lex_file(lx), row_line,
                    "row %d has %d of %d values (end of file); the %d complete rows are used",
                    m->nrow + 1, c, ncol, m->nrow);
        return DYN_OK;
      }
      tok = dyn_lex_next(lx);
      if (c == 0) row_line = dyn_lex_line(lx);
      double v;
      if (!whole_number(tok, &v) || !isfinite(v)) {
        return dyn_lex_error(lx, err, DYN_ERR_DATA,
                             "row %d, column \"%s\": expected a finite number, found \"%s\"",
                             m->nrow + 1, m->colnames[c], tok);
      }
      if (fabs(v) > DYN_IO_MAX_MAGNITUDE) { /* 1e300 would overflow the filters and splines */
        return dyn_lex_error(lx, err, DYN_ERR_DATA,
                             "row %d, column \"%s\": expected a magnitude of at most %g, found %s",
                             m->nrow + 1, m->colnames[c], DYN_IO_MAX_MAGNITUDE, tok);
      }
      m->data[(long)m->nrow * ncol + c] = v;
    }
    if (m->nrow == 0) m->line_of_first_row = row_line;
    if (tcol >= 0) {
      double t = m->data[(long)m->nrow * ncol + tcol];
      if (m->nrow > 0 && !(t > prev_t)) {
        return dyn_error_set(err, DYN_ERR_DATA, dyn_lex_file(lx), row_line,
                             "row %d: expected time > %.15g (strictly increasing), found %.15g",
                             m->nrow + 1, prev_t, t);
      }
      prev_t = t;
    }
    m->nrow++;
  }
  if (nrow >= 0 && m->nrow < nrow) {
    dyn_io_warn(&m->warning_list, &m->nwarning, dyn_lex_file(lx), nrow_line,
                "datarows %d, but the file has %d rows; the %d rows are used", nrow, m->nrow,
                m->nrow);
  }
  int xline = 0;
  if (nrow >= 0 && dyn_lex_peek(lx, &xline) != NULL) {
    /* more data than datarows: SIMM read datarows rows and ignored the rest */
    long extra = 0;
    while (dyn_lex_next(lx) != NULL) extra++;
    dyn_io_warn(&m->warning_list, &m->nwarning, dyn_lex_file(lx), xline,
                "datarows %d, but %ld more values follow (%ld rows of %d); the first %d rows are "
                "used, as SIMM did", nrow, extra, extra / ncol, ncol, nrow);
  }
  return DYN_OK;
}

dyn_status dyn_motion_read(const char *path, dyn_motion *out, dyn_error *err) {
  dyn_error_clear(err);
  if (!out) return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "out is NULL");
  memset(out, 0, sizeof *out);
  if (!path) return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "path is NULL");
  dyn_lexer lx;
  dyn_status st = dyn_lex_open(&lx, path, DYN_LEX_PREPROCESS | DYN_LEX_DATA, err);
  if (st != DYN_OK) return st;
  dyn_motion m;
  memset(&m, 0, sizeof m);
  m.in_degrees = 1;
  m.otherdata = -1;
  header h = {-1, -1, 0, 0};
  int dummy_counts[DYN_WARN_COUNT] = {0};
  st = read_header(&lx, &m, &h, err);
  if (st == DYN_OK && h.ncol < 0) {
    st = dyn_lex_error(&lx, err, DYN_ERR_MISSING,
                       "expected \"datacolumns <n>\" (or nColumns=) before \"endheader\"");
  }
  if (st == DYN_OK && h.ncol > MAX_COLUMNS) {
    st = dyn_error_set(err, DYN_ERR_LIMIT, path, h.ncol_line,
                       "expected at most %d columns, found datacolumns %d", MAX_COLUMNS, h.ncol);
  }
  if (st == DYN_OK) st = read_names(&lx, &m, h.ncol, err);
  if (st == DYN_OK) st = read_rows(&lx, &m, h.nrow, h.nrow_line, err);
  if (st == DYN_OK) dyn_pp_take_warnings(&lx.pp, dummy_counts, &m.warning_list, &m.nwarning);
  dyn_lex_close(&lx);
  if (st != DYN_OK) {
    dyn_motion_free(&m);
    return st;
  }
  *out = m;
  return DYN_OK;
}
