/* mot_write.c -- writer of the Pipeline output motion file (docs/formats.md#output-motion).
 *
 * Layout, header byte-identical to the 2005 Pipeline so SIMM-era tools read it:
 *   name <mot->name, or sd_motion when NULL/empty>
 *   datacolumns <ncol>
 *   datarows <nrow>
 *   range <first %lf> <last %lf>     time column if present and nrow > 0, else mot->range
 *                                    (has_range), else 0 and 0
 *   cursor 1.0 1.0 0.0
 *   keys m_key
 *   wrap
 *   enforce_loops no
 *   enforce_constraints no
 *   calc_derivatives <step_s %lf>
 *   endheader
 *   (blank line)
 *   <name>\t<name>\t...              every name followed by a TAB
 *   <value>\t<value>\t...            one row per line, every value followed by a TAB
 * dynsim deviation (docs/formats.md#output-motion PROP, STYLE F5): values are written with the
 * shortest of "%.15g" / "%.17g" that reads back to the identical double (so 0.01 stays "0.01", and
 * write -> read is exact, which also keeps a strictly increasing time column strictly
 * increasing), instead of the Pipeline's %12.7lf. Numbers are formatted in the C locale
 * (see dyn_fmt_number). Non-finite values are refused (DYN_ERR_VALUE) since no reader takes them.
 * Written through dyn_atomic_open/commit: the target is replaced only on success.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "dynsim_io.h"
#include "io/io_internal.h"

int dyn_motion_find_column(const dyn_motion *mot, const char *name) {
  if (!mot || !name || !mot->colnames) return -1;
  int found = -1;
  for (int i = 0; i < mot->ncol; i++) {
    if (mot->colnames[i] && !strcmp(mot->colnames[i], name)) {
      if (found >= 0) return -2; /* ambiguous */
      found = i;
    }
  }
  if (found >= 0) return found;
  /* name#k: the k-th column called name */
  const char *hash = strrchr(name, '#');
  if (!hash || hash == name || !hash[1]) return -1;
  char *end;
  long k = strtol(hash + 1, &end, 10);
  if (*end || k < 1) return -1;
  size_t len = (size_t)(hash - name);
  for (int i = 0; i < mot->ncol; i++) {
    if (mot->colnames[i] && strlen(mot->colnames[i]) == len &&
        !memcmp(mot->colnames[i], name, len) && --k == 0) {
      return i;
    }
  }
  return -1;
}

char *dyn_io_file_buffer(dyn_atomic_file *af, size_t want) {
  if (af->direct != 0 || want <= BUFSIZ) return NULL;
  const size_t size = want < ((size_t)1 << 14) ? want : ((size_t)1 << 14);
  char *buf = malloc(size);
  if (buf && setvbuf(af->fp, buf, _IOFBF, size) != 0) {
    free(buf);
    return NULL;
  }
  return buf;
}

dyn_status dyn_motion_write(const char *path, const dyn_motion *mot, double step_s,
                            dyn_error *err) {
  dyn_error_clear(err);
  if (!path || !mot) return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "path or motion is NULL");
  if (mot->ncol < 0 || mot->nrow < 0 || (mot->ncol > 0 && !mot->colnames) ||
      (mot->ncol > 0 && mot->nrow > 0 && !mot->data)) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "motion has inconsistent sizes");
  }
  if (mot->name && strpbrk(mot->name, "\r\n")) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "motion name contains a line break");
  }
  for (int c = 0; c < mot->ncol; c++) {
    if (!mot->colnames[c] || !mot->colnames[c][0] || strpbrk(mot->colnames[c], " \t\r\n")) {
      return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0,
                           "column %d: expected a non-empty name without white space", c + 1);
    }
  }
  for (long k = 0; k < (long)mot->nrow * mot->ncol; k++) {
    if (!isfinite(mot->data[k])) {
      return dyn_error_set(err, DYN_ERR_VALUE, path, 0,
                           "row %ld, column \"%s\": expected a finite value, found %g",
                           k / mot->ncol + 1, mot->colnames[k % mot->ncol], mot->data[k]);
    }
  }
  if (!isfinite(step_s)) {
    return dyn_error_set(err, DYN_ERR_BAD_ARG, path, 0, "step_s is not finite");
  }

  /* range: first and last time if there is a time column, else the struct's */
  double r0 = 0, r1 = 0;
  int tc = dyn_motion_find_column(mot, "time");
  if (tc >= 0 && mot->nrow > 0) {
    r0 = mot->data[tc];
    r1 = mot->data[(long)(mot->nrow - 1) * mot->ncol + tc];
  } else if (mot->has_range) {
    r0 = mot->range[0];
    r1 = mot->range[1];
  }

  dyn_atomic_file af;
  dyn_status st = dyn_atomic_open(&af, path, err);
  if (st != DYN_OK) return st;
  FILE *fp = af.fp;
  /* writes of up to 16 KiB (dyn_io_file_buffer): header, names, values of <= 25 characters */
  char *iobuf = dyn_io_file_buffer(&af, 4096 + (size_t)mot->ncol * 64 +
                                            (size_t)mot->nrow * (size_t)mot->ncol * 26);
  char a[64], b[64];
  fprintf(fp, "name %s\n", mot->name && mot->name[0] ? mot->name : "sd_motion");
  fprintf(fp, "datacolumns %d\ndatarows %d\n", mot->ncol, mot->nrow);
  dyn_fmt_number(a, sizeof a, "%f", r0);
  dyn_fmt_number(b, sizeof b, "%f", r1);
  fprintf(fp, "range %s %s\n", a, b);
  fputs("cursor 1.0 1.0 0.0\nkeys m_key\nwrap\nenforce_loops no\nenforce_constraints no\n", fp);
  dyn_fmt_number(a, sizeof a, "%f", step_s);
  fprintf(fp, "calc_derivatives %s\nendheader\n\n", a);
  for (int c = 0; c < mot->ncol; c++) {
    fputs(mot->colnames[c], fp);
    fputc('\t', fp);
  }
  fputc('\n', fp);
  /* one row of text at a time, written with one fwrite */
  char *line = malloc((size_t)mot->ncol * (DYN_FMT_DOUBLE_MAX + 1) + 2);
  if (!line) {
    dyn_atomic_abort(&af);
    free(iobuf);
    return dyn_error_set(err, DYN_ERR_NOMEM, path, 0, "out of memory");
  }
  for (int r = 0; r < mot->nrow; r++) {
    char *p = line;
    for (int c = 0; c < mot->ncol; c++) {
      /* lossless, F5 */
      p += dyn_fmt_double(p, DYN_FMT_DOUBLE_MAX + 1, mot->data[(long)r * mot->ncol + c]);
      *p++ = '\t';
    }
    *p++ = '\n';
    fwrite(line, 1, (size_t)(p - line), fp);
    /* what dynsim writes, dynsim reads back: never more than the readers' data limit */
    if (af.direct == 0 && (r & 1023) == 1023 && ftell(fp) > DYN_IO_MAX_DATA_BYTES) {
      free(line);
      dyn_atomic_abort(&af);
      free(iobuf);
      return dyn_error_set(err, DYN_ERR_LIMIT, path, 0,
                           "expected a motion of at most %ld bytes (the readers' limit), found "
                           "more after row %d of %d",
                           (long)DYN_IO_MAX_DATA_BYTES, r + 1, mot->nrow);
    }
  }
  free(line);
  if (af.direct == 0 && ftell(fp) > DYN_IO_MAX_DATA_BYTES) {
    dyn_atomic_abort(&af);
    free(iobuf);
    return dyn_error_set(err, DYN_ERR_LIMIT, path, 0,
                         "expected a motion of at most %ld bytes (the readers' limit)",
                         (long)DYN_IO_MAX_DATA_BYTES);
  }
  st = dyn_atomic_commit(&af, err);
  free(iobuf); /* after the file is closed */
  return st;
}

void dyn_motion_free(dyn_motion *mot) {
  if (!mot) return;
  free(mot->name);
  if (mot->colnames) {
    for (int i = 0; i < mot->ncol; i++) free(mot->colnames[i]);
  }
  free(mot->colnames);
  free(mot->data);
  free(mot->warning_list);
  memset(mot, 0, sizeof *mot);
}
