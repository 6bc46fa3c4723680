#pragma once
// Loading a YAML file with one clear line per problem: every configuration reader (world,
// camera intrinsics, realism profile, vehicle file) starts the same way.
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>

namespace uav_indoor_nav {

/// The root node of the YAML file at `path`. On a missing or unreadable file, or invalid YAML
/// (the parser's message on one line), calls `fail(what)`, which must throw.
inline YAML::Node loadYamlFile(const std::string& path, const std::function<void(const std::string&)>& fail) {
  if (!std::ifstream(path).good()) fail("cannot be opened (missing or unreadable)");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    std::string m = e.what();
    for (char& c : m)
      if (c == '\n') c = ' ';
    fail("is not valid YAML (" + m + ")");
  }
  throw std::logic_error("loadYamlFile: fail() returned for " + path);
}

}  // namespace uav_indoor_nav
