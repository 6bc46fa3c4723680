// Small pieces the identification gtests share: relative error, a sweep config, and H1's truth
// in the fit's terms (complex pair, real poles, DC gain) from a transfer function.
#pragma once

#include <cmath>
#include <stdexcept>

#include "uav_indoor_nav/ident/excitation.h"
#include "uav_indoor_nav/ident/tf_fit.h"
#include "uav_indoor_nav/model/state_space.h"

namespace ident_test {

using namespace uav_indoor_nav;

inline double rel(double a, double b) { return std::abs(a / b - 1.0); }

inline ident::SweepConfig sweep(double f0, double f1, double duration) {
  ident::SweepConfig c;
  c.f0_hz = f0;
  c.f1_hz = f1;
  c.duration_s = duration;
  return c;
}

struct H1Truth {
  double wn, zeta, slow, fast, dc;
};
inline H1Truth truthOf(const model::TransferFunction& h1) {
  ident::FourthOrderPoles q;
  if (!ident::splitFourthOrderPoles(model::toStateSpace(h1).poles(), &q))
    throw std::invalid_argument("truthOf: H1 has not one complex pair and two real poles");
  return {q.wn, q.zeta, q.slow, q.fast, h1.evaluate(0.0).real()};
}

}  // namespace ident_test
