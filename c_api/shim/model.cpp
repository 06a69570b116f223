// model.cpp -- dyn_model: load the SIMM files, resolve coordinates, joints, kinematic segments
// and muscles into the immutable SI description (STYLE S3), plus the query functions.
#include <cmath>
#include <cstring>
#include <deque>

#include "internal.hpp"

using namespace SimTK;

namespace {

constexpr int kMaxQ = 64;  // coordinates per model (fixed buffers in the mobilizer)

dyn_status model_error(dyn_error *err, dyn_status code, const char *file, int line,
                       const char *fmt, ...) DYN_PRINTF(5, 6);
dyn_status model_error(dyn_error *err, dyn_status code, const char *file, int line,
                       const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  dyn_error_vset(err, code, file, line, fmt, ap);
  va_end(ap);
  return code;
}

// coordinates: the gencoords that are the identity DOF of some joint, in joint-file order
dyn_status resolve_coordinates(dyn_model *m, std::vector<int> &gc2q, dyn_error *err) {
  const dyn_jnt_file &j = m->jnt;
  gc2q.assign(j.ngencoord, -1);
  for (int ij = 0; ij < j.njoint; ij++) {
    for (int k = 0; k < 6; k++) {
      const dyn_jnt_dof &d = j.joints[ij].dof[k];
      if (d.kind != DYN_DOF_FUNCTION) continue;
      const dyn_jnt_gencoord &g = j.gencoords[d.gencoord];
      if (g.joint == ij && g.dof == k && gc2q[d.gencoord] < 0) {
        if ((int)m->qs.size() >= kMaxQ) {
          return model_error(err, DYN_ERR_LIMIT, j.path, g.line, "more than %d coordinates", kMaxQ);
        }
        dyn::ModelQ q;
        q.name = g.name;
        q.gencoord = d.gencoord;
        q.rotational = g.rotational != 0;
        q.user_per_si = std::fabs(g.user_per_si);  // our coordinate is the gencoord itself
        q.range[0] = g.range[0];
        q.range[1] = g.range[1];
        q.default_value = g.default_value;
        q.locked = g.locked != 0;
        q.clamped = g.clamped != 0;
        if (g.restraint_active) {
          if (g.restraint >= 0) q.restraint = &j.functions[g.restraint];
          if (g.min_restraint >= 0) q.min_restraint = &j.functions[g.min_restraint];
          if (g.max_restraint >= 0) q.max_restraint = &j.functions[g.max_restraint];
        }
        gc2q[d.gencoord] = (int)m->qs.size();
        m->qs.push_back(q);
      }
    }
  }
  // every gencoord used by a DOF must be a coordinate
  for (int ij = 0; ij < j.njoint; ij++) {
    for (int k = 0; k < 6; k++) {
      const dyn_jnt_dof &d = j.joints[ij].dof[k];
      if (d.kind == DYN_DOF_FUNCTION && gc2q[d.gencoord] < 0) {
        return model_error(err, DYN_ERR_MODEL, j.path, d.line,
                           "joint \"%s\": gencoord \"%s\" drives this DOF but is not the identity "
                           "DOF (function through (x,x) with slope 1) of any joint",
                           j.joints[ij].name, j.gencoords[d.gencoord].name);
      }
    }
  }
  return DYN_OK;
}

void setup_chain(const dyn_model *m, const dyn_jnt_joint &jj, const std::vector<int> &gc2q,
                 dyn::JointChain &c) {
  for (int i = 0; i < 4; i++) c.order[i] = jj.order[i];
  for (int a = 0; a < 3; a++) c.axis[a] = Vec3(jj.axis[a][0], jj.axis[a][1], jj.axis[a][2]);
  for (int k = 0; k < 6; k++) {
    const dyn_jnt_dof &d = jj.dof[k];
    dyn::Dof &o = c.dof[k];
    o.scale_out = k >= 3 ? 1.0 / dyn::kDegPerRad : 1.0;
    if (d.kind == DYN_DOF_FUNCTION) {
      o.is_function = true;
      o.f = &m->jnt.functions[d.function];
      o.iq = gc2q[d.gencoord];
      o.user_per_si = m->qs[o.iq].user_per_si;
    } else {
      o.value = d.value;
    }
  }
}

// is the joint exactly a pin about one rotation axis with constant translation first?
bool pin_fast_path(dyn::ModelJoint &J) {
  const dyn::JointChain &c = J.chain;
  if (J.qs.size() != 1 || c.order[0] != 0) return false;
  int rot = -1;
  for (int k = 0; k < 6; k++) {
    const dyn::Dof &d = c.dof[k];
    if (k < 3 && d.is_function) return false;
    if (k >= 3) {
      if (d.is_function) {
        if (rot >= 0) return false;
        rot = k;
      } else if (d.value != 0.0) {
        return false;
      }
    }
  }
  if (rot < 0) return false;
  const dyn::Dof &d = c.dof[rot];
  // identity: exactly two knots on y = x (SI angle = q)
  const dyn_function *f = d.f;
  if (f->kind == DYN_FUNC_STEP || f->n != 2) return false;
  if (f->x[0] != f->y[0] || f->x[1] != f->y[1]) return false;
  J.pin_axis = c.axis[rot - 3];
  J.pin_offset = Vec3(c.dof[0].value, c.dof[1].value, c.dof[2].value);
  return true;
}

dyn_status resolve_joints(dyn_model *m, const std::vector<int> &gc2q, dyn_error *err) {
  const dyn_jnt_file &j = m->jnt;
  m->ground = j.ground;
  m->segs.resize(j.nsegment);
  std::vector<int> parent_joint(j.nsegment, -1);
  for (int ij = 0; ij < j.njoint; ij++) {
    int c = j.joints[ij].child;
    if (c == j.ground) {
      return model_error(err, DYN_ERR_UNSUPPORTED, j.path, j.joints[ij].line,
                         "joint \"%s\": the ground segment cannot be a child (reversed joints "
                         "are not supported)", j.joints[ij].name);
    }
    if (parent_joint[c] >= 0) {
      return model_error(err, DYN_ERR_UNSUPPORTED, j.path, j.joints[ij].line,
                         "joint \"%s\": segment \"%s\" is already the child of joint \"%s\" "
                         "(closed loops are not supported)", j.joints[ij].name,
                         j.segments[c].name, j.joints[parent_joint[c]].name);
    }
    parent_joint[c] = ij;
  }
  // breadth-first from ground: parents before children
  std::deque<int> queue{j.ground};
  std::vector<char> seen(j.nsegment, 0);
  seen[j.ground] = 1;
  while (!queue.empty()) {
    int p = queue.front();
    queue.pop_front();
    for (int ij = 0; ij < j.njoint; ij++) {
      const dyn_jnt_joint &jj = j.joints[ij];
      if (jj.parent != p) continue;
      dyn::ModelJoint J;
      J.jnt_index = ij;
      J.name = jj.name;
      J.parent = jj.parent;
      J.child = jj.child;
      setup_chain(m, jj, gc2q, J.chain);
      for (int iq = 0; iq < (int)m->qs.size(); iq++) {
        const dyn_jnt_gencoord &g = j.gencoords[m->qs[iq].gencoord];
        if (g.joint == ij) {
          J.qs.push_back(iq);
          m->qs[iq].joint = (int)m->joints.size();
        }
      }
      bool foreign = false;
      for (const dyn::Dof &d : J.chain.dof) {
        if (!d.is_function) continue;
        bool own = false;
        for (int iq : J.qs) own = own || iq == d.iq;
        foreign = foreign || !own;
      }
      if (foreign && !J.qs.empty()) {
        return model_error(err, DYN_ERR_UNSUPPORTED, j.path, jj.line,
                           "joint \"%s\" has its own coordinates and also DOFs driven by another "
                           "joint's gencoord; only joints without own coordinates may do that",
                           jj.name);
      }
      if (J.qs.empty()) {
        J.kind = J.chain.all_constant() ? DYN_JOINT_WELD : DYN_JOINT_KINEMATIC;
      } else if (pin_fast_path(J)) {
        J.kind = DYN_JOINT_PIN;
      } else {
        J.kind = DYN_JOINT_CUSTOM;
      }
      if (J.kind == DYN_JOINT_KINEMATIC && m->segs[p].kinematic) {
        return model_error(err, DYN_ERR_UNSUPPORTED, j.path, jj.line,
                           "joint \"%s\": a kinematic segment (\"%s\") cannot carry another "
                           "kinematic segment", jj.name, j.segments[p].name);
      }
      if (m->segs[p].kinematic) {
        return model_error(err, DYN_ERR_UNSUPPORTED, j.path, jj.line,
                           "joint \"%s\": parent \"%s\" is a kinematic segment (its pose is a "
                           "function of another joint's gencoord); it cannot carry joints",
                           jj.name, j.segments[p].name);
      }
      int child = jj.child;
      m->segs[child].parent_joint = (int)m->joints.size();
      m->segs[child].kinematic = J.kind == DYN_JOINT_KINEMATIC;
      m->segs[child].host = m->segs[child].kinematic ? p : child;
      m->joints.push_back(J);
      if (!seen[child]) {
        seen[child] = 1;
        queue.push_back(child);
      }
    }
  }
  for (int s = 0; s < j.nsegment; s++) {
    dyn::ModelSegment &S = m->segs[s];
    const dyn_jnt_segment &js = j.segments[s];
    S.name = js.name;
    S.jnt_index = s;
    if (s == j.ground) S.host = s;
    if (!seen[s]) {
      return model_error(err, DYN_ERR_MODEL, j.path, js.line,
                         "segment \"%s\" is not connected to the ground segment \"%s\" by joints",
                         js.name, j.segments[j.ground].name);
    }
    S.mass_kg = js.mass_kg;
    S.com = Vec3(js.com_m[0], js.com_m[1], js.com_m[2]);
    for (int r = 0; r < 3; r++) {
      for (int c = 0; c < 3; c++) S.inertia(r, c) = js.inertia[3 * r + c];
    }
  }
  return DYN_OK;
}

// a kinematic segment's mass is lumped into its host at the default pose (models/README.md)
void lump_kinematic_masses(dyn_model *m) {
  std::vector<double> q0(m->qs.size());
  for (size_t i = 0; i < q0.size(); i++) q0[i] = m->qs[i].default_value;
  for (dyn::ModelSegment &S : m->segs) {
    if (!S.kinematic || S.mass_kg <= 0) continue;
    dyn::ModelSegment &H = m->segs[S.host];
    Transform X = m->joints[S.parent_joint].chain.transform(q0.data());
    Vec3 c_k = X * S.com;
    Mat33 I_k = X.R() * S.inertia * ~X.R();
    double mt = H.mass_kg + S.mass_kg;
    Vec3 c = (H.mass_kg * H.com + S.mass_kg * c_k) / mt;
    auto shift = [](double mass, const Vec3 &d) {
      Mat33 E(1);
      return mass * ((~d * d) * E - d * ~d);
    };
    Mat33 I = H.inertia + shift(H.mass_kg, H.com - c) + I_k + shift(S.mass_kg, c_k - c);
    H.mass_kg = mt;
    H.com = c;
    H.inertia = I;
    H.lumped_mass_kg += S.mass_kg;
  }
}

dyn_status resolve_muscles(dyn_model *m, const std::vector<int> &gc2q, dyn_error *err) {
  const dyn_msl_file &f = m->msl;
  const dyn_jnt_file &j = m->jnt;
  auto find_q = [&](const char *name) -> int {
    int g = dyn_jnt_find_gencoord(&j, name);
    return g >= 0 ? gc2q[g] : -1;
  };
  for (int im = 0; im < f.nmuscle; im++) {
    const dyn_msl_muscle &src = f.muscles[im];
    dyn::ModelMuscle M;
    M.name = src.name;
    M.src = &src;
    if (src.nwrap > 0) {
      return model_error(err, DYN_ERR_UNSUPPORTED, f.path, src.line,
                         "muscle \"%s\" uses wrap object \"%s\": wrap objects are not supported "
                         "yet", src.name, src.wrap_objects[0]);
    }
    if (src.npoint < 2) {
      return model_error(err, DYN_ERR_MODEL, f.path, src.line,
                         "muscle \"%s\" has %d path points; at least 2 are needed", src.name,
                         src.npoint);
    }
    for (int ip = 0; ip < src.npoint; ip++) {
      const dyn_msl_point &sp = src.points[ip];
      dyn::PathPoint P;
      P.line = sp.line;
      P.segment = dyn_jnt_find_segment(&j, sp.segment);
      if (P.segment < 0) {
        return model_error(err, DYN_ERR_UNDEFINED, f.path, sp.line,
                           "muscle \"%s\": segment \"%s\" is not in the joint file %s", src.name,
                           sp.segment, j.path);
      }
      P.host = m->segs[P.segment].host;
      P.p = Vec3(sp.p_m[0], sp.p_m[1], sp.p_m[2]);
      for (int c = 0; c < 3; c++) {
        if (sp.moving[c] < 0) continue;
        P.moving[c] = &f.functions[sp.moving[c]];
        P.moving_iq[c] = find_q(sp.moving_gc[c]);
        if (P.moving_iq[c] < 0) {
          return model_error(err, DYN_ERR_UNDEFINED, f.path, sp.line,
                             "muscle \"%s\": moving point uses \"%s\", which is not a coordinate "
                             "of the model", src.name, sp.moving_gc[c]);
        }
      }
      for (int r = 0; r < sp.nrange; r++) {
        int iq = find_q(sp.ranges[r].gencoord);
        if (iq < 0) {
          return model_error(err, DYN_ERR_UNDEFINED, f.path, sp.line,
                             "muscle \"%s\": range names \"%s\", which is not a coordinate of "
                             "the model", src.name, sp.ranges[r].gencoord);
        }
        double s = m->qs[iq].user_per_si;
        P.ranges.push_back({iq, sp.ranges[r].lo / s, sp.ranges[r].hi / s});
      }
      M.points.push_back(P);
    }
    dyn_muscle_info &I = M.info;
    I.max_force_N = src.max_force_N;
    I.opt_fiber_length_m = src.opt_fiber_length_m;
    I.tendon_slack_length_m = src.tendon_slack_length_m;
    I.pennation_rad = src.pennation_rad;
    I.max_contraction_velocity = src.max_contraction_velocity;
    I.timescale_s = src.timescale_s;
    I.activation1 = src.activation1;
    I.activation2 = src.activation2;
    I.damping = src.damping;
    I.model = src.model;
    I.law = DYN_MUSCLE_SIMM4;
    I.has_pulse = src.has_pulse;
    I.onset_s = src.onset_s;
    I.offset_s = src.offset_s;
    I.level = src.level;
    I.npoint = src.npoint;
    if (src.tendon_curve >= 0) M.tendon = &f.functions[src.tendon_curve];
    if (src.active_curve >= 0) M.active = &f.functions[src.active_curve];
    if (src.passive_curve >= 0) M.passive = &f.functions[src.passive_curve];
    if (src.fv_curve >= 0) M.fv = &f.functions[src.fv_curve];
    if (!M.tendon || !M.active) {
      return model_error(err, DYN_ERR_MISSING, f.path, src.line,
                         "muscle \"%s\" has no tendon or active force-length curve", src.name);
    }
    if (src.excitation >= 0) {
      M.excitation = &f.functions[src.excitation];
      const char *ab = src.excitation_abscissa ? src.excitation_abscissa : "time";
      if (strcmp(ab, "time") != 0) {
        M.excitation_iq = find_q(ab);
        if (M.excitation_iq < 0) {
          return model_error(err, DYN_ERR_UNDEFINED, f.path, src.line,
                             "muscle \"%s\": excitation abscissa \"%s\" is neither time nor a "
                             "coordinate", src.name, ab);
        }
      }
    }
    m->muscles.push_back(M);
  }
  return DYN_OK;
}

}  // namespace

extern "C" {

dyn_model *dyn_model_load(const char *jnt_path, const char *msl_path, dyn_error *err) {
  dyn_error_clear(err);
  if (!jnt_path) {
    dyn_error_set(err, DYN_ERR_BAD_ARG, nullptr, 0, "dyn_model_load: jnt_path is NULL");
    return nullptr;
  }
  dyn_model *m = nullptr;
  try {
    m = new dyn_model();
    dyn_status st = dyn_jnt_read(jnt_path, &m->jnt, err);
    if (st == DYN_OK && msl_path) {
      st = dyn_msl_read(msl_path, &m->msl, err);
      m->has_msl = st == DYN_OK;
    }
    // GCV functions (begingcvspline, gcv_spline excitations) are fitted now (spec §8)
    for (int pass = 0; st == DYN_OK && pass < 2; pass++) {
      dyn_function *fs = pass ? m->msl.functions : m->jnt.functions;
      int nf = pass ? m->msl.nfunction : m->jnt.nfunction;
      const char *path = pass ? m->msl.path : m->jnt.path;
      for (int i = 0; st == DYN_OK && i < nf; i++) {
        if (fs[i].kind != DYN_FUNC_GCV) continue;
        dyn_error e2;
        st = dyn_function_fit_gcv(&fs[i], fs[i].cutoff_hz, &e2);
        if (st != DYN_OK) {
          dyn_error_set(err, st, path, fs[i].line, "GCV spline: %s", e2.message);
        }
      }
    }
    std::vector<int> gc2q;
    if (st == DYN_OK) st = resolve_coordinates(m, gc2q, err);
    if (st == DYN_OK) st = resolve_joints(m, gc2q, err);
    if (st == DYN_OK && m->has_msl) st = resolve_muscles(m, gc2q, err);
    if (st == DYN_OK) {
      lump_kinematic_masses(m);
      for (size_t ij = 0; ij < m->joints.size(); ij++) {
        m->distal.push_back(dyn::distal_segments(m, (int)ij));
      }
      m->gravity = Vec3(m->jnt.gravity[0], m->jnt.gravity[1], m->jnt.gravity[2]);
      // assemble once to catch Simbody-level problems at load time
      auto S = dyn::build_system(m, true);
      dyn::finish_system(*S);
      return m;
    }
  } catch (const std::exception &e) {
    dyn_error_set(err, DYN_ERR_MODEL, jnt_path, 0, "cannot assemble the model: %s", e.what());
  } catch (...) {
    dyn_error_set(err, DYN_ERR_INTERNAL, jnt_path, 0, "unknown exception while loading");
  }
  dyn_model_destroy(m);
  return nullptr;
}

void dyn_model_destroy(dyn_model *m) {
  if (!m) return;
  dyn_jnt_free(&m->jnt);
  dyn_msl_free(&m->msl);
  delete m;
}

int dyn_model_nq(const dyn_model *m) { return m ? (int)m->qs.size() : 0; }
int dyn_model_nsegment(const dyn_model *m) { return m ? (int)m->segs.size() : 0; }
int dyn_model_njoint(const dyn_model *m) { return m ? (int)m->joints.size() : 0; }
int dyn_model_nmuscle(const dyn_model *m) { return m ? (int)m->muscles.size() : 0; }

const char *dyn_model_q_name(const dyn_model *m, int i) {
  return m && i >= 0 && i < (int)m->qs.size() ? m->qs[i].name.c_str() : nullptr;
}
const char *dyn_model_segment_name(const dyn_model *m, int i) {
  return m && i >= 0 && i < (int)m->segs.size() ? m->segs[i].name.c_str() : nullptr;
}
const char *dyn_model_joint_name(const dyn_model *m, int i) {
  return m && i >= 0 && i < (int)m->joints.size() ? m->joints[i].name.c_str() : nullptr;
}
const char *dyn_model_muscle_name(const dyn_model *m, int i) {
  return m && i >= 0 && i < (int)m->muscles.size() ? m->muscles[i].name.c_str() : nullptr;
}

int dyn_model_find_q(const dyn_model *m, const char *name) {
  if (!m || !name) return -1;
  for (size_t i = 0; i < m->qs.size(); i++) {
    if (m->qs[i].name == name) return (int)i;
  }
  return -1;
}
int dyn_model_find_segment(const dyn_model *m, const char *name) {
  if (!m || !name) return -1;
  for (size_t i = 0; i < m->segs.size(); i++) {
    if (m->segs[i].name == name) return (int)i;
  }
  return -1;
}
int dyn_model_find_muscle(const dyn_model *m, const char *name) {
  if (!m || !name) return -1;
  for (size_t i = 0; i < m->muscles.size(); i++) {
    if (m->muscles[i].name == name) return (int)i;
  }
  return -1;
}

dyn_status dyn_model_get_q_info(const dyn_model *m, int iq, dyn_q_info *info) {
  if (!m || iq < 0 || iq >= (int)m->qs.size() || !info) return DYN_ERR_BAD_ARG;
  const dyn::ModelQ &q = m->qs[iq];
  info->rotational = q.rotational;
  info->user_per_si = q.user_per_si;
  info->range[0] = q.range[0];
  info->range[1] = q.range[1];
  info->default_value = q.default_value;
  info->locked = q.locked;
  info->clamped = q.clamped;
  info->joint = q.joint;
  return DYN_OK;
}

dyn_status dyn_model_get_segment_info(const dyn_model *m, int is, dyn_segment_info *info) {
  if (!m || is < 0 || is >= (int)m->segs.size() || !info) return DYN_ERR_BAD_ARG;
  const dyn::ModelSegment &s = m->segs[is];
  // report the segment's own (file) inertial properties, not the lumped ones
  const dyn_jnt_segment &js = m->jnt.segments[is];
  info->mass_kg = js.mass_kg;
  for (int i = 0; i < 3; i++) info->com_m[i] = js.com_m[i];
  for (int i = 0; i < 9; i++) info->inertia[i] = js.inertia[i];
  info->parent_joint = s.parent_joint;
  info->kinematic = s.kinematic;
  return DYN_OK;
}

dyn_status dyn_model_get_joint_info(const dyn_model *m, int ij, dyn_joint_info *info) {
  if (!m || ij < 0 || ij >= (int)m->joints.size() || !info) return DYN_ERR_BAD_ARG;
  const dyn::ModelJoint &J = m->joints[ij];
  info->kind = J.kind;
  info->parent = J.parent;
  info->child = J.child;
  info->nmobility = (int)J.qs.size();
  info->first_q = J.qs.empty() ? -1 : J.qs[0];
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
  if (!m || im < 0 || im >= (int)m->muscles.size() || !info) return DYN_ERR_BAD_ARG;
  *info = m->muscles[im].info;
  return DYN_OK;
}

dyn_status dyn_model_get_gravity(const dyn_model *m, double g[3]) {
  if (!m || !g) return DYN_ERR_BAD_ARG;
  for (int i = 0; i < 3; i++) g[i] = m->gravity[i];
  return DYN_OK;
}

}  // extern "C"
