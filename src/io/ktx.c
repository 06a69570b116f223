/* ktx.c -- reader, writer and element-name classifier of the Pipeline kinetics file .ktx
 * (docs/formats.md#kinetics-file).
 *
 * Dialect accepted by dyn_ktx_read (F4):
 * - C-preprocessed like the other SIMM files (docs/formats.md#preprocessing, src/io/preproc.c); a
 *   token starting with '#' skips the rest of its line; CRLF and LF; keywords case-sensitive.
 * - Header: `frames n` (or `numframes`), `elements n` (or `numelements`), `otherdata n` in any
 *   order, all three required (DYN_ERR_MISSING at end of file), and optionally
 *   `enforce_constraints <bool>` (default yes). Reading of the header stops as soon as the three
 *   counts have been seen (so a later enforce_constraints is an element name, as in the
 *   Pipeline). A repeated count overrides the earlier one. Any other header token is
 *   DYN_ERR_PARSE. frames >= 0, 1 <= elements <= MAX_ELEMENTS, otherdata >= 0.
 * - Then `elements` names (white space separated, may span lines). Width of each element:
 *   6 numbers for `<segment>_force[tag]`, 3 for `<segment>_torque[tag]`, 1 otherwise, with the
 *   segment names given by the caller (docs/formats.md#ktx-layout; no gencoord names are known
 *   here, so a gencoord and a segment with the same name are resolved in favour of the segment).
 * - Frames are LINE based: each frame is read from one line. A line with fewer numbers than a
 *   row needs ends the data (frame count reduced to the complete frames,
 *   docs/formats.md#ktx-layout; remaining lines are ignored); so does the end of file before
 *   `frames` frames. Both load with a file:line warning in warning_list that gives the counts. A line with more numbers than a row needs, a token that is not a finite
 *   number, or any token after `frames` complete frames is DYN_ERR_DATA with its file:line. A first
 *   value on the line of the last name is allowed (the frame then starts there).
 * - An element named `time` must be strictly increasing (DYN_ERR_DATA).
 * - The `otherdata` count is stored as written; checking it needs the gencoord names, so it is
 *   the caller's job (dyn_ktx_classify).
 *
 * dyn_ktx_write writes the layout of docs/formats.md#output-kinetics (values with the shortest of
 * %.15g / %.17g that reads back exactly -- lossless, F5 -- space separated; names on
 * lines broken after `time` and after every `*_acc*` name; `enforce_constraints no` first when
 * the flag is 0, so the file reads back equal).
 */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "io_internal.h"

#define MAX_ELEMENTS 10000

/* ---- classification (docs/formats.md#ktx-element-names) -------------------------------------- */

/* characters compare equal under the docs/formats.md#names mapping (non-[A-Za-z0-9] -> '_') */
static char map_char(char c) { return isalnum((unsigned char)c) ? c : '_'; }

/* length of the longest name in names[] that is a prefix of s (mapped); -1 if none */
static int longest_prefix(const char *s, const char *const *names, int n, int *index) {
  int best = -1;
  *index = -1;
  for (int i = 0; names && i < n; i++) {
    const char *p = names[i];
    if (!p || !p[0]) continue;
    int k = 0;
    while (p[k] && s[k] && map_char(p[k]) == map_char(s[k])) k++;
    if (!p[k] && k > best) {
      best = k;
      *index = i;
    }
  }
  return best;
}

/* tag := "" | "_lin" | "_spl" | "_gcv" [ "_" DIGITS [ "." DIGITS ] ]; must consume all of s */
static int parse_tag(const char *s, dyn_ktx_element *e) {
  e->tag = DYN_TAG_STEP;
  e->cutoff_hz = -1;
  e->decimal_cutoff = 0;
  if (!*s) return 1;
  if (!strcmp(s, "_lin")) {
    e->tag = DYN_TAG_LIN;
    return 1;
  }
  if (!strcmp(s, "_spl")) {
    e->tag = DYN_TAG_SPL;
    return 1;
  }
  if (strncmp(s, "_gcv", 4) != 0) return 0;
  s += 4;
  e->tag = DYN_TAG_GCV;
  if (!*s) return 1; /* no number: cut-off -1, no smoothing */
  if (*s++ != '_' || !isdigit((unsigned char)*s)) return 0;
  const char *d = s;
  while (isdigit((unsigned char)*s)) s++;
  if (*s == '.') {
    s++;
    if (!isdigit((unsigned char)*s)) return 0;
    while (isdigit((unsigned char)*s)) s++;
    e->decimal_cutoff = 1;
  }
  if (*s) return 0;
  e->cutoff_hz = dyn_strtod(d, NULL);
  return isfinite(e->cutoff_hz);
}

/* after the prefix: the suffix (may be "") then a tag, nothing else */
static int suffix_then_tag(const char *rest, const char *suffix, dyn_ktx_element *e) {
  size_t n = strlen(suffix);
  if (strncmp(rest, suffix, n) != 0) return 0;
  return parse_tag(rest + n, e);
}

dyn_ktx_element dyn_ktx_classify(const char *name, const char *const *gencoord_names, int ngc,
                                 const char *const *segment_names, int nseg) {
  dyn_ktx_element e;
  memset(&e, 0, sizeof e);
  e.quantity = DYN_KTX_OTHER;
  e.index = -1;
  e.cutoff_hz = -1;
  if (!name) return e;

  /* Q, Q_vel, Q_acc, Q_torque, in this order, on the longest gencoord prefix */
  int gi, len = longest_prefix(name, gencoord_names, ngc, &gi);
  if (len > 0) {
    static const char *const qsuffix[] = {"", "_vel", "_acc", "_torque"};
    static const dyn_ktx_quantity qkind[] = {DYN_KTX_POS, DYN_KTX_VEL, DYN_KTX_ACC,
                                             DYN_KTX_Q_TORQUE};
    for (int k = 0; k < 4; k++) {
      if (suffix_then_tag(name + len, qsuffix[k], &e)) {
        e.quantity = qkind[k];
        e.index = gi;
        return e;
      }
    }
  }
  /* SEG_force, SEG_torque on the longest segment prefix */
  int si;
  len = longest_prefix(name, segment_names, nseg, &si);
  if (len > 0) {
    if (suffix_then_tag(name + len, "_force", &e)) {
      e.quantity = DYN_KTX_SEG_FORCE;
      e.index = si;
      return e;
    }
    if (suffix_then_tag(name + len, "_torque", &e)) {
      e.quantity = DYN_KTX_SEG_TORQUE;
      e.index = si;
      return e;
    }
  }
  memset(&e, 0, sizeof e);
  e.index = -1;
  e.cutoff_hz = -1;
  e.quantity = !strcmp(name, "time") ? DYN_KTX_TIME : DYN_KTX_OTHER;
  return e;
}

/* ---- reader ---------------------------------------------------------------------------- */

static int whole_number(const char *t, double *v) { return dyn_parse_number(t, v); }

static dyn_status read_count(dyn_lexer *lx, const char *key, int min, int max, int *v,
                             dyn_error *err) {
  dyn_status st = dyn_lex_read_int(lx, key, v, err);
  if (st != DYN_OK) return st;
  if (*v < min || *v > max) {
    return dyn_lex_error(lx, err, *v > max ? DYN_ERR_LIMIT : DYN_ERR_VALUE,
                         "expected %d <= \"%s\" <= %d, found %d", min, key, max, *v);
  }
  return DYN_OK;
}

static dyn_status read_header(dyn_lexer *lx, dyn_ktx *k, dyn_error *err) {
  int seen_f = 0, seen_e = 0, seen_o = 0;
  dyn_status st = DYN_OK;
  while (!(seen_f && seen_e && seen_o)) {
    const char *tok = dyn_lex_next(lx);
    if (!tok) {
      return dyn_error_set(err, DYN_ERR_MISSING, dyn_lex_file(lx), dyn_lex_line(lx),
                           "expected %s%s%s in the header, found end of file",
                           seen_f ? "" : "\"frames <n>\" ", seen_e ? "" : "\"elements <n>\" ",
                           seen_o ? "" : "\"otherdata <n>\"");
    }
    if (!strcmp(tok, "frames") || !strcmp(tok, "numframes")) {
      st = read_count(lx, "frames", 0, 0x7fffffff, &k->nframes, err);
      k->line_of_first_row = dyn_lex_line(lx); /* the frames line until a frame is read */
      seen_f = 1;
    } else if (!strcmp(tok, "elements") || !strcmp(tok, "numelements")) {
      st = read_count(lx, "elements", 1, MAX_ELEMENTS, &k->nelements, err);
      seen_e = 1;
    } else if (!strcmp(tok, "otherdata")) {
      st = read_count(lx, "otherdata", 0, 0x7fffffff, &k->otherdata, err);
      seen_o = 1;
    } else if (!strcmp(tok, "enforce_constraints")) {
      st = dyn_lex_read_bool(lx, "enforce_constraints", &k->enforce_constraints, err);
    } else {
      st = dyn_lex_error(lx, err, DYN_ERR_PARSE,
                         "expected frames, elements, otherdata or enforce_constraints, found "
                         "\"%s\"",
                         tok);
    }
    if (st != DYN_OK) return st;
  }
  return DYN_OK;
}

static dyn_status read_names(dyn_lexer *lx, dyn_ktx *k, const char *const *seg, int nseg,
                             dyn_error *err) {
  int n = k->nelements;
  k->names = calloc((size_t)n, sizeof *k->names);
  k->width = calloc((size_t)n, sizeof *k->width);
  k->offset = calloc((size_t)n, sizeof *k->offset);
  if (!k->names || !k->width || !k->offset) {
    return dyn_lex_error(lx, err, DYN_ERR_NOMEM, "out of memory");
  }
  for (int i = 0; i < n; i++) {
    const char *tok = dyn_lex_next(lx);
    if (!tok) {
      return dyn_error_set(err, DYN_ERR_DATA, dyn_lex_file(lx), dyn_lex_line(lx),
                           "expected %d element names (elements), found end of file after %d",
                           n, i);
    }
    double v;
    if (whole_number(tok, &v)) {
      return dyn_lex_error(lx, err, DYN_ERR_DATA,
                           "expected %d element names (elements), found the number \"%s\" after "
                           "%d names",
                           n, tok, i);
    }
    if (i == 0) k->line_of_names = dyn_lex_line(lx);
    k->names[i] = dyn_strdup(tok);
    if (!k->names[i]) return dyn_lex_error(lx, err, DYN_ERR_NOMEM, "out of memory");
    dyn_ktx_element e = dyn_ktx_classify(tok, NULL, 0, seg, nseg);
    k->width[i] = e.quantity == DYN_KTX_SEG_FORCE ? 6 : e.quantity == DYN_KTX_SEG_TORQUE ? 3 : 1;
    k->offset[i] = k->ncol;
    k->ncol += k->width[i];
  }
  return DYN_OK;
}

/* one frame per line; a short line ends the data */
static dyn_status read_frames(dyn_lexer *lx, dyn_ktx *k, dyn_error *err) {
  int want = k->nframes, ncol = k->ncol, cap = 0, got = 0;
  int tcol = -1;
  for (int i = 0; i < k->nelements; i++) {
    if (!strcmp(k->names[i], "time")) tcol = k->offset[i];
  }
  k->nframes = 0;
  const int frames_line = k->line_of_first_row;
  k->line_of_first_row = 0;
  double prev_t = 0;
  /* a frame may start on the line of the last name */
  int on_name_line = dyn_lex_more_on_line(lx);
  while (k->nframes < want) {
    int line;
    if (!on_name_line && dyn_lex_peek(lx, &line) == NULL) break; /* fewer frames: truncate */
    on_name_line = 0;
    long need = (long)(k->nframes + 1) * ncol;
    if (need > 0x7fffffffL || dyn_grow((void **)&k->data, &cap, (int)need, sizeof(double)) != 0) {
      return dyn_lex_error(lx, err, DYN_ERR_LIMIT, "too many values (%d frames of %d)",
                           k->nframes + 1, ncol);
    }
    double *row = k->data + (long)k->nframes * ncol;
    int row_line = 0;
    for (got = 0; got < ncol; got++) {
      const char *tok = dyn_lex_next(lx);
      if (got == 0) row_line = dyn_lex_line(lx);
      double v;
      if (!whole_number(tok, &v) || !isfinite(v)) {
        int el = 0;
        while (el + 1 < k->nelements && k->offset[el + 1] <= got) el++;
        return dyn_lex_error(lx, err, DYN_ERR_DATA,
                             "frame %d, value %d (element \"%s\"): expected a finite number, "
                             "found \"%s\"",
                             k->nframes + 1, got + 1, k->names[el], tok);
      }
      if (fabs(v) > DYN_IO_MAX_MAGNITUDE) { /* 1e300 would overflow the filters and splines */
        int el = 0;
        while (el + 1 < k->nelements && k->offset[el + 1] <= got) el++;
        return dyn_lex_error(lx, err, DYN_ERR_DATA,
                             "frame %d, value %d (element \"%s\"): expected a magnitude of at "
                             "most %g, found %s",
                             k->nframes + 1, got + 1, k->names[el], DYN_IO_MAX_MAGNITUDE, tok);
      }
      row[got] = v;
      if (got + 1 < ncol && !dyn_lex_more_on_line(lx)) {
        got++;
        break;
      }
    }
    if (got < ncol) {
      /* a short frame ends the data (docs/formats.md#ktx-layout), as in the Pipeline, which
         warned: so do we, with the counts and what is used */
      long rest = 0;
      while (dyn_lex_next(lx) != NULL) rest++;
      if (rest) {
        dyn_io_warn(&k->warning_list, &k->nwarning, dyn_lex_file(lx), row_line,
                    "frame %d has %d of %d numbers, which ends the data: %d of frames %d are "
                    "used, the %ld values after it are ignored",
                    k->nframes + 1, got, ncol, k->nframes, want, rest);
      } else {
        dyn_io_warn(&k->warning_list, &k->nwarning, dyn_lex_file(lx), row_line,
                    "frame %d has %d of %d numbers, which ends the data: %d of frames %d are used",
                    k->nframes + 1, got, ncol, k->nframes, want);
      }
      return DYN_OK;
    }
    if (dyn_lex_more_on_line(lx)) {
      const char *extra = dyn_lex_next(lx);
      return dyn_lex_error(lx, err, DYN_ERR_DATA,
                           "frame %d: expected %d numbers on the line, found more (\"%s\")",
                           k->nframes + 1, ncol, extra);
    }
    if (k->nframes == 0) k->line_of_first_row = row_line;
    if (tcol >= 0) {
      if (k->nframes > 0 && !(row[tcol] > prev_t)) {
        return dyn_error_set(err, DYN_ERR_DATA, dyn_lex_file(lx), row_line,
                             "frame %d: expected time > %.15g (strictly increasing), found %.15g",
                             k->nframes + 1, prev_t, row[tcol]);
      }
      prev_t = row[tcol];
    }
    k->nframes++;
  }
  if (k->nframes < want) {
    dyn_io_warn(&k->warning_list, &k->nwarning, dyn_lex_file(lx), frames_line,
                "frames %d, but the file has %d frames; the %d frames are used", want,
                k->nframes, k->nframes);
  }
  if (k->nframes == want) {
    const char *tok = dyn_lex_next(lx);
    if (tok) {
      return dyn_lex_error(lx, err, DYN_ERR_DATA,
                           "expected end of data after %d frames (frames), found \"%s\"", want,
                           tok);
    }
  }
  return DYN_OK;
}

dyn_status dyn_ktx_read(const char *path, const char *const *segment_names, int nsegment,
                        dyn_ktx *out, dyn_error *err) {
  dyn_error_clear(err);
  if (!out) return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "out is NULL");
  memset(out, 0, sizeof *out);
  if (!path) return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "path is NULL");
  if (nsegment < 0 || (nsegment > 0 && !segment_names)) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "segment_names/nsegment inconsistent");
  }
  dyn_lexer lx;
  dyn_status st = dyn_lex_open(&lx, path, DYN_LEX_PREPROCESS | DYN_LEX_DATA, err);
  if (st != DYN_OK) return st;
  dyn_ktx k;
  memset(&k, 0, sizeof k);
  k.enforce_constraints = 1;
  st = read_header(&lx, &k, err);
  if (st == DYN_OK) st = read_names(&lx, &k, segment_names, nsegment, err);
  if (st == DYN_OK) st = read_frames(&lx, &k, err);
  if (st == DYN_OK) {
    int counts[DYN_WARN_COUNT] = {0};
    dyn_pp_take_warnings(&lx.pp, counts, &k.warning_list, &k.nwarning);
  }
  dyn_lex_close(&lx);
  if (st != DYN_OK) {
    dyn_ktx_free(&k);
    return st;
  }
  *out = k;
  return DYN_OK;
}

void dyn_ktx_free(dyn_ktx *k) {
  if (!k) return;
  if (k->names) {
    for (int i = 0; i < k->nelements; i++) free(k->names[i]);
  }
  free(k->names);
  free(k->width);
  free(k->offset);
  free(k->data);
  free(k->warning_list);
  memset(k, 0, sizeof *k);
}

/* ---- writer (docs/formats.md#output-kinetics) ------------------------------------------------ */


dyn_status dyn_ktx_write(const char *path, const dyn_ktx *k, dyn_error *err) {
  dyn_error_clear(err);
  if (!path || !k) return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "path or kinetics is NULL");
  if (k->nelements < 1 || k->nframes < 0 || !k->names || !k->width ||
      (k->nframes > 0 && !k->data)) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "kinetics struct has inconsistent sizes");
  }
  int ncol = 0;
  for (int i = 0; i < k->nelements; i++) {
    if (!k->names[i] || !k->names[i][0] || strpbrk(k->names[i], " \t\r\n")) {
      return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0,
                           "element %d: expected a non-empty name without white space", i + 1);
    }
    if (k->width[i] != 1 && k->width[i] != 3 && k->width[i] != 6) {
      return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "element \"%s\": width %d not 1, 3, 6",
                           k->names[i], k->width[i]);
    }
    ncol += k->width[i];
  }
  if (ncol != k->ncol) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "ncol %d != sum of widths %d", k->ncol,
                         ncol);
  }
  for (long j = 0; j < (long)k->nframes * ncol; j++) {
    if (!isfinite(k->data[j])) {
      return dyn_error_set(err, DYN_ERR_VALUE, path, 0,
                           "frame %ld, value %ld: expected a finite value, found %g",
                           j / ncol + 1, j % ncol + 1, k->data[j]);
    }
  }
  dyn_atomic_file af;
  dyn_status st = dyn_atomic_open(&af, path, err);
  if (st != DYN_OK) return st;
  FILE *fp = af.fp;
  char *iobuf = dyn_io_file_buffer(&af, 4096 + (size_t)k->nelements * 64 +
                                            (size_t)k->nframes * (size_t)ncol * 26);
  if (!k->enforce_constraints) fputs("enforce_constraints no\n", fp);
  fprintf(fp, "frames %d\nelements %d\notherdata %d\n\n", k->nframes, k->nelements,
          k->otherdata);
  for (int i = 0; i < k->nelements; i++) {
    const char *nm = k->names[i];
    int brk = i + 1 == k->nelements || !strcmp(nm, "time") || strstr(nm, "_acc") != NULL;
    fputs(nm, fp);
    fputc(brk ? '\n' : ' ', fp);
  }
  /* one frame of text at a time, written with one fwrite */
  char *line = malloc((size_t)ncol * (DYN_FMT_DOUBLE_MAX + 1) + 1);
  if (!line) {
    dyn_atomic_abort(&af);
    free(iobuf);
    return dyn_error_set(err, DYN_ERR_NOMEM, path, 0, "out of memory");
  }
  for (int r = 0; r < k->nframes; r++) {
    char *p = line;
    for (int c = 0; c < ncol; c++) {
      p += dyn_fmt_double(p, DYN_FMT_DOUBLE_MAX + 1, k->data[(long)r * ncol + c]); /* exact */
      *p++ = c + 1 < ncol ? ' ' : '\n';
    }
    fwrite(line, 1, (size_t)(p - line), fp);
  }
  free(line);
  /* what dynsim writes, dynsim reads back: never more than the readers' data limit */
  if (af.direct == 0 && ftell(fp) > DYN_IO_MAX_DATA_BYTES) {
    dyn_atomic_abort(&af);
    free(iobuf);
    return dyn_error_set(err, DYN_ERR_LIMIT, path, 0,
                         "expected kinetics of at most %ld bytes (the readers' limit)",
                         (long)DYN_IO_MAX_DATA_BYTES);
  }
  st = dyn_atomic_commit(&af, err);
  free(iobuf); /* after the file is closed */
  return st;
}
