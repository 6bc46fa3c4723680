// Vehicle files: the paper's file is the design model; the default airframe is 10-20 % off it;
// bad files are refused with a line naming the key.
#include <gtest/gtest.h>

#include <algorithm>
#include <complex>
#include <cstdio>
#include <fstream>

#include "uav_indoor_nav/model/vehicle.h"

using namespace uav_indoor_nav::model;

namespace {
const std::string kDir = std::string(UAV_SOURCE_DIR) + "/config/vehicles/";
std::string writeTemp(const std::string& text) {
  const std::string p = ::testing::TempDir() + "vehicle_test.yaml";
  std::ofstream(p) << text;
  return p;
}
double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }
}  // namespace

TEST(Vehicle, PaperFileIsTheDesignModel) {
  const VehicleParams v = readVehicle(kDir + "paper.yaml");
  const ModelParams p;
  EXPECT_EQ(v.model.h1.num, p.h1.num);
  EXPECT_EQ(v.model.h1.den, p.h1.den);
  EXPECT_DOUBLE_EQ(v.model.h2_gain, p.h2_gain);
  EXPECT_DOUBLE_EQ(v.model.h2_pole, p.h2_pole);
  EXPECT_DOUBLE_EQ(v.model.h4_gain, p.h4_gain);
  EXPECT_DOUBLE_EQ(v.model.h5_gain, p.h5_gain);
  EXPECT_DOUBLE_EQ(v.model.h5_pole, p.h5_pole);
  EXPECT_EQ(v.actuator_delay_s, 0.0);
  EXPECT_EQ(v.drag_quadratic_per_m, 0.0);
}

TEST(Vehicle, DefaultAirframeDiffersTenToTwentyPercent) {
  const VehicleParams v = readVehicle(kDir + "airframe_a.yaml");
  const ModelParams p;
  for (double r : {rel(v.model.h2_gain, p.h2_gain), rel(v.model.h2_pole, p.h2_pole), rel(v.model.h4_gain, p.h4_gain),
                   rel(v.model.h5_gain, p.h5_gain), rel(v.model.h5_pole, p.h5_pole),
                   rel(v.model.h1.evaluate(0.0).real(), p.h1.evaluate(0.0).real())}) {
    EXPECT_GE(r, 0.095);
    EXPECT_LE(r, 0.20);
  }
  // Each H1 pole moves 10-20 % (sorted by magnitude, they pair up).
  auto sortedAbs = [](const Eigen::VectorXcd& v) {
    std::vector<std::complex<double>> s(v.data(), v.data() + v.size());
    std::sort(s.begin(), s.end(), [](auto a, auto b) { return std::abs(a) < std::abs(b) || (std::abs(a) == std::abs(b) && a.imag() < b.imag()); });
    return s;
  };
  const auto a = sortedAbs(toStateSpace(v.model.h1).poles()), b = sortedAbs(toStateSpace(p.h1).poles());
  for (size_t i = 0; i < a.size(); ++i) {
    const double r = std::abs(a[i] - b[i]) / std::abs(b[i]);
    EXPECT_GE(r, 0.10) << i;
    EXPECT_LE(r, 0.20) << i;
  }
  EXPECT_GT(v.actuator_delay_s, 0.0);
  EXPECT_GT(v.drag_quadratic_per_m, 0.0);
}

TEST(Vehicle, BadFilesNameTheProblem) {
  auto msg = [](const std::string& path) {
    try {
      readVehicle(path);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg("/nonexistent/v.yaml").find("cannot be opened"), std::string::npos);
  EXPECT_NE(msg(writeTemp("h2_gain: [1, 2\n")).find("not valid YAML"), std::string::npos);
  EXPECT_NE(msg(writeTemp("h2_gain: -3\n")).find("h2_gain"), std::string::npos);
  EXPECT_NE(msg(writeTemp("actuator_delay_s: .nan\n")).find("actuator_delay_s"), std::string::npos);
  EXPECT_NE(msg(writeTemp("h1_den: [1, 2, 3]\n")).find("h1_den"), std::string::npos);
  EXPECT_NE(msg(writeTemp("h2_gain: fast\n")).find("h2_gain must be a number"), std::string::npos);
}

TEST(QuadrotorModel, ExternalAccelerationActsAndIsFelt) {
  QuadrotorModel m(ModelParams{}, 0.001);
  m.setExternalAccelerationNed(Eigen::Vector3d(0.1, 0.0, 0.0));
  for (int i = 0; i < 1000; ++i) m.step(StickInput{});
  EXPECT_NEAR(m.velocityNed().x(), 0.1, 0.01);  // ~ a t for 1 s (drag pole 0.095/s)
  EXPECT_NEAR(m.accelerationNed().x(), 0.1 - 0.09508 * m.velocityNed().x(), 1e-9);
}
