/* cmd_plot.c -- 'dynsim plot FILE...': result columns against time, one panel per unit.
 *
 * Why gnuplot (driven as a subprocess) rather than PLplot's C API: gnuplot is one Debian
 * package (gnuplot-nox) that is already a de-facto standard for plotting text columns, its
 * cairo terminals write PNG, SVG and PDF from one script, and the script it runs is plain text
 * a student can keep and edit; the CLI only writes the selected columns to a temporary data
 * file and a script, runs `gnuplot script`, and renames the finished output into place (no
 * hand-written rasterizer or SVG writer, no link-time dependency for the library).
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "plot_util.h"

#define MAX_FILES 16
#define MAX_SERIES 128

static const char *const presets[] = {"angles", "torques", "forces", "activations", "reactions"};
enum { P_ANGLES = 0, P_TORQUES, P_FORCES, P_ACTIVATIONS, P_REACTIONS, P_N };

/* colour-blind-safe-ish qualitative palette (Tableau 10) */
static const char *const colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                      "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

typedef struct series {
  int file, col;
  plot_unit unit;
  int group;  /* panels split by (unit, group); group > 0: reaction component 1 x, 2 y, 3 net */
  int panel, colour;
} series;

typedef struct plot_opts {
  const char *files[MAX_FILES];
  int nfile;
  const char *columns; /* comma list, Nullable */
  int preset;          /* -1: default per file */
  const char *out;     /* Nullable: <first input>.png */
  const char *title;   /* Nullable */
  const char *joint;   /* reactions preset: joint name, Nullable = hip, else the first */
  int mark_peaks;
  int width, height;   /* px; 0 = automatic */
} plot_opts;

static void help(FILE *out) {
  fprintf(out,
          "usage: dynsim plot FILE.mot|FILE.ktx [FILE2 ...] [--columns a,b,...]\n"
          "                   [--preset angles|torques|forces|activations|reactions]\n"
          "                   [-o out.png|out.svg|out.pdf] [--title T] [--joint NAME]\n"
          "                   [--mark-peaks] [--size WxH]\n\n"
          "Plots result columns against time with gnuplot: several files are overlaid (same\n"
          "colour per column, one dash pattern per file, legend file:column), and a selection\n"
          "that mixes units gets one panel per unit, on a common time axis.\n"
          "Units come from the column names: <q> deg, <q>_vel deg/s, <q>_acc deg/s^2,\n"
          "*_torque N m, *_frc / *_reaction_* / *_resultant_* N, activations (-), *_len m.\n\n"
          "  --columns a,b,...   columns to plot (each must exist in at least one file; a name\n"
          "                      that repeats, as ground_force_px with two force plates, is\n"
          "                      named name#1, name#2, ...)\n"
          "  --preset P          angles:      the gencoords (deg)\n"
          "                      torques:     <q>_torque, the joint moments (N m)\n"
          "                      forces:      <muscle>_frc, muscle forces (N)\n"
          "                      activations: muscle activations (0..1)\n"
          "                      reactions:   <joint>_reaction_x/y/net with the muscle share\n"
          "                                   (<joint>_reaction_muscles_x/y) and the gravity and\n"
          "                                   inertial parts (N, parent segment frame)\n"
          "                      default: torques for an inverse-dynamics output (no\n"
          "                      activations or muscle forces in it), otherwise angles\n"
          "  --joint NAME        joint for --preset reactions (default hip, else the first)\n"
          "  -o FILE             output; the extension picks the format (default: the first\n"
          "                      input with .png); written atomically, never over an input\n"
          "  --title T           plot title (default: the file names and the selection)\n"
          "  --mark-peaks        mark the time of the maximum and minimum of every curve of the\n"
          "                      first panel, with a dotted line through all panels\n"
          "  --size WxH          image size in pixels (PNG/SVG; PDF scales it at 100 px/in)\n\n"
          "Needs gnuplot (Debian package gnuplot-nox) on PATH.\n"
          "exit codes: 0 ok, 1 usage error, 2 input error (unreadable file, unknown column),\n"
          "            4 gnuplot missing or failed.\n");
}

/* ---- selection ------------------------------------------------------------------------- */

static int ends_with(const char *s, const char *suf) {
  size_t n = strlen(s), k = strlen(suf);
  return n > k && !strcmp(s + n - k, suf);
}

/* reactions preset: the joint whose <joint>_reaction_x column exists */
static int reaction_joint(const plot_table *t, const char *joint, char *buf, size_t n) {
  if (joint) {
    snprintf(buf, n, "%s", joint);
    char col[300];
    snprintf(col, sizeof col, "%s_reaction_x", joint);
    return plot_table_find(t, col) >= 0;
  }
  if (plot_table_find(t, "hip_reaction_x") >= 0) {
    snprintf(buf, n, "hip");
    return 1;
  }
  for (int i = 0; i < t->ncol; i++) {
    if (ends_with(t->names[i], "_reaction_x")) {
      snprintf(buf, n, "%.*s", (int)(strlen(t->names[i]) - strlen("_reaction_x")), t->names[i]);
      return 1;
    }
  }
  return 0;
}

static int default_preset(const plot_table *t) {
  int torque = 0;
  for (int i = 0; i < t->ncol; i++) {
    plot_unit u = plot_unit_of(t, i);
    if (u == PU_ACTIVATION || ends_with(t->names[i], "_frc")) return P_ANGLES;
    if (u == PU_TORQUE && ends_with(t->names[i], "_torque") && !strstr(t->names[i], "_reaction")) {
      torque = 1;
    }
  }
  return torque ? P_TORQUES : P_ANGLES;
}

static int add_series(series *s, int *ns, int file, int col, plot_unit u) {
  if (*ns >= MAX_SERIES) return -1;
  memset(&s[*ns], 0, sizeof s[*ns]);
  s[*ns].file = file;
  s[*ns].col = col;
  s[*ns].unit = u;
  (*ns)++;
  return 0;
}

/* the columns of preset p in table t, in the order a report wants them */
static int select_preset(const plot_table *t, int file, int p, const char *joint, series *s,
                         int *ns) {
  int before = *ns;
  if (p == P_REACTIONS) {
    char j[200];
    if (!reaction_joint(t, joint, j, sizeof j)) return 0;
    /* one panel per component: the total (bone-on-bone) load and its parts by Newton's law,
     * total = muscles + gravity + inertial; the magnitude panel adds the resultant (muscles
     * lumped as joint torques, what inverse dynamics alone reports) */
    const char *parts[] = {"reaction_x", "reaction_muscles_x", "reaction_gravity_x",
                           "reaction_inertial_x", "reaction_y", "reaction_muscles_y",
                           "reaction_gravity_y", "reaction_inertial_y", "reaction_net",
                           "resultant_net"};
    const int group[] = {1, 1, 1, 1, 2, 2, 2, 2, 3, 3};
    for (int k = 0; k < 10; k++) {
      char col[300];
      snprintf(col, sizeof col, "%s_%s", j, parts[k]);
      int c = plot_table_find(t, col);
      if (c >= 0) {
        if (add_series(s, ns, file, c, PU_FORCE) < 0) return -1;
        s[*ns - 1].group = group[k];
      }
    }
    return *ns - before;
  }
  for (int c = 0; c < t->ncol; c++) {
    plot_unit u = plot_unit_of(t, c);
    const char *name = t->names[c];
    int take = 0;
    switch (p) {
      case P_ANGLES: take = u == PU_ANGLE; break;
      case P_TORQUES:
        take = u == PU_TORQUE && ends_with(name, "_torque") && !strstr(name, "_reaction");
        break;
      case P_FORCES: take = ends_with(name, "_frc"); break;
      case P_ACTIVATIONS: take = u == PU_ACTIVATION; break;
      default: break;
    }
    if (take && add_series(s, ns, file, c, u) < 0) return -1;
  }
  return *ns - before;
}

static void list_columns(plot_table *t, int nt) {
  fprintf(stderr, "dynsim: available columns:");
  for (int f = 0; f < nt; f++) {
    fprintf(stderr, "\n  %s:", t[f].path);
    for (int c = 0; c < t[f].ncol; c++) fprintf(stderr, " %s", t[f].names[c]);
  }
  fputc('\n', stderr);
}

/* --columns a,b,c: each name in every file that has it; exit code or 0 */
static int select_columns(const char *list, plot_table *t, int nt, series *s, int *ns) {
  char *copy = malloc(strlen(list) + 1);
  if (!copy) return EXIT_INTERNAL;
  strcpy(copy, list);
  int rc = 0;
  for (char *save = NULL, *name = strtok_r(copy, ",", &save); name;
       name = strtok_r(NULL, ",", &save)) {
    while (*name == ' ') name++;
    int found = 0;
    for (int f = 0; f < nt; f++) {
      int c = plot_table_find(&t[f], name);
      if (c == -2) {
        cli_errorf("plot: column '%s' appears more than once in %s; name one as '%s#1', "
                   "'%s#2', ...", name, t[f].path, name, name);
        rc = EXIT_INPUT;
        goto done;
      }
      if (c < 0) continue;
      found = 1;
      if (add_series(s, ns, f, c, plot_unit_of(&t[f], c)) < 0) {
        cli_errorf("plot: more than %d curves", MAX_SERIES);
        rc = EXIT_USAGE;
        goto done;
      }
    }
    if (!found) {
      cli_errorf("plot: unknown column '%s'", name);
      list_columns(t, nt);
      rc = EXIT_INPUT;
      goto done;
    }
  }
done:
  free(copy);
  return rc;
}

/* ---- gnuplot script -------------------------------------------------------------------- */

/* a gnuplot single-quoted string: ' is escaped as ''; a control character (a newline would
 * end the string and start a command) becomes '?', so no user text reaches gnuplot as code */
static void put_quoted(FILE *f, const char *s) {
  fputc('\'', f);
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    if (c == '\'') fputc('\'', f);
    fputc(c < 0x20 || c == 0x7f ? '?' : c, f);
  }
  fputc('\'', f);
}

static int has_control(const char *s) {
  for (; *s; s++) {
    if ((unsigned char)*s < 0x20 || *s == 0x7f) return 1;
  }
  return 0;
}

static const char *panel_label(const series *s, int ns, int panel, const plot_table *t,
                               char *buf, size_t n) {
  plot_unit u = PU_OTHER;
  int all_frc = 1, all_reaction = 1, in_deg = 1, group = 0, first = -1;
  for (int i = 0; i < ns; i++) {
    if (s[i].panel != panel) continue;
    if (first < 0) first = i;
    group = s[i].group;
    const char *name = t[s[i].file].names[s[i].col];
    u = s[i].unit;
    in_deg = t[s[i].file].in_degrees;
    if (!ends_with(name, "_frc")) all_frc = 0;
    if (!strstr(name, "_reaction") && !strstr(name, "_resultant")) all_reaction = 0;
  }
  const char *q = plot_unit_quantity(u);
  if (u == PU_FORCE && all_frc) q = "muscle force";
  if (u == PU_FORCE && all_reaction) q = "joint reaction force, parent frame";
  if (u == PU_ACTIVATION) q = "activation";
  if (group > 0) {
    const plot_table *tb = &t[s[first].file];
    const char *name = tb->names[s[first].col];
    const char *r = strstr(name, "_re");
    const char *comp[] = {"", "x", "y", "magnitude"};
    snprintf(buf, n, "%.*s reaction %s (N)", r ? (int)(r - name) : 0, name, comp[group]);
    return buf;
  }
  snprintf(buf, n, "%s (%s)", q, plot_unit_text(u, in_deg));
  return buf;
}

static int write_data(const char *dir, int f, const plot_table *t, const series *s, int ns) {
  char path[4096];
  snprintf(path, sizeof path, "%s/data%d.txt", dir, f);
  FILE *fp = fopen(path, "w");
  if (!fp) return -1;
  fprintf(fp, "# time");
  for (int i = 0; i < ns; i++) {
    if (s[i].file == f) fprintf(fp, " %s", t->names[s[i].col]);
  }
  fputc('\n', fp);
  for (int r = 0; r < t->nrow; r++) {
    const double *row = t->data + (size_t)r * t->ncol;
    fprintf(fp, "%.10g", row[t->itime]);
    for (int i = 0; i < ns; i++) {
      if (s[i].file != f) continue;
      double v = row[s[i].col];
      if (isfinite(v)) fprintf(fp, " %.10g", v);
      else fprintf(fp, " NaN");
    }
    fputc('\n', fp);
  }
  return fclose(fp);
}

/* data column (1-based, time = 1) of series i in its file's data file */
static int data_column(const series *s, int i) {
  int k = 2;
  for (int j = 0; j < i; j++) {
    if (s[j].file == s[i].file) k++;
  }
  return k;
}

static void mark_peaks(FILE *g, const series *s, int ns, const plot_table *t) {
  for (int i = 0; i < ns; i++) {
    if (s[i].panel != 0) continue;
    const plot_table *tb = &t[s[i].file];
    int imax = -1, imin = -1;
    for (int r = 0; r < tb->nrow; r++) {
      double v = tb->data[(size_t)r * tb->ncol + s[i].col];
      if (!isfinite(v)) continue;
      if (imax < 0 || v > tb->data[(size_t)imax * tb->ncol + s[i].col]) imax = r;
      if (imin < 0 || v < tb->data[(size_t)imin * tb->ncol + s[i].col]) imin = r;
    }
    if (imax < 0) continue;
    int rows[2] = {imax, imin};
    for (int k = 0; k < 2; k++) {
      double tt = tb->data[(size_t)rows[k] * tb->ncol + tb->itime];
      double v = tb->data[(size_t)rows[k] * tb->ncol + s[i].col];
      const char *c = colours[s[i].colour % 10];
      fprintf(g, "set arrow from %.10g, graph 0 to %.10g, graph 1 nohead lc rgb '%s' dt 3 lw 1\n",
              tt, tt, c);
      fprintf(g, "set label '%.3g s' at %.10g,%.10g point pt 7 ps 0.9 lc rgb '%s' tc rgb '%s' "
                 "left offset 0.8,%s front\n", tt, tt, v, c, c, k == 0 ? "0.3" : "-0.3");
    }
  }
}

static int write_script(FILE *g, const plot_opts *o, const char *ext, const char *tmp_out,
                        const char *dir, const plot_table *t, int nt, const series *s, int ns,
                        int npanel) {
  /* size: 1000 px wide, 330 px per panel plus title; PDF at 100 px per inch */
  int w = o->width > 0 ? o->width : 1000;
  int h = o->height > 0 ? o->height : 70 + 330 * npanel;
  if (!strcmp(ext, "png")) {
    fprintf(g, "set terminal pngcairo size %d,%d noenhanced font 'Sans,11' linewidth 1.4\n", w, h);
  } else if (!strcmp(ext, "svg")) {
    fprintf(g, "set terminal svg size %d,%d noenhanced font 'Sans,11' linewidth 1.4 background "
               "'white'\n", w, h);
  } else {
    fprintf(g, "set terminal pdfcairo size %.2fin,%.2fin noenhanced font 'Sans,9' linewidth 1.4\n",
            w / 100.0, h / 100.0);
  }
  fprintf(g, "set output ");
  put_quoted(g, tmp_out);
  fprintf(g, "\nset encoding utf8\nset datafile missing 'NaN'\n");

  /* common time axis: the union of the files' time ranges */
  double t0 = INFINITY, t1 = -INFINITY;
  for (int f = 0; f < nt; f++) {
    for (int r = 0; r < t[f].nrow; r++) {
      double v = t[f].data[(size_t)r * t[f].ncol + t[f].itime];
      if (v < t0) t0 = v;
      if (v > t1) t1 = v;
    }
  }
  if (!(t1 > t0)) t1 = t0 + 1;
  fprintf(g, "set xrange [%.10g:%.10g]\n", t0, t1);

  /* title */
  char title[1024];
  if (o->title) {
    snprintf(title, sizeof title, "%s", o->title);
  } else {
    size_t len = 0;
    title[0] = '\0';
    for (int f = 0; f < nt && len < sizeof title - 1; f++) {
      len += (size_t)snprintf(title + len, sizeof title - len, "%s%s", f ? " vs " : "", t[f].path);
    }
    if (len < sizeof title - 1 && o->preset >= 0) {
      snprintf(title + len, sizeof title - len, ": %s", presets[o->preset]);
    }
  }
  /* the same horizontal margins in every panel, so that the time axes line up; legend right */
  double top = 1.0 - 50.0 / h, bottom = 60.0 / h;
  double step = (top - bottom) / npanel;
  fprintf(g, "set multiplot title ");
  put_quoted(g, title);
  fprintf(g, " font ',13'\n");
  fprintf(g, "set lmargin at screen %.4f\nset rmargin at screen %.4f\n", 90.0 / w,
          1.0 - 260.0 / w);
  double rm = 1.0 - 260.0 / w;
  fprintf(g, "set offsets 0, 0, graph 0.06, graph 0.06\n");
  fprintf(g, "set grid lc rgb '#dddddd' lw 1\nset border lw 1\nset tics nomirror out\n"
             "set xzeroaxis lt 1 lc rgb '#999999' lw 1\nset format y '%%g'\n");
  if (o->mark_peaks) mark_peaks(g, s, ns, t);

  for (int p = 0; p < npanel; p++) {
    char ylabel[256];
    fprintf(g, "set tmargin at screen %.4f\nset bmargin at screen %.4f\n", top - p * step,
            top - (p + 1) * step + 0.06 * step);
    fprintf(g, "set key at screen %.4f, screen %.4f left top Left reverse samplen 3 spacing 1.1\n",
            rm + 15.0 / w, top - p * step);
    fprintf(g, "set ylabel ");
    put_quoted(g, panel_label(s, ns, p, t, ylabel, sizeof ylabel));
    fputc('\n', g);
    if (p == npanel - 1) fprintf(g, "set xlabel 'time (s)'\nset format x '%%g'\n");
    else fprintf(g, "unset xlabel\nset format x ''\n");
    fprintf(g, "plot ");
    int first = 1;
    for (int i = 0; i < ns; i++) {
      if (s[i].panel != p) continue;
      char legend[600];
      if (nt > 1) snprintf(legend, sizeof legend, "%s:%s", t[s[i].file].label, t[s[i].file].names[s[i].col]);
      else snprintf(legend, sizeof legend, "%s", t[s[i].file].names[s[i].col]);
      char data[4096];
      snprintf(data, sizeof data, "%s/data%d.txt", dir, s[i].file);
      fprintf(g, "%s", first ? "" : ", \\\n     ");
      put_quoted(g, data);
      fprintf(g, " using 1:%d with lines lw 2 lc rgb '%s' dt %d title ", data_column(s, i),
              colours[s[i].colour % 10], 1 + s[i].file % 5);
      put_quoted(g, legend);
      first = 0;
    }
    fputc('\n', g);
    if (p == 0 && o->mark_peaks) fprintf(g, "unset label\n");
  }
  fprintf(g, "unset multiplot\nset output\n");
  return ferror(g) ? -1 : 0;
}

/* ---- command --------------------------------------------------------------------------- */

static int parse(int argc, char **argv, plot_opts *o) {
  memset(o, 0, sizeof *o);
  o->preset = -1;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      help(stdout);
      return -1;
    } else if (!strcmp(a, "--columns") && v) {
      o->columns = v;
      i++;
    } else if (!strcmp(a, "--preset") && v) {
      for (int p = 0; p < P_N; p++) {
        if (!strcmp(v, presets[p])) o->preset = p;
      }
      if (o->preset < 0) {
        cli_errorf("plot: unknown preset '%s' (angles, torques, forces, activations, reactions)", v);
        return EXIT_USAGE;
      }
      i++;
    } else if (!strcmp(a, "-o") && v) {
      o->out = v;
      i++;
    } else if (!strcmp(a, "--title") && v) {
      if (has_control(v)) {
        cli_errorf("plot: --title expects printable text, found a control character");
        return EXIT_USAGE;
      }
      o->title = v;
      i++;
    } else if (!strcmp(a, "--joint") && v) {
      o->joint = v;
      i++;
    } else if (!strcmp(a, "--mark-peaks")) {
      o->mark_peaks = 1;
    } else if (!strcmp(a, "--size") && v) {
      if (sscanf(v, "%dx%d", &o->width, &o->height) != 2 || o->width < 200 || o->height < 150 ||
          o->width > 10000 || o->height > 10000) {
        cli_errorf("plot: --size expects WxH in pixels (200x150 .. 10000x10000), found '%s'", v);
        return EXIT_USAGE;
      }
      i++;
    } else if (a[0] == '-' && a[1]) {
      cli_errorf("plot: unknown or incomplete option '%s' (see dynsim plot --help)", a);
      return EXIT_USAGE;
    } else {
      if (o->nfile >= MAX_FILES) {
        cli_errorf("plot: at most %d files", MAX_FILES);
        return EXIT_USAGE;
      }
      o->files[o->nfile++] = a;
    }
  }
  if (o->nfile == 0) {
    cli_errorf("plot: expected at least one FILE.mot or FILE.ktx (see dynsim plot --help)");
    return EXIT_USAGE;
  }
  if (o->columns && o->preset >= 0) {
    cli_errorf("plot: give --columns or --preset, not both");
    return EXIT_USAGE;
  }
  return 0;
}

/* the plot itself, once the tables are read and the curves chosen */
static int render(const plot_opts *o, const char *out, const char *ext, plot_table *t, int nt,
                  series *s, int ns, int npanel) {
  char gnuplot[4096];
  if (!cli_find_program("gnuplot", gnuplot, sizeof gnuplot)) {
    cli_errorf("plot: gnuplot not found on PATH (install the Debian package gnuplot-nox)");
    return EXIT_INTERNAL;
  }
  char dir[] = "/tmp/dynsim-plot-XXXXXX";
  if (!mkdtemp(dir)) {
    cli_errorf("plot: cannot create a temporary directory: %s", strerror(errno));
    return EXIT_INTERNAL;
  }
  char script[4096], tmp_out[4096];
  snprintf(script, sizeof script, "%s/plot.gp", dir);
  int rc = EXIT_OK;
  if (cli_tmp_output(out, tmp_out, sizeof tmp_out) != 0) {
    cli_errorf("%s: cannot write: %s", out, strerror(errno));
    rc = EXIT_INPUT;
    goto cleanup_dir;
  }
  for (int f = 0; f < nt; f++) {
    if (write_data(dir, f, &t[f], s, ns) != 0) {
      cli_errorf("plot: cannot write the data file in %s", dir);
      rc = EXIT_INTERNAL;
      goto cleanup;
    }
  }
  FILE *g = fopen(script, "w");
  if (!g || write_script(g, o, ext, tmp_out, dir, t, nt, s, ns, npanel) != 0 || fclose(g) != 0) {
    cli_errorf("plot: cannot write the gnuplot script in %s", dir);
    rc = EXIT_INTERNAL;
    goto cleanup;
  }
  char *args[] = {gnuplot, script, NULL};
  int st = cli_run_program(args, 0);
  if (st != 0) {
    cli_errorf("plot: gnuplot failed (exit status %d) on %s", st, script);
    rc = EXIT_INTERNAL;
    goto cleanup;
  }
  /* gnuplot exits 0 on a full disk: the file must be complete before it is renamed */
  if (cli_output_complete(tmp_out, ext) != 0 ||
      (!strcmp(ext, "pdf") && cli_pdf_fixed_dates(tmp_out) != 0)) {
    cli_errorf("%s: cannot write: the plot file is incomplete (disk full?)", out);
    rc = EXIT_INPUT;
    goto cleanup;
  }
  if (cli_commit_output(tmp_out, out) != 0) {
    cli_errorf("%s: cannot write: %s", out, strerror(errno));
    rc = EXIT_INPUT;
  }
cleanup:
  cli_discard_output(tmp_out);
  for (int f = 0; f < nt; f++) {
    char p[4096];
    snprintf(p, sizeof p, "%s/data%d.txt", dir, f);
    unlink(p);
  }
  unlink(script);
cleanup_dir:
  rmdir(dir);
  return rc;
}

int cmd_plot(int argc, char **argv) {
  plot_opts o;
  int rc = parse(argc, argv, &o);
  if (rc != 0) return rc < 0 ? EXIT_OK : rc;

  /* output name and format */
  char def_out[4096], ext[16];
  const char *out = o.out;
  if (!out) {
    const char *dot = strrchr(o.files[0], '.');
    const char *slash = strrchr(o.files[0], '/');
    int n = (dot && (!slash || dot > slash)) ? (int)(dot - o.files[0]) : (int)strlen(o.files[0]);
    snprintf(def_out, sizeof def_out, "%.*s.png", n, o.files[0]);
    out = def_out;
  }
  cli_extension(out, ext, sizeof ext);
  if (strcmp(ext, "png") && strcmp(ext, "svg") && strcmp(ext, "pdf")) {
    cli_errorf("plot: output '%s': expected a .png, .svg or .pdf name", out);
    return EXIT_USAGE;
  }
  {
    dyn_error gerr;
    if (dyn_output_check(out, o.files, o.nfile, &gerr) != DYN_OK) {
      cli_print_error(&gerr);
      return EXIT_INPUT;
    }
  }

  plot_table t[MAX_FILES];
  int nt = 0;
  series s[MAX_SERIES];
  int ns = 0;
  for (; nt < o.nfile; nt++) {
    dyn_error err;
    if (plot_table_read(o.files[nt], &t[nt], &err) != DYN_OK) {
      cli_print_error(&err);
      rc = cli_exit_code(err.code);
      goto done;
    }
  }

  /* curves */
  if (o.columns) {
    rc = select_columns(o.columns, t, nt, s, &ns);
    if (rc) goto done;
  } else {
    for (int f = 0; f < nt; f++) {
      int p = o.preset >= 0 ? o.preset : default_preset(&t[f]);
      if (select_preset(&t[f], f, p, o.joint, s, &ns) < 0) {
        cli_errorf("plot: more than %d curves", MAX_SERIES);
        rc = EXIT_USAGE;
        goto done;
      }
    }
    if (ns == 0) {
      const char *why[] = {"gencoord columns", "<q>_torque columns (an inverse-dynamics output)",
                           "<muscle>_frc columns (output_muscle_forces yes)",
                           "activation columns (output_muscle_activations yes)",
                           "<joint>_reaction_x/y columns (output_joint_reaction_forces yes)"};
      int p = o.preset >= 0 ? o.preset : P_ANGLES;
      cli_errorf("plot: preset '%s' found no %s in the input", presets[p], why[p]);
      list_columns(t, nt);
      rc = EXIT_INPUT;
      goto done;
    }
  }

  /* panels: one per unit, in order of first appearance; colours: one per column name */
  int npanel = 0;
  plot_unit punit[PU_NUNIT + 4];
  int pgroup[PU_NUNIT + 4];
  for (int i = 0; i < ns; i++) {
    int p = 0;
    while (p < npanel && (punit[p] != s[i].unit || pgroup[p] != s[i].group)) p++;
    if (p == npanel) {
      punit[npanel] = s[i].unit;
      pgroup[npanel++] = s[i].group;
    }
    s[i].panel = p;
    int c = -1;
    for (int j = 0; j < i && c < 0; j++) {
      if (s[j].panel == p && !strcmp(t[s[j].file].names[s[j].col], t[s[i].file].names[s[i].col])) {
        c = s[j].colour;
      }
    }
    if (c < 0) {
      c = 0;
      for (int j = 0; j < i; j++) {
        if (s[j].panel == p && s[j].colour >= c) c = s[j].colour + 1;
      }
    }
    s[i].colour = c;
  }

  rc = render(&o, out, ext, t, nt, s, ns, npanel);
  if (rc == EXIT_OK) printf("wrote %s\n", out);
done:
  for (int f = 0; f < nt; f++) plot_table_free(&t[f]);
  return rc;
}
