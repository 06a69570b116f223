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
  int found = -1;
  for (int i = 0; i < t->ncol; i++) {
    if (t->names[i] && !strcmp(t->names[i], name)) {
      if (found >= 0) return -2; /* repeated name (a Pipeline .mot with two force plates) */
      found = i;
    }
  }
  if (found >= 0) return found;
  /* name#k: the k-th column of that name */
  const char *hash = strrchr(name, '#');
  if (!hash || hash == name || !hash[1]) return -1;
  char *end;
  long k = strtol(hash + 1, &end, 10);
  if (*end || k < 1) return -1;
  size_t len = (size_t)(hash - name);
  for (int i = 0; i < t->ncol; i++) {
    if (t->names[i] && strlen(t->names[i]) == len && !memcmp(t->names[i], name, len) &&
        --k == 0) {
      return i;
    }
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

/* length of name without a kinetics-file tag (_gcv, _gcv_<n>, _spl, _lin, _step;
 * docs/formats.md#ktx-element-names) */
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

/* the CLI's own temporaries (gnuplot's and ffmpeg's outputs), for the signal handler; the
 * library keeps its own (dyn_output_remove_temporaries) */
#define CLI_TMP_SLOTS 8
static char cli_tmp_path[CLI_TMP_SLOTS][4096];
static volatile int cli_tmp_used[CLI_TMP_SLOTS];

static void cli_track(const char *tmp) {
  for (int i = 0; i < CLI_TMP_SLOTS; i++) {
    if (!cli_tmp_used[i]) {
      snprintf(cli_tmp_path[i], sizeof cli_tmp_path[i], "%s", tmp);
      cli_tmp_used[i] = 1;
      return;
    }
  }
}

static void cli_untrack(const char *tmp) {
  for (int i = 0; i < CLI_TMP_SLOTS; i++) {
    if (cli_tmp_used[i] && !strcmp(cli_tmp_path[i], tmp)) cli_tmp_used[i] = 0;
  }
}

void cli_remove_temporaries(void) {
  for (int i = 0; i < CLI_TMP_SLOTS; i++) {
    if (cli_tmp_used[i]) unlink(cli_tmp_path[i]);
  }
}

static int is_char_device(const char *path) {
  struct stat s;
  return stat(path, &s) == 0 && S_ISCHR(s.st_mode);
}

int cli_tmp_output(const char *out, char *tmp, size_t n) {
  const char *slash = strrchr(out, '/');
  size_t ndir = slash ? (size_t)(slash - out) + 1 : 0;
  const char *base = out + ndir;
  char ext[16], dir[4096];
  cli_extension(out, ext, sizeof ext);
  snprintf(dir, sizeof dir, "%.*s", (int)ndir, out);
  if (is_char_device(out)) { /* /dev/null: the temporary goes to TMPDIR, then is copied */
    const char *td = getenv("TMPDIR");
    snprintf(dir, sizeof dir, "%s/", td && td[0] ? td : "/tmp");
    base = "dynsim-out";
  }
  for (int k = 0; k < 100; k++) {
    int len = snprintf(tmp, n, "%s.%s.tmp%ld-%d%s%s", dir, base, (long)getpid(), k,
                       ext[0] ? "." : "", ext);
    if (len < 0 || (size_t)len >= n) {
      errno = ENAMETOOLONG;
      return -1;
    }
    int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd >= 0) {
      close(fd);
      cli_track(tmp);
      return 0;
    }
    if (errno != EEXIST) return -1;
  }
  return -1;
}

/* copy tmp into the device out (never rename over a device node) */
static int copy_to_device(const char *tmp, const char *out) {
  FILE *in = fopen(tmp, "rb"), *o = in ? fopen(out, "wb") : NULL;
  int bad = !in || !o;
  char buf[65536];
  size_t k;
  while (!bad && (k = fread(buf, 1, sizeof buf, in)) > 0) bad = fwrite(buf, 1, k, o) != k;
  if (in && ferror(in)) bad = 1;
  if (in) fclose(in);
  if (o && fclose(o) != 0) bad = 1;
  return bad ? -1 : 0;
}

int cli_commit_output(const char *tmp, const char *out) {
  int rc = is_char_device(out) ? copy_to_device(tmp, out) : rename(tmp, out);
  int e = errno;
  if (rc != 0 || is_char_device(out)) unlink(tmp);
  cli_untrack(tmp);
  errno = e;
  return rc;
}

void cli_discard_output(const char *tmp) {
  unlink(tmp);
  cli_untrack(tmp);
}

int cli_same_file(const char *a, const char *b) {
  struct stat sa, sb;
  if (stat(a, &sa) != 0 || stat(b, &sb) != 0) return 0;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

int cli_output_complete(const char *path, const char *ext) {
  FILE *f = fopen(path, "rb");
  if (!f) return -1;
  unsigned char tail[64];
  size_t n = 0;
  if (fseek(f, 0, SEEK_END) == 0) {
    long size = ftell(f);
    long from = size > (long)sizeof tail ? size - (long)sizeof tail : 0;
    if (size > 0 && fseek(f, from, SEEK_SET) == 0) n = fread(tail, 1, sizeof tail, f);
  }
  fclose(f);
  if (n == 0) return -1;
  const char *want = NULL;
  size_t wn = 0;
  static const unsigned char png_end[] = {'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
  if (!strcmp(ext, "png")) {
    return n >= 8 && !memcmp(tail + n - 8, png_end, 8) ? 0 : -1;
  } else if (!strcmp(ext, "gif")) {
    return tail[n - 1] == 0x3b ? 0 : -1;
  } else if (!strcmp(ext, "svg")) {
    want = "</svg>";
  } else if (!strcmp(ext, "pdf")) {
    want = "%%EOF";
  } else {
    return 0;
  }
  wn = strlen(want);
  while (n > 0 && (tail[n - 1] == '\n' || tail[n - 1] == '\r' || tail[n - 1] == ' ')) n--;
  return n >= wn && !memcmp(tail + n - wn, want, wn) ? 0 : -1;
}

int cli_pdf_fixed_dates(const char *path) {
  /* cairo stamps /CreationDate (D:YYYYMMDDHHmmSS...) with the wall clock: overwrite the
     digits in place (same length, so the xref offsets stay right) with a fixed date */
  FILE *f = fopen(path, "r+b");
  if (!f) return -1;
  long size = fseek(f, 0, SEEK_END) == 0 ? ftell(f) : -1;
  char *buf = size > 0 && size < (1L << 28) ? malloc((size_t)size) : NULL;
  if (!buf || fseek(f, 0, SEEK_SET) != 0) {
    free(buf);
    fclose(f);
    return -1;
  }
  size_t n = fread(buf, 1, (size_t)size, f);
  int rc = 0;
  const char *keys[] = {"/CreationDate (D:", "/ModDate (D:"};
  for (int k = 0; k < 2; k++) {
    size_t kl = strlen(keys[k]);
    for (size_t i = 0; i + kl + 14 <= n; i++) {
      if (memcmp(buf + i, keys[k], kl) != 0) continue;
      size_t j = i + kl, e = j;
      while (e < n && buf[e] != ')') e++;
      if (e >= n) break;
      char fixed[64];
      snprintf(fixed, sizeof fixed, "20000101000000Z");
      for (size_t c = j; c < e; c++) buf[c] = c - j < strlen(fixed) ? fixed[c - j] : ' ';
      if (fseek(f, (long)j, SEEK_SET) != 0 || fwrite(buf + j, 1, e - j, f) != e - j) rc = -1;
    }
  }
  free(buf);
  if (fclose(f) != 0) rc = -1;
  return rc;
}
