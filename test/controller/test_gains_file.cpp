// The controller's gains file: what ident::gainsYaml writes is read back; bad files name the problem.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "uav_indoor_nav/controller/gains_file.h"

using uav_indoor_nav::controller::Gains;
using uav_indoor_nav::controller::readGainsFile;

namespace {

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string error(const std::string& path) {
  try {
    readGainsFile(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(GainsFile, ReadsTheDesignersFormat) {
  const std::string p = writeFile("gains_ok.yaml",
                                  "# Outer-loop controller gains (cfg/Controller.cfg), from uav_indoor_nav::ident::gainsYaml.\n"
                                  "#   x/y: gain margin 16.99 dB at 5.144 rad/s, ...\n"
                                  "f1: -0.08749511\nf2: -0.40000000\nf3: -0.05000000\nf4: 0.07000000\nf5: -0.53569473\n");
  const Gains g = readGainsFile(p);
  EXPECT_DOUBLE_EQ(g.f1, -0.08749511);
  EXPECT_DOUBLE_EQ(g.f2, -0.4);
  EXPECT_DOUBLE_EQ(g.f3, -0.05);
  EXPECT_DOUBLE_EQ(g.f4, 0.07);
  EXPECT_DOUBLE_EQ(g.f5, -0.53569473);
}

TEST(GainsFile, BadFilesNamed) {
  const std::string missing = ::testing::TempDir() + "no_such_gains.yaml";
  EXPECT_EQ(error(missing), "gains file " + missing + ": cannot be opened (missing or unreadable)");
  std::string p = writeFile("gains_f3.yaml", "f1: -0.3\nf2: -0.4\nf4: 0.07\nf5: -0.5\n");
  EXPECT_EQ(error(p), "gains file " + p + ": key f3 is missing");
  p = writeFile("gains_text.yaml", "f1: -0.3\nf2: fast\nf3: -0.05\nf4: 0.07\nf5: -0.5\n");
  EXPECT_EQ(error(p), "gains file " + p + ": f2 must be a number");
  p = writeFile("gains_range.yaml", "f1: -7\nf2: -0.4\nf3: -0.05\nf4: 0.07\nf5: -0.5\n");
  EXPECT_EQ(error(p), "gains file " + p + ": f1 = -7.000000 outside [-5, 5]");
  p = writeFile("gains_nan.yaml", "f1: .nan\nf2: -0.4\nf3: -0.05\nf4: 0.07\nf5: -0.5\n");
  EXPECT_NE(error(p).find("f1 = nan outside"), std::string::npos) << error(p);
  p = writeFile("gains_typo.yaml", "F1: -0.3\nf1: -0.3\nf2: -0.4\nf3: -0.05\nf4: 0.07\nf5: -0.5\n");
  EXPECT_EQ(error(p), "gains file " + p + ": unknown key 'F1' (only f1..f5)");
  p = writeFile("gains_list.yaml", "[1, 2]\n");
  EXPECT_EQ(error(p), "gains file " + p + ": must be a map with the keys f1..f5");
  p = writeFile("gains_bad.yaml", "f1: [\n");
  EXPECT_EQ(error(p).rfind("gains file " + p + ": is not valid YAML", 0), 0u) << error(p);
}
