#include "uav_indoor_nav/controller/gains_file.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "uav_indoor_nav/common/yaml_file.h"
#include "uav_indoor_nav/model/vehicle.h"

namespace uav_indoor_nav {
namespace controller {

std::string checkDesignLoops(const Gains& g, const model::ModelParams& m) {
  ControllerParams p;
  p.gains = g;
  p.model = m;
  const OuterLoopController c(p);
  struct Named {
    const char* name;
    DesignLoop loop;
  };
  for (const Named& l : {Named{"x/y", c.horizontalDesignLoop()}, Named{"z", c.heaveDesignLoop()},
                         Named{"yaw", c.yawDesignLoop()}}) {
    const Eigen::VectorXcd poles = Eigen::EigenSolver<Eigen::MatrixXd>(l.loop.closedLoop()).eigenvalues();
    for (int i = 0; i < poles.size(); ++i)
      if (!(poles[i].real() < 0.0)) {
        std::ostringstream e;
        e << "the " << l.name << " loop is unstable on the design model (closed-loop pole " << poles[i].real()
          << (poles[i].imag() >= 0 ? " + " : " - ") << std::abs(poles[i].imag()) << "i)";
        return e.str();
      }
  }
  return "";
}

GainsFile readGainsFile(const std::string& path) {
  auto fail = [&](const std::string& what) -> void { throw std::runtime_error("controller gains " + path + ": " + what); };
  YAML::Node root = loadYamlFile(path, fail);
  if (!root.IsMap()) fail("must be a map of keys");
  GainsFile out;
  out.name = root["name"] ? root["name"].as<std::string>("") : "";
  auto gain = [&](const char* key, double& v) {
    if (!root[key]) fail(std::string("missing key ") + key);
    try {
      v = root[key].as<double>();
    } catch (const YAML::Exception&) {
      fail(std::string(key) + " must be a number");
    }
    if (!std::isfinite(v) || std::abs(v) > 5.0) fail(std::string(key) + " = " + std::to_string(v) + " out of range [-5, 5]");
  };
  gain("f1", out.gains.f1);
  gain("f2", out.gains.f2);
  gain("f3", out.gains.f3);
  gain("f4", out.gains.f4);
  gain("f5", out.gains.f5);
  // The design model: the vehicle-file keys (readVehicle checks them and fills in the paper's).
  try {
    out.model = model::readVehicle(path).model;
  } catch (const std::runtime_error& e) {
    fail(std::string("design model: ") + e.what());
  }
  const std::string loops = checkDesignLoops(out.gains, out.model);
  if (!loops.empty()) fail(loops);
  return out;
}

}  // namespace controller
}  // namespace uav_indoor_nav
