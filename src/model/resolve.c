/* resolve.c -- the read SIMM files into the resolved model: which gencoords are coordinates
 * and which joint owns each, mobilizer kinds (weld, pin, custom, kinematic), kinematic
 * segments and their hosts, mass lumping, muscles with resolved path points, and the distal
 * segment sets of every joint (docs/model-layer.md). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/dyn_internal.h"
#include "io/io_internal.h"
#include "model/model.h"

static const double kDegPerRad = 57.295779513082320876798154814105;

/* coordinates: the gencoords that are the identity DOF of some joint, in joint-file order */
static dyn_status resolve_coordinates(dyn_mmodel *m, const dyn_jnt_file *j, int *gc2q,
                                      dyn_error *err) {
  for (int g = 0; g < j->ngencoord; g++) gc2q[g] = -1;
  for (int ij = 0; ij < j->njoint; ij++) {
    for (int k = 0; k < 6; k++) {
      const dyn_jnt_dof *d = &j->joints[ij].dof[k];
      if (d->kind != DYN_DOF_FUNCTION) continue;
      const dyn_jnt_gencoord *g = &j->gencoords[d->gencoord];
      if (g->joint != ij || g->dof != k || gc2q[d->gencoord] >= 0) continue;
      dyn_mq *q = &m->q[m->nq];
      q->name = g->name;
      q->gencoord = d->gencoord;
      q->joint = -1;
      q->rotational = g->rotational != 0;
      q->user_per_si = fabs(g->user_per_si);  /* our coordinate is the gencoord itself */
      q->range[0] = g->range[0];
      q->range[1] = g->range[1];
      q->default_value = g->default_value;
      q->locked = g->locked != 0;
      q->clamped = g->clamped != 0;
      if (g->restraint_active) {
        if (g->restraint >= 0) q->restraint = &j->functions[g->restraint];
        if (g->min_restraint >= 0) q->min_restraint = &j->functions[g->min_restraint];
        if (g->max_restraint >= 0) q->max_restraint = &j->functions[g->max_restraint];
      }
      gc2q[d->gencoord] = m->nq++;
    }
  }
  /* a gencoord that drives DOFs without being the identity DOF of any joint (a spine roll
   * spread over several vertebrae) is a coordinate too, after those, in joint-file order of
   * first use; the first joint in build order with a body claims it (classify_joint) */
  for (int ij = 0; ij < j->njoint; ij++) {
    for (int k = 0; k < 6; k++) {
      const dyn_jnt_dof *d = &j->joints[ij].dof[k];
      if (d->kind != DYN_DOF_FUNCTION || gc2q[d->gencoord] >= 0) continue;
      const dyn_jnt_gencoord *g = &j->gencoords[d->gencoord];
      dyn_mq *q = &m->q[m->nq];
      q->name = g->name;
      q->gencoord = d->gencoord;
      q->joint = -1;
      q->rotational = g->rotational != 0;
      q->user_per_si = fabs(g->user_per_si);
      q->range[0] = g->range[0];
      q->range[1] = g->range[1];
      q->default_value = g->default_value;
      q->locked = g->locked != 0;
      q->clamped = g->clamped != 0;
      if (g->restraint_active) {
        if (g->restraint >= 0) q->restraint = &j->functions[g->restraint];
        if (g->min_restraint >= 0) q->min_restraint = &j->functions[g->min_restraint];
        if (g->max_restraint >= 0) q->max_restraint = &j->functions[g->max_restraint];
      }
      gc2q[d->gencoord] = m->nq++;
    }
  }
  (void)err;
  return DYN_OK;
}

static void setup_chain(const dyn_mmodel *m, const dyn_jnt_file *j, const dyn_jnt_joint *jj,
                        const int *gc2q, dyn_chain *c) {
  memset(c, 0, sizeof *c);
  for (int i = 0; i < 4; i++) c->order[i] = jj->order[i];
  memcpy(c->axis, jj->axis, sizeof c->axis);
  for (int k = 0; k < 6; k++) {
    const dyn_jnt_dof *d = &jj->dof[k];
    dyn_mdof *o = &c->dof[k];
    o->scale_out = k >= 3 ? 1.0 / kDegPerRad : 1.0;
    o->user_per_si = 1;
    o->iq = -1;
    if (d->kind == DYN_DOF_FUNCTION) {
      o->is_function = 1;
      o->f = &j->functions[d->function];
      o->iq = gc2q[d->gencoord];
      o->user_per_si = m->q[o->iq].user_per_si;
    } else {
      o->value = d->value;
    }
  }
}

/* is the joint exactly a pin about one rotation axis with constant translation first? */
static int pin_fast_path(dyn_mjoint *J) {
  const dyn_chain *c = &J->chain;
  if (J->nq != 1 || c->order[0] != 0) return 0;
  int rot = -1;
  for (int k = 0; k < 6; k++) {
    const dyn_mdof *d = &c->dof[k];
    if (k < 3 && d->is_function) return 0;
    if (k >= 3 && d->is_function) {
      if (rot >= 0) return 0;
      rot = k;
    } else if (k >= 3 && d->value != 0.0) {
      return 0;
    }
  }
  if (rot < 0) return 0;
  /* identity: exactly two knots on y = x (SI angle = q) */
  const dyn_function *f = c->dof[rot].f;
  if (f->kind == DYN_FUNC_STEP || f->n != 2) return 0;
  if (f->x[0] != f->y[0] || f->x[1] != f->y[1]) return 0;
  memcpy(J->pin_axis, c->axis[rot - 3], sizeof J->pin_axis);
  for (int i = 0; i < 3; i++) J->pin_offset[i] = c->dof[i].value;
  return 1;
}

static int carries_joints(const dyn_jnt_file *j, int seg) {
  for (int ij = 0; ij < j->njoint; ij++) {
    if (j->joints[ij].parent == seg) return 1;
  }
  return 0;
}

static int has_q(const int *list, int n, int iq) {
  for (int i = 0; i < n; i++) {
    if (list[i] == iq) return 1;
  }
  return 0;
}

/* The joint's own coordinates, its coupled mobilities and its mobilizer kind. Own: the
 * gencoords whose identity DOF it holds, and non-identity coordinates no earlier joint has
 * claimed. A joint with no own coordinate whose child is massless and carries no joints is
 * kinematic (no body); otherwise every coordinate it does not own becomes a coupled mobility
 * (docs/model.md#coupled-coordinates). */
static dyn_status classify_joint(dyn_mmodel *m, const dyn_jnt_file *j, int ij, int p,
                                 dyn_mjoint *J, dyn_error *err) {
  const dyn_jnt_joint *jj = &j->joints[ij];
  int drv[6], nd = 0;  /* coordinates driving this joint's DOFs */
  for (int k = 0; k < 6; k++) {
    const dyn_mdof *d = &J->chain.dof[k];
    if (d->is_function && !has_q(drv, nd, d->iq)) drv[nd++] = d->iq;
  }
  for (int iq = 0; iq < m->nq; iq++) {
    if (j->gencoords[m->q[iq].gencoord].joint == ij) J->q[J->nq++] = iq;
  }
  const int leaf = j->segments[jj->child].mass_kg == 0 && !carries_joints(j, jj->child);
  if (J->nq == 0 && nd > 0 && leaf) {
    J->kind = DYN_JOINT_KINEMATIC;
  } else {
    for (int i = 0; i < nd; i++) {
      const int iq = drv[i];
      if (has_q(J->q, J->nq, iq)) continue;
      if (m->q[iq].joint < 0 && j->gencoords[m->q[iq].gencoord].joint < 0) {
        J->q[J->nq++] = iq;  /* claimed: resolve_joints records the owner */
        m->q[iq].joint = -2;
      } else {
        J->shadow[J->nshadow++] = iq;
      }
    }
    m->nshadow += J->nshadow;
    if (J->nq == 0 && J->nshadow == 0) {
      J->kind = DYN_JOINT_WELD;
    } else {
      J->kind = J->nshadow == 0 && pin_fast_path(J) ? DYN_JOINT_PIN : DYN_JOINT_CUSTOM;
    }
  }
  if (m->seg[p].kinematic) {  /* cannot happen: a kinematic segment carries no joints */
    return dyn_error_set(err, DYN_ERR_UNSUPPORTED, j->path, jj->line,
                         "joint \"%s\": parent \"%s\" is a kinematic segment (its pose is a "
                         "function of another joint's gencoord); it cannot carry joints",
                         jj->name, j->segments[p].name);
  }
  return DYN_OK;
}

/* every coordinate has an owner joint with a body: a gencoord that only moves massless
 * kinematic segments would have nothing to carry its dynamics */
static dyn_status check_owners(const dyn_mmodel *m, const dyn_jnt_file *j, dyn_error *err) {
  for (int iq = 0; iq < m->nq; iq++) {
    if (m->q[iq].joint >= 0) continue;
    const dyn_jnt_gencoord *g = &j->gencoords[m->q[iq].gencoord];
    int line = g->line;
    const char *joint = "?", *seg = "?";
    for (int k = 0; k < m->njoint; k++) {
      if (dyn_chain_depends_on(&m->joint[k].chain, iq)) {
        line = j->joints[m->joint[k].jnt_index].line;
        joint = m->joint[k].name;
        seg = j->segments[m->joint[k].child].name;
        break;
      }
    }
    return dyn_error_set(err, DYN_ERR_MODEL, j->path, line,
                         "joint \"%s\": gencoord \"%s\" is the identity DOF of no joint and "
                         "moves only massless segments without joints (\"%s\"); expected it to "
                         "drive at least one joint whose child has mass or carries joints",
                         joint, g->name, seg);
  }
  return DYN_OK;
}

/* every segment is the child of at most one joint, and never the ground */
static dyn_status check_tree(const dyn_jnt_file *j, int *parent_joint, dyn_error *err) {
  for (int s = 0; s < j->nsegment; s++) parent_joint[s] = -1;
  for (int ij = 0; ij < j->njoint; ij++) {
    const int c = j->joints[ij].child;
    if (c == j->ground) {
      return dyn_error_set(err, DYN_ERR_UNSUPPORTED, j->path, j->joints[ij].line,
                           "joint \"%s\": the ground segment cannot be a child (reversed joints "
                           "are not supported)", j->joints[ij].name);
    }
    if (parent_joint[c] >= 0) {
      return dyn_error_set(err, DYN_ERR_UNSUPPORTED, j->path, j->joints[ij].line,
                           "joint \"%s\": segment \"%s\" is already the child of joint \"%s\" "
                           "(closed loops are not supported)", j->joints[ij].name,
                           j->segments[c].name, j->joints[parent_joint[c]].name);
    }
    parent_joint[c] = ij;
  }
  return DYN_OK;
}

/* joints breadth-first from the ground (parents before children); queue (nsegment) */
static dyn_status resolve_joints(dyn_mmodel *m, const dyn_jnt_file *j, const int *gc2q,
                                 int *queue, char *seen, dyn_error *err) {
  int head = 0, tail = 0;
  queue[tail++] = j->ground;
  seen[j->ground] = 1;
  while (head < tail) {
    const int p = queue[head++];
    for (int ij = 0; ij < j->njoint; ij++) {
      const dyn_jnt_joint *jj = &j->joints[ij];
      if (jj->parent != p) continue;
      dyn_mjoint *J = &m->joint[m->njoint];
      memset(J, 0, sizeof *J);
      J->jnt_index = ij;
      J->name = jj->name;
      J->parent = jj->parent;
      J->child = jj->child;
      setup_chain(m, j, jj, gc2q, &J->chain);
      dyn_status st = classify_joint(m, j, ij, p, J, err);
      if (st != DYN_OK) return st;
      for (int i = 0; i < J->nq; i++) m->q[J->q[i]].joint = m->njoint;
      dyn_mseg *c = &m->seg[jj->child];
      c->parent_joint = m->njoint;
      c->kinematic = J->kind == DYN_JOINT_KINEMATIC;
      c->host = c->kinematic ? p : jj->child;
      m->njoint++;
      if (!seen[jj->child]) {
        seen[jj->child] = 1;
        queue[tail++] = jj->child;
      }
    }
  }
  return DYN_OK;
}

static dyn_status resolve_segments(dyn_mmodel *m, const dyn_jnt_file *j, const char *seen,
                                   dyn_error *err) {
  for (int s = 0; s < j->nsegment; s++) {
    dyn_mseg *S = &m->seg[s];
    const dyn_jnt_segment *js = &j->segments[s];
    S->name = js->name;
    if (s == j->ground) S->host = s;
    if (!seen[s]) {
      return dyn_error_set(err, DYN_ERR_MODEL, j->path, js->line,
                           "segment \"%s\" is not connected to the ground segment \"%s\" by "
                           "joints", js->name, j->segments[j->ground].name);
    }
    S->mass_kg = js->mass_kg;
    memcpy(S->com, js->com_m, sizeof S->com);
    memcpy(S->inertia, js->inertia, sizeof S->inertia);
  }
  return DYN_OK;
}

/* I += mass (|d|^2 E - d d^T): the parallel-axis shift of a point mass at d */
static void add_shift(double *I, double mass, const double d[3]) {
  const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  for (int r = 0; r < 3; r++) {
    for (int c = 0; c < 3; c++) I[3 * r + c] += mass * ((r == c ? dd : 0.0) - d[r] * d[c]);
  }
}

/* a kinematic segment's mass would be lumped into its host at the default pose; since a
 * massive one gets a coupled body (classify_joint), every kinematic segment is massless and
 * this changes nothing */
static void lump_kinematic_masses(dyn_mmodel *m, double *q0) {
  for (int i = 0; i < m->nq; i++) q0[i] = m->q[i].default_value;
  for (int s = 0; s < m->nseg; s++) {
    dyn_mseg *S = &m->seg[s];
    if (!S->kinematic || S->mass_kg <= 0) continue;
    dyn_mseg *H = &m->seg[S->host];
    dyn_xform X;
    dyn_chain_transform(&m->joint[S->parent_joint].chain, q0, &X);
    double ck[3], Ik[9], t[9], c[3], dh[3], dk[3];
    dyn_xform_point(&X, S->com, ck);
    for (int r = 0; r < 3; r++) {  /* Ik = R I R^T */
      for (int k = 0; k < 3; k++) {
        t[3 * r + k] = 0;
        for (int l = 0; l < 3; l++) t[3 * r + k] += X.R[3 * r + l] * S->inertia[3 * l + k];
      }
    }
    for (int r = 0; r < 3; r++) {
      for (int k = 0; k < 3; k++) {
        Ik[3 * r + k] = 0;
        for (int l = 0; l < 3; l++) Ik[3 * r + k] += t[3 * r + l] * X.R[3 * k + l];
      }
    }
    const double mt = H->mass_kg + S->mass_kg;
    for (int i = 0; i < 3; i++) {
      c[i] = (H->mass_kg * H->com[i] + S->mass_kg * ck[i]) / mt;
      dh[i] = H->com[i] - c[i];
      dk[i] = ck[i] - c[i];
    }
    add_shift(H->inertia, H->mass_kg, dh);
    for (int i = 0; i < 9; i++) H->inertia[i] += Ik[i];
    add_shift(H->inertia, S->mass_kg, dk);
    H->mass_kg = mt;
    memcpy(H->com, c, sizeof c);
    H->lumped_mass_kg += S->mass_kg;
  }
}

/* distal[j][s]: segment s is distal to joint j (its child and every descendant) */
static void distal_sets(dyn_mmodel *m) {
  for (int ij = 0; ij < m->njoint; ij++) {
    char *in = m->distal + (size_t)ij * m->nseg;
    in[m->joint[ij].child] = 1;
    /* joints are in build order (parents first): one pass marks every descendant */
    for (int k = 0; k < m->njoint; k++) {
      if (in[m->joint[k].parent]) in[m->joint[k].child] = 1;
    }
  }
}

static int find_q(const dyn_jnt_file *j, const int *gc2q, const char *name) {
  const int g = dyn_jnt_find_gencoord(j, name);
  return g >= 0 ? gc2q[g] : -1;
}

static dyn_status resolve_point(dyn_mmodel *m, const dyn_jnt_file *j, const dyn_msl_file *f,
                                const int *gc2q, const dyn_msl_muscle *src,
                                const dyn_msl_point *sp, dyn_mpoint *P, dyn_error *err) {
  P->line = sp->line;
  P->segment = dyn_jnt_find_segment(j, sp->segment);
  if (P->segment < 0) {
    return dyn_error_set(err, DYN_ERR_UNDEFINED, f->path, sp->line,
                         "muscle \"%s\": segment \"%s\" is not in the joint file %s", src->name,
                         sp->segment, j->path);
  }
  P->host = m->seg[P->segment].host;
  memcpy(P->p, sp->p_m, sizeof P->p);
  for (int c = 0; c < 3; c++) {
    P->moving_iq[c] = -1;
    if (sp->moving[c] < 0) continue;
    P->moving[c] = &f->functions[sp->moving[c]];
    P->moving_iq[c] = find_q(j, gc2q, sp->moving_gc[c]);
    if (P->moving_iq[c] < 0) {
      return dyn_error_set(err, DYN_ERR_UNDEFINED, f->path, sp->line,
                           "muscle \"%s\": moving point uses \"%s\", which is not a coordinate "
                           "of the model", src->name, sp->moving_gc[c]);
    }
  }
  P->ranges = calloc((size_t)sp->nrange + 1, sizeof *P->ranges);
  if (!P->ranges) return dyn_error_set(err, DYN_ERR_NOMEM, f->path, sp->line, "out of memory");
  for (int r = 0; r < sp->nrange; r++) {
    const int iq = find_q(j, gc2q, sp->ranges[r].gencoord);
    if (iq < 0) {
      return dyn_error_set(err, DYN_ERR_UNDEFINED, f->path, sp->line,
                           "muscle \"%s\": range names \"%s\", which is not a coordinate of "
                           "the model", src->name, sp->ranges[r].gencoord);
    }
    const double s = m->q[iq].user_per_si;
    P->ranges[P->nrange++] = (dyn_mrange){iq, sp->ranges[r].lo / s, sp->ranges[r].hi / s};
  }
  return DYN_OK;
}

static void muscle_info(const dyn_msl_muscle *src, dyn_muscle_info *I) {
  memset(I, 0, sizeof *I);
  I->max_force_N = src->max_force_N;
  I->opt_fiber_length_m = src->opt_fiber_length_m;
  I->tendon_slack_length_m = src->tendon_slack_length_m;
  I->pennation_rad = src->pennation_rad;
  I->max_contraction_velocity = src->max_contraction_velocity;
  I->timescale_s = src->timescale_s;
  I->activation1 = src->activation1;
  I->activation2 = src->activation2;
  I->damping = src->damping;
  I->model = src->model;
  I->law = DYN_MUSCLE_SIMM4;
  I->has_pulse = src->has_pulse;
  I->onset_s = src->onset_s;
  I->offset_s = src->offset_s;
  I->level = src->level;
  I->npoint = src->npoint;
  I->nwrap = src->nwrap;
}

static dyn_status resolve_curves(const dyn_jnt_file *j, const dyn_msl_file *f, const int *gc2q,
                                 const dyn_msl_muscle *src, dyn_mmuscle *M, dyn_error *err) {
  if (src->tendon_curve >= 0) M->tendon = &f->functions[src->tendon_curve];
  if (src->active_curve >= 0) M->active = &f->functions[src->active_curve];
  if (src->passive_curve >= 0) M->passive = &f->functions[src->passive_curve];
  if (src->fv_curve >= 0) M->fv = &f->functions[src->fv_curve];
  if (!M->tendon || !M->active) {
    return dyn_error_set(err, DYN_ERR_MISSING, f->path, src->line,
                         "muscle \"%s\" has no tendon or active force-length curve", src->name);
  }
  M->excitation_iq = -1;
  if (src->excitation < 0) return DYN_OK;
  M->excitation = &f->functions[src->excitation];
  const char *ab = src->excitation_abscissa ? src->excitation_abscissa : "time";
  if (strcmp(ab, "time") == 0) return DYN_OK;
  M->excitation_iq = find_q(j, gc2q, ab);
  if (M->excitation_iq < 0) {
    return dyn_error_set(err, DYN_ERR_UNDEFINED, f->path, src->line,
                         "muscle \"%s\": excitation abscissa \"%s\" is neither time nor a "
                         "coordinate", src->name, ab);
  }
  return DYN_OK;
}

/* the jnt file's wrap objects (docs/formats.md#wrap-objects) */
static dyn_status resolve_wraps(dyn_mmodel *m, const dyn_jnt_file *j, dyn_error *err) {
  static const char *const types[] = {"sphere", "cylinder", "ellipsoid", "torus"};
  m->wrap = calloc((size_t)j->nwrap + 1, sizeof *m->wrap);
  if (!m->wrap) return dyn_error_set(err, DYN_ERR_NOMEM, j->path, 0, "out of memory");
  for (int i = 0; i < j->nwrap; i++) {
    const dyn_jnt_wrap *w = &j->wraps[i];
    dyn_mwrap *W = &m->wrap[i];
    m->nwrap++;
    W->name = w->name;
    W->type = DYN_WRAPOBJ_SPHERE;
    for (int t = 0; w->type && t < 4; t++) {
      if (!strcmp(w->type, types[t])) W->type = (dyn_wrap_type)t;
    }
    if (w->segment < 0 || w->segment >= m->nseg) {
      return dyn_error_set(err, DYN_ERR_UNDEFINED, j->path, w->line,
                           "wrap object \"%s\": expected a segment of the model, found index %d",
                           w->name, w->segment);
    }
    W->segment = w->segment;
    W->host = m->seg[w->segment].host;
    memcpy(W->X_SW.R, w->R, sizeof W->X_SW.R);
    memcpy(W->X_SW.p, w->translation_m, sizeof W->X_SW.p);
    memcpy(W->radius, w->radius, sizeof W->radius);
    W->quad_axis = w->quadrant_axis;
    W->quad_sign = w->quadrant_sign;
    W->active = w->active;
    W->method = w->method;
    W->line = w->line;
    const double *r = w->radius;
    const int equal = W->type == DYN_WRAPOBJ_ELLIPSOID && r[0] == r[1] && r[1] == r[2];
    if (W->type == DYN_WRAPOBJ_ELLIPSOID && equal) W->type = DYN_WRAPOBJ_SPHERE;
  }
  return DYN_OK;
}

/* a muscle's `wrapobject` lines: the object by name, its method, its point range */
static dyn_status resolve_wrap_uses(dyn_mmodel *m, const dyn_msl_file *f,
                                    const dyn_msl_muscle *src, dyn_mmuscle *M, dyn_error *err) {
  if (src->nwrap == 0) return DYN_OK;
  M->wraps = calloc((size_t)src->nwrap, sizeof *M->wraps);
  if (!M->wraps) return dyn_error_set(err, DYN_ERR_NOMEM, f->path, src->line, "out of memory");
  for (int k = 0; k < src->nwrap; k++) {
    const int line = src->wrap_line ? src->wrap_line[k] : src->line;
    int iw = -1;
    for (int i = 0; i < m->nwrap; i++) {
      if (dyn_name_eq(m->wrap[i].name, src->wrap_objects[k])) iw = i;
    }
    if (iw < 0) {
      return dyn_error_set(err, DYN_ERR_UNDEFINED, f->path, line,
                           "muscle \"%s\": expected a wrap object of the joint file after "
                           "'wrapobject', found \"%s\"", src->name, src->wrap_objects[k]);
    }
    const dyn_mwrap *W = &m->wrap[iw];
    if (W->type == DYN_WRAPOBJ_TORUS && W->quad_axis >= 0) {
      return dyn_error_set(err, DYN_ERR_UNSUPPORTED, f->path, line,
                           "muscle \"%s\" uses wrap object \"%s\": a torus with a quadrant "
                           "is not supported yet (use quadrant all)", src->name, W->name);
    }
    if (W->type == DYN_WRAPOBJ_ELLIPSOID && W->quad_axis >= 0) {
      return dyn_error_set(err, DYN_ERR_UNSUPPORTED, f->path, line,
                           "muscle \"%s\" uses wrap object \"%s\": an ellipsoid with a "
                           "quadrant is not supported yet (use quadrant all)", src->name,
                           W->name);
    }
    dyn_mwrapuse *U = &M->wraps[k];
    M->nwrap++;
    U->iw = iw;
    U->method = src->wrap_method && src->wrap_method[k] ? src->wrap_method[k] : W->method;
    U->p1 = U->p2 = -1;
    if (src->wrap_range && src->wrap_range[2 * k] > 0) {
      U->p1 = src->wrap_range[2 * k] - 1;
      U->p2 = src->wrap_range[2 * k + 1] - 1;
    }
  }
  return DYN_OK;
}

static dyn_status resolve_muscle(dyn_mmodel *m, const dyn_jnt_file *j, const dyn_msl_file *f,
                                 const int *gc2q, const dyn_msl_muscle *src, dyn_mmuscle *M,
                                 dyn_error *err) {
  M->name = src->name;
  M->src = src;
  if (src->npoint < 2) {
    return dyn_error_set(err, DYN_ERR_MODEL, f->path, src->line,
                         "muscle \"%s\" has %d path points; at least 2 are needed", src->name,
                         src->npoint);
  }
  M->points = calloc((size_t)src->npoint, sizeof *M->points);
  if (!M->points) return dyn_error_set(err, DYN_ERR_NOMEM, f->path, src->line, "out of memory");
  for (int ip = 0; ip < src->npoint; ip++) {
    M->npoint++;
    dyn_status st = resolve_point(m, j, f, gc2q, src, &src->points[ip], &M->points[ip], err);
    if (st != DYN_OK) return st;
  }
  dyn_status st = resolve_wrap_uses(m, f, src, M, err);
  if (st != DYN_OK) return st;
  if (src->npoint + 2 * src->nwrap > m->max_points) m->max_points = src->npoint + 2 * src->nwrap;
  muscle_info(src, &M->info);
  return resolve_curves(j, f, gc2q, src, M, err);
}

/* mark the coordinates that move segment s within its host: the kinematic joints from s up to
 * its host body */
static void mark_kinematic(const dyn_mmodel *m, int s, char *in) {
  for (int guard = 0; guard < m->nseg && m->seg[s].kinematic && m->seg[s].parent_joint >= 0;
       guard++) {
    const dyn_mjoint *J = &m->joint[m->seg[s].parent_joint];
    for (int j = 0; j < m->nq; j++) {
      if (dyn_chain_depends_on(&J->chain, j)) in[j] = 1;
    }
    s = J->parent;
  }
}

/* mark in `in` (nq flags) the coordinates that move body segment `host`'s frame */
static void mark_host(const dyn_mmodel *m, int host, char *in) {
  for (int j = 0; j < m->nq; j++) {
    if (m->distal[(size_t)m->q[j].joint * m->nseg + host]) in[j] = 1;
  }
  for (int ij = 0; ij < m->njoint; ij++) {  /* coupled mobilities turning a joint above it */
    const dyn_mjoint *J = &m->joint[ij];
    if (!m->distal[(size_t)ij * m->nseg + host]) continue;
    for (int k = 0; k < J->nshadow; k++) in[J->shadow[k]] = 1;
  }
}

/* 1 if joint ij moves some but not all of the n host bodies h (docs/model-layer.md#per-muscle-coordinates) */
static int crosses(const dyn_mmodel *m, int ij, const int *h, int n) {
  int k = 0;
  for (int i = 0; i < n; i++) k += m->distal[(size_t)ij * m->nseg + h[i]] != 0;
  return k > 0 && k < n;
}

/* a list of the coordinates flagged in `in` (nq) into *list, *n */
static dyn_status flagged(const dyn_mmodel *m, const char *in, int **list, int *n) {
  *list = calloc((size_t)m->nq + 1, sizeof **list);
  if (!*list) return DYN_ERR_NOMEM;
  for (int j = 0; j < m->nq; j++) {
    if (in[j]) (*list)[(*n)++] = j;
  }
  return DYN_OK;
}

/* each muscle's coordinate lists (dyn_mmuscle.coord, .cross); needs the distal sets. in, own
 * (nq flags), h (capacity max_points): scratch */
static dyn_status muscle_coords(dyn_mmodel *m, char *in, char *own, int *h) {
  for (int im = 0; im < m->nmuscle; im++) {
    dyn_mmuscle *M = &m->muscle[im];
    int nh = 0;
    memset(in, 0, (size_t)m->nq);
    memset(own, 0, (size_t)m->nq);  /* coordinates moving a point within its body or the
                                       active point set */
    for (int ip = 0; ip < M->npoint; ip++) {
      const dyn_mpoint *P = &M->points[ip];
      h[nh++] = P->host;
      mark_kinematic(m, P->segment, own);
      for (int c = 0; c < 3; c++) {
        if (P->moving[c]) own[P->moving_iq[c]] = 1;
      }
      for (int r = 0; r < P->nrange; r++) own[P->ranges[r].iq] = 1;
    }
    for (int w = 0; w < M->nwrap; w++) {
      const dyn_mwrap *W = &m->wrap[M->wraps[w].iw];
      h[nh++] = W->host;
      mark_kinematic(m, W->segment, own);
    }
    for (int i = 0; i < nh; i++) mark_host(m, h[i], in);
    for (int j = 0; j < m->nq; j++) in[j] = in[j] || own[j];
    dyn_status st = flagged(m, in, &M->coord, &M->ncoord);
    if (st != DYN_OK) return st;
    /* the crossed ones: a coordinate turning every host body together moves the path rigidly */
    for (int j = 0; j < m->nq; j++) {
      if (crosses(m, m->q[j].joint, h, nh)) own[j] = 1;
    }
    for (int ij = 0; ij < m->njoint; ij++) {  /* coupled mobilities of a crossed joint */
      for (int k = 0; crosses(m, ij, h, nh) && k < m->joint[ij].nshadow; k++) {
        own[m->joint[ij].shadow[k]] = 1;
      }
    }
    st = flagged(m, own, &M->cross, &M->ncross);
    if (st != DYN_OK) return st;
  }
  return DYN_OK;
}

static dyn_status allocate(dyn_mmodel *m, const dyn_jnt_file *j, const dyn_msl_file *f,
                           dyn_error *err) {
  const size_t ns = (size_t)j->nsegment, nj = (size_t)j->njoint;
  m->q = calloc((size_t)j->ngencoord + 1, sizeof *m->q);
  m->joint = calloc(nj + 1, sizeof *m->joint);
  m->seg = calloc(ns + 1, sizeof *m->seg);
  m->distal = calloc(nj * ns + 1, 1);
  m->muscle = calloc((f ? (size_t)f->nmuscle : 0) + 1, sizeof *m->muscle);
  if (!m->q || !m->joint || !m->seg || !m->distal || !m->muscle) {
    return dyn_error_set(err, DYN_ERR_NOMEM, j->path, 0, "out of memory");
  }
  m->nseg = j->nsegment;
  for (int s = 0; s < j->nsegment; s++) m->seg[s].parent_joint = -1;
  return DYN_OK;
}

static dyn_status resolve_all(dyn_mmodel *m, const dyn_jnt_file *j, const dyn_msl_file *f,
                              int *work, dyn_error *err) {
  int *gc2q = work, *queue = work + j->ngencoord, *parent_joint = queue + j->nsegment;
  char *seen = (char *)(parent_joint + j->nsegment);
  dyn_status st = allocate(m, j, f, err);
  if (st == DYN_OK) st = resolve_coordinates(m, j, gc2q, err);
  if (st == DYN_OK) st = check_tree(j, parent_joint, err);
  if (st == DYN_OK) st = resolve_joints(m, j, gc2q, queue, seen, err);
  if (st == DYN_OK) st = check_owners(m, j, err);
  if (st == DYN_OK) st = resolve_segments(m, j, seen, err);
  if (st == DYN_OK) st = resolve_wraps(m, j, err);
  for (int im = 0; st == DYN_OK && f && im < f->nmuscle; im++) {
    m->nmuscle++;
    st = resolve_muscle(m, j, f, gc2q, &f->muscles[im], &m->muscle[im], err);
  }
  if (st != DYN_OK) return st;
  lump_kinematic_masses(m, (double *)work);
  distal_sets(m);
  memcpy(m->gravity, j->gravity, sizeof m->gravity);
  char *in = calloc(2 * (size_t)m->nq + 1, 1);
  int *h = calloc((size_t)m->max_points + 1, sizeof *h);
  st = in && h ? muscle_coords(m, in, in + m->nq, h) : DYN_ERR_NOMEM;
  free(in);
  free(h);
  if (st != DYN_OK) return dyn_error_set(err, st, j->path, 0, "out of memory");
  return DYN_OK;
}

dyn_status dyn_mmodel_resolve(dyn_mmodel *m, const dyn_jnt_file *j, const dyn_msl_file *f,
                              dyn_error *err) {
  memset(m, 0, sizeof *m);
  m->ground = j->ground;
  /* scratch: gc2q (ngencoord), queue, parent_joint (nsegment each), seen (nsegment chars);
   * reused afterwards as q0 (nq doubles) for the mass lumping */
  const size_t nint = (size_t)j->ngencoord + 2 * (size_t)j->nsegment;
  const size_t bytes = nint * sizeof(int) + (size_t)j->nsegment + 16;
  const size_t qbytes = ((size_t)j->ngencoord + 1) * sizeof(double);
  int *work = calloc(1, bytes > qbytes ? bytes : qbytes);
  if (!work) return dyn_error_set(err, DYN_ERR_NOMEM, j->path, 0, "out of memory");
  dyn_status st = resolve_all(m, j, f, work, err);
  free(work);
  if (st != DYN_OK) dyn_mmodel_free(m);
  return st;
}

void dyn_mmodel_free(dyn_mmodel *m) {
  if (!m) return;
  for (int im = 0; m->muscle && im < m->nmuscle; im++) {
    for (int ip = 0; ip < m->muscle[im].npoint; ip++) free(m->muscle[im].points[ip].ranges);
    free(m->muscle[im].points);
    free(m->muscle[im].wraps);
    free(m->muscle[im].coord);
    free(m->muscle[im].cross);
  }
  free(m->wrap);
  free(m->q);
  free(m->joint);
  free(m->seg);
  free(m->muscle);
  free(m->distal);
  memset(m, 0, sizeof *m);
}

void dyn_mmodel_restraints(const dyn_mmodel *m, const double *q, double *tau) {
  for (int i = 0; i < m->nq; i++) {
    const dyn_mq *c = &m->q[i];
    const double s = c->user_per_si, qu = q[i] * s;
    double t = 0;
    /* docs/formats.md#jnt-gencoords: restraint over the whole range; min/max restraints outside it
     * (user units) */
    if (c->restraint) t += dyn_function_eval(c->restraint, qu, NULL, NULL);
    if (c->min_restraint && q[i] < c->range[0]) {
      t += dyn_function_eval(c->min_restraint, c->range[0] * s - qu, NULL, NULL);
    }
    if (c->max_restraint && q[i] > c->range[1]) {
      t -= dyn_function_eval(c->max_restraint, qu - c->range[1] * s, NULL, NULL);
    }
    tau[i] = t;
  }
}
