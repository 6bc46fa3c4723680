#include "uav_indoor_nav/controller/gains_file.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "uav_indoor_nav/common/yaml_file.h"

namespace uav_indoor_nav {
namespace controller {

Gains readGainsFile(const std::string& path) {
  auto fail = [&](const std::string& what) -> void { throw std::runtime_error("gains file " + path + ": " + what); };
  const YAML::Node root = loadYamlFile(path, fail);
  if (!root.IsMap()) fail("must be a map with the keys f1..f5");
  Gains g;
  const std::pair<const char*, double*> keys[] = {{"f1", &g.f1}, {"f2", &g.f2}, {"f3", &g.f3}, {"f4", &g.f4},
                                                  {"f5", &g.f5}};
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>("");
    bool known = false;
    for (const auto& key : keys) known = known || k == key.first;
    if (!known) fail("unknown key '" + k + "' (only f1..f5)");
  }
  for (const auto& key : keys) {
    const YAML::Node n = root[key.first];
    if (!n) fail(std::string("key ") + key.first + " is missing");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(std::string(key.first) + " must be a number");
    }
    if (!(std::isfinite(v) && std::abs(v) <= kGainsFileLimit))
      fail(std::string(key.first) + " = " + std::to_string(v) + " outside [-5, 5]");
    *key.second = v;
  }
  return g;
}

}  // namespace controller
}  // namespace uav_indoor_nav
