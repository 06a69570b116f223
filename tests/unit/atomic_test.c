/* atomic_test.c -- the atomic output files every writer uses (src/common/error.c): the
 * temporary file is new (O_CREAT | O_EXCL), sits next to the target, gets mode 0666 less the
 * process umask (no umask() calls in the library, which would race with other threads), and
 * is gone after commit (renamed onto the target) or abort (removed). */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"
#include "common/dyn_internal.h"

static char dir[256];

static int n_entries(void) { /* files in dir, counted by trying the names we made */
  char p[512];
  int n = 0;
  const char *names[] = {"a.txt", "b.txt"};
  for (int i = 0; i < 2; i++) {
    snprintf(p, sizeof p, "%s/%s", dir, names[i]);
    n += access(p, F_OK) == 0;
  }
  return n;
}

/* write "hello\n" to dir/name atomically under umask um; return the file's permission bits */
static int write_with_umask(const char *name, mode_t um) {
  char path[512];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  mode_t old = umask(um);
  dyn_atomic_file af;
  dyn_error err;
  CHECK_STATUS(dyn_atomic_open(&af, path, &err), DYN_OK);
  CHECK(strncmp(af.tmp_path, path, strlen(path)) == 0); /* next to the target */
  CHECK(access(af.tmp_path, F_OK) == 0); /* created at open, not at commit */
  fputs("hello\n", af.fp);
  char tmp[sizeof af.tmp_path];
  snprintf(tmp, sizeof tmp, "%s", af.tmp_path);
  CHECK_STATUS(dyn_atomic_commit(&af, &err), DYN_OK);
  umask(old);
  CHECK(access(tmp, F_OK) != 0); /* renamed away */
  struct stat st;
  CHECK(stat(path, &st) == 0);
  return (int)(st.st_mode & 0777);
}

int main(void) {
  snprintf(dir, sizeof dir, "/tmp/dynsim_atomic_XXXXXX");
  if (!mkdtemp(dir)) return 1;

  /* the mode is 0666 & ~umask, as for a file made by fopen(path, "w") */
  CHECK(write_with_umask("a.txt", 022) == 0644);
  CHECK(write_with_umask("b.txt", 077) == 0600);
  CHECK(write_with_umask("a.txt", 027) == 0640); /* replacing a.txt takes the new mode */
  CHECK(n_entries() == 2);

  /* two writers of one target at once get two distinct new temporary files */
  char path[512];
  snprintf(path, sizeof path, "%s/a.txt", dir);
  dyn_atomic_file f1, f2;
  CHECK_STATUS(dyn_atomic_open(&f1, path, NULL), DYN_OK);
  CHECK_STATUS(dyn_atomic_open(&f2, path, NULL), DYN_OK);
  CHECK(strcmp(f1.tmp_path, f2.tmp_path) != 0);
  char t1[sizeof f1.tmp_path], t2[sizeof f2.tmp_path];
  snprintf(t1, sizeof t1, "%s", f1.tmp_path);
  snprintf(t2, sizeof t2, "%s", f2.tmp_path);
  /* abort removes the temporary file and leaves the target as it was */
  dyn_atomic_abort(&f1);
  dyn_atomic_abort(&f2);
  CHECK(access(t1, F_OK) != 0 && access(t2, F_OK) != 0);
  FILE *fp = fopen(path, "r");
  char line[32] = "";
  CHECK(fp && fgets(line, sizeof line, fp) && strcmp(line, "hello\n") == 0);
  if (fp) fclose(fp);

  /* a directory that does not exist: DYN_ERR_IO naming the target, nothing created */
  char bad[600];
  snprintf(bad, sizeof bad, "%s/no_such_dir/c.txt", dir);
  dyn_atomic_file f3;
  dyn_error err;
  CHECK_STATUS(dyn_atomic_open(&f3, bad, &err), DYN_ERR_IO);
  CHECK_STR_CONTAINS(err.file, "no_such_dir/c.txt");
  CHECK(f3.fp == NULL);
  dyn_atomic_abort(&f3); /* harmless after a failed open */

  snprintf(path, sizeof path, "%s/a.txt", dir);
  remove(path);
  snprintf(path, sizeof path, "%s/b.txt", dir);
  remove(path);
  CHECK(rmdir(dir) == 0); /* empty: no temporary file was left behind */
  return check_summary();
}
