/* cmd_view.c -- 'dynsim view JNT MSL MOTION.mot': live playback in the Simbody visualizer
 * (dynsim_view.h) when an X display exists; a clear message and exit 2 otherwise. */
#define _POSIX_C_SOURCE 200809L

#include <glob.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "anim.h"
#include "cli.h"
#include "dynsim_view.h"
#include "plot_util.h"

static void help(FILE *out) {
  fprintf(out,
          "usage: dynsim view JNT MSL MOTION.mot [--slowdown X] [--loops N]\n\n"
          "Plays the motion in the Simbody visualizer window (bone lines, joints, muscle lines\n"
          "coloured blue .. red by activation or force, as 'dynsim animate'). Needs an X\n"
          "display (DISPLAY) and the simbody-visualizer program of libsimbody-dev; without a\n"
          "display use 'dynsim animate' for a GIF.\n\n"
          "  --slowdown X   play X times slower than real time (default 1)\n"
          "  --loops N      play N times (default 1)\n\n"
          "exit codes: 0 ok, 1 usage error, 2 input error or no display / no visualizer,\n"
          "            4 the visualizer failed.\n");
}

/* the visualizer program: on PATH, or where Debian installs it */
static int find_visualizer(char *buf, size_t n) {
  const char *name = getenv("SIMBODY_VISUALIZER_NAME");
  if (!name || !*name) name = "simbody-visualizer";
  if (cli_find_program(name, buf, n)) return 1;
  char pattern[512];
  snprintf(pattern, sizeof pattern, "/usr/lib/*/simbody/libexec/%s", name);
  glob_t g;
  int found = glob(pattern, 0, NULL, &g) == 0 && g.gl_pathc > 0;
  if (found) snprintf(buf, n, "%s", g.gl_pathv[0]);
  globfree(&g);
  return found;
}

int cmd_view(int argc, char **argv) {
  const char *pos[3];
  int npos = 0, loops = 1;
  double slowdown = 1;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    char *end;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      help(stdout);
      return EXIT_OK;
    } else if (!strcmp(a, "--slowdown") && v) {
      slowdown = strtod(v, &end);
      if (*end || !(slowdown > 0 && slowdown <= 100)) {
        cli_errorf("view: --slowdown expects a number in (0, 100], found '%s'", v);
        return EXIT_USAGE;
      }
      i++;
    } else if (!strcmp(a, "--loops") && v) {
      loops = (int)strtol(v, &end, 10);
      if (*end || loops < 1 || loops > 1000) {
        cli_errorf("view: --loops expects an integer in [1, 1000], found '%s'", v);
        return EXIT_USAGE;
      }
      i++;
    } else if (a[0] == '-' && a[1]) {
      cli_errorf("view: unknown or incomplete option '%s' (see dynsim view --help)", a);
      return EXIT_USAGE;
    } else if (npos < 3) {
      pos[npos++] = a;
    } else {
      cli_errorf("view: expected JNT MSL MOTION.mot, found an extra argument '%s'", a);
      return EXIT_USAGE;
    }
  }
  if (npos != 3) {
    cli_errorf("view: expected JNT MSL MOTION.mot (see dynsim view --help)");
    return EXIT_USAGE;
  }

  /* never construct a Visualizer without a display (docs/model.md#simbody-visualizer) */
  const char *display = getenv("DISPLAY");
  if (!display || !*display) {
    cli_errorf("view: no display (DISPLAY is not set); use 'dynsim animate JNT MSL MOT -o kick.gif' "
               "for a headless animation");
    return EXIT_INPUT;
  }
  char viz[4096];
  if (!find_visualizer(viz, sizeof viz)) {
    cli_errorf("view: the Simbody visualizer program (simbody-visualizer, Debian package "
               "libsimbody-dev) was not found on PATH or in /usr/lib/*/simbody/libexec/");
    return EXIT_INPUT;
  }
  /* Debian installs simbody-visualizer, Simbody looks for simbody-visualizer_d (notes, Build 5) */
  setenv("SIMBODY_VISUALIZER_NAME", strrchr(viz, '/') + 1, 0);

  dyn_error err;
  dyn_motion mot;
  memset(&mot, 0, sizeof mot);
  anim_track tr;
  memset(&tr, 0, sizeof tr);
  int rc = EXIT_OK;
  dyn_model *m = dyn_model_load(pos[0], pos[1], &err);
  if (!m || dyn_motion_read(pos[2], &mot, &err) != DYN_OK ||
      anim_track_make(m, &mot, pos[2], NULL, 0, 1, &tr, &err) != DYN_OK) {
    cli_print_error(&err);
    rc = cli_exit_code(err.code);
    goto done;
  }
  {
    int nw = cli_print_model_warnings(m);
    for (int i = 0; i < mot.nwarning; i++, nw++) {
      cli_print_warning(mot.warning_list[i].file, mot.warning_list[i].line,
                        mot.warning_list[i].text);
    }
    if (cli_strict && nw > 0) {
      cli_errorf("--strict: %d warning%s counted as error%s", nw, nw == 1 ? "" : "s",
                 nw == 1 ? "" : "s");
      rc = EXIT_INPUT;
      goto done;
    }
  }
  dyn_status st = dyn_model_view_motion(m, tr.nframe, tr.t, tr.q, tr.nq, tr.value, tr.nmuscle,
                                        slowdown, loops, &err);
  if (st != DYN_OK) {
    cli_print_error(&err);
    rc = st == DYN_ERR_UNSUPPORTED ? EXIT_INPUT : cli_exit_code(st);
  }
done:
  anim_track_free(&tr);
  dyn_motion_free(&mot);
  dyn_model_destroy(m);
  return rc;
}
