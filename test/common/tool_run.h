// Runs a command-line tool of the package in a test (popen): its exit status and its output,
// stdout and stderr together.
#pragma once

#include <array>
#include <cstdio>
#include <string>

namespace uav_indoor_nav {
namespace test {

struct ToolRun {
  int rc = -1;      // pclose's status (0: the tool returned 0)
  std::string out;  // stdout and stderr
};

inline ToolRun runTool(const std::string& tool, const std::string& args) {
  ToolRun r;
  FILE* p = popen((tool + " " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 512> buf;
  while (fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  r.rc = pclose(p);
  return r;
}

}  // namespace test
}  // namespace uav_indoor_nav
