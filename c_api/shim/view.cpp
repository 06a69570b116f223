// view.cpp -- dyn_model_view_motion: playback in the Simbody visualizer (dynsim_view.h).
// The visualizer only needs a System to attach to; the scene is drawn in ground by a
// DecorationGenerator: each frame's primitives come from src/model/scene.c (dyn_scene_frame),
// and this file turns each into a decoration.
#include <chrono>
#include <cstdlib>
#include <thread>

#include "dynsim_view.h"
#include "internal.hpp"

extern "C" {
#include "model/scene.h"
}

using namespace SimTK;

namespace {

class Scene : public DecorationGenerator {
 public:
  explicit Scene(const dyn_model *m) {
    if (dyn_scene_init(&sc_, m) != DYN_OK) throw std::bad_alloc();
  }
  ~Scene() override { dyn_scene_free(&sc_); }
  void set_frame(const double *q, const double *value) {
    q_ = q;
    value_ = value;
  }
  void generateDecorations(const State &, Array_<DecorativeGeometry> &geom) override {
    if (!q_ || dyn_scene_frame(&sc_, q_, value_) != DYN_OK) return;
    for (int i = 0; i < sc_.nprim; i++) {
      const dyn_scene_prim &p = sc_.prim[i];
      const Vec3 a(p.a[0], p.a[1], p.a[2]), b(p.b[0], p.b[1], p.b[2]);
      const Vec3 rgb(p.rgb[0], p.rgb[1], p.rgb[2]);
      if (p.sphere) {
        geom.push_back(DecorativeSphere(p.size).setTransform(Transform(a)).setColor(rgb));
      } else {
        geom.push_back(DecorativeLine(a, b).setLineThickness(p.size).setColor(rgb));
      }
    }
  }

 private:
  dyn_scene sc_;
  const double *q_ = nullptr, *value_ = nullptr;
};

}  // namespace

extern "C" dyn_status dyn_model_view_motion(const dyn_model *m, int nframe, const double *t_s,
                                            const double *q, int nq, const double *muscle_value,
                                            int nmuscle, double slowdown, int loops,
                                            dyn_error *err) {
  dyn_status st = dyn_scene_check_view(m, nframe, t_s, q, nq, muscle_value, nmuscle, slowdown,
                                       loops, std::getenv("DISPLAY"), err);
  if (st != DYN_OK) return st;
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
  Scene *scene = new Scene(m);  // owned by viz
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
