// joint.cpp -- the SIMM joint as one Simbody custom mobilizer (spec §3.3).
//
// A SIMM joint is four elementary factors applied in `order`, body-fixed: the translation
// t = (tx, ty, tz) along the current axes, and rotations r_i about axis_i (current frame).
// Every DOF is a constant or a function of one model coordinate. With the factors k written as
// unit twists S_k (rotation: (a_k, a_k x (p - o_k)); translation: (0, d_k), all in F, a_k and
// d_k the factor's axis carried along by the earlier rotations, o_k the origin it acts at),
//   V_FM = sum_k vdot_k S_k(p_M),            vdot_k = v_k'(q) qdot
//   H column j = sum_{k driven by q_j} v_k' S_k(p_M)
//   HDot u = sum_k v_k'' qdot^2 S_k + sum_k vdot_k dS_k/dt,
//   dS_k/dt (rotation) = (w_<k x a_k, (w_<k x a_k) x (p_M - o_k) + a_k x (pdot_M - odot_k)),
//   dS_k/dt (translation) = (0, w_<k x d_k),
// where w_<k and odot_k are the angular velocity and origin velocity of the frame the factor
// acts in. The knee of the kick model (one coordinate, tx(q), ty(q), r3 = q) reduces to the
// H-matrix recipe of simbody-notes.md.
#include <cmath>
#include <cstdarg>

#include "internal.hpp"

using namespace SimTK;

namespace dyn {

void Dof::eval(const double *q, double *v, double *d1, double *d2) const {
  if (!is_function) {
    *v = value;
    *d1 = 0;
    *d2 = 0;
    return;
  }
  double fd1 = 0, fd2 = 0;
  double fv = dyn_function_eval(f, q[iq] * user_per_si, &fd1, &fd2);
  *v = scale_out * fv;
  *d1 = scale_out * fd1 * user_per_si;
  *d2 = scale_out * fd2 * user_per_si * user_per_si;
}

namespace {

struct Factor {
  bool rot;
  Vec3 dir;     // a_k or d_k in F
  Vec3 origin;  // o_k: origin of the frame the factor acts in, in F
  double v, v1, v2;
  int iq;
};

// walk the chain; fills up to 6 factors and returns X_FM
int walk(const JointChain &c, const double *q, Factor *fs, Transform *X) {
  Rotation R;  // identity
  Vec3 o(0);
  int n = 0;
  for (int step = 0; step < 4; step++) {
    int kind = c.order[step];
    if (kind == 0) {
      for (int comp = 0; comp < 3; comp++) {
        Factor &f = fs[n++];
        f.rot = false;
        c.dof[comp].eval(q, &f.v, &f.v1, &f.v2);
        f.iq = c.dof[comp].is_function ? c.dof[comp].iq : -1;
        f.dir = R * Vec3(comp == 0, comp == 1, comp == 2);
        f.origin = o;
        o += f.dir * f.v;
      }
    } else {
      Factor &f = fs[n++];
      f.rot = true;
      const Dof &d = c.dof[2 + kind];
      d.eval(q, &f.v, &f.v1, &f.v2);
      f.iq = d.is_function ? d.iq : -1;
      const Vec3 &ax = c.axis[kind - 1];
      f.dir = R * ax;
      f.origin = o;
      R = R * Rotation(f.v, UnitVec3(ax));
    }
  }
  *X = Transform(R, o);
  return n;
}

inline SpatialVec twist(const Factor &f, const Vec3 &p) {
  if (f.rot) return SpatialVec(f.dir, f.dir % (p - f.origin));
  return SpatialVec(Vec3(0), f.dir);
}

}  // namespace

Transform JointChain::transform(const double *q) const {
  Factor fs[6];
  Transform X;
  walk(*this, q, fs, &X);
  return X;
}

void JointChain::jacobian(const double *q, const int *iqs, int n, SpatialVec *cols) const {
  Factor fs[6];
  Transform X;
  int nf = walk(*this, q, fs, &X);
  for (int j = 0; j < n; j++) {
    cols[j] = SpatialVec(Vec3(0), Vec3(0));
    for (int k = 0; k < nf; k++) {
      if (fs[k].iq == iqs[j]) cols[j] += fs[k].v1 * twist(fs[k], X.p());
    }
  }
}

SpatialVec JointChain::velocity(const double *q, const double *qdot) const {
  Factor fs[6];
  Transform X;
  int nf = walk(*this, q, fs, &X);
  SpatialVec V(Vec3(0), Vec3(0));
  for (int k = 0; k < nf; k++) {
    if (fs[k].iq >= 0) V += fs[k].v1 * qdot[fs[k].iq] * twist(fs[k], X.p());
  }
  return V;
}

void JointChain::hdot_columns(const double *q, const double *qdot, const int *iqs, int n,
                              SpatialVec *cols) const {
  Factor fs[6];
  Transform X;
  int nf = walk(*this, q, fs, &X);
  const Vec3 pM = X.p();
  double vdot[6];
  for (int k = 0; k < nf; k++) vdot[k] = fs[k].iq >= 0 ? fs[k].v1 * qdot[fs[k].iq] : 0.0;
  SpatialVec V(Vec3(0), Vec3(0));
  for (int k = 0; k < nf; k++) V += vdot[k] * twist(fs[k], pM);
  const Vec3 pMdot = V[1];
  for (int j = 0; j < n; j++) cols[j] = SpatialVec(Vec3(0), Vec3(0));

  // HDot_j = sum_{k driven by q_j} (v_k'' qdot_j S_k + v_k' dS_k/dt)
  Vec3 w(0);  // angular velocity of the frame factor k acts in
  for (int k = 0; k < nf; k++) {
    const Factor &f = fs[k];
    if (f.iq >= 0) {
      Vec3 odot(0);  // velocity of the origin the factor acts at, from the earlier factors
      for (int m = 0; m < k; m++) odot += vdot[m] * twist(fs[m], f.origin)[1];
      Vec3 adot = w % f.dir;
      SpatialVec Sdot = f.rot ? SpatialVec(adot, adot % (pM - f.origin) + f.dir % (pMdot - odot))
                              : SpatialVec(Vec3(0), adot);
      SpatialVec col = (f.v2 * qdot[f.iq]) * twist(f, pM) + f.v1 * Sdot;
      for (int j = 0; j < n; j++) {
        if (iqs[j] == f.iq) cols[j] += col;
      }
    }
    if (f.rot) w += vdot[k] * f.dir;
  }
}

Vec3 JointChain::point_derivative(const double *q, int iq, const Vec3 &p_M) const {
  Factor fs[6];
  Transform X;
  int nf = walk(*this, q, fs, &X);
  Vec3 p_F = X * p_M;
  Vec3 d(0);
  for (int k = 0; k < nf; k++) {
    if (fs[k].iq == iq) d += fs[k].v1 * twist(fs[k], p_F)[1];
  }
  return d;
}

bool JointChain::depends_on(int iq) const {
  for (const Dof &d : dof) {
    if (d.is_function && d.iq == iq) return true;
  }
  return false;
}

bool JointChain::all_constant() const {
  for (const Dof &d : dof) {
    if (d.is_function) return false;
  }
  return true;
}

dyn_status fail(dyn_error *err, dyn_status code, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  dyn_error_vset(err, code, nullptr, 0, fmt, ap);
  va_end(ap);
  return code;
}

}  // namespace dyn
