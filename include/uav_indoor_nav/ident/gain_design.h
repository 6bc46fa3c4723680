// Gains from an identified model (docs/identification.md), ROS-free: the controller's structure
// (Table I: u = F (x - x_ref), DESIGN.md), poles placed on the design models (H3 = H1(0) H2 for
// x/y, H5 for z, H4 for yaw), then checked on the full identified model with its delay: the
// closed-loop poles and the gain and phase margins of each loop broken at the stick.
#pragma once

#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "uav_indoor_nav/controller/outer_loop_controller.h"
#include "uav_indoor_nav/model/vehicle.h"

namespace uav_indoor_nav {
namespace ident {

/// Closed-loop pole targets: x/y and z second order (s^2 + a1 s + a0), yaw first order.
struct DesignTargets {
  std::complex<double> xy[2], z[2];
  double yaw = 0.0;
  /// The paper's (DESIGN.md): x/y -1.280, -1.273; z -0.660 +- 0.494i; yaw -1.667.
  static DesignTargets paper();
  /// x/y and z: natural frequency bandwidth_rad_s and damping; yaw: -bandwidth_rad_s.
  /// Throws std::invalid_argument for a bandwidth outside (0, 20] or a damping outside (0, 2].
  static DesignTargets fromBandwidth(double bandwidth_rad_s, double damping);
};

struct Margins {
  double gain_margin_db = 0.0;      // +inf when the phase never reaches -180 deg
  double phase_margin_deg = 0.0;    // +inf when |L| never crosses 1
  double crossover_rad_s = 0.0;     // gain crossover
  double phase_crossover_rad_s = 0.0;
};

/// Margins of a loop transfer L(jw) (negative feedback), over w in [1e-3, 1e3] rad/s: the
/// smallest over every crossing.
Margins loopMargins(const std::function<std::complex<double>(double w)>& L);

struct LoopReport {
  std::string name;                 // "x/y", "z", "yaw"
  Margins margins;                  // on the full identified model with its delay
  Eigen::VectorXcd design_poles;    // closed loop on the design model
  Eigen::VectorXcd full_poles;      // closed loop on the full identified model, delay as Pade(2)
};

struct GainDesign {
  controller::Gains gains;
  LoopReport xy, z, yaw;
  /// Empty if every loop has at least min_gain_margin_db and min_phase_margin_deg; else one
  /// line naming the first loop that falls short.
  std::string margin_failure;
};

/// Places the targets on `m`'s design models (as the paper did: so the x/y poles on the full
/// model differ from them, DESIGN.md); margins with `delay_s` [s] (the stick-to-response delay
/// the identification found) and the closed-loop poles on the full model.
GainDesign designGains(const model::ModelParams& m, double delay_s, const DesignTargets& t,
                       double min_gain_margin_db = 6.0, double min_phase_margin_deg = 35.0);

/// The same reports for given gains (e.g. the paper's on another vehicle).
GainDesign analyseGains(const controller::Gains& g, const model::ModelParams& m, double delay_s,
                        double min_gain_margin_db = 6.0, double min_phase_margin_deg = 35.0);

/// Writes a gains file the controller loads (controller::readGainsFile): f1..f5, the design model
/// in the vehicle-file keys, and the design's figures as comments. Throws std::runtime_error if
/// the file cannot be written.
void writeGainsFile(const std::string& path, const std::string& name, const GainDesign& d,
                    const model::ModelParams& m, const std::string& comment);

/// A readable block: per loop the closed-loop poles (design and full model) and the margins.
std::string describe(const GainDesign& d);

}  // namespace ident
}  // namespace uav_indoor_nav
