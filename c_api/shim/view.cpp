// view.cpp -- dyn_model_view_motion: playback in the Simbody visualizer (dynsim_view.h).
// The visualizer only needs a System to attach to; the scene is drawn in ground by a
// DecorationGenerator from the public pose and path calls, so this file translates only
// (STYLE S1): a ground-only MultibodySystem, one State whose time is the frame time.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <thread>
#include <vector>

#include "dynsim_view.h"
#include "internal.hpp"

using namespace SimTK;

namespace {

// blue (0) .. red (1), as the cairo animation (src/cli/anim_render.c)
Vec3 value_colour(double v) {
  return Vec3(0.10 + 0.85 * v, 0.10 + 0.15 * (1 - std::abs(2 * v - 1)), 0.90 - 0.80 * v);
}

class Scene : public DecorationGenerator {
 public:
  Scene(const dyn_model *m, int nq, int nmuscle) : m_(m), nq_(nq), nm_(nmuscle) {
    int ns = dyn_model_nsegment(m);
    pos_.resize(3 * ns);
    rot_.resize(9 * ns);
    parent_.assign(ns, -1);
    has_child_.assign(ns, 0);
    mass_.assign(ns, 0);
    com_.assign(3 * ns, 0);
    for (int s = 0; s < ns; s++) {
      dyn_segment_info si;
      dyn_model_get_segment_info(m, s, &si);
      mass_[s] = si.mass_kg;
      for (int i = 0; i < 3; i++) com_[3 * s + i] = si.com_m[i];
      if (si.parent_joint >= 0) {
        dyn_joint_info ji;
        dyn_model_get_joint_info(m, si.parent_joint, &ji);
        parent_[s] = ji.parent;
      }
    }
    for (int s = 0; s < ns; s++) {
      if (parent_[s] >= 0 && mass_[s] > 0) has_child_[parent_[s]] = 1;
    }
    int maxp = 1;
    for (int im = 0; im < nmuscle; im++) {
      dyn_muscle_info mi;
      if (dyn_model_get_muscle_info(m, im, &mi) == DYN_OK && mi.npoint + 2 * mi.nwrap > maxp) {
        maxp = mi.npoint + 2 * mi.nwrap;  // tangent points of wrap objects
      }
    }
    pts_.resize(3 * maxp);
  }
  void set_frame(const double *q, const double *value) {
    q_ = q;
    value_ = value;
  }
  void generateDecorations(const State &, Array_<DecorativeGeometry> &geom) override {
    int ns = (int)mass_.size();
    if (!q_ || dyn_model_calc_segment_poses(m_, q_, nq_, pos_.data(), rot_.data(), ns, nullptr) != DYN_OK) {
      return;
    }
    auto at = [&](int s) { return Vec3(pos_[3 * s], pos_[3 * s + 1], pos_[3 * s + 2]); };
    // a massive segment without massive children (the shank + foot): bone line to twice its
    // COM offset, the far end of a uniform rod with that COM
    for (int s = 0; s < ns; s++) {
      if (parent_[s] < 0 || mass_[s] <= 0 || has_child_[s]) continue;
      const double *R = &rot_[9 * s];
      Vec3 c(com_[3 * s], com_[3 * s + 1], com_[3 * s + 2]);
      Vec3 e = at(s) + 2 * Vec3(R[0] * c[0] + R[1] * c[1] + R[2] * c[2],
                                R[3] * c[0] + R[4] * c[1] + R[5] * c[2],
                                R[6] * c[0] + R[7] * c[1] + R[8] * c[2]);
      geom.push_back(DecorativeLine(at(s), e).setLineThickness(8).setColor(Vec3(0.45, 0.42, 0.38)));
    }
    for (int c = 0; c < ns; c++) {
      int p = parent_[c];
      if (p < 0 || mass_[c] <= 0) continue;
      geom.push_back(DecorativeSphere(0.015).setTransform(Transform(at(c))).setColor(Vec3(0.2)));
      if (mass_[p] > 0) {
        geom.push_back(DecorativeLine(at(p), at(c)).setLineThickness(8).setColor(Vec3(0.45, 0.42, 0.38)));
      }
    }
    for (int im = 0; im < nm_; im++) {
      int np = 0;
      if (dyn_model_calc_muscle_path(m_, q_, nq_, im, pts_.data(), (int)pts_.size() / 3, &np,
                                     nullptr) != DYN_OK) {
        continue;
      }
      Vec3 col = value_ ? value_colour(value_[im]) : Vec3(0.65, 0.12, 0.12);
      for (int i = 0; i + 1 < np; i++) {
        Vec3 a(pts_[3 * i], pts_[3 * i + 1], pts_[3 * i + 2]);
        Vec3 b(pts_[3 * i + 3], pts_[3 * i + 4], pts_[3 * i + 5]);
        geom.push_back(DecorativeLine(a, b).setLineThickness(3).setColor(col));
      }
    }
    wrap_outlines(geom, ns);
  }

 private:
  // wrap objects as thin outlines, the same curves as `animate` draws
  // (docs/formats.md#wrap-objects): c(t) = o + a cos t + b sin t in the wrap frame
  void wrap_curve(Array_<DecorativeGeometry> &geom, const dyn_mwrap &w, const Vec3 &o,
                  const Vec3 &a, const Vec3 &b, double span) {
    const double *R = &rot_[9 * w.segment];
    Vec3 prev;
    for (int k = 0; k <= 48; k++) {
      const double t = span * k / 48.0;
      const Vec3 pw = o + a * std::cos(t) + b * std::sin(t);
      double ps[3];
      for (int i = 0; i < 3; i++) {
        ps[i] = w.X_SW.p[i] + w.X_SW.R[3 * i] * pw[0] + w.X_SW.R[3 * i + 1] * pw[1] +
                w.X_SW.R[3 * i + 2] * pw[2];
      }
      Vec3 g;
      for (int i = 0; i < 3; i++) {
        g[i] = pos_[3 * w.segment + i] + R[3 * i] * ps[0] + R[3 * i + 1] * ps[1] +
               R[3 * i + 2] * ps[2];
      }
      if (k) {
        geom.push_back(
            DecorativeLine(prev, g).setLineThickness(1).setColor(Vec3(0.25, 0.45, 0.75)));
      }
      prev = g;
    }
  }
  void wrap_outlines(Array_<DecorativeGeometry> &geom, int ns) {
    const dyn_mmodel &mm = m_->mm;
    const Vec3 z0(0, 0, 0);
    for (int i = 0; i < mm.nwrap; i++) {
      const dyn_mwrap &w = mm.wrap[i];
      if (w.segment < 0 || w.segment >= ns) continue;
      const double r0 = w.radius[0], r1 = w.radius[1];
      if (w.type == DYN_WRAPOBJ_SPHERE || w.type == DYN_WRAPOBJ_ELLIPSOID) {
        const bool sph = w.type == DYN_WRAPOBJ_SPHERE;
        const Vec3 ex(r0, 0, 0), ey(0, sph ? r0 : r1, 0), ez(0, 0, sph ? r0 : w.radius[2]);
        wrap_curve(geom, w, z0, ex, ey, 2 * Pi);
        wrap_curve(geom, w, z0, ey, ez, 2 * Pi);
        wrap_curve(geom, w, z0, ez, ex, 2 * Pi);
      } else if (w.type == DYN_WRAPOBJ_CYLINDER) {
        const double hh = r0;  // the model keeps no height (infinite in the wrap): one radius
        for (int e = -1; e <= 1; e += 2) {
          wrap_curve(geom, w, Vec3(0, 0, e * hh), Vec3(r0, 0, 0), Vec3(0, r0, 0), 2 * Pi);
        }
        for (int k = 0; k < 4; k++) {
          const Vec3 o(r0 * std::cos(k * Pi / 2), r0 * std::sin(k * Pi / 2), 0);
          wrap_curve(geom, w, o, Vec3(0, 0, -hh), z0, Pi);
        }
      } else if (w.type == DYN_WRAPOBJ_TORUS) {
        for (int e = -1; e <= 1; e += 2) {
          wrap_curve(geom, w, z0, Vec3(r1 + e * r0, 0, 0), Vec3(0, r1 + e * r0, 0), 2 * Pi);
        }
        for (int k = 0; k < 4; k++) {
          const double c = std::cos(k * Pi / 2), sn = std::sin(k * Pi / 2);
          wrap_curve(geom, w, Vec3(r1 * c, r1 * sn, 0), Vec3(r0 * c, r0 * sn, 0),
                     Vec3(0, 0, r0), 2 * Pi);
        }
      }
    }
  }

  const dyn_model *m_;
  int nq_, nm_;
  std::vector<double> pos_, rot_, pts_, mass_, com_;
  std::vector<int> parent_, has_child_;
  const double *q_ = nullptr, *value_ = nullptr;
};

}  // namespace

extern "C" dyn_status dyn_model_view_motion(const dyn_model *m, int nframe, const double *t_s,
                                            const double *q, int nq, const double *muscle_value,
                                            int nmuscle, double slowdown, int loops,
                                            dyn_error *err) {
  if (!m || nframe < 1 || !t_s || !q || nq != dyn_model_nq(m) ||
      (muscle_value && nmuscle != dyn_model_nmuscle(m)) || !(slowdown > 0) || loops < 1) {
    return dyn::fail(err, DYN_ERR_BAD_ARG, "dyn_model_view_motion: bad argument (nq %d, model %d)",
                     nq, m ? dyn_model_nq(m) : -1);
  }
  const char *display = std::getenv("DISPLAY");
  if (!display || !*display) {
    return dyn::fail(err, DYN_ERR_UNSUPPORTED, "no display (DISPLAY is not set): the Simbody "
                     "visualizer needs an X server");
  }
  DYN_SHIM_TRY
  MultibodySystem sys;
  SimbodyMatterSubsystem matter(sys);
  Visualizer viz(sys);
  viz.setShutdownWhenDestructed(true);
  viz.setBackgroundType(Visualizer::SolidColor);
  viz.setBackgroundColor(Vec3(1));
  viz.setShowSimTime(true);
  viz.setWindowTitle("dynsim view");
  // sagittal view: camera on the +z (right) side looking along -z, x anterior to the right
  viz.setCameraTransform(Transform(Vec3(0.15, -0.45, 2.1)));
  Scene *scene = new Scene(m, nq, dyn_model_nmuscle(m));  // owned by viz
  viz.addDecorationGenerator(scene);
  State state = sys.realizeTopology();
  for (int loop = 0; loop < loops; loop++) {
    auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < nframe; k++) {
      scene->set_frame(q + (size_t)k * nq, muscle_value ? muscle_value + (size_t)k * nmuscle : nullptr);
      state.setTime(t_s[k]);
      sys.realize(state, Stage::Position);
      std::this_thread::sleep_until(
          start + std::chrono::duration<double>((t_s[k] - t_s[0]) * slowdown));
      viz.drawFrameNow(state);
    }
  }
  return DYN_OK;
  DYN_SHIM_CATCH(err)
}
