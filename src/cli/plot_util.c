/* plot_util.c -- see plot_util.h. */
#define _POSIX_C_SOURCE 200809L

#include "plot_util.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dynsim_io.h"

/* ---- tables ---------------------------------------------------------------------------- */

static char *dup_str(const char *s) {
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

static char *file_label(const char *path) {
  const char *b = strrchr(path, '/');
  b = b ? b + 1 : path;
  char *l = dup_str(b);
  if (!l) return NULL;
  char *dot = strrchr(l, '.');
  if (dot && dot != l) *dot = '\0';
  return l;
}

const char *cli_extension(const char *path, char *buf, size_t n) {
  const char *b = strrchr(path, '/');
  b = b ? b + 1 : path;
  const char *dot = strrchr(b, '.');
  size_t i = 0;
  if (dot && n > 0) {
    for (dot++; *dot && i + 1 < n; dot++, i++) {
      buf[i] = (char)((*dot >= 'A' && *dot <= 'Z') ? *dot - 'A' + 'a' : *dot);
    }
  }
  if (n > 0) buf[i] = '\0';
  return buf;
}

static dyn_status read_ktx(const char *path, plot_table *t, dyn_error *err) {
  dyn_ktx k;
  dyn_status st = dyn_ktx_read(path, NULL, 0, &k, err);
  if (st != DYN_OK) return st;
  t->ncol = k.ncol;
  t->nrow = k.nframes;
  t->names = calloc((size_t)k.ncol, sizeof *t->names);
  t->data = k.data;
  k.data = NULL;
  if (!t->names) {
    dyn_ktx_free(&k);
    return DYN_ERR_NOMEM;
  }
  /* elements wider than one number (<seg>_force, <seg>_torque) get _1.._n suffixes */
  for (int e = 0; e < k.nelements; e++) {
    for (int j = 0; j < k.width[e]; j++) {
      char buf[256];
      if (k.width[e] == 1) snprintf(buf, sizeof buf, "%s", k.names[e]);
      else snprintf(buf, sizeof buf, "%s_%d", k.names[e], j + 1);
      t->names[k.offset[e] + j] = dup_str(buf);
    }
  }
  dyn_ktx_free(&k);
  return DYN_OK;
}

static dyn_status read_mot(const char *path, plot_table *t, dyn_error *err) {
  dyn_motion m;
  dyn_status st = dyn_motion_read(path, &m, err);
  if (st != DYN_OK) return st;
  t->ncol = m.ncol;
  t->nrow = m.nrow;
  t->names = m.colnames;
  t->data = m.data;
  t->in_degrees = m.in_degrees;
  m.colnames = NULL;
  m.data = NULL;
  m.ncol = 0;
  dyn_motion_free(&m);
  return DYN_OK;
}

dyn_status plot_table_read(const char *path, plot_table *t, dyn_error *err) {
  memset(t, 0, sizeof *t);
  t->path = path;
  t->in_degrees = 1;
  char ext[16];
  cli_extension(path, ext, sizeof ext);
  dyn_status st = !strcmp(ext, "ktx") ? read_ktx(path, t, err) : read_mot(path, t, err);
  if (st != DYN_OK) {
    plot_table_free(t);
    return st;
  }
  t->label = file_label(path);
  t->itime = plot_table_find(t, "time");
  if (t->itime < 0 || t->nrow < 1) {
    if (err) {
      memset(err, 0, sizeof *err);
      err->code = DYN_ERR_DATA;
      snprintf(err->file, sizeof err->file, "%s", path);
      snprintf(err->message, sizeof err->message, "%s",
               t->itime < 0 ? "expected a \"time\" column to plot against, found none"
                            : "expected at least one data row, found none");
    }
    plot_table_free(t);
    return DYN_ERR_DATA;
  }
  return DYN_OK;
}

void plot_table_free(plot_table *t) {
  if (!t) return;
  if (t->names) {
    for (int i = 0; i < t->ncol; i++) free(t->names[i]);
  }
  free(t->names);
  free(t->data);
  free(t->label);
  memset(t, 0, sizeof *t);
}

int plot_table_find(const plot_table *t, const char *name) {
  for (int i = 0; i < t->ncol; i++) {
    if (t->names[i] && !strcmp(t->names[i], name)) return i;
  }
  return -1;
}

/* ---- units ----------------------------------------------------------------------------- */

static int ends_with(const char *s, const char *suf) {
  size_t n = strlen(s), k = strlen(suf);
  return n > k && !strcmp(s + n - k, suf);
}

/* t has a column "<base><suffix>" where base is the first nbase chars of a name */
static int has_companion(const plot_table *t, const char *base, size_t nbase, const char *suffix) {
  char buf[512];
  if (nbase + strlen(suffix) + 1 > sizeof buf) return 0;
  memcpy(buf, base, nbase);
  strcpy(buf + nbase, suffix);
  return plot_table_find(t, buf) >= 0;
}

/* length of name without a kinetics-file tag (_gcv, _gcv_<n>, _spl, _lin, _step; spec §6.2) */
static size_t untagged_length(const char *name) {
  size_t n = strlen(name);
  const char *tags[] = {"_spl", "_lin", "_step", "_gcv"};
  const char *g = strstr(name, "_gcv_");
  if (g && strspn(g + 5, "0123456789.") == strlen(g + 5) && g[5]) return (size_t)(g - name);
  for (int i = 0; i < 4; i++) {
    if (ends_with(name, tags[i])) return n - strlen(tags[i]);
  }
  return n;
}

/* The rules follow the column names written by src/tools (run_forward.c, run_inverse.c,
 * run_output.c): <q>, <q>_vel, <q>_acc, <q>_torque, <m> (activation), <m>_frc, <m>_len,
 * <m>_fib_len, <m>_fib_vel, <m>_ma_<q>, <m>_torque_<q>, <q>_musc_torque,
 * <joint>_reaction_*, <joint>_resultant_*. A bare name is a muscle activation when the file
 * also has <name>_frc, _len, _fib_len or _exc (every muscle output is per muscle), otherwise a
 * gencoord; gencoords are taken as rotational (the kick has no translational one). */
plot_unit plot_unit_of(const plot_table *t, int icol) {
  const char *s = t->names[icol];
  if (!strcmp(s, "time")) return PU_TIME;
  if (strstr(s, "_reaction_") || strstr(s, "_resultant_") || ends_with(s, "_reaction")) {
    return strstr(s, "_torque") || strstr(s, "_moment") ? PU_TORQUE : PU_FORCE;
  }
  if (ends_with(s, "_torque") || strstr(s, "_torque_") || ends_with(s, "_moment")) return PU_TORQUE;
  if (ends_with(s, "_frc") || ends_with(s, "_force")) return PU_FORCE;
  if (ends_with(s, "_exc") || ends_with(s, "_excitation") || ends_with(s, "_act") ||
      ends_with(s, "_activation")) {
    return PU_ACTIVATION;
  }
  if (ends_with(s, "_len") || strstr(s, "_ma_")) return PU_LENGTH;
  if (ends_with(s, "_fib_vel")) return PU_SPEED;
  size_t n = untagged_length(s);
  if (n > 4 && !strncmp(s + n - 4, "_vel", 4)) return PU_ANGVEL;
  if (n > 4 && !strncmp(s + n - 4, "_acc", 4)) return PU_ANGACC;
  if (has_companion(t, s, n, "_frc") || has_companion(t, s, n, "_len") ||
      has_companion(t, s, n, "_fib_len") || has_companion(t, s, n, "_exc")) {
    return PU_ACTIVATION;
  }
  return PU_ANGLE;
}

const char *plot_unit_text(plot_unit u, int in_degrees) {
  switch (u) {
    case PU_TIME: return "s";
    case PU_ANGLE: return in_degrees ? "deg" : "rad";
    case PU_ANGVEL: return in_degrees ? "deg/s" : "rad/s";
    case PU_ANGACC: return in_degrees ? "deg/s^2" : "rad/s^2";
    case PU_TORQUE: return "N m";
    case PU_FORCE: return "N";
    case PU_ACTIVATION: return "-";
    case PU_LENGTH: return "m";
    case PU_SPEED: return "m/s";
    default: return "";
  }
}

const char *plot_unit_quantity(plot_unit u) {
  switch (u) {
    case PU_TIME: return "time";
    case PU_ANGLE: return "joint angle";
    case PU_ANGVEL: return "angular velocity";
    case PU_ANGACC: return "angular acceleration";
    case PU_TORQUE: return "joint moment";
    case PU_FORCE: return "force";
    case PU_ACTIVATION: return "activation";
    case PU_LENGTH: return "length";
    case PU_SPEED: return "fiber velocity";
    default: return "value";
  }
}

/* ---- subprocesses ---------------------------------------------------------------------- */

int cli_find_program(const char *name, char *buf, size_t n) {
  const char *path = getenv("PATH");
  if (!path || !*path) path = "/usr/bin:/bin";
  while (*path) {
    size_t len = strcspn(path, ":");
    if (len > 0 && len + strlen(name) + 2 <= n) {
      memcpy(buf, path, len);
      buf[len] = '/';
      strcpy(buf + len + 1, name);
      if (access(buf, X_OK) == 0) return 1;
    }
    path += len;
    if (*path == ':') path++;
  }
  return 0;
}

static int wait_status(int pid) {
  int status;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int cli_run_program(char *const argv[], int keep_stdout) {
  fflush(NULL);
  pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    if (!keep_stdout) {
      int fd = open("/dev/null", O_WRONLY);
      if (fd >= 0) dup2(fd, 1);
    }
    execv(argv[0], argv);
    _exit(127);
  }
  return wait_status(pid);
}

FILE *cli_popen_write(char *const argv[], int *pid) {
  int fds[2];
  fflush(NULL);
  if (pipe(fds) < 0) return NULL;
  pid_t p = fork();
  if (p < 0) {
    close(fds[0]);
    close(fds[1]);
    return NULL;
  }
  if (p == 0) {
    dup2(fds[0], 0);
    close(fds[0]);
    close(fds[1]);
    int fd = open("/dev/null", O_WRONLY);
    if (fd >= 0) dup2(fd, 1);
    execv(argv[0], argv);
    _exit(127);
  }
  close(fds[0]);
  *pid = (int)p;
  return fdopen(fds[1], "wb");
}

int cli_pclose_wait(FILE *f, int pid) {
  fclose(f);
  return wait_status(pid);
}

/* ---- atomic outputs -------------------------------------------------------------------- */

int cli_tmp_output(const char *out, char *tmp, size_t n) {
  const char *slash = strrchr(out, '/');
  size_t ndir = slash ? (size_t)(slash - out) + 1 : 0;
  const char *base = out + ndir;
  char ext[16];
  cli_extension(out, ext, sizeof ext);
  for (int k = 0; k < 100; k++) {
    int len = snprintf(tmp, n, "%.*s.%s.tmp%ld-%d%s%s", (int)ndir, out, base, (long)getpid(), k,
                       ext[0] ? "." : "", ext);
    if (len < 0 || (size_t)len >= n) {
      errno = ENAMETOOLONG;
      return -1;
    }
    int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd >= 0) {
      close(fd);
      return 0;
    }
    if (errno != EEXIST) return -1;
  }
  return -1;
}

int cli_commit_output(const char *tmp, const char *out) {
  if (rename(tmp, out) == 0) return 0;
  int e = errno;
  unlink(tmp);
  errno = e;
  return -1;
}

int cli_same_file(const char *a, const char *b) {
  struct stat sa, sb;
  if (stat(a, &sa) != 0 || stat(b, &sb) != 0) return 0;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}
