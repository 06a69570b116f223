// function_based_oracle.hpp -- a test oracle for the SIMM custom mobilizer (c_api/shim/system.cpp):
// each joint as Simbody's MobilizedBody::FunctionBased, its six DOFs SimTK::Functions over the C
// DOF evaluation (src/model/chain.c). Only tests build it (dyn::build_system's MobilizerFactory
// hook); the shipped shim has Pin and the custom mobilizer only. Include after internal.hpp.
#ifndef DYN_TEST_FUNCTION_BASED_ORACLE_HPP
#define DYN_TEST_FUNCTION_BASED_ORACLE_HPP

#include <stdexcept>

#include "internal.hpp"

namespace oracle {

using namespace SimTK;

// One SIMM DOF as a SimTK::Function of the joint's own coordinates (FunctionBased oracle).
class DofFunction : public SimTK::Function {
 public:
  DofFunction(const dyn_mmodel *mm, const dyn_mdof &d, const dyn_mjoint &J)
      : d_(d), J_(J), qf_(mm->nq + 1) {}
  Real calcValue(const Vector &x) const override {
    double v, d1, d2;
    dyn_mdof_eval(&d_, full(x), &v, &d1, &d2);
    return v;
  }
  Real calcDerivative(const Array_<int> &comp, const Vector &x) const override {
    double v, d1, d2;
    dyn_mdof_eval(&d_, full(x), &v, &d1, &d2);
    for (int c : comp) {
      if (!d_.is_function || J_.q[c] != d_.iq) return 0;
    }
    return comp.size() == 1 ? d1 : comp.size() == 2 ? d2 : 0.0;
  }
  int getArgumentSize() const override { return J_.nq; }
  int getMaxDerivativeOrder() const override { return 2; }

 private:
  const double *full(const Vector &x) const {
    for (int i = 0; i < J_.nq; i++) qf_[J_.q[i]] = x[i];
    return qf_.data();
  }
  dyn_mdof d_;
  const dyn_mjoint &J_;
  mutable std::vector<double> qf_;
};

inline MobilizedBody function_based(MobilizedBody &parent, const Transform &X_PF, const Body &body,
                                    const dyn_mmodel *mm,
                             const dyn_mjoint &J) {
  const dyn_chain &c = J.chain;
  if (c.order[0] != 0) {
    throw std::runtime_error("FunctionBased oracle needs the translation first in `order`");
  }
  Array_<const SimTK::Function *> fs(6);
  Array_<Array_<int>> idx(6);
  Array_<Vec3> axes(6);
  for (int k = 0; k < 3; k++) {
    int r = c.order[1 + k];  // rotation sequence r_a r_b r_c (body-fixed)
    fs[k] = new DofFunction(mm, c.dof[2 + r], J);
    axes[k] = Vec3(c.axis[r - 1][0], c.axis[r - 1][1], c.axis[r - 1][2]);
    fs[3 + k] = new DofFunction(mm, c.dof[k], J);
    axes[3 + k] = Vec3(k == 0, k == 1, k == 2);
    for (int i = 0; i < J.nq; i++) idx[k].push_back(i), idx[3 + k].push_back(i);
  }
  return MobilizedBody::FunctionBased(parent, X_PF, body, Transform(), J.nq, fs, idx,
                                      axes);
}

}  // namespace oracle

#endif
