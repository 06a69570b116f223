/* cmd_animate.c -- 'dynsim animate JNT MSL MOTION.mot -o kick.gif|kick.mp4': headless
 * rendering of a motion with cairo (src/cli/draw/anim_render.c, in the drawing module this
 * command opens: anim_load.c), encoded as an animated GIF with giflib (draw/anim_gif.c) or as
 * MP4 by piping raw frames to ffmpeg when it is on PATH. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "anim.h"
#include "cli.h"
#include "plot_util.h"

static void help(FILE *out) {
  fprintf(out,
          "usage: dynsim animate JNT MSL MOTION.mot -o kick.gif|kick.mp4 [--ghost NOMINAL.mot]\n"
          "                      [--size WxH] [--fps N] [--frames-png DIR] [--quiet]\n\n"
          "Renders the motion headless in the sagittal plane (x anterior to the right, y up) at\n"
          "one fixed scale that fits the whole motion: segments as outlines with bone lines,\n"
          "joint centres, centres of mass, wrap objects as thin blue outlines, and each\n"
          "muscle as a line along its path coloured\n"
          "blue (0) .. red (1) by activation (columns named after the muscles) or, without\n"
          "them, by force (<muscle>_frc / the largest force of the motion); the time in each\n"
          "frame. The motion columns <gencoord> are in degrees (radians if the header says\n"
          "inDegrees=no).\n\n"
          "  -o FILE            .gif (giflib, 256 fixed colours, loops) or .mp4 (needs ffmpeg)\n"
          "  --ghost MOT        a second motion (e.g. the nominal kick) drawn in light grey\n"
          "  --size WxH         frame size in pixels (default 600x640; even numbers for .mp4)\n"
          "  --fps N            resample the motion at N frames per second (default: one frame\n"
          "                     per motion row, shown for the row spacing)\n"
          "  --frames-png DIR   also write every frame as DIR/frame_NNNN.png\n"
          "  --quiet            no summary line on stdout\n\n"
          "GIF frame delays are whole hundredths of a second, at least 0.02 s (browsers slow\n"
          "shorter ones down); 100 Hz motions therefore play at half speed unless --fps 50.\n"
          "exit codes: 0 ok, 1 usage error, 2 input error, 4 encoder missing or failed.\n");
}

typedef struct anim_opts {
  const char *jnt, *msl, *mot, *out, *ghost, *frames_dir;
  int w, h, quiet;
  double fps;
} anim_opts;

static int parse(int argc, char **argv, anim_opts *o) {
  memset(o, 0, sizeof *o);
  o->w = 600;
  o->h = 640;
  const char *pos[3];
  int npos = 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      help(stdout);
      return -1;
    } else if (!strcmp(a, "-o") && v) {
      o->out = v;
      i++;
    } else if (!strcmp(a, "--ghost") && v) {
      o->ghost = v;
      i++;
    } else if (!strcmp(a, "--frames-png") && v) {
      o->frames_dir = v;
      i++;
    } else if (!strcmp(a, "--size") && v) {
      if (sscanf(v, "%dx%d", &o->w, &o->h) != 2 || o->w < 160 || o->h < 160 || o->w > 4096 ||
          o->h > 4096) {
        cli_errorf("animate: --size expects WxH in pixels (160 .. 4096), found '%s'", v);
        return EXIT_USAGE;
      }
      i++;
    } else if (!strcmp(a, "--fps") && v) {
      char *end;
      o->fps = strtod(v, &end);
      if (*end || !(o->fps >= 1 && o->fps <= 200)) {
        cli_errorf("animate: --fps expects a number in [1, 200], found '%s'", v);
        return EXIT_USAGE;
      }
      i++;
    } else if (!strcmp(a, "--quiet")) {
      o->quiet = 1;
    } else if (a[0] == '-' && a[1]) {
      cli_errorf("animate: unknown or incomplete option '%s' (see dynsim animate --help)", a);
      return EXIT_USAGE;
    } else if (npos < 3) {
      pos[npos++] = a;
    } else {
      cli_errorf("animate: expected JNT MSL MOTION.mot, found an extra argument '%s'", a);
      return EXIT_USAGE;
    }
  }
  if (npos != 3 || !o->out) {
    cli_errorf("animate: expected JNT MSL MOTION.mot -o OUT.gif|OUT.mp4 (see dynsim animate --help)");
    return EXIT_USAGE;
  }
  o->jnt = pos[0];
  o->msl = pos[1];
  o->mot = pos[2];
  return 0;
}

/* frame times: the motion's rows, or a uniform grid at fps over its range */
static double *frame_times(const dyn_motion *mot, double fps, int *nframe, double *dt) {
  int it = dyn_motion_find_column(mot, "time");
  if (it < 0 || mot->nrow < 1) return NULL;
  double t0 = mot->data[it], t1 = mot->data[(size_t)(mot->nrow - 1) * mot->ncol + it];
  int n = fps > 0 ? (int)floor((t1 - t0) * fps + 1e-9) + 1 : mot->nrow;
  double *t = malloc(sizeof(double) * (size_t)n);
  if (!t) return NULL;
  for (int k = 0; k < n; k++) {
    t[k] = fps > 0 ? t0 + k / fps : mot->data[(size_t)k * mot->ncol + it];
  }
  *nframe = n;
  *dt = fps > 0 ? 1.0 / fps : (n > 1 ? (t1 - t0) / (n - 1) : 0.04);
  return t;
}

typedef struct encoder {
  const anim_draw_api *api;
  anim_gif *gif;
  FILE *pipe;
  int pid;
} encoder;

static int open_encoder(encoder *e, const anim_draw_api *api, const anim_opts *o,
                        const char *ext, const char *tmp, double dt, dyn_error *err) {
  memset(e, 0, sizeof *e);
  e->api = api;
  if (!strcmp(ext, "gif")) {
    int delay = (int)lround(dt * 100);
    if (delay < 2) delay = 2;
    e->gif = api->gif_open(tmp, o->w, o->h, delay, err);
    if (!e->gif) return EXIT_INPUT;
    return 0;
  }
  char ffmpeg[4096], size[32], rate[32];
  if (!cli_find_program("ffmpeg", ffmpeg, sizeof ffmpeg)) {
    cli_errorf("animate: .mp4 needs ffmpeg, which is not on PATH: write a .gif instead, or "
               "install ffmpeg (Debian package ffmpeg)");
    return EXIT_INTERNAL;
  }
  if (o->w % 2 || o->h % 2) {
    cli_errorf("animate: .mp4 (yuv420p) needs an even frame size, found %dx%d", o->w, o->h);
    return EXIT_USAGE;
  }
  snprintf(size, sizeof size, "%dx%d", o->w, o->h);
  snprintf(rate, sizeof rate, "%.6g", 1.0 / dt);
  /* cairo ARGB32 on a little-endian machine is B, G, R, A in memory */
  char *args[] = {ffmpeg, "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "bgra",
                  "-s", size, "-r", rate, "-i", "-", "-pix_fmt", "yuv420p", "-c:v", "libx264",
                  (char *)tmp, NULL};
  e->pipe = cli_popen_write(args, &e->pid);
  if (!e->pipe) {
    cli_errorf("animate: cannot start %s: %s", ffmpeg, strerror(errno));
    return EXIT_INTERNAL;
  }
  return 0;
}

static int encode_frame(encoder *e, anim_frame *f, int w, int h, dyn_error *err) {
  int stride = 0;
  const unsigned char *px = e->api->frame_pixels(f, &stride);
  if (e->gif) return e->api->gif_add(e->gif, px, stride, err);
  for (int y = 0; y < h; y++) {
    if (fwrite(px + (size_t)y * stride, 4, (size_t)w, e->pipe) != (size_t)w) return -1;
  }
  return 0;
}

static int close_encoder(encoder *e, dyn_error *err) {
  if (e->gif) return e->api->gif_close(e->gif, err);
  if (e->pipe) return cli_pclose_wait(e->pipe, e->pid) == 0 ? 0 : -1;
  return 0;
}

/* render every frame into the encoder (and PNGs); exit code */
static int render(const anim_opts *o, const dyn_model *m, const dyn_msl_file *msl,
                  const dyn_jnt_file *jnt, const anim_track *tr, const anim_track *gh,
                  encoder *enc) {
  dyn_error err;
  const anim_draw_api *api = enc->api;
  const anim_track *tracks[2] = {tr, gh};
  anim_scene *sc = api->scene_create(m, msl, o->w, o->h, tracks, gh ? 2 : 1, &err);
  if (!sc) {
    cli_print_error(&err);
    return EXIT_INPUT;
  }
  api->scene_set_wraps(sc, jnt);
  anim_frame *frame = api->frame_create(o->w, o->h);
  if (!frame) {
    api->scene_destroy(sc);
    cli_errorf("animate: out of memory for a %dx%d frame", o->w, o->h);
    return EXIT_INTERNAL;
  }
  const char *caption = strrchr(o->mot, '/') ? strrchr(o->mot, '/') + 1 : o->mot;
  int rc = EXIT_OK, nframes_written = 0;
  for (int k = 0; k < tr->nframe && rc == EXIT_OK; k++) {
    if (api->scene_draw(sc, frame, tr, k, gh, caption, &err) != DYN_OK) {
      cli_print_error(&err);
      rc = EXIT_INPUT;
      break;
    }
    if (encode_frame(enc, frame, o->w, o->h, &err) != 0) {
      cli_errorf("animate: %s: cannot write frame %d", o->out, k);
      rc = EXIT_INTERNAL;
    }
    if (o->frames_dir && rc == EXIT_OK) {
      /* each frame complete or absent: a temporary, checked, then renamed */
      char path[4096], tmp[4200];
      snprintf(path, sizeof path, "%s/frame_%04d.png", o->frames_dir, k);
      if (cli_tmp_output(path, tmp, sizeof tmp) != 0 ||
          api->frame_write_png(frame, tmp) != 0 ||
          cli_output_complete(tmp, "png") != 0 || cli_commit_output(tmp, path) != 0) {
        cli_discard_output(tmp);
        cli_errorf("animate: %s: cannot write", path);
        rc = EXIT_INPUT;
      } else {
        nframes_written = k + 1;
      }
    }
  }
  /* all or nothing: a failed animation takes its frames away again */
  for (int k = 0; rc != EXIT_OK && k < nframes_written; k++) {
    char path[4096];
    snprintf(path, sizeof path, "%s/frame_%04d.png", o->frames_dir, k);
    unlink(path);
  }
  api->frame_destroy(frame);
  api->scene_destroy(sc);
  return rc;
}

int cmd_animate(int argc, char **argv) {
  anim_opts o;
  int rc = parse(argc, argv, &o);
  if (rc != 0) return rc < 0 ? EXIT_OK : rc;
  char ext[16];
  cli_extension(o.out, ext, sizeof ext);
  if (strcmp(ext, "gif") && strcmp(ext, "mp4")) {
    cli_errorf("animate: output '%s': expected a .gif or .mp4 name", o.out);
    return EXIT_USAGE;
  }
  const char *inputs[4] = {o.jnt, o.msl, o.mot, o.ghost};
  if ((rc = cli_guard_output(o.out, NULL, inputs, 4)) != EXIT_OK) return rc;
  if (o.frames_dir) {
    struct stat st;
    if (stat(o.frames_dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
      cli_errorf("animate: --frames-png: '%s' is not a directory", o.frames_dir);
      return EXIT_USAGE;
    }
  }

  dyn_error err;
  dyn_model *m = NULL;
  dyn_msl_file msl;
  dyn_jnt_file jnt;
  dyn_motion mot, gmot;
  memset(&msl, 0, sizeof msl);
  memset(&jnt, 0, sizeof jnt);
  memset(&mot, 0, sizeof mot);
  memset(&gmot, 0, sizeof gmot);
  anim_track tr, gh;
  memset(&tr, 0, sizeof tr);
  memset(&gh, 0, sizeof gh);
  double *t = NULL;
  char tmp[4096] = "";
  int frames_done = 0; /* every frame PNG was written */
  encoder enc;
  memset(&enc, 0, sizeof enc);

  if (!(m = dyn_model_load(o.jnt, o.msl, &err)) || dyn_msl_read(o.msl, &msl, &err) != DYN_OK ||
      dyn_jnt_read(o.jnt, &jnt, &err) != DYN_OK ||
      dyn_motion_read(o.mot, &mot, &err) != DYN_OK ||
      (o.ghost && dyn_motion_read(o.ghost, &gmot, &err) != DYN_OK)) {
    cli_print_error(&err);
    rc = cli_exit_code(err.code);
    goto done;
  }
  {
    /* the model's and the motions' warnings; errors under --strict */
    int nw = cli_print_model_warnings(m);
    const dyn_motion *ms[2] = {&mot, o.ghost ? &gmot : NULL};
    for (int k = 0; k < 2; k++) {
      for (int i = 0; ms[k] && i < ms[k]->nwarning; i++, nw++) {
        cli_print_warning(ms[k]->warning_list[i].file, ms[k]->warning_list[i].line,
                          ms[k]->warning_list[i].text);
      }
    }
    if (cli_strict && nw > 0) {
      cli_errorf("--strict: %d warning%s counted as error%s", nw, nw == 1 ? "" : "s",
                 nw == 1 ? "" : "s");
      rc = EXIT_INPUT;
      goto done;
    }
  }
  int nframe = 0;
  double dt = 0;
  t = frame_times(&mot, o.fps, &nframe, &dt);
  if (!t) {
    cli_errorf("%s: expected a \"time\" column and at least one row", o.mot);
    rc = EXIT_INPUT;
    goto done;
  }
  if (anim_track_make(m, &mot, o.mot, t, nframe, 1, &tr, &err) != DYN_OK ||
      (o.ghost && anim_track_make(m, &gmot, o.ghost, t, nframe, 0, &gh, &err) != DYN_OK)) {
    cli_print_error(&err);
    rc = cli_exit_code(err.code);
    goto done;
  }
  if (cli_tmp_output(o.out, tmp, sizeof tmp) != 0) {
    cli_errorf("%s: cannot write: %s", o.out, strerror(errno));
    tmp[0] = '\0';
    rc = EXIT_INPUT;
    goto done;
  }
  char why[512];
  const anim_draw_api *api = anim_draw_load(why, sizeof why);
  if (!api) {
    cli_errorf("animate: cannot open the drawing module: %s", why);
    rc = EXIT_INTERNAL;
    goto done;
  }
  rc = open_encoder(&enc, api, &o, ext, tmp, dt, &err);
  if (rc != 0) {
    if (enc.gif == NULL && !strcmp(ext, "gif")) cli_print_error(&err);
    goto done;
  }
  rc = render(&o, m, &msl, &jnt, &tr, o.ghost ? &gh : NULL, &enc);
  frames_done = rc == EXIT_OK && o.frames_dir; /* render removes its frames on failure */
  if (close_encoder(&enc, &err) != 0 && rc == EXIT_OK) {
    cli_errorf("animate: %s: the encoder failed", o.out);
    rc = EXIT_INTERNAL;
  }
  if (rc == EXIT_OK && cli_output_complete(tmp, ext) != 0) {
    cli_errorf("%s: cannot write: the animation file is incomplete (disk full?)", o.out);
    rc = EXIT_INPUT;
  }
  if (rc == EXIT_OK) {
    if (cli_commit_output(tmp, o.out) != 0) {
      cli_errorf("%s: cannot write: %s", o.out, strerror(errno));
      rc = EXIT_INPUT;
    } else {
      tmp[0] = '\0';
      if (!o.quiet) {
        printf("wrote %s: %d frames, %dx%d, %.3g s per frame%s\n", o.out, nframe, o.w, o.h,
               !strcmp(ext, "gif") && dt < 0.02 ? 0.02 : dt,
               tr.value ? (tr.value_is_force ? ", muscles coloured by force"
                                             : ", muscles coloured by activation")
                        : "");
      }
    }
  }
done:
  if (tmp[0]) cli_discard_output(tmp);
  /* all or nothing: an animation that could not be written takes its frames away too */
  for (int k = 0; rc != EXIT_OK && frames_done && k < tr.nframe; k++) {
    char path[4096];
    snprintf(path, sizeof path, "%s/frame_%04d.png", o.frames_dir, k);
    unlink(path);
  }
  anim_track_free(&tr);
  anim_track_free(&gh);
  free(t);
  dyn_motion_free(&mot);
  dyn_motion_free(&gmot);
  dyn_msl_free(&msl);
  dyn_jnt_free(&jnt);
  dyn_model_destroy(m);
  return rc;
}
