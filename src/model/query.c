/* query.c -- loading the model handle (read, fit GCV functions through the engine, resolve,
 * assemble once through the engine) and its query functions (dynsim.h, dynsim_model.h): counts, names,
 * lookups, per-coordinate/segment/joint/muscle info, the reader warnings, planarity and which
 * joints a muscle crosses. Plain reads of the resolved model (resolve.c); no Simbody. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "model/handle.h"

/* GCV functions (begingcvspline, gcv_spline excitations) are fitted at load, through the
 * engine (docs/model.md#gcv-smoothing) */
static dyn_status fit_gcv(const dyn_model_engine *e, dyn_function *fs, int nf, const char *path,
                          dyn_error *err) {
  for (int i = 0; i < nf; i++) {
    if (fs[i].kind != DYN_FUNC_GCV) continue;
    dyn_error e2;
    dyn_status st = e->fit_gcv(&fs[i], fs[i].cutoff_hz, &e2);
    if (st != DYN_OK) return dyn_error_set(err, st, path, fs[i].line, "GCV spline: %s", e2.message);
  }
  return DYN_OK;
}

static dyn_status read_and_resolve(dyn_model *m, const char *jnt_path, const char *msl_path,
                                   dyn_error *err) {
  dyn_status st = dyn_jnt_read(jnt_path, &m->jnt, err);
  if (st == DYN_OK && msl_path) {
    st = dyn_msl_read(msl_path, &m->msl, err);
    m->has_msl = st == DYN_OK;
  }
  const dyn_model_engine *e = m->engine;
  if (st == DYN_OK) st = fit_gcv(e, m->jnt.functions, m->jnt.nfunction, m->jnt.path, err);
  if (st == DYN_OK) st = fit_gcv(e, m->msl.functions, m->msl.nfunction, m->msl.path, err);
  if (st == DYN_OK) st = dyn_mmodel_resolve(&m->mm, &m->jnt, m->has_msl ? &m->msl : NULL, err);
  return st;
}

dyn_model *dyn_model_load_with(const dyn_model_engine *engine, const char *jnt_path,
                               const char *msl_path, dyn_error *err) {
  dyn_error_clear(err);
  if (!jnt_path) {
    dyn_error_set(err, DYN_ERR_BAD_ARG, NULL, 0, "dyn_model_load: jnt_path is NULL");
    return NULL;
  }
  dyn_model *m = calloc(1, sizeof *m);
  if (!m) {
    dyn_error_set(err, DYN_ERR_NOMEM, jnt_path, 0, "out of memory");
    return NULL;
  }
  m->engine = engine;
  if (read_and_resolve(m, jnt_path, msl_path, err) == DYN_OK) {
    const dyn_status st = engine->assemble(m, &m->spare);
    if (st == DYN_OK) return m;
    if (st == DYN_ERR_MODEL) {
      /* the engine's own text (SimTK file names, origin-shifted numbers) means nothing to a
       * user and never reaches a message; the readers and resolve.c check what they can name */
      dyn_error_set(err, st, m->jnt.path, 0, "expected a model the dynamics engine can assemble, "
                    "found one it refuses (no segment, joint or gencoord check of dynsim failed; "
                    "please report the file)");
    } else {
      dyn_error_set(err, st, m->jnt.path, 0, "unknown exception while loading");
    }
  }
  dyn_model_destroy(m);
  return NULL;
}

void dyn_model_destroy(dyn_model *m) {
  if (!m) return;
  if (m->spare && m->engine && m->engine->inverse_free) m->engine->inverse_free(m->spare);
  dyn_mmodel_free(&m->mm);
  dyn_jnt_free(&m->jnt);
  dyn_msl_free(&m->msl);
  free(m);
}

void *dyn_model_borrow_inverse(const dyn_model *m) {
  if (!m || !m->spare) return NULL;
  int *busy = (int *)&m->spare_busy;  /* logically mutable: the lending flag alone */
  return __atomic_exchange_n(busy, 1, __ATOMIC_ACQUIRE) == 0 ? m->spare : NULL;
}

int dyn_model_return_inverse(const dyn_model *m, void *inv) {
  if (!m || !inv || inv != m->spare) return 0;
  __atomic_store_n((int *)&m->spare_busy, 0, __ATOMIC_RELEASE);
  return 1;
}

int dyn_model_nq(const dyn_model *m) { return m ? m->mm.nq : 0; }
int dyn_model_nsegment(const dyn_model *m) { return m ? m->mm.nseg : 0; }
int dyn_model_njoint(const dyn_model *m) { return m ? m->mm.njoint : 0; }
int dyn_model_nmuscle(const dyn_model *m) { return m ? m->mm.nmuscle : 0; }

const char *dyn_model_q_name(const dyn_model *m, int i) {
  return m && i >= 0 && i < m->mm.nq ? m->mm.q[i].name : NULL;
}
const char *dyn_model_segment_name(const dyn_model *m, int i) {
  return m && i >= 0 && i < m->mm.nseg ? m->mm.seg[i].name : NULL;
}
const char *dyn_model_joint_name(const dyn_model *m, int i) {
  return m && i >= 0 && i < m->mm.njoint ? m->mm.joint[i].name : NULL;
}
const char *dyn_model_muscle_name(const dyn_model *m, int i) {
  return m && i >= 0 && i < m->mm.nmuscle ? m->mm.muscle[i].name : NULL;
}

int dyn_model_find_q(const dyn_model *m, const char *name) {
  for (int i = 0; m && name && i < m->mm.nq; i++) {
    if (!strcmp(m->mm.q[i].name, name)) return i;
  }
  return -1;
}
int dyn_model_find_segment(const dyn_model *m, const char *name) {
  for (int i = 0; m && name && i < m->mm.nseg; i++) {
    if (!strcmp(m->mm.seg[i].name, name)) return i;
  }
  return -1;
}
int dyn_model_find_muscle(const dyn_model *m, const char *name) {
  for (int i = 0; m && name && i < m->mm.nmuscle; i++) {
    if (!strcmp(m->mm.muscle[i].name, name)) return i;
  }
  return -1;
}

dyn_status dyn_model_get_q_info(const dyn_model *m, int iq, dyn_q_info *info) {
  if (!m || iq < 0 || iq >= m->mm.nq || !info) return DYN_ERR_BAD_ARG;
  const dyn_mq *q = &m->mm.q[iq];
  info->rotational = q->rotational;
  info->user_per_si = q->user_per_si;
  info->range[0] = q->range[0];
  info->range[1] = q->range[1];
  info->default_value = q->default_value;
  info->locked = q->locked;
  info->clamped = q->clamped;
  info->joint = q->joint;
  return DYN_OK;
}

dyn_status dyn_model_get_segment_info(const dyn_model *m, int is, dyn_segment_info *info) {
  if (!m || is < 0 || is >= m->mm.nseg || !info) return DYN_ERR_BAD_ARG;
  /* report the segment's own (file) inertial properties, not the lumped ones */
  const dyn_jnt_segment *js = &m->jnt.segments[is];
  info->mass_kg = js->mass_kg;
  for (int i = 0; i < 3; i++) info->com_m[i] = js->com_m[i];
  for (int i = 0; i < 9; i++) info->inertia[i] = js->inertia[i];
  info->parent_joint = m->mm.seg[is].parent_joint;
  info->kinematic = m->mm.seg[is].kinematic;
  return DYN_OK;
}

dyn_status dyn_model_get_joint_info(const dyn_model *m, int ij, dyn_joint_info *info) {
  if (!m || ij < 0 || ij >= m->mm.njoint || !info) return DYN_ERR_BAD_ARG;
  const dyn_mjoint *J = &m->mm.joint[ij];
  info->kind = J->kind;
  info->parent = J->parent;
  info->child = J->child;
  info->nmobility = J->nq;
  info->first_q = J->nq == 0 ? -1 : J->q[0];
  return DYN_OK;
}

const char *dyn_joint_kind_name(dyn_joint_kind kind) {
  switch (kind) {
    case DYN_JOINT_WELD: return "weld";
    case DYN_JOINT_PIN: return "pin";
    case DYN_JOINT_SLIDER: return "slider";
    case DYN_JOINT_CUSTOM: return "custom";
    case DYN_JOINT_KINEMATIC: return "kinematic";
  }
  return "unknown";
}

dyn_status dyn_model_get_muscle_info(const dyn_model *m, int im, dyn_muscle_info *info) {
  if (!m || im < 0 || im >= m->mm.nmuscle || !info) return DYN_ERR_BAD_ARG;
  *info = m->mm.muscle[im].info;
  return DYN_OK;
}

dyn_status dyn_model_get_gravity(const dyn_model *m, double g[3]) {
  if (!m || !g) return DYN_ERR_BAD_ARG;
  for (int i = 0; i < 3; i++) g[i] = m->mm.gravity[i];
  return DYN_OK;
}

const dyn_function *dyn_model_muscle_excitation(const dyn_model *m, int im, int *gencoord) {
  if (gencoord) *gencoord = 0;
  if (!m || im < 0 || im >= m->mm.nmuscle) return NULL;
  const dyn_mmuscle *M = &m->mm.muscle[im];
  if (M->info.has_pulse || !M->excitation) return NULL;
  if (gencoord) *gencoord = M->excitation_iq >= 0;
  return M->excitation;
}

int dyn_model_is_planar(const dyn_model *m) {
  if (!m || m->mm.gravity[2] != 0) return 0;
  for (int ij = 0; ij < m->mm.njoint; ij++) {
    const dyn_chain *c = &m->mm.joint[ij].chain;
    if (c->dof[2].is_function) return 0; /* tz varies */
    for (int k = 3; k < 6; k++) {
      const dyn_mdof *d = &c->dof[k];
      const double *ax = c->axis[k - 3];
      if ((d->is_function || d->value != 0) && (fabs(ax[0]) > 1e-12 || fabs(ax[1]) > 1e-12)) {
        return 0; /* a rotation about an axis out of the x-y plane's normal */
      }
    }
  }
  return 1;
}

int dyn_model_muscle_crosses(const dyn_model *m, int im, int ij) {
  if (!m || im < 0 || im >= m->mm.nmuscle || ij < 0 || ij >= m->mm.njoint) return 0;
  const char *in = m->mm.distal + (size_t)ij * m->mm.nseg; /* precomputed at load */
  const dyn_mmuscle *M = &m->mm.muscle[im];
  int inside = 0, outside = 0;
  for (int k = 0; k < M->npoint; k++) {
    if (in[M->points[k].host]) inside = 1; else outside = 1;
  }
  /* a wrap object's segment is loaded by the path too (docs/formats.md#wrap-objects) */
  for (int k = 0; k < M->nwrap; k++) {
    if (in[m->mm.wrap[M->wraps[k].iw].host]) inside = 1; else outside = 1;
  }
  return inside && outside;
}

const char *dyn_model_muscle_wrap_name(const dyn_model *m, int im, int k) {
  if (!m || im < 0 || im >= m->mm.nmuscle) return NULL;
  const dyn_mmuscle *M = &m->mm.muscle[im];
  if (k < 0 || k >= M->nwrap) return NULL;
  return m->mm.wrap[M->wraps[k].iw].name;
}

/* the joint file's reader warnings, then the muscle file's */
int dyn_model_warning_count(const dyn_model *m) {
  if (!m) return 0;
  return m->jnt.nwarning + (m->has_msl ? m->msl.nwarning : 0);
}

dyn_status dyn_model_warning(const dyn_model *m, int i, const char **file, int *line,
                             const char **text) {
  if (!m || i < 0 || i >= dyn_model_warning_count(m)) return DYN_ERR_BAD_ARG;
  const dyn_read_warning *w =
      i < m->jnt.nwarning ? &m->jnt.warning_list[i] : &m->msl.warning_list[i - m->jnt.nwarning];
  if (file) *file = w->file;
  if (line) *line = w->line;
  if (text) *text = w->text;
  return DYN_OK;
}
