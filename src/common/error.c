/* error.c -- status strings, error filling, version, atomic output. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdint.h>
#include <locale.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "dyn_internal.h"
#include "dynsim_io.h"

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

/* ---- outputs: temporaries registered for signal cleanup, batches, special files ---------- */

/* Live temporary files, so that a signal handler can remove them (async-signal-safe: a slot is
 * claimed with an atomic exchange, filled, then marked ready; the handler only reads ready
 * slots and calls unlink). A process with more live temporaries than slots still works; the
 * extra ones are just not removed on a signal. */
#define DYN_TMP_SLOTS 64
static char tmp_slot_path[DYN_TMP_SLOTS][4096];
static volatile int tmp_slot_state[DYN_TMP_SLOTS]; /* 0 free, 1 filling, 2 ready */

static int tmp_register(const char *path) {
  for (int i = 0; i < DYN_TMP_SLOTS; i++) {
    if (__sync_bool_compare_and_swap(&tmp_slot_state[i], 0, 1)) {
      snprintf(tmp_slot_path[i], sizeof tmp_slot_path[i], "%s", path);
      __sync_synchronize();
      tmp_slot_state[i] = 2;
      return i;
    }
  }
  return -1;
}

static void tmp_unregister(int slot) {
  if (slot < 0 || slot >= DYN_TMP_SLOTS) return;
  __sync_synchronize();
  tmp_slot_state[slot] = 0;
}

void dyn_output_remove_temporaries(void) {
  for (int i = 0; i < DYN_TMP_SLOTS; i++) {
    if (tmp_slot_state[i] == 2) unlink(tmp_slot_path[i]);
  }
}

/* The calling thread's open batch: committed files wait here until dyn_output_batch_end. */
typedef struct pending_output {
  char tmp[4096], path[4096];
  int slot;
} pending_output;
static __thread int batch_depth;
static __thread int batch_n, batch_cap;
static __thread pending_output *batch_list;

void dyn_output_batch_begin(void) { batch_depth++; }

dyn_status dyn_output_batch_end(int commit, dyn_error *err) {
  if (batch_depth <= 0) return DYN_OK;
  if (--batch_depth > 0) return DYN_OK; /* nested: the outermost end decides */
  dyn_status st = DYN_OK;
  int i = 0;
  for (; commit && i < batch_n; i++) {
    if (rename(batch_list[i].tmp, batch_list[i].path) != 0) {
      st = dyn_error_set(err, DYN_ERR_IO, batch_list[i].path, 0,
                         "cannot rename output into place: %s", strerror(errno));
      break;
    }
    tmp_unregister(batch_list[i].slot);
  }
  for (; i < batch_n; i++) {
    unlink(batch_list[i].tmp);
    tmp_unregister(batch_list[i].slot);
  }
  free(batch_list);
  batch_list = NULL;
  batch_n = batch_cap = 0;
  return st;
}

const char *dyn_output_kind(const char *path) {
  struct stat s;
  if (!strcmp(path, "-")) return NULL;
  if (lstat(path, &s) != 0) return NULL; /* does not exist yet */
  if (S_ISLNK(s.st_mode) && stat(path, &s) != 0) return NULL; /* dangling: replaced */
  if (S_ISREG(s.st_mode) || S_ISCHR(s.st_mode)) return NULL;
  if (S_ISDIR(s.st_mode)) return "a directory";
  if (S_ISFIFO(s.st_mode)) return "a FIFO";
  if (S_ISBLK(s.st_mode)) return "a block device";
  if (S_ISSOCK(s.st_mode)) return "a socket";
  return "not a regular file";
}

static int same_output_path(const char *a, const char *b) {
  if (!strcmp(a, b)) return 1;
  struct stat sa, sb;
  if (stat(a, &sa) == 0 && stat(b, &sb) == 0) {
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  }
  /* not there yet: compare the resolved directories and the names */
  char da[PATH_MAX], db[PATH_MAX], ra[PATH_MAX], rb[PATH_MAX];
  const char *na = strrchr(a, '/'), *nb = strrchr(b, '/');
  snprintf(da, sizeof da, "%.*s", na ? (int)(na - a) + 1 : 1, na ? a : ".");
  snprintf(db, sizeof db, "%.*s", nb ? (int)(nb - b) + 1 : 1, nb ? b : ".");
  if (!realpath(da, ra) || !realpath(db, rb)) return 0;
  return !strcmp(ra, rb) && !strcmp(na ? na + 1 : a, nb ? nb + 1 : b);
}

dyn_status dyn_output_check(const char *out, const char *const *inputs, int ninputs,
                            dyn_error *err) {
  if (!out) return dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "NULL output path");
  if (!strcmp(out, "-")) return DYN_OK;
  const char *kind = dyn_output_kind(out);
  if (kind) {
    return dyn_error_set(err, DYN_ERR_IO, out, 0,
                         "expected a regular file or a character device as output, found %s",
                         kind);
  }
  struct stat so, si;
  if (stat(out, &so) != 0 || S_ISCHR(so.st_mode)) return DYN_OK; /* new file, or a device */
  for (int i = 0; i < ninputs; i++) {
    if (inputs && inputs[i] && stat(inputs[i], &si) == 0 && si.st_dev == so.st_dev &&
        si.st_ino == so.st_ino) {
      return dyn_error_set(err, DYN_ERR_BAD_ARG, out, 0,
                           "refusing to overwrite an input file with an output");
    }
  }
  return DYN_OK;
}

dyn_status dyn_output_check_distinct(const char *const *outs, int n, dyn_error *err) {
  for (int i = 0; i < n; i++) {
    for (int j = 0; j < i; j++) {
      if (outs[i] && outs[j] && strcmp(outs[i], "-") && same_output_path(outs[i], outs[j])) {
        return dyn_error_set(err, DYN_ERR_DUPLICATE, outs[i], 0,
                             "two outputs are the same file (\"%s\" and \"%s\")", outs[j],
                             outs[i]);
      }
    }
  }
  return DYN_OK;
}

dyn_status dyn_atomic_open(dyn_atomic_file *af, const char *path, dyn_error *err) {
  memset(af, 0, sizeof *af);
  af->slot = -1;
  if (strlen(path) + 32 >= sizeof af->tmp_path) {
    return dyn_error_set(err, DYN_ERR_IO, path, 0, "output path too long");
  }
  snprintf(af->path, sizeof af->path, "%s", path);
  if (!strcmp(path, "-")) { /* standard output, written directly */
    af->fp = stdout;
    af->direct = 2;
    return DYN_OK;
  }
  const char *kind = dyn_output_kind(path);
  if (kind) {
    return dyn_error_set(err, DYN_ERR_IO, path, 0,
                         "expected a regular file or a character device as output, found %s",
                         kind);
  }
  struct stat s, ls;
  char real[PATH_MAX];
  int is_link = lstat(path, &ls) == 0 && S_ISLNK(ls.st_mode);
  if (is_link && realpath(path, real) && strlen(real) + 32 < sizeof af->tmp_path) {
    /* a link is written through (the link stays); /dev/stdout -> /proc/self/fd/1 directly */
    if (!strncmp(real, "/proc/", 6)) {
      af->fp = fopen(path, "w");
      if (!af->fp) {
        return dyn_error_set(err, DYN_ERR_IO, path, 0, "cannot open output: %s",
                             strerror(errno));
      }
      af->direct = 1;
      return DYN_OK;
    }
    snprintf(af->path, sizeof af->path, "%s", real);
    path = af->path;
  }
  if (stat(path, &s) == 0 && S_ISCHR(s.st_mode)) { /* /dev/null, /dev/tty: write directly */
    af->fp = fopen(path, "w");
    if (!af->fp) {
      return dyn_error_set(err, DYN_ERR_IO, path, 0, "cannot open output device: %s",
                           strerror(errno));
    }
    af->direct = 1;
    return DYN_OK;
  }
  for (int i = 0; i < batch_n; i++) {
    if (same_output_path(batch_list[i].path, path)) {
      return dyn_error_set(err, DYN_ERR_DUPLICATE, path, 0,
                           "two outputs of this run are the same file");
    }
  }
  /* O_EXCL on a fresh name: the mode is 0666 less the umask, as for any new file */
  int fd = -1;
  unsigned long r = (unsigned long)getpid() * 2654435761u ^ (unsigned long)(uintptr_t)af;
  for (int k = 0; k < 100 && fd < 0; k++) {
    r = r * 6364136223846793005u + 1442695040888963407u;
    snprintf(af->tmp_path, sizeof af->tmp_path, "%.4000s.tmp%06lx", path, (r >> 24) & 0xffffff);
    fd = open(af->tmp_path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    af->tmp_path[0] = '\0';
    return dyn_error_set(err, DYN_ERR_IO, path, 0, "cannot create output file: %s",
                         strerror(errno));
  }
  af->slot = tmp_register(af->tmp_path);
  af->fp = fdopen(fd, "w");
  if (!af->fp) {
    close(fd);
    unlink(af->tmp_path);
    tmp_unregister(af->slot);
    return dyn_error_set(err, DYN_ERR_IO, path, 0, "cannot open output file: %s",
                         strerror(errno));
  }
  return DYN_OK;
}

dyn_status dyn_atomic_commit(dyn_atomic_file *af, dyn_error *err) {
  if (!af->fp) return dyn_error_set(err, DYN_ERR_INTERNAL, af->path, 0, "file not open");
  int bad = ferror(af->fp) != 0;
  if (fflush(af->fp) != 0) bad = 1;
  int e = errno;
  if (af->direct == 2) {
    af->fp = NULL;
    return bad ? dyn_error_set(err, DYN_ERR_IO, "-", 0, "write to standard output failed: %s",
                               strerror(e))
               : DYN_OK;
  }
  if (fclose(af->fp) != 0) bad = 1, e = errno;
  af->fp = NULL;
  if (af->direct) {
    return bad ? dyn_error_set(err, DYN_ERR_IO, af->path, 0, "write failed: %s", strerror(e))
               : DYN_OK;
  }
  if (bad) {
    unlink(af->tmp_path);
    tmp_unregister(af->slot);
    return dyn_error_set(err, DYN_ERR_IO, af->path, 0, "write failed: %s", strerror(e));
  }
  if (batch_depth > 0) { /* renamed with the rest of the batch */
    if (batch_n == batch_cap) {
      int cap = batch_cap ? 2 * batch_cap : 8;
      pending_output *nl = realloc(batch_list, sizeof *nl * (size_t)cap);
      if (!nl) {
        unlink(af->tmp_path);
        tmp_unregister(af->slot);
        return dyn_error_set(err, DYN_ERR_NOMEM, af->path, 0, "out of memory");
      }
      batch_list = nl;
      batch_cap = cap;
    }
    pending_output *p = &batch_list[batch_n++];
    snprintf(p->tmp, sizeof p->tmp, "%s", af->tmp_path);
    snprintf(p->path, sizeof p->path, "%s", af->path);
    p->slot = af->slot;
    return DYN_OK;
  }
  if (rename(af->tmp_path, af->path) != 0) {
    e = errno;
    unlink(af->tmp_path);
    tmp_unregister(af->slot);
    return dyn_error_set(err, DYN_ERR_IO, af->path, 0, "cannot rename output into place: %s",
                         strerror(e));
  }
  tmp_unregister(af->slot);
  return DYN_OK;
}

void dyn_atomic_abort(dyn_atomic_file *af) {
  if (af->fp && af->direct != 2) fclose(af->fp);
  if (af->fp == stdout) fflush(stdout);
  af->fp = NULL;
  if (!af->direct && af->tmp_path[0]) {
    unlink(af->tmp_path);
    tmp_unregister(af->slot);
  }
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

int dyn_parse_number(const char *tok, double *v) {
  /* the one number grammar of every reader: [+-] digits [. [digits]] | [+-] . digits, then an
     optional exponent e|E [+-] digits; nothing else in the token (no hex, inf, nan, blanks) */
  const char *p = tok;
  if (*p == '+' || *p == '-') p++;
  int digits = 0;
  while (*p >= '0' && *p <= '9') p++, digits++;
  if (*p == '.') {
    p++;
    while (*p >= '0' && *p <= '9') p++, digits++;
  }
  if (!digits) return 0;
  if (*p == 'e' || *p == 'E') {
    p++;
    if (*p == '+' || *p == '-') p++;
    if (!(*p >= '0' && *p <= '9')) return 0;
    while (*p >= '0' && *p <= '9') p++;
  }
  if (*p) return 0;
  char *end;
  double x = dyn_strtod(tok, &end);
  if (end != p) return 0;
  *v = x;
  return 1;
}
