/* anim_track.c -- a motion sampled on the model at the frame times of 'dynsim animate'
 * (anim.h); the drawing itself is the drawing module's (src/cli/draw/). */
#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "anim.h"

/* ---- tracks ---------------------------------------------------------------------------- */

static void set_err(dyn_error *err, dyn_status code, const char *file, const char *msg) {
  if (!err) return;
  memset(err, 0, sizeof *err);
  err->code = code;
  if (file) snprintf(err->file, sizeof err->file, "%s", file);
  snprintf(err->message, sizeof err->message, "%s", msg);
}

/* linear interpolation of column c of mot at time tt (clamped to the motion's range) */
static double sample(const dyn_motion *mot, int itime, int c, double tt) {
  const double *d = mot->data;
  int n = mot->nrow, w = mot->ncol;
  if (n == 1 || tt <= d[itime]) return d[c];
  if (tt >= d[(size_t)(n - 1) * w + itime]) return d[(size_t)(n - 1) * w + c];
  int lo = 0, hi = n - 1;
  while (hi - lo > 1) {
    int mid = (lo + hi) / 2;
    if (d[(size_t)mid * w + itime] <= tt) lo = mid;
    else hi = mid;
  }
  double t0 = d[(size_t)lo * w + itime], t1 = d[(size_t)hi * w + itime];
  double f = t1 > t0 ? (tt - t0) / (t1 - t0) : 0;
  return d[(size_t)lo * w + c] * (1 - f) + d[(size_t)hi * w + c] * f;
}

dyn_status anim_track_make(const dyn_model *m, const dyn_motion *mot, const char *path,
                           const double *t, int nframe, int want_values, anim_track *out,
                           dyn_error *err) {
  memset(out, 0, sizeof *out);
  int itime = dyn_motion_find_column(mot, "time");
  if (itime < 0 || mot->nrow < 1) {
    set_err(err, DYN_ERR_DATA, path, "expected a \"time\" column and at least one row");
    return DYN_ERR_DATA;
  }
  int nq = dyn_model_nq(m), nm = dyn_model_nmuscle(m);
  if (!t) nframe = mot->nrow;
  out->nframe = nframe;
  out->nq = nq;
  out->nmuscle = nm;
  out->t = malloc(sizeof(double) * (size_t)nframe);
  out->q = malloc(sizeof(double) * (size_t)nframe * (size_t)(nq > 0 ? nq : 1));
  if (!out->t || !out->q) {
    anim_track_free(out);
    set_err(err, DYN_ERR_NOMEM, NULL, "out of memory");
    return DYN_ERR_NOMEM;
  }
  for (int k = 0; k < nframe; k++) {
    out->t[k] = t ? t[k] : mot->data[(size_t)k * mot->ncol + itime];
  }

  /* coordinates: file value / (file unit per SI unit); radians files need no degree factor */
  int found = 0;
  for (int iq = 0; iq < nq; iq++) {
    dyn_q_info qi;
    dyn_model_get_q_info(m, iq, &qi);
    int c = dyn_motion_find_column(mot, dyn_model_q_name(m, iq));
    double f = qi.user_per_si;
    if (qi.rotational && !mot->in_degrees) f *= M_PI / 180.0;
    if (c == -2) { /* a repeated name: which one is the gencoord cannot be told */
      char msg[400];
      snprintf(msg, sizeof msg, "column \"%s\" appears more than once: which one is the "
               "gencoord is ambiguous", dyn_model_q_name(m, iq));
      anim_track_free(out);
      set_err(err, DYN_ERR_DUPLICATE, path, msg);
      return DYN_ERR_DUPLICATE;
    }
    if (c < 0) {
      fprintf(stderr, "dynsim: %s: no column \"%s\": the gencoord stays at its default\n", path,
              dyn_model_q_name(m, iq));
    } else {
      found++;
    }
    for (int k = 0; k < nframe; k++) {
      out->q[(size_t)k * nq + iq] = c < 0 ? qi.default_value : sample(mot, itime, c, out->t[k]) / f;
    }
  }
  if (nq > 0 && found == 0) {
    anim_track_free(out);
    set_err(err, DYN_ERR_DATA, path, "expected a column for at least one gencoord of the model, "
            "found none");
    return DYN_ERR_DATA;
  }

  /* muscle colours: activation columns (named after the muscles) first, else <muscle>_frc */
  if (!want_values || nm == 0) return DYN_OK;
  int *col = malloc(sizeof(int) * (size_t)nm);
  if (!col) {
    anim_track_free(out);
    return DYN_ERR_NOMEM;
  }
  int nact = 0, nfrc = 0;
  for (int im = 0; im < nm; im++) {
    if (dyn_motion_find_column(mot, dyn_model_muscle_name(m, im)) >= 0) nact++;
  }
  if (nact == 0) {
    for (int im = 0; im < nm; im++) {
      char name[300];
      snprintf(name, sizeof name, "%s_frc", dyn_model_muscle_name(m, im));
      col[im] = dyn_motion_find_column(mot, name);
      if (col[im] >= 0) nfrc++;
    }
  } else {
    for (int im = 0; im < nm; im++) col[im] = dyn_motion_find_column(mot, dyn_model_muscle_name(m, im));
  }
  if (nact + nfrc > 0) {
    out->value = malloc(sizeof(double) * (size_t)nframe * (size_t)nm);
    if (!out->value) {
      free(col);
      anim_track_free(out);
      return DYN_ERR_NOMEM;
    }
    double vmax = 0;
    for (int k = 0; k < nframe; k++) {
      for (int im = 0; im < nm; im++) {
        double v = col[im] < 0 ? 0 : sample(mot, itime, col[im], out->t[k]);
        if (!isfinite(v)) v = 0;
        out->value[(size_t)k * nm + im] = v;
        if (fabs(v) > vmax) vmax = fabs(v);
      }
    }
    out->value_is_force = nact == 0;
    out->force_max_N = out->value_is_force ? vmax : 0;
    for (size_t i = 0; i < (size_t)nframe * nm; i++) {
      double v = out->value[i];
      if (out->value_is_force) v = vmax > 0 ? fabs(v) / vmax : 0;
      out->value[i] = v < 0 ? 0 : v > 1 ? 1 : v;
    }
  }
  free(col);
  return DYN_OK;
}

void anim_track_free(anim_track *tr) {
  if (!tr) return;
  free(tr->t);
  free(tr->q);
  free(tr->value);
  memset(tr, 0, sizeof *tr);
}

