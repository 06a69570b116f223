/* lexer.c -- tokens over preprocessed SIMM text (docs/formats.md#lexical-rules), see io_internal.h.
 *
 * Dialect: tokens are maximal runs of non-blank characters (blank = space, tab, CR, LF, VT, FF);
 * a token starting with '#' skips the rest of its line; numbers are C doubles parsed in the C
 * locale (dyn_strtod) and must fill the whole token; `(x, y)` pairs may contain blanks anywhere
 * and be split over tokens and lines, exponents and '+' are accepted inside (superset of
 * SIMM, docs/formats.md#numbers); names are compared with the docs/formats.md#names '_' mapping.
 */
#define __STDC_WANT_IEC_60559_BFP_EXT__ 1 /* strfromd */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "io/io_internal.h"

static int is_blank(int c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

static int copy_to(char **buf, size_t *cap, const char *s, size_t n) {
  if (n + 1 > *cap) {
    size_t nc = *cap ? *cap : 64;
    while (nc < n + 1) nc *= 2;
    char *p = realloc(*buf, nc);
    if (!p) return -1;
    *buf = p;
    *cap = nc;
  }
  memcpy(*buf, s, n);
  (*buf)[n] = '\0';
  return 0;
}

static void set_origin(dyn_lexer *lx, int oline) {
  lx->tok_oline = oline;
  if (oline >= 0 && oline < lx->pp.nline) {
    lx->tok_file = lx->pp.files[lx->pp.line_file[oline]];
    lx->tok_line = lx->pp.line_no[oline];
  } else if (lx->pp.nline > 0) {
    lx->tok_file = lx->pp.files[lx->pp.line_file[lx->pp.nline - 1]];
    lx->tok_line = lx->pp.line_no[lx->pp.nline - 1];
  } else {
    lx->tok_file = lx->pp.nfile ? lx->pp.files[0] : "";
    lx->tok_line = 0;
  }
}

static dyn_status lex_init(dyn_lexer *lx, int flags, dyn_error *err) {
  lx->flags = flags;
  lx->pos = 0;
  lx->oline = 0;
  lx->tok_oline = -1;
  lx->tok_file = lx->pp.nfile ? lx->pp.files[0] : "";
  lx->tok_line = 0;
  if (copy_to(&lx->tok, &lx->tokcap, "", 0)) {
    dyn_error_set(err, DYN_ERR_NOMEM, lx->tok_file, 0, "out of memory");
    dyn_lex_close(lx);
    return DYN_ERR_NOMEM;
  }
  return DYN_OK;
}

dyn_status dyn_lex_open_string(dyn_lexer *lx, const char *name, const char *text, size_t len,
                               int flags, dyn_error *err) {
  memset(lx, 0, sizeof *lx);
  dyn_status rc = (flags & DYN_LEX_PREPROCESS)
                      ? dyn_pp_run_string(name, text, len, flags, &lx->pp, err)
                      : dyn_pp_raw_string(name, text, len, &lx->pp, err);
  if (rc != DYN_OK) {
    memset(lx, 0, sizeof *lx);
    return rc;
  }
  return lex_init(lx, flags, err);
}

dyn_status dyn_lex_open(dyn_lexer *lx, const char *path, int flags, dyn_error *err) {
  memset(lx, 0, sizeof *lx);
  char *data;
  size_t len;
  dyn_status rc = dyn_io_read_file_max(
      path, flags & DYN_LEX_DATA ? DYN_IO_MAX_DATA_BYTES : DYN_IO_MAX_FILE_BYTES, &data, &len, err);
  if (rc != DYN_OK) return rc;
  rc = dyn_lex_open_string(lx, path, data, len, flags & ~DYN_LEX_DATA, err);
  free(data);
  return rc;
}

void dyn_lex_close(dyn_lexer *lx) {
  if (!lx) return;
  dyn_pp_free(&lx->pp);
  free(lx->tok);
  free(lx->peek);
  memset(lx, 0, sizeof *lx);
}

/* find the next token from (*pos, *oline) without changing lx; returns 0 at end */
static int scan(const dyn_lexer *lx, size_t *pos, int *oline, size_t *start, size_t *end) {
  const char *s = lx->pp.text;
  size_t n = lx->pp.len, p = *pos;
  int l = *oline;
  if (!s) return 0;
  for (;;) {
    while (p < n && is_blank(s[p])) {
      if (s[p] == '\n') l++;
      p++;
    }
    if (p >= n) {
      *pos = p;
      *oline = l;
      return 0;
    }
    size_t a = p;
    while (p < n && !is_blank(s[p])) p++;
    if (s[a] == '#' && !(lx->flags & DYN_LEX_NO_HASH_COMMENTS)) {
      while (p < n && s[p] != '\n') p++;
      continue;
    }
    *start = a;
    *end = p;
    *pos = p;
    *oline = l;
    return 1;
  }
}

const char *dyn_lex_next(dyn_lexer *lx) {
  size_t a, b;
  if (!lx->pp.text || !scan(lx, &lx->pos, &lx->oline, &a, &b)) return NULL;
  if (copy_to(&lx->tok, &lx->tokcap, lx->pp.text + a, b - a)) return NULL; /* see note */
  set_origin(lx, lx->oline);
  return lx->tok;
}

const char *dyn_lex_peek(dyn_lexer *lx, int *line) {
  size_t pos = lx->pos, a, b;
  int ol = lx->oline;
  if (!lx->pp.text || !scan(lx, &pos, &ol, &a, &b)) return NULL;
  if (copy_to(&lx->peek, &lx->peekcap, lx->pp.text + a, b - a)) return NULL;
  if (line) *line = (ol >= 0 && ol < lx->pp.nline) ? lx->pp.line_no[ol] : 0;
  return lx->peek;
}

dyn_status dyn_lex_rest_of_line(dyn_lexer *lx, char **out, dyn_error *err) {
  *out = NULL;
  const char *s = lx->pp.text ? lx->pp.text : "";
  size_t n = lx->pp.len, p = lx->pos;
  while (p < n && s[p] != '\n' && is_blank(s[p])) p++;
  size_t a = p;
  while (p < n && s[p] != '\n') p++;
  size_t b = p;
  while (b > a && is_blank(s[b - 1])) b--;
  lx->pos = p;
  char *r = malloc(b - a + 1);
  if (!r) return dyn_lex_error(lx, err, DYN_ERR_NOMEM, "out of memory");
  memcpy(r, s + a, b - a);
  r[b - a] = '\0';
  *out = r;
  return DYN_OK;
}

void dyn_lex_skip_line(dyn_lexer *lx) {
  const char *s = lx->pp.text;
  if (!s) return;
  while (lx->pos < lx->pp.len && s[lx->pos] != '\n') lx->pos++;
}

int dyn_lex_more_on_line(dyn_lexer *lx) {
  const char *s = lx->pp.text;
  if (!s) return 0;
  size_t p = lx->pos;
  while (p < lx->pp.len && s[p] != '\n' && is_blank(s[p])) p++;
  if (p >= lx->pp.len || s[p] == '\n') return 0;
  if (s[p] == '#' && !(lx->flags & DYN_LEX_NO_HASH_COMMENTS)) return 0;
  return 1;
}

const char *dyn_lex_file(const dyn_lexer *lx) { return lx->tok_file ? lx->tok_file : ""; }
int dyn_lex_line(const dyn_lexer *lx) { return lx->tok_line; }

dyn_status dyn_lex_error(const dyn_lexer *lx, dyn_error *err, dyn_status code, const char *fmt,
                         ...) {
  va_list ap;
  va_start(ap, fmt);
  dyn_error_vset(err, code, dyn_lex_file(lx), lx->tok_line, fmt, ap);
  va_end(ap);
  return code;
}

/* ---- numbers ------------------------------------------------------------------------- */

/* parse a whole string as a finite double: digits, '.', sign, exponent only */
static int parse_number(const char *s, double *v) {
  if (!*s) return 0;
  for (const char *p = s; *p; p++) {
    if (!strchr("0123456789.+-eE", *p)) return 0;
  }
  double d;
  if (!dyn_parse_number(s, &d) || !isfinite(d)) return 0;
  *v = d;
  return 1;
}

/* a token for messages: at most 60 characters */
#define SHOW(t) (int)(strlen(t) > 60 ? 60 : strlen(t)), (t)

dyn_status dyn_lex_read_double(dyn_lexer *lx, const char *after, double *v, dyn_error *err) {
  const char *t = dyn_lex_next(lx);
  if (!t) {
    return dyn_lex_error(lx, err, DYN_ERR_PARSE, "expected a number after '%s', found end of file",
                         after);
  }
  if (!parse_number(t, v)) {
    return dyn_lex_error(lx, err, DYN_ERR_VALUE, "expected a number after '%s', found '%.*s'",
                         after, SHOW(t));
  }
  return DYN_OK;
}

dyn_status dyn_lex_read_int(dyn_lexer *lx, const char *after, int *v, dyn_error *err) {
  const char *t = dyn_lex_next(lx);
  if (!t) {
    return dyn_lex_error(lx, err, DYN_ERR_PARSE,
                         "expected an integer after '%s', found end of file", after);
  }
  char *end;
  errno = 0;
  long l = strtol(t, &end, 10);
  if (end == t || *end != '\0' || errno || l < INT_MIN || l > INT_MAX) {
    return dyn_lex_error(lx, err, DYN_ERR_VALUE, "expected an integer after '%s', found '%.*s'",
                         after, SHOW(t));
  }
  *v = (int)l;
  return DYN_OK;
}

dyn_status dyn_lex_read_name(dyn_lexer *lx, const char *what, const char *after,
                             const char **tok, dyn_error *err) {
  *tok = dyn_lex_next(lx);
  if (!*tok) {
    return dyn_lex_error(lx, err, DYN_ERR_PARSE, "expected %s after '%s', found end of file",
                         what, after);
  }
  return DYN_OK;
}

int dyn_parse_bool(const char *t, int *v) {
  static const char *const yes[] = {"yes", "true", "on"};
  static const char *const no[] = {"no", "false", "off"};
  for (int i = 0; i < 3; i++) {
    size_t k = strlen(yes[i]);
    if (strlen(t) == k) {
      size_t j = 0;
      while (j < k && tolower((unsigned char)t[j]) == yes[i][j]) j++;
      if (j == k) {
        *v = 1;
        return 1;
      }
    }
    k = strlen(no[i]);
    if (strlen(t) == k) {
      size_t j = 0;
      while (j < k && tolower((unsigned char)t[j]) == no[i][j]) j++;
      if (j == k) {
        *v = 0;
        return 1;
      }
    }
  }
  return 0;
}

dyn_status dyn_lex_read_bool(dyn_lexer *lx, const char *after, int *v, dyn_error *err) {
  const char *t = dyn_lex_next(lx);
  if (!t) {
    return dyn_lex_error(lx, err, DYN_ERR_PARSE, "expected yes/no after '%s', found end of file",
                         after);
  }
  if (!dyn_parse_bool(t, v)) {
    return dyn_lex_error(lx, err, DYN_ERR_VALUE, "expected yes/no after '%s', found '%.*s'",
                         after, SHOW(t));
  }
  return DYN_OK;
}

/* skip blanks and '#' comments from pos */
static void skip_blank_comments(dyn_lexer *lx) {
  const char *s = lx->pp.text;
  size_t n = lx->pp.len;
  if (!s) return;
  for (;;) {
    while (lx->pos < n && is_blank(s[lx->pos])) {
      if (s[lx->pos] == '\n') lx->oline++;
      lx->pos++;
    }
    if (lx->pos < n && s[lx->pos] == '#' && !(lx->flags & DYN_LEX_NO_HASH_COMMENTS)) {
      while (lx->pos < n && s[lx->pos] != '\n') lx->pos++;
      continue;
    }
    return;
  }
}

int dyn_lex_at_pair(dyn_lexer *lx) {
  skip_blank_comments(lx);
  return lx->pp.text && lx->pos < lx->pp.len && lx->pp.text[lx->pos] == '(';
}

dyn_status dyn_lex_read_pair(dyn_lexer *lx, const char *after, double *x, double *y,
                             dyn_error *err) {
  skip_blank_comments(lx);
  const char *s = lx->pp.text;
  size_t n = lx->pp.len;
  if (!s || lx->pos >= n) {
    return dyn_lex_error(lx, err, DYN_ERR_PARSE, "expected '(x, y)' after '%s', found end of file",
                         after);
  }
  if (s[lx->pos] != '(') {
    const char *t = dyn_lex_next(lx);
    return dyn_lex_error(lx, err, DYN_ERR_PARSE, "expected '(x, y)' after '%s', found '%.*s'",
                         after, SHOW(t ? t : ""));
  }
  int start_line = lx->oline;
  size_t a = lx->pos;
  size_t p = a + 1;
  int l = lx->oline;
  char compact[DYN_IO_MAX_PAIR_CHARS + 1];
  size_t k = 0;
  int too_long = 0;
  while (p < n && s[p] != ')') {
    if (s[p] == '\n') l++;
    if (!is_blank(s[p])) {
      if (k < DYN_IO_MAX_PAIR_CHARS) {
        compact[k++] = s[p];
      } else {
        too_long = 1;
      }
    }
    if (s[p] == '(' || (p - a) > 4 * DYN_IO_MAX_PAIR_CHARS) break;
    p++;
  }
  compact[k] = '\0';
  /* the pair text (up to ')') becomes the current token */
  size_t tend = (p < n && s[p] == ')') ? p + 1 : p;
  if (copy_to(&lx->tok, &lx->tokcap, s + a, tend - a > 200 ? 200 : tend - a)) {
    return dyn_lex_error(lx, err, DYN_ERR_NOMEM, "out of memory");
  }
  set_origin(lx, start_line);
  if (p >= n || s[p] != ')') {
    return dyn_lex_error(lx, err, DYN_ERR_PARSE,
                         "expected ')' to close the pair '%.*s' after '%s', found %s", SHOW(lx->tok),
                         after, p >= n ? "end of file" : "'('");
  }
  lx->pos = p + 1;
  lx->oline = l;
  char *comma = strchr(compact, ',');
  if (too_long || !comma) {
    return dyn_lex_error(lx, err, DYN_ERR_PARSE, "expected '(x, y)' after '%s', found '%.*s'",
                         after, SHOW(lx->tok));
  }
  *comma = '\0';
  if (!parse_number(compact, x) || !parse_number(comma + 1, y)) {
    return dyn_lex_error(lx, err, DYN_ERR_VALUE,
                         "expected two numbers in '(x, y)' after '%s', found '%.*s'", after,
                         SHOW(lx->tok));
  }
  return DYN_OK;
}

int dyn_parse_function_name(const char *t, int *id) {
  if (t[0] != 'f' || !isdigit((unsigned char)t[1])) return 0;
  long v = 0;
  const char *p = t + 1;
  while (isdigit((unsigned char)*p)) {
    v = v * 10 + (*p - '0');
    if (v > INT_MAX) return 0;
    p++;
  }
  if (*p) return 0;
  *id = (int)v;
  return 1;
}

dyn_status dyn_lex_read_funcref(dyn_lexer *lx, const char *first, const char *after, int *id,
                                char **gc, dyn_error *err) {
  *gc = NULL;
  char buf[512];
  size_t k = 0;
  const char *t = first ? first : dyn_lex_next(lx);
  if (!t) {
    return dyn_lex_error(lx, err, DYN_ERR_PARSE,
                         "expected 'f<N>(<gencoord>)' after '%s', found end of file", after);
  }
  /* gather tokens up to the ')' (spaces allowed inside the parentheses) */
  int ntok = 0;
  for (;;) {
    size_t tl = strlen(t);
    if (k + tl >= sizeof buf - 1) break;
    memcpy(buf + k, t, tl);
    k += tl;
    buf[k] = '\0';
    if (strchr(buf, ')') || ++ntok > 16) break;
    int line;
    const char *nx = dyn_lex_peek(lx, &line);
    if (!nx || (!strchr(buf, '(') && nx[0] != '(')) break;
    t = dyn_lex_next(lx);
  }
  buf[k] = '\0';
  char *open = strchr(buf, '('), *close = strchr(buf, ')');
  int ok = open && close && close > open + 1 && close[1] == '\0' && !strchr(open + 1, '(');
  if (ok) {
    *open = '\0';
    ok = dyn_parse_function_name(buf, id);
  }
  if (!ok) {
    if (open && !*open) *open = '(';
    return dyn_lex_error(lx, err, DYN_ERR_PARSE,
                         "expected 'f<N>(<gencoord>)' after '%s', found '%.*s'", after,
                         SHOW(buf));
  }
  *close = '\0';
  *gc = dyn_strdup(open + 1);
  if (!*gc) return dyn_lex_error(lx, err, DYN_ERR_NOMEM, "out of memory");
  return DYN_OK;
}

/* ---- function blocks ------------------------------------------------------------------ */
int dyn_function_begin_kind(const char *t, dyn_function_kind *kind, const char **end_kw) {
  static const struct {
    const char *begin, *end;
    dyn_function_kind kind;
  } tab[] = {
      {"beginfunction", "endfunction", DYN_FUNC_NATURAL_CUBIC},
      {"beginnaturalcubicspline", "endnaturalcubicspline", DYN_FUNC_NATURAL_CUBIC},
      {"beginlinearfunction", "endlinearfunction", DYN_FUNC_LINEAR},
      {"beginstepfunction", "endstepfunction", DYN_FUNC_STEP},
      {"begingcvspline", "endgcvspline", DYN_FUNC_GCV},
  };
  for (size_t i = 0; i < sizeof tab / sizeof tab[0]; i++) {
    if (!strcmp(t, tab[i].begin)) {
      *kind = tab[i].kind;
      *end_kw = tab[i].end;
      return 1;
    }
  }
  return 0;
}

dyn_status dyn_lex_read_function_body(dyn_lexer *lx, const char *end_kw, const char *what,
                                      int begin_line, dyn_function *f, dyn_error *err) {
  int cap = 0, capy = 0;
  dyn_status rc = DYN_OK;
  f->n = 0;
  f->line = begin_line;
  for (;;) {
    if (dyn_lex_at_pair(lx)) {
      double x, y;
      rc = dyn_lex_read_pair(lx, what, &x, &y, err);
      if (rc != DYN_OK) break;
      /* a spline through 1e300 overflows to nan at its first evaluation: refuse here */
      if (fabs(x) > DYN_IO_MAX_MAGNITUDE || fabs(y) > DYN_IO_MAX_MAGNITUDE) {
        rc = dyn_lex_error(lx, err, DYN_ERR_VALUE,
                           "%s: expected x and y of magnitude at most %g, found (%.10g, %.10g)",
                           what, DYN_IO_MAX_MAGNITUDE, x, y);
        break;
      }
      if (f->n > 0 && !(x > f->x[f->n - 1])) {
        rc = dyn_lex_error(lx, err, DYN_ERR_VALUE,
                           "%s: x values must increase, found %.10g after %.10g", what, x,
                           f->x[f->n - 1]);
        break;
      }
      if (dyn_grow((void **)&f->x, &cap, f->n + 1, sizeof(double)) ||
          dyn_grow((void **)&f->y, &capy, f->n + 1, sizeof(double))) {
        rc = dyn_lex_error(lx, err, DYN_ERR_NOMEM, "out of memory");
        break;
      }
      f->x[f->n] = x;
      f->y[f->n] = y;
      f->n++;
      continue;
    }
    const char *t = dyn_lex_next(lx);
    if (!t) {
      rc = dyn_lex_error(lx, err, DYN_ERR_PARSE,
                         "expected '%s' to close %s (line %d), found end of file", end_kw, what,
                         begin_line);
      break;
    }
    if (!strcmp(t, end_kw)) break;
    if (f->kind == DYN_FUNC_GCV && (!strcmp(t, "cutoff") || !strcmp(t, "cutoff_frequency"))) {
      char kw[32];
      snprintf(kw, sizeof kw, "%s", t);
      rc = dyn_lex_read_double(lx, kw, &f->cutoff_hz, err);
      if (rc != DYN_OK) break;
      continue;
    }
    rc = dyn_lex_error(lx, err, DYN_ERR_PARSE, "expected '(x, y)' or '%s' in %s, found '%.*s'",
                       end_kw, what, SHOW(t));
    break;
  }
  if (rc == DYN_OK && f->n < (f->kind == DYN_FUNC_GCV ? 6 : 2)) {
    rc = dyn_error_set(err, DYN_ERR_VALUE, dyn_lex_file(lx), begin_line,
                       "%s has %d point%s; at least %d are required", what, f->n,
                       f->n == 1 ? "" : "s", f->kind == DYN_FUNC_GCV ? 6 : 2);
  }
  if (rc == DYN_OK) {
    rc = dyn_function_prepare(f);
    if (rc != DYN_OK) {
      rc = dyn_error_set(err, rc, dyn_lex_file(lx), begin_line, "%s: cannot prepare function",
                         what);
    }
  }
  if (rc != DYN_OK) {
    free(f->x);
    free(f->y);
    free(f->coef);
    f->x = f->y = f->coef = NULL;
    f->n = 0;
  }
  return rc;
}

/* ---- names and numbers out -------------------------------------------------------------- */
int dyn_name_eq(const char *a, const char *b) {
  for (;; a++, b++) {
    if (!*a || !*b) return !*a && !*b;
    char ca = isalnum((unsigned char)*a) ? *a : '_';
    char cb = isalnum((unsigned char)*b) ? *b : '_';
    if (ca != cb) return 0;
  }
}

/* %.15g or %.17g into buf, with '.' whatever LC_NUMERIC says (the library never sets a locale,
   but a host may). strfromd (ISO/IEC TS 18661-1, glibc >= 2.25) formats the number itself
   without going through printf's format machinery, which a library that registers printf
   extensions (libquadmath, loaded with Simbody's LAPACK) sends down its slow positional path:
   the same text, a third fewer instructions per number. The writers' data go through
   dyn_fmt_double (fmt_double.cpp), which gives strfromd's bytes from exact digits. */
void dyn_fmt_number(char *buf, size_t size, const char *fmt, double v) {
  strfromd(buf, size, fmt, v);
  for (char *c = buf; *c; c++) {
    if (*c == ',') *c = '.';
  }
}

void dyn_fmt_fixed(char *buf, size_t size, double v) {
  if (!isfinite(v)) {
    snprintf(buf, size, "%g", v);
    return;
  }
  /* first try the usual short forms, then add decimals until the value reads back */
  for (int p = 0; p <= 340; p = p < 20 ? p + 1 : p + 10) {
    snprintf(buf, size, "%.*f", p, v);
    if (dyn_strtod(buf, NULL) == v) return;
  }
  snprintf(buf, size, "%.340f", v);
}

const char *dyn_lex_quote(const char *t, char *buf, size_t n) {
  if (!t) return "end of file";
  snprintf(buf, n, "'%.60s'", t);
  return buf;
}

dyn_status dyn_lex_skip_block(dyn_lexer *lx, const char *begin_tok, dyn_error *err) {
  char end[128], begin[128];
  snprintf(begin, sizeof begin, "%s", begin_tok);
  snprintf(end, sizeof end, "end%s", begin_tok + 5);
  int line = dyn_lex_line(lx), depth = 1;
  const char *t;
  while ((t = dyn_lex_next(lx)) != NULL) {
    if (!strcmp(t, begin)) depth++;
    if (!strcmp(t, end) && --depth == 0) return DYN_OK;
  }
  return dyn_error_set(err, DYN_ERR_PARSE, dyn_lex_file(lx), line,
                       "expected '%s' to close '%s', found end of file", end, begin);
}

dyn_status dyn_lex_read_function_block(dyn_lexer *lx, const char *begin_tok, dyn_function *f,
                                       dyn_error *err) {
  dyn_function_kind kind;
  const char *end_kw;
  if (!dyn_function_begin_kind(begin_tok, &kind, &end_kw)) { /* callers pass a begin keyword */
    return dyn_error_set(err, DYN_ERR_INTERNAL, dyn_lex_file(lx), dyn_lex_line(lx),
                         "'%s' does not begin a function", begin_tok);
  }
  char bkw[64], qb[72];
  snprintf(bkw, sizeof bkw, "%s", begin_tok);
  int line = dyn_lex_line(lx);
  const char *t = dyn_lex_next(lx);
  int id;
  memset(f, 0, sizeof *f);
  if (!t || !dyn_parse_function_name(t, &id)) {
    return dyn_lex_error(lx, err, DYN_ERR_PARSE, "expected a function name f<N> after '%s', found %s",
                         bkw, dyn_lex_quote(t, qb, sizeof qb));
  }
  char what[64];
  snprintf(what, sizeof what, "function f%d", id);
  f->id = id;
  f->kind = kind;
  return dyn_lex_read_function_body(lx, end_kw, what, line, f, err);
}

void dyn_io_warn(dyn_read_warning **list, int *n, const char *file, int line, const char *fmt, ...) {
  dyn_read_warning *nl = realloc(*list, sizeof **list * (size_t)(*n + 1));
  if (!nl) return;
  *list = nl;
  dyn_read_warning *w = &nl[(*n)++];
  snprintf(w->file, sizeof w->file, "%s", file ? file : "");
  w->line = line;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(w->text, sizeof w->text, fmt, ap);
  va_end(ap);
}
