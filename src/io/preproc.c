/* preproc.c -- the C-preprocessor subset SIMM runs over .jnt/.msl/.mot/.ktx files
 * (docs/formats.md#preprocessing).
 *
 * Dialect accepted (our reading of acpp -P, a modified GNU cccp):
 *  - comments: / * ... * / (may span lines; newlines kept so line numbers stay) and // to end of
 *    line. An unterminated / * is an error naming the line where it starts.
 *  - line ends: LF or CRLF; a lone CR and NUL bytes count as blanks.
 *  - directives: a line whose first non-blank character is '#'. A directive line ending in '\'
 *    continues on the next line. Recognised: #define NAME body (object-like; token
 *    replacement, rescanned, a macro never expands inside itself; a function-like #define is
 *    an error), #undef NAME, #if/#elif <integer expression> (C operators ! ~ + - * / % << >>
 *    < <= > >= == != & ^ | && || ?: and parentheses, integer constants, defined(NAME) /
 *    defined NAME, other identifiers are 0), #ifdef, #ifndef, #else, #endif (balanced per file),
 *    #include "file" or <file> (relative to the including file's directory, depth <= 16).
 *    Any other '#' line is a comment (output as an empty line).
 *  - macros are expanded in every active non-directive line, outside "double quotes"; numbers
 *    such as 1e5 are never split into identifiers.
 *  - {expr}: after expansion, every outermost {...} is replaced by the value of the arithmetic
 *    inside (numbers incl. exponents, + - * /, unary +-, parentheses, nested braces) printed
 *    like printf("%lf") = 6 decimals (SIMM's acpp `handle_c_expression`), or with %.17g under
 *    DYN_LEX_EXACT_BRACES. Nested braces (typically from a macro whose body has braces used
 *    inside another brace) are rounded at every level, innermost first, as acpp evaluates the
 *    inner brace, prints it and rescans. Each rounding that changes a value by more than 1 %
 *    counts the warning DYN_WARN_ROUNDED_BRACE. A '{' without '}' on its line is an error.
 *  Errors are DYN_ERR_PREPROC with the original file and line, except I/O (DYN_ERR_IO),
 *  size limits (DYN_ERR_LIMIT) and memory (DYN_ERR_NOMEM).
 */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "io/io_internal.h"

#define PP_MAX_OUTPUT_BYTES (128L * 1024 * 1024) /* total preprocessed text */
#define PP_MAX_LINE_OUT (1L * 1024 * 1024)      /* one expanded line */
#define PP_MAX_COND_DEPTH 256                   /* nested #if in one file */

/* ---- growable string ------------------------------------------------------------------- */
typedef struct sbuf {
  char *s;
  size_t n, cap;
} sbuf;

static int sb_reserve(sbuf *b, size_t extra) {
  if (b->n + extra + 1 <= b->cap) return 0;
  size_t cap = b->cap ? b->cap : 256;
  while (cap < b->n + extra + 1) {
    if (cap > SIZE_MAX / 2) return -1;
    cap *= 2;
  }
  char *s = realloc(b->s, cap);
  if (!s) return -1;
  b->s = s;
  b->cap = cap;
  return 0;
}
static int sb_putn(sbuf *b, const char *s, size_t n) {
  if (sb_reserve(b, n)) return -1;
  memcpy(b->s + b->n, s, n);
  b->n += n;
  b->s[b->n] = '\0';
  return 0;
}
static int sb_putc(sbuf *b, char c) { return sb_putn(b, &c, 1); }

int dyn_grow(void **arr, int *cap, int need, size_t elem) {
  if (need <= *cap) return 0;
  if (need < 0 || elem == 0) return -1;
  size_t nc = *cap > 0 ? (size_t)*cap : 8;
  while (nc < (size_t)need) nc *= 2;
  if (nc > (size_t)INT_MAX) nc = (size_t)INT_MAX;
  if (nc < (size_t)need || nc > SIZE_MAX / elem) return -1;
  void *p = realloc(*arr, nc * elem);
  if (!p) return -1;
  memset((char *)p + (size_t)*cap * elem, 0, (nc - (size_t)*cap) * elem);
  *arr = p;
  *cap = (int)nc;
  return 0;
}

/* ---- file reading ---------------------------------------------------------------------- */
dyn_status dyn_io_read_file(const char *path, char **data, size_t *len, dyn_error *err) {
  return dyn_io_read_file_max(path, DYN_IO_MAX_FILE_BYTES, data, len, err);
}

dyn_status dyn_io_read_file_max(const char *path, long max_bytes, char **data, size_t *len,
                                dyn_error *err) {
  *data = NULL;
  *len = 0;
  FILE *fp = fopen(path, "rb");
  if (!fp) {
    return dyn_error_set(err, DYN_ERR_IO, path, 0, "cannot open file: %s", strerror(errno));
  }
  sbuf b = {0};
  char chunk[65536];
  size_t got;
  while ((got = fread(chunk, 1, sizeof chunk, fp)) > 0) {
    if (b.n + got > (size_t)max_bytes) {
      fclose(fp);
      free(b.s);
      return dyn_error_set(err, DYN_ERR_LIMIT, path, 0, "file larger than %ld bytes",
                           max_bytes);
    }
    if (sb_putn(&b, chunk, got)) {
      fclose(fp);
      free(b.s);
      return dyn_error_set(err, DYN_ERR_NOMEM, path, 0, "out of memory reading file");
    }
  }
  int bad = ferror(fp);
  fclose(fp);
  if (bad) {
    free(b.s);
    return dyn_error_set(err, DYN_ERR_IO, path, 0, "read error");
  }
  if (!b.s && sb_reserve(&b, 0)) {
    return dyn_error_set(err, DYN_ERR_NOMEM, path, 0, "out of memory reading file");
  }
  b.s[b.n] = '\0';
  *data = b.s;
  *len = b.n;
  return DYN_OK;
}

/* ---- state ----------------------------------------------------------------------------- */
typedef struct macro {
  char *name;
  char *body;
  int disabled; /* currently being expanded */
} macro;

typedef struct pp_state {
  int flags;
  macro *macros;
  int nmacro, capmacro;
  dyn_pp_text *out;
  sbuf text;
  int linecap, filecap;
  dyn_error *err;
  const char *cur_file; /* for error messages */
  int cur_line;
} pp_state;

static dyn_status pp_err(pp_state *st, dyn_status code, const char *fmt, ...) DYN_PRINTF(3, 4);
static dyn_status pp_err(pp_state *st, dyn_status code, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  dyn_error_vset(st->err, code, st->cur_file, st->cur_line, fmt, ap);
  va_end(ap);
  return code;
}
static dyn_status pp_nomem(pp_state *st) { return pp_err(st, DYN_ERR_NOMEM, "out of memory"); }

static int add_file(pp_state *st, const char *path) {
  dyn_pp_text *o = st->out;
  if (dyn_grow((void **)&o->files, &st->filecap, o->nfile + 1, sizeof(char *))) return -1;
  o->files[o->nfile] = dyn_strdup(path);
  if (!o->files[o->nfile]) return -1;
  return o->nfile++;
}

static dyn_status emit_line(pp_state *st, int file, int line, const char *s, size_t n) {
  dyn_pp_text *o = st->out;
  if (st->text.n + n + 1 > (size_t)PP_MAX_OUTPUT_BYTES) {
    return pp_err(st, DYN_ERR_LIMIT, "preprocessed text larger than %ld bytes",
                  (long)PP_MAX_OUTPUT_BYTES);
  }
  if (o->nline + 1 > st->linecap) {
    int cap = st->linecap;
    if (dyn_grow((void **)&o->line_file, &cap, o->nline + 1, sizeof(int))) return pp_nomem(st);
    int *ln = realloc(o->line_no, (size_t)cap * sizeof(int));
    if (!ln) return pp_nomem(st); /* line_file grew; harmless, the run stops here */
    o->line_no = ln;
    st->linecap = cap;
  }
  if (sb_putn(&st->text, s, n) || sb_putc(&st->text, '\n')) return pp_nomem(st);
  o->line_file[o->nline] = file;
  o->line_no[o->nline] = line;
  o->nline++;
  return DYN_OK;
}

/* normalise: CRLF -> LF, lone CR and NUL -> blank */
static char *normalise(const char *src, size_t len, size_t *outlen) {
  char *d = malloc(len + 1);
  if (!d) return NULL;
  size_t j = 0;
  for (size_t i = 0; i < len; i++) {
    char c = src[i];
    if (c == '\r') {
      if (i + 1 < len && src[i + 1] == '\n') continue;
      c = ' ';
    } else if (c == '\0') {
      c = ' ';
    }
    d[j++] = c;
  }
  d[j] = '\0';
  *outlen = j;
  return d;
}

/* strip comments in place (same length of lines: comment text becomes blanks, newlines kept) */
static dyn_status strip_comments(pp_state *st, char *s, size_t n) {
  int line = 1;
  for (size_t i = 0; i < n; i++) {
    if (s[i] == '\n') {
      line++;
    } else if (s[i] == '/' && i + 1 < n && s[i + 1] == '*') {
      int start = line;
      s[i] = s[i + 1] = ' ';
      size_t j = i + 2;
      while (j < n && !(s[j] == '*' && j + 1 < n && s[j + 1] == '/')) {
        if (s[j] == '\n') {
          line++;
        } else {
          s[j] = ' ';
        }
        j++;
      }
      if (j >= n) {
        st->cur_line = start;
        return pp_err(st, DYN_ERR_PREPROC, "expected '*/' to close the comment opened here, "
                                           "found end of file");
      }
      s[j] = s[j + 1] = ' ';
      i = j + 1;
    } else if (s[i] == '/' && i + 1 < n && s[i + 1] == '/') {
      while (i < n && s[i] != '\n') s[i++] = ' ';
      i--; /* let the loop see the newline */
    }
  }
  return DYN_OK;
}

static int is_id0(int c) { return isalpha((unsigned char)c) || c == '_'; }
static int is_id(int c) { return isalnum((unsigned char)c) || c == '_'; }

static int find_macro(const pp_state *st, const char *name, size_t n) {
  for (int i = 0; i < st->nmacro; i++) {
    if (strlen(st->macros[i].name) == n && !memcmp(st->macros[i].name, name, n)) return i;
  }
  return -1;
}

/* ---- macro expansion ------------------------------------------------------------------- */
static dyn_status expand(pp_state *st, const char *s, size_t n, sbuf *out, int depth) {
  if (depth > DYN_IO_MAX_MACRO_DEPTH) {
    return pp_err(st, DYN_ERR_PREPROC, "macro expansion nested deeper than %d",
                  DYN_IO_MAX_MACRO_DEPTH);
  }
  size_t i = 0;
  while (i < n) {
    if (out->n > (size_t)PP_MAX_LINE_OUT) {
      return pp_err(st, DYN_ERR_LIMIT, "line longer than %ld bytes after macro expansion",
                    (long)PP_MAX_LINE_OUT);
    }
    char c = s[i];
    size_t j = i;
    if (c == '"') {
      /* string literal copied verbatim */
      j++;
      while (j < n && s[j] != '"' && s[j] != '\n') j++;
      if (j < n && s[j] == '"') j++;
      if (sb_putn(out, s + i, j - i)) return pp_nomem(st);
    } else if (isdigit((unsigned char)c) || (c == '.' && i + 1 < n && isdigit((unsigned char)s[i + 1]))) {
      /* pp-number: digits, letters, '.', and signs after an exponent letter */
      while (j < n && (is_id(s[j]) || s[j] == '.' ||
                       ((s[j] == '+' || s[j] == '-') && strchr("eEpP", s[j - 1])))) {
        j++;
      }
      if (sb_putn(out, s + i, j - i)) return pp_nomem(st);
    } else if (is_id0(c)) {
      while (j < n && is_id(s[j])) j++;
      int m = find_macro(st, s + i, j - i);
      if (m >= 0 && !st->macros[m].disabled) {
        st->macros[m].disabled = 1;
        dyn_status rc = expand(st, st->macros[m].body, strlen(st->macros[m].body), out, depth + 1);
        st->macros[m].disabled = 0;
        if (rc != DYN_OK) return rc;
      } else if (sb_putn(out, s + i, j - i)) {
        return pp_nomem(st);
      }
    } else {
      j++;
      if (sb_putc(out, c)) return pp_nomem(st);
    }
    i = j;
  }
  return DYN_OK;
}

/* ---- {expr}: double arithmetic --------------------------------------------------------- */
typedef struct dparser {
  const char *s;
  size_t i, n;
  int depth;
  const char *msg; /* first error */
  int exact;       /* DYN_LEX_EXACT_BRACES: no rounding */
  int nrounded;    /* brace results that rounding changed by more than 1 % */
  dyn_pp_text *out; /* where the rounding warnings go */
  const char *file;
  int line;
} dparser;

/* a brace result as acpp writes it back into the text: printf("%lf"), 6 decimals */
static double dp_round(dparser *p, double v) {
  if (p->exact || !isfinite(v)) return v;
  char num[400];
  snprintf(num, sizeof num, "%f", v);
  double r = dyn_strtod(num, NULL);
  if (v != 0.0 && fabs(r - v) > 0.01 * fabs(v)) {
    p->nrounded++;
    if (p->out) {
      dyn_io_warn(&p->out->warning_list, &p->out->nwarning, p->file, p->line,
                  "{expr} value %.9g rounded to %s (SIMM's preprocessor keeps 6 decimals)", v, num);
    }
  }
  return r;
}

static void dp_blank(dparser *p) {
  while (p->i < p->n && isspace((unsigned char)p->s[p->i])) p->i++;
}
static double dp_expr(dparser *p);
static double dp_primary(dparser *p) {
  dp_blank(p);
  if (p->i >= p->n) {
    p->msg = "expected a number or '(', found end of expression";
    return 0;
  }
  char c = p->s[p->i];
  if (c == '(' || c == '{') {
    char close = c == '(' ? ')' : '}';
    if (++p->depth > DYN_IO_MAX_EXPR_DEPTH) {
      p->msg = "expression nested too deeply";
      return 0;
    }
    p->i++;
    double v = dp_expr(p);
    p->depth--;
    dp_blank(p);
    if (p->msg) return 0;
    if (p->i >= p->n || p->s[p->i] != close) {
      p->msg = close == ')' ? "expected ')'" : "expected '}'";
      return 0;
    }
    p->i++;
    /* an inner brace is rounded before the outer one uses it, as acpp evaluates the
       innermost brace first and rescans the printed text */
    return c == '{' ? dp_round(p, v) : v;
  }
  if (isdigit((unsigned char)c) || c == '.') {
    /* copy the number so strtod cannot run past the expression */
    char num[128];
    size_t k = 0;
    while (p->i + k < p->n && k < sizeof num - 1 &&
           (isalnum((unsigned char)p->s[p->i + k]) || p->s[p->i + k] == '.' ||
            ((p->s[p->i + k] == '+' || p->s[p->i + k] == '-') && k > 0 &&
             (p->s[p->i + k - 1] == 'e' || p->s[p->i + k - 1] == 'E')))) {
      num[k] = p->s[p->i + k];
      k++;
    }
    num[k] = '\0';
    char *end;
    double v = dyn_strtod(num, &end);
    if (end == num || *end != '\0') {
      p->msg = "malformed number";
      return 0;
    }
    p->i += k;
    return v;
  }
  p->msg = "expected a number or '('";
  return 0;
}
static double dp_unary(dparser *p) {
  dp_blank(p);
  if (p->i < p->n && (p->s[p->i] == '-' || p->s[p->i] == '+')) {
    char op = p->s[p->i++];
    if (++p->depth > DYN_IO_MAX_EXPR_DEPTH) {
      p->msg = "expression nested too deeply";
      return 0;
    }
    double v = dp_unary(p);
    p->depth--;
    return op == '-' ? -v : v;
  }
  return dp_primary(p);
}
static double dp_term(dparser *p) {
  double v = dp_unary(p);
  for (;;) {
    if (p->msg) return 0;
    dp_blank(p);
    if (p->i >= p->n || (p->s[p->i] != '*' && p->s[p->i] != '/')) return v;
    char op = p->s[p->i++];
    double w = dp_unary(p);
    v = op == '*' ? v * w : v / w;
  }
}
static double dp_expr(dparser *p) {
  double v = dp_term(p);
  for (;;) {
    if (p->msg) return 0;
    dp_blank(p);
    if (p->i >= p->n || (p->s[p->i] != '+' && p->s[p->i] != '-')) return v;
    char op = p->s[p->i++];
    double w = dp_term(p);
    v = op == '+' ? v + w : v - w;
  }
}

/* replace every outermost {...} of line s by its value */
static dyn_status eval_braces(pp_state *st, const char *s, size_t n, sbuf *out) {
  size_t i = 0;
  while (i < n) {
    if (s[i] != '{') {
      if (sb_putc(out, s[i])) return pp_nomem(st);
      i++;
      continue;
    }
    size_t j = i + 1;
    int level = 1;
    while (j < n && level > 0) {
      if (s[j] == '{') level++;
      if (s[j] == '}') level--;
      j++;
    }
    if (level > 0) {
      return pp_err(st, DYN_ERR_PREPROC, "expected '}' to close '{' on this line, found end "
                                         "of line");
    }
    dparser p = {s + i + 1, 0, j - i - 2, 0, NULL, (st->flags & DYN_LEX_EXACT_BRACES) != 0, 0,
                 st->out, st->cur_file, st->cur_line};
    double v = dp_expr(&p);
    dp_blank(&p);
    if (!p.msg && p.i < p.n) p.msg = "expected an operator";
    if (p.msg) {
      return pp_err(st, DYN_ERR_PREPROC, "in {%.*s}: %s", (int)(j - i - 2 > 200 ? 200 : j - i - 2),
                    s + i + 1, p.msg);
    }
    if (!isfinite(v)) {
      return pp_err(st, DYN_ERR_PREPROC, "{%.*s} is not finite (division by zero?)",
                    (int)(j - i - 2 > 200 ? 200 : j - i - 2), s + i + 1);
    }
    char num[400];
    if (p.exact) {
      snprintf(num, sizeof num, "%.17g", v);
    } else {
      snprintf(num, sizeof num, "%f", dp_round(&p, v));
    }
    st->out->warnings[DYN_WARN_ROUNDED_BRACE] += p.nrounded;
    if (sb_putn(out, num, strlen(num))) return pp_nomem(st);
    i = j;
  }
  return DYN_OK;
}

/* ---- #if: integer arithmetic ----------------------------------------------------------- */
typedef struct iparser {
  const char *s;
  size_t i, n;
  int depth;
  const char *msg;
} iparser;

static void ip_blank(iparser *p) {
  while (p->i < p->n && isspace((unsigned char)p->s[p->i])) p->i++;
}
static int ip_op(iparser *p, const char *op) {
  ip_blank(p);
  size_t k = strlen(op);
  if (p->i + k > p->n || memcmp(p->s + p->i, op, k) != 0) return 0;
  /* do not take '<' of "<<" or "<=", '&' of "&&", etc. */
  if (k == 1 && p->i + 1 < p->n) {
    char c = op[0], d = p->s[p->i + 1];
    if ((c == '<' && (d == '<' || d == '=')) || (c == '>' && (d == '>' || d == '=')) ||
        (c == '&' && d == '&') || (c == '|' && d == '|') || (c == '!' && d == '=') ||
        (c == '=' && d == '=')) {
      return 0;
    }
  }
  p->i += k;
  return 1;
}
typedef long long ll;
static ll wrap_add(ll a, ll b) { return (ll)((unsigned long long)a + (unsigned long long)b); }
static ll wrap_sub(ll a, ll b) { return (ll)((unsigned long long)a - (unsigned long long)b); }
static ll wrap_mul(ll a, ll b) { return (ll)((unsigned long long)a * (unsigned long long)b); }

static ll ip_cond(iparser *p);
static ll ip_unary(iparser *p) {
  if (p->msg) return 0;
  if (++p->depth > DYN_IO_MAX_EXPR_DEPTH) {
    p->msg = "expression nested too deeply";
    return 0;
  }
  ll v = 0;
  ip_blank(p);
  if (p->i >= p->n) {
    p->msg = "expected a value, found end of line";
  } else if (ip_op(p, "!")) {
    v = !ip_unary(p);
  } else if (ip_op(p, "~")) {
    v = (ll)~(unsigned long long)ip_unary(p);
  } else if (ip_op(p, "-")) {
    v = wrap_sub(0, ip_unary(p));
  } else if (ip_op(p, "+")) {
    v = ip_unary(p);
  } else if (ip_op(p, "(")) {
    v = ip_cond(p);
    if (!p->msg && !ip_op(p, ")")) p->msg = "expected ')'";
  } else if (isdigit((unsigned char)p->s[p->i])) {
    char num[64];
    size_t k = 0;
    while (p->i + k < p->n && k < sizeof num - 1 && isalnum((unsigned char)p->s[p->i + k])) {
      num[k] = p->s[p->i + k];
      k++;
    }
    num[k] = '\0';
    char *end;
    errno = 0;
    unsigned long long u = strtoull(num, &end, 0);
    while (*end == 'u' || *end == 'U' || *end == 'l' || *end == 'L') end++;
    if (*end != '\0' || errno) {
      p->msg = "malformed integer constant";
    }
    v = (ll)u;
    p->i += k;
  } else if (is_id0(p->s[p->i])) {
    while (p->i < p->n && is_id(p->s[p->i])) p->i++;
    v = 0; /* an identifier left after expansion is 0 (C rule) */
  } else {
    p->msg = "expected an integer expression";
  }
  p->depth--;
  return v;
}
static ll ip_mul(iparser *p) {
  ll v = ip_unary(p);
  for (;;) {
    if (p->msg) return 0;
    if (ip_op(p, "*")) {
      v = wrap_mul(v, ip_unary(p));
    } else if (ip_op(p, "/") || ip_op(p, "%")) {
      char op = p->s[p->i - 1];
      ll w = ip_unary(p);
      if (p->msg) return 0;
      if (w == 0) {
        p->msg = "division by zero";
        return 0;
      }
      if (w == -1) {
        v = op == '/' ? wrap_sub(0, v) : 0;
      } else {
        v = op == '/' ? v / w : v % w;
      }
    } else {
      return v;
    }
  }
}
static ll ip_add(iparser *p) {
  ll v = ip_mul(p);
  for (;;) {
    if (p->msg) return 0;
    if (ip_op(p, "+")) {
      v = wrap_add(v, ip_mul(p));
    } else if (ip_op(p, "-")) {
      v = wrap_sub(v, ip_mul(p));
    } else {
      return v;
    }
  }
}
static ll ip_shift(iparser *p) {
  ll v = ip_add(p);
  for (;;) {
    if (p->msg) return 0;
    if (ip_op(p, "<<")) {
      v = (ll)((unsigned long long)v << (ip_add(p) & 63));
    } else if (ip_op(p, ">>")) {
      ll w = ip_add(p) & 63;
      v = v < 0 ? (ll) ~(~(unsigned long long)v >> w) : (ll)((unsigned long long)v >> w);
    } else {
      return v;
    }
  }
}
static ll ip_rel(iparser *p) {
  ll v = ip_shift(p);
  for (;;) {
    if (p->msg) return 0;
    if (ip_op(p, "<=")) {
      v = v <= ip_shift(p);
    } else if (ip_op(p, ">=")) {
      v = v >= ip_shift(p);
    } else if (ip_op(p, "<")) {
      v = v < ip_shift(p);
    } else if (ip_op(p, ">")) {
      v = v > ip_shift(p);
    } else {
      return v;
    }
  }
}
static ll ip_eq(iparser *p) {
  ll v = ip_rel(p);
  for (;;) {
    if (p->msg) return 0;
    if (ip_op(p, "==")) {
      v = v == ip_rel(p);
    } else if (ip_op(p, "!=")) {
      v = v != ip_rel(p);
    } else {
      return v;
    }
  }
}
static ll ip_band(iparser *p) {
  ll v = ip_eq(p);
  while (!p->msg && ip_op(p, "&")) v &= ip_eq(p);
  return v;
}
static ll ip_bxor(iparser *p) {
  ll v = ip_band(p);
  while (!p->msg && ip_op(p, "^")) v ^= ip_band(p);
  return v;
}
static ll ip_bor(iparser *p) {
  ll v = ip_bxor(p);
  while (!p->msg && ip_op(p, "|")) v |= ip_bxor(p);
  return v;
}
static ll ip_land(iparser *p) {
  ll v = ip_bor(p);
  while (!p->msg && ip_op(p, "&&")) {
    ll w = ip_bor(p);
    v = v && w;
  }
  return v;
}
static ll ip_lor(iparser *p) {
  ll v = ip_land(p);
  while (!p->msg && ip_op(p, "||")) {
    ll w = ip_land(p);
    v = v || w;
  }
  return v;
}
static ll ip_cond(iparser *p) {
  if (++p->depth > DYN_IO_MAX_EXPR_DEPTH) {
    p->msg = "expression nested too deeply";
    return 0;
  }
  ll c = ip_lor(p);
  if (!p->msg && ip_op(p, "?")) {
    ll a = ip_cond(p);
    if (!p->msg && !ip_op(p, ":")) p->msg = "expected ':'";
    ll b = ip_cond(p);
    c = c ? a : b;
  }
  p->depth--;
  return c;
}

/* evaluate a #if / #elif expression: defined() first, then macros, then integers */
static dyn_status eval_if(pp_state *st, const char *s, size_t n, int *value) {
  sbuf pre = {0}, exp = {0};
  dyn_status rc = DYN_OK;
  size_t i = 0;
  while (i < n && rc == DYN_OK) {
    if (is_id0(s[i])) {
      size_t j = i;
      while (j < n && is_id(s[j])) j++;
      if (j - i == 7 && !memcmp(s + i, "defined", 7)) {
        size_t k = j;
        while (k < n && isspace((unsigned char)s[k])) k++;
        int paren = k < n && s[k] == '(';
        if (paren) k++;
        while (k < n && isspace((unsigned char)s[k])) k++;
        size_t a = k;
        while (k < n && is_id(s[k])) k++;
        if (k == a || !is_id0(s[a])) {
          rc = pp_err(st, DYN_ERR_PREPROC, "expected a macro name after 'defined'");
          break;
        }
        size_t b = k;
        while (k < n && isspace((unsigned char)s[k])) k++;
        if (paren) {
          if (k >= n || s[k] != ')') {
            rc = pp_err(st, DYN_ERR_PREPROC, "expected ')' after 'defined(%.*s'",
                        (int)(b - a > 100 ? 100 : b - a), s + a);
            break;
          }
          k++;
        } else {
          k = b;
        }
        if (sb_putn(&pre, find_macro(st, s + a, b - a) >= 0 ? " 1 " : " 0 ", 3)) rc = pp_nomem(st);
        i = k;
      } else {
        if (sb_putn(&pre, s + i, j - i)) rc = pp_nomem(st);
        i = j;
      }
    } else {
      if (sb_putc(&pre, s[i])) rc = pp_nomem(st);
      i++;
    }
  }
  if (rc == DYN_OK) rc = expand(st, pre.s ? pre.s : "", pre.n, &exp, 0);
  if (rc == DYN_OK) {
    iparser p = {exp.s ? exp.s : "", 0, exp.n, 0, NULL};
    ll v = ip_cond(&p);
    ip_blank(&p);
    if (!p.msg && p.i < p.n) p.msg = "expected an operator";
    if (!p.msg && exp.n == 0) p.msg = "expected an expression, found nothing";
    if (p.msg) {
      rc = pp_err(st, DYN_ERR_PREPROC, "#if expression '%.*s': %s", (int)(n > 200 ? 200 : n), s,
                  p.msg);
    } else {
      *value = v != 0;
    }
  }
  free(pre.s);
  free(exp.s);
  return rc;
}

/* ---- directives and the line loop ------------------------------------------------------- */
typedef struct cond {
  int parent_active; /* the enclosing region is active */
  int taken;         /* some branch already taken */
  int active;        /* current branch active */
  int seen_else;
  int line;
} cond;

static dyn_status process_text(pp_state *st, int file, const char *src, size_t len, int depth);

static char *dir_join(const char *base, const char *rel, size_t rlen) {
  const char *slash = strrchr(base, '/');
  size_t dlen = (rel[0] == '/' || !slash) ? 0 : (size_t)(slash - base + 1);
  char *p = malloc(dlen + rlen + 1);
  if (!p) return NULL;
  memcpy(p, base, dlen);
  memcpy(p + dlen, rel, rlen);
  p[dlen + rlen] = '\0';
  return p;
}

static dyn_status do_include(pp_state *st, const char *args, size_t n, int depth) {
  size_t i = 0;
  while (i < n && isspace((unsigned char)args[i])) i++;
  char close = 0;
  if (i < n && args[i] == '"') close = '"';
  if (i < n && args[i] == '<') close = '>';
  if (!close) {
    return pp_err(st, DYN_ERR_PREPROC, "expected \"file\" after #include, found '%.*s'",
                  (int)(n - i > 100 ? 100 : n - i), args + i);
  }
  size_t a = ++i;
  while (i < n && args[i] != close) i++;
  if (i >= n || i == a) {
    return pp_err(st, DYN_ERR_PREPROC, "expected \"file\" after #include");
  }
  if (depth + 1 > DYN_IO_MAX_INCLUDE_DEPTH) {
    return pp_err(st, DYN_ERR_PREPROC, "#include nested deeper than %d (recursive include?)",
                  DYN_IO_MAX_INCLUDE_DEPTH);
  }
  char *path = dir_join(st->cur_file, args + a, i - a);
  if (!path) return pp_nomem(st);
  char *data;
  size_t dlen;
  dyn_error ioerr;
  dyn_status rc = dyn_io_read_file(path, &data, &dlen, &ioerr);
  if (rc != DYN_OK) {
    rc = pp_err(st, rc, "cannot #include \"%s\": %s", path, ioerr.message);
    free(path);
    return rc;
  }
  int idx = add_file(st, path);
  free(path);
  if (idx < 0) {
    free(data);
    return pp_nomem(st);
  }
  const char *save_file = st->cur_file;
  int save_line = st->cur_line;
  rc = process_text(st, idx, data, dlen, depth + 1);
  free(data);
  st->cur_file = save_file;
  st->cur_line = save_line;
  return rc;
}

static dyn_status do_define(pp_state *st, const char *s, size_t n) {
  size_t i = 0;
  while (i < n && isspace((unsigned char)s[i])) i++;
  size_t a = i;
  if (i >= n || !is_id0(s[i])) {
    return pp_err(st, DYN_ERR_PREPROC, "expected a macro name after #define, found '%.*s'",
                  (int)(n - i > 100 ? 100 : n - i), s + i);
  }
  while (i < n && is_id(s[i])) i++;
  size_t b = i;
  if (i < n && s[i] == '(') {
    return pp_err(st, DYN_ERR_PREPROC, "function-like macro %.*s() not supported (only "
                  "object-like #define NAME value)", (int)(b - a > 100 ? 100 : b - a), s + a);
  }
  while (i < n && isspace((unsigned char)s[i])) i++;
  size_t e = n;
  while (e > i && isspace((unsigned char)s[e - 1])) e--;
  char *body = malloc(e - i + 1);
  if (!body) return pp_nomem(st);
  memcpy(body, s + i, e - i);
  body[e - i] = '\0';
  int m = find_macro(st, s + a, b - a);
  if (m >= 0) {
    free(st->macros[m].body);
    st->macros[m].body = body;
    return DYN_OK;
  }
  if (dyn_grow((void **)&st->macros, &st->capmacro, st->nmacro + 1, sizeof(macro))) {
    free(body);
    return pp_nomem(st);
  }
  char *name = malloc(b - a + 1);
  if (!name) {
    free(body);
    return pp_nomem(st);
  }
  memcpy(name, s + a, b - a);
  name[b - a] = '\0';
  st->macros[st->nmacro].name = name;
  st->macros[st->nmacro].body = body;
  st->macros[st->nmacro].disabled = 0;
  st->nmacro++;
  return DYN_OK;
}

/* name of a macro argument of #ifdef/#ifndef/#undef; returns length 0 if missing */
static size_t macro_arg(const char *s, size_t n, size_t *start) {
  size_t i = 0;
  while (i < n && isspace((unsigned char)s[i])) i++;
  *start = i;
  if (i >= n || !is_id0(s[i])) return 0;
  while (i < n && is_id(s[i])) i++;
  return i - *start;
}

/* every reader's text rule: a leading UTF-8 byte order mark is skipped; a NUL byte is an error
 * at its line (it is not text, and it would silently cut a number) */
static dyn_status check_text(pp_state *st, int file, const char **src, size_t *len) {
  if (*len >= 3 && !memcmp(*src, "\xEF\xBB\xBF", 3)) {
    *src += 3;
    *len -= 3;
  }
  const char *nul = memchr(*src, '\0', *len);
  if (!nul) return DYN_OK;
  int line = 1;
  for (const char *c = *src; c < nul; c++) line += *c == '\n';
  st->cur_file = st->out->files[file];
  st->cur_line = line;
  return pp_err(st, DYN_ERR_PARSE, "expected text, found a NUL byte");
}

static dyn_status process_text(pp_state *st, int file, const char *src, size_t len, int depth) {
  size_t n;
  dyn_status crc = check_text(st, file, &src, &len);
  if (crc != DYN_OK) return crc;
  char *s = normalise(src, len, &n);
  if (!s) return pp_nomem(st);
  st->cur_file = st->out->files[file];
  st->cur_line = 0;
  dyn_status rc = strip_comments(st, s, n);
  cond *cs = NULL;
  int ncond = 0, capcond = 0;
  sbuf dline = {0}, exp = {0}, fin = {0};
  size_t pos = 0;
  int line = 0;
  while (rc == DYN_OK && pos < n) {
    /* one physical line */
    size_t a = pos;
    while (pos < n && s[pos] != '\n') pos++;
    size_t b = pos;
    if (pos < n) pos++;
    line++;
    st->cur_line = line;
    int active = ncond == 0 || cs[ncond - 1].active;
    size_t k = a;
    while (k < b && isspace((unsigned char)s[k])) k++;
    if (k >= b || s[k] != '#') {
      if (!active) {
        rc = emit_line(st, file, line, "", 0);
        continue;
      }
      exp.n = fin.n = 0;
      rc = expand(st, s + a, b - a, &exp, 0);
      if (rc == DYN_OK) rc = eval_braces(st, exp.s ? exp.s : "", exp.n, &fin);
      if (rc == DYN_OK) rc = emit_line(st, file, line, fin.s ? fin.s : "", fin.n);
      continue;
    }
    /* directive, with '\' continuation lines joined */
    int first_line = line;
    dline.n = 0;
    if (sb_putn(&dline, s + k + 1, b - k - 1)) {
      rc = pp_nomem(st);
      break;
    }
    rc = emit_line(st, file, line, "", 0);
    while (rc == DYN_OK && dline.n > 0 && dline.s[dline.n - 1] == '\\' && pos < n) {
      dline.n--;
      a = pos;
      while (pos < n && s[pos] != '\n') pos++;
      b = pos;
      if (pos < n) pos++;
      line++;
      if (sb_putc(&dline, ' ') || sb_putn(&dline, s + a, b - a)) rc = pp_nomem(st);
      if (rc == DYN_OK) rc = emit_line(st, file, line, "", 0);
    }
    if (rc != DYN_OK) break;
    if (dline.n > 0 && dline.s[dline.n - 1] == '\\') dline.n--;
    st->cur_line = first_line;
    const char *d = dline.s ? dline.s : "";
    size_t dn = dline.n;
    size_t i = 0;
    while (i < dn && isspace((unsigned char)d[i])) i++;
    size_t na = i;
    while (i < dn && is_id(d[i])) i++;
    size_t nl = i - na;
    const char *args = d + i;
    size_t nargs = dn - i;
#define DIR_IS(word) (nl == sizeof(word) - 1 && !memcmp(d + na, word, nl))
    if (DIR_IS("if") || DIR_IS("ifdef") || DIR_IS("ifndef")) {
      if (ncond >= PP_MAX_COND_DEPTH) {
        rc = pp_err(st, DYN_ERR_PREPROC, "#if nested deeper than %d", PP_MAX_COND_DEPTH);
        break;
      }
      if (dyn_grow((void **)&cs, &capcond, ncond + 1, sizeof(cond))) {
        rc = pp_nomem(st);
        break;
      }
      int v = 0;
      if (active) {
        if (DIR_IS("if")) {
          rc = eval_if(st, args, nargs, &v);
        } else {
          size_t ms, ml = macro_arg(args, nargs, &ms);
          if (!ml) {
            rc = pp_err(st, DYN_ERR_PREPROC, "expected a macro name after #%.*s", (int)nl, d + na);
          } else {
            v = find_macro(st, args + ms, ml) >= 0;
            if (DIR_IS("ifndef")) v = !v;
          }
        }
      }
      cond c = {active, v, active && v, 0, first_line};
      cs[ncond++] = c;
    } else if (DIR_IS("elif")) {
      if (ncond == 0 || cs[ncond - 1].seen_else) {
        rc = pp_err(st, DYN_ERR_PREPROC, ncond ? "#elif after #else" : "#elif without #if");
        break;
      }
      cond *c = &cs[ncond - 1];
      if (c->parent_active && !c->taken) {
        int v = 0;
        rc = eval_if(st, args, nargs, &v);
        c->active = v;
        c->taken = v;
      } else {
        c->active = 0;
      }
    } else if (DIR_IS("else")) {
      if (ncond == 0 || cs[ncond - 1].seen_else) {
        rc = pp_err(st, DYN_ERR_PREPROC, ncond ? "second #else for one #if" : "#else without #if");
        break;
      }
      cond *c = &cs[ncond - 1];
      c->seen_else = 1;
      c->active = c->parent_active && !c->taken;
      c->taken = 1;
    } else if (DIR_IS("endif")) {
      if (ncond == 0) {
        rc = pp_err(st, DYN_ERR_PREPROC, "#endif without #if");
        break;
      }
      ncond--;
    } else if (!active) {
      /* other directives in skipped regions do nothing */
    } else if (DIR_IS("define")) {
      rc = do_define(st, args, nargs);
    } else if (DIR_IS("undef")) {
      size_t ms, ml = macro_arg(args, nargs, &ms);
      int m = ml ? find_macro(st, args + ms, ml) : -1;
      if (m >= 0) {
        free(st->macros[m].name);
        free(st->macros[m].body);
        st->macros[m] = st->macros[--st->nmacro];
      }
    } else if (DIR_IS("include")) {
      rc = do_include(st, args, nargs, depth);
      st->cur_file = st->out->files[file];
    }
    /* anything else: a comment */
#undef DIR_IS
  }
  if (rc == DYN_OK && ncond > 0) {
    st->cur_line = cs[ncond - 1].line;
    rc = pp_err(st, DYN_ERR_PREPROC, "expected #endif for this #if, found end of file");
  }
  free(cs);
  free(dline.s);
  free(exp.s);
  free(fin.s);
  free(s);
  return rc;
}

static dyn_status pp_start(pp_state *st, const char *name, int flags, dyn_pp_text *out,
                           dyn_error *err) {
  memset(st, 0, sizeof *st);
  memset(out, 0, sizeof *out);
  st->flags = flags;
  st->out = out;
  st->err = err;
  st->cur_file = name;
  if (add_file(st, name) < 0) return pp_nomem(st);
  return DYN_OK;
}

static dyn_status pp_finish(pp_state *st, dyn_status rc) {
  for (int i = 0; i < st->nmacro; i++) {
    free(st->macros[i].name);
    free(st->macros[i].body);
  }
  free(st->macros);
  if (rc == DYN_OK && !st->text.s && sb_reserve(&st->text, 0)) rc = pp_nomem(st);
  if (rc != DYN_OK) {
    free(st->text.s);
    dyn_pp_free(st->out);
    return rc;
  }
  st->text.s[st->text.n] = '\0';
  st->out->text = st->text.s;
  st->out->len = st->text.n;
  return DYN_OK;
}

dyn_status dyn_pp_run_string(const char *name, const char *text, size_t len, int flags,
                             dyn_pp_text *out, dyn_error *err) {
  pp_state st;
  dyn_status rc = pp_start(&st, name ? name : "", flags, out, err);
  if (rc == DYN_OK) rc = process_text(&st, 0, text, len, 0);
  return pp_finish(&st, rc);
}

dyn_status dyn_pp_run_file(const char *path, int flags, dyn_pp_text *out, dyn_error *err) {
  char *data;
  size_t len;
  memset(out, 0, sizeof *out);
  dyn_status rc = dyn_io_read_file(path, &data, &len, err);
  if (rc != DYN_OK) return rc;
  rc = dyn_pp_run_string(path, data, len, flags, out, err);
  free(data);
  return rc;
}

dyn_status dyn_pp_raw_string(const char *name, const char *text, size_t len, dyn_pp_text *out,
                             dyn_error *err) {
  pp_state st;
  dyn_status rc = pp_start(&st, name ? name : "", 0, out, err);
  size_t n = 0;
  if (rc == DYN_OK) rc = check_text(&st, 0, &text, &len);
  char *s = rc == DYN_OK ? normalise(text, len, &n) : NULL;
  if (rc != DYN_OK) return pp_finish(&st, rc);
  if (rc == DYN_OK && !s) rc = pp_nomem(&st);
  size_t pos = 0;
  int line = 0;
  while (rc == DYN_OK && pos < n) {
    size_t a = pos;
    while (pos < n && s[pos] != '\n') pos++;
    rc = emit_line(&st, 0, ++line, s + a, pos - a);
    if (pos < n) pos++;
  }
  free(s);
  return pp_finish(&st, rc);
}

void dyn_pp_free(dyn_pp_text *pp) {
  if (!pp) return;
  free(pp->text);
  free(pp->line_file);
  free(pp->line_no);
  for (int i = 0; i < pp->nfile; i++) free(pp->files[i]);
  free(pp->files);
  free(pp->warning_list);
  memset(pp, 0, sizeof *pp);
}

void dyn_pp_take_warnings(dyn_pp_text *pp, int *counts, dyn_read_warning **list, int *n) {
  for (int k = 0; k < DYN_WARN_COUNT; k++) {
    counts[k] += pp->warnings[k];
    pp->warnings[k] = 0;
  }
  for (int i = 0; i < pp->nwarning; i++) {
    dyn_io_warn(list, n, pp->warning_list[i].file, pp->warning_list[i].line, "%s",
                pp->warning_list[i].text);
  }
  free(pp->warning_list);
  pp->warning_list = NULL;
  pp->nwarning = 0;
}
