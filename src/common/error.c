/* error.c -- status strings, error filling, version, atomic output. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <locale.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "dyn_internal.h"

int dyn_version_number(void) { return DYN_VERSION_NUMBER; }
const char *dyn_version_string(void) { return DYN_VERSION_STRING; }

const char *dyn_status_string(dyn_status code) {
  switch (code) {
#define DYN_STATUS_TEXT_(name, value, text) \
  case name:                                \
    return text;
    DYN_STATUS_LIST(DYN_STATUS_TEXT_)
#undef DYN_STATUS_TEXT_
  }
  return "unknown status";
}

const char *dyn_status_name(dyn_status code) {
  switch (code) {
#define DYN_STATUS_NAME_(name, value, text) \
  case name:                                \
    return #name;
    DYN_STATUS_LIST(DYN_STATUS_NAME_)
#undef DYN_STATUS_NAME_
  }
  return "DYN_UNKNOWN";
}

void dyn_error_clear(dyn_error *err) {
  if (!err) return;
  err->code = DYN_OK;
  err->file[0] = '\0';
  err->line = 0;
  err->message[0] = '\0';
}

void dyn_error_copy(dyn_error *dst, const dyn_error *src) {
  if (!dst) return;
  if (!src) {
    dyn_error_clear(dst);
    return;
  }
  if (dst != src) memcpy(dst, src, sizeof *dst);
}

dyn_status dyn_error_vset(dyn_error *err, dyn_status code, const char *file, int line,
                          const char *fmt, va_list ap) {
  if (!err) return code;
  err->code = code;
  snprintf(err->file, sizeof err->file, "%s", file ? file : "");
  err->line = line;
  vsnprintf(err->message, sizeof err->message, fmt, ap);
  return code;
}

dyn_status dyn_error_set(dyn_error *err, dyn_status code, const char *file, int line,
                         const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  dyn_error_vset(err, code, file, line, fmt, ap);
  va_end(ap);
  return code;
}

char *dyn_strdup(const char *s) {
  if (!s) return NULL;
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

dyn_status dyn_atomic_open(dyn_atomic_file *af, const char *path, dyn_error *err) {
  memset(af, 0, sizeof *af);
  if (strlen(path) + 32 >= sizeof af->tmp_path) {
    return dyn_error_set(err, DYN_ERR_IO, path, 0, "output path too long");
  }
  snprintf(af->path, sizeof af->path, "%s", path);
  /* a fresh name next to the target, created with O_EXCL (never an existing file) and mode
     0666 less the process umask, which the kernel applies (no umask() calls: they would race
     with other threads creating files) */
  static __thread unsigned long counter = 0;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; attempt++) {
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    unsigned long tag = (unsigned long)ts.tv_nsec ^ ((unsigned long)(size_t)af << 8) ^ ++counter;
    snprintf(af->tmp_path, sizeof af->tmp_path, "%s.tmp%ld.%08lx", path, (long)getpid(),
             tag & 0xffffffffUL);
    fd = open(af->tmp_path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    af->tmp_path[0] = '\0';
    return dyn_error_set(err, DYN_ERR_IO, path, 0, "cannot create output file: %s",
                         strerror(errno));
  }
  af->fp = fdopen(fd, "w");
  if (!af->fp) {
    close(fd);
    unlink(af->tmp_path);
    return dyn_error_set(err, DYN_ERR_IO, path, 0, "cannot open output file: %s",
                         strerror(errno));
  }
  return DYN_OK;
}

dyn_status dyn_atomic_commit(dyn_atomic_file *af, dyn_error *err) {
  if (!af->fp) return dyn_error_set(err, DYN_ERR_INTERNAL, af->path, 0, "file not open");
  int bad = ferror(af->fp) != 0;
  if (fflush(af->fp) != 0) bad = 1;
  if (fclose(af->fp) != 0) bad = 1;
  af->fp = NULL;
  if (bad) {
    unlink(af->tmp_path);
    return dyn_error_set(err, DYN_ERR_IO, af->path, 0, "write failed: %s", strerror(errno));
  }
  if (rename(af->tmp_path, af->path) != 0) {
    int e = errno;
    unlink(af->tmp_path);
    return dyn_error_set(err, DYN_ERR_IO, af->path, 0, "cannot rename output into place: %s",
                         strerror(e));
  }
  return DYN_OK;
}

void dyn_atomic_abort(dyn_atomic_file *af) {
  if (af->fp) {
    fclose(af->fp);
    af->fp = NULL;
  }
  if (af->tmp_path[0]) unlink(af->tmp_path);
}

double dyn_strtod(const char *s, char **end) {
  /* strtod honours LC_NUMERIC; the library never calls setlocale, but a host program may.
     Parse in the C locale through a private locale object when available. */
#if defined(__GLIBC__)
  static __thread locale_t cloc = (locale_t)0; /* per-thread cache, created once */
  if (!cloc) cloc = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
  if (cloc) return strtod_l(s, end, cloc);
#endif
  return strtod(s, end);
}
