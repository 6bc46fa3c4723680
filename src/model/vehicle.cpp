#include "uav_indoor_nav/model/vehicle.h"
#include "uav_indoor_nav/common/yaml_file.h"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace uav_indoor_nav {
namespace model {

Eigen::Vector3d airAccelerationNed(const VehicleParams& vehicle, const Eigen::Vector3d& velocity_ned,
                                   const Eigen::Vector3d& draft_ned) {
  Eigen::Vector3d v_air = velocity_ned - draft_ned;
  v_air.z() = 0.0;
  Eigen::Vector3d a = vehicle.model.h2_pole * draft_ned - vehicle.drag_quadratic_per_m * v_air.norm() * v_air;
  a.z() = 0.0;
  return a;
}

VehicleParams readVehicle(const std::string& path) {
  auto fail = [&](const std::string& what) -> void { throw std::runtime_error("vehicle " + path + ": " + what); };
  YAML::Node root = loadYamlFile(path, fail);
  if (!root.IsMap()) fail("must be a map of keys");
  VehicleParams v;
  auto num = [&](const char* key, double& out, double lo, double hi) {
    if (!root[key]) return;
    try {
      out = root[key].as<double>();
    } catch (const YAML::Exception&) {
      fail(std::string(key) + " must be a number");
    }
    if (!std::isfinite(out) || out < lo || out > hi)
      fail(std::string(key) + " = " + std::to_string(out) + " out of range [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "]");
  };
  auto list = [&](const char* key, std::vector<double>& out, size_t n) {
    if (!root[key]) return;
    const YAML::Node l = root[key];
    if (!l.IsSequence() || l.size() != n) fail(std::string(key) + " must be a list of " + std::to_string(n) + " numbers");
    out.clear();
    for (const auto& x : l) {
      double d = 0.0;
      try {
        d = x.as<double>();
      } catch (const YAML::Exception&) {
        fail(std::string(key) + " must hold numbers");
      }
      if (!std::isfinite(d) || d <= 0.0) fail(std::string(key) + " must hold finite numbers > 0");
      out.push_back(d);
    }
  };
  if (root["name"]) v.name = root["name"].as<std::string>();
  list("h1_num", v.model.h1.num, 1);
  list("h1_den", v.model.h1.den, 5);
  num("h2_gain", v.model.h2_gain, 0.1, 100.0);
  num("h2_pole_per_s", v.model.h2_pole, 0.0, 10.0);
  num("h4_gain", v.model.h4_gain, 0.1, 50.0);
  num("h5_gain", v.model.h5_gain, -100.0, -0.1);
  num("h5_pole_per_s", v.model.h5_pole, 0.01, 50.0);
  num("actuator_delay_s", v.actuator_delay_s, 0.0, 0.2);
  num("drag_quadratic_per_m", v.drag_quadratic_per_m, 0.0, 2.0);
  // H1 must be stable (all poles in the left half plane), as an airframe with an attitude loop is.
  const Eigen::VectorXcd poles = toStateSpace(v.model.h1).poles();
  for (int i = 0; i < poles.size(); ++i)
    if (!(poles[i].real() < 0.0)) fail("h1_den has a pole with real part >= 0 (unstable attitude loop)");
  return v;
}

}  // namespace model
}  // namespace uav_indoor_nav
