// The `identify` and `design_gains` commands end to end: a closed-loop identification flight
// (ident_flight.h) written as a real bag with the flight side's topics (/control/input,
// /ident/excitation, /ident/status, /imu/data, /odom, /ground_truth/odom), identify run on it as
// a process, its files checked and its model.yaml within 5 % of the vehicle (H2's pole aside, see
// test_identify); then the bad inputs, each one line on stderr, a non-zero exit and no model or
// gains: no /ident/status, a 3 s sweep, an excitation too small for coherence, an aborted flight,
// and a design whose margins fail.
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/String.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "ident_flight.h"
#include "uav_indoor_nav/ControlInput.h"
#include "ident_test_util.h"

using namespace uav_indoor_nav;
using ident_test::rel;

namespace {
constexpr double kT0 = 100.0;  // bag time of the flight's t = 0 [s]

bool exists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}

std::string slurp(const std::string& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

uav_indoor_nav::ControlInput stick(const model::StickInput& s, const ros::Time& t) {
  uav_indoor_nav::ControlInput m;
  m.header.stamp = t;
  m.lat = s.lat;
  m.lon = s.lon;
  m.col = s.col;
  m.ped = s.ped;
  return m;
}

nav_msgs::Odometry odom(const ident_flight::Sample& s, const Eigen::Vector3d& v_ned, const ros::Time& t) {
  nav_msgs::Odometry o;
  o.header.stamp = t;
  o.header.frame_id = "odom";
  o.child_frame_id = "base_link";
  const Eigen::Matrix3d r = frames::eulerToMatrix({s.roll, s.pitch, s.yaw});
  const Eigen::Quaterniond q = frames::nedFrdToEnuFlu(Eigen::Quaterniond(r));
  const Eigen::Vector3d p = frames::nedToEnu(s.position_ned), v = frames::frdToFlu(r.transpose() * v_ned);
  o.pose.pose.position.x = p.x();
  o.pose.pose.position.y = p.y();
  o.pose.pose.position.z = p.z();
  o.pose.pose.orientation.w = q.w();
  o.pose.pose.orientation.x = q.x();
  o.pose.pose.orientation.y = q.y();
  o.pose.pose.orientation.z = q.z();
  o.twist.twist.linear.x = v.x();
  o.twist.twist.linear.y = v.y();
  o.twist.twist.linear.z = v.z();
  return o;
}

// The flight as the recorder writes it; without_status leaves /ident/status out.
void writeBag(const std::string& path, const ident_flight::FlightLog& log, bool with_status = true) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  size_t next_status = 0;
  for (const ident_flight::Sample& s : log.samples) {
    const ros::Time t(kT0 + s.t);
    while (with_status && next_status < log.status.size() && log.status[next_status].first <= s.t + 1e-9) {
      std_msgs::String m;
      m.data = log.status[next_status].second;
      bag.write("/ident/status", ros::Time(kT0 + log.status[next_status].first), m);
      ++next_status;
    }
    sensor_msgs::Imu imu;
    imu.header.stamp = t;
    imu.header.frame_id = "base_link";
    const Eigen::Quaterniond q =
        frames::nedFrdToEnuFlu(Eigen::Quaterniond(frames::eulerToMatrix({s.roll, s.pitch, s.yaw})));
    imu.orientation.w = q.w();
    imu.orientation.x = q.x();
    imu.orientation.y = q.y();
    imu.orientation.z = q.z();
    const Eigen::Vector3d w = frames::frdToFlu(s.rate_frd);
    imu.angular_velocity.x = w.x();
    imu.angular_velocity.y = w.y();
    imu.angular_velocity.z = w.z();
    bag.write("/imu/data", t, imu);
    if (!s.tick) continue;
    bag.write("/control/input", t, stick(s.stick, t));
    bag.write("/ident/excitation", t, stick(s.excitation, t));
    bag.write("/odom", t, odom(s, s.velocity_ned, t));
    bag.write("/ground_truth/odom", t, odom(s, s.velocity_ned_truth, t));
  }
  bag.close();
}

struct Result {
  int code;
  std::string out, err;
};
Result run(const std::string& args) {
  static int n = 0;
  const std::string o = ::testing::TempDir() + "/identify_run_" + std::to_string(n) + ".out",
                    e = ::testing::TempDir() + "/identify_run_" + std::to_string(n++) + ".err";
  const int status = std::system((args + " > " + o + " 2> " + e).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(o), slurp(e)};
}

std::string tempDir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/" + name;
  std::system(("rm -rf '" + d + "' && mkdir -p '" + d + "'").c_str());
  return d;
}

// wn, zeta, slow, fast real poles and DC gain of an H1.
std::vector<double> h1Figures(const model::TransferFunction& h1) {
  const Eigen::VectorXcd p = model::toStateSpace(h1).poles();
  double wn = 0, zeta = 0;
  std::vector<double> real;
  for (int i = 0; i < p.size(); ++i) {
    if (std::abs(p[i].imag()) > 1e-6) {
      wn = std::abs(p[i]);
      zeta = -p[i].real() / wn;
    } else {
      real.push_back(-p[i].real());
    }
  }
  std::sort(real.begin(), real.end());
  return {wn, zeta, real.at(0), real.at(1), h1.evaluate(0.0).real()};
}

ident_flight::FlightLog colFlight(double sweep_s = 80.0, double amplitude = 0.2, double abort_after = -1.0) {
  ident_flight::FlightConfig fc;
  fc.channels = {ident::StickChannel::kCol};
  fc.sweep_s = sweep_s;
  fc.amplitude = amplitude;
  fc.abort_after_s = abort_after;
  return ident_flight::fly(fc);
}
}  // namespace

TEST(IdentifyCommand, BagOfAirframeAToModelAndGains) {
  ident_flight::FlightConfig fc;
  fc.vehicle = model::readVehicle(std::string(UAV_SOURCE_DIR) + "/config/vehicles/airframe_a.yaml");
  fc.seed = 3;
  const std::string dir = tempDir("identify_airframe_a"), bag = dir + "/flight.bag", out = dir + "/out";
  writeBag(bag, ident_flight::fly(fc));
  const Result r = run(std::string(IDENTIFY_EXE) + " " + bag + " --out " + out + " --design");
  std::printf("%s%s", r.out.c_str(), r.err.c_str());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  for (const char* f : {"model.yaml", "fit_report.yaml", "gains.yaml", "lat_H1_response.csv", "lat_H1_prbs.csv",
                        "lat_H1_bode.png", "lat_H2_bode.png", "lon_H1_bode.png", "lon_H2_bode.png",
                        "col_H5_bode.png", "ped_H4_bode.png", "ped_H4_response.csv"})
    EXPECT_TRUE(exists(out + "/" + f)) << f;
  const model::VehicleParams got = model::readVehicle(out + "/model.yaml");
  const model::ModelParams& m = fc.vehicle.model;
  const std::vector<double> a = h1Figures(got.model.h1), b = h1Figures(m.h1);
  const char* names[] = {"wn", "zeta", "slow pole", "fast pole", "dc"};
  for (size_t i = 0; i < a.size(); ++i) {
    std::printf("[ figures  ] bag, model.yaml H1 %s %.4f (%.4f) %+.1f %%\n", names[i], a[i], b[i],
                100.0 * (a[i] / b[i] - 1.0));
    EXPECT_LT(rel(a[i], b[i]), 0.05) << names[i];
  }
  std::printf(
      "[ figures  ] bag, model.yaml H2 K %.4f (%.4f) pole %.4f (%.4f); H4 %.4f (%.4f); H5 %.3f (%.3f) pole %.4f "
      "(%.4f); delay %.1f ms (%.1f)\n",
      got.model.h2_gain, m.h2_gain, got.model.h2_pole, m.h2_pole, got.model.h4_gain, m.h4_gain, got.model.h5_gain,
      m.h5_gain, got.model.h5_pole, m.h5_pole, 1e3 * got.actuator_delay_s, 1e3 * fc.vehicle.actuator_delay_s);
  EXPECT_LT(rel(got.model.h2_gain, m.h2_gain), 0.05);
  EXPECT_LT(rel(got.model.h2_pole, m.h2_pole), 0.4);  // see test_identify: not within 5 %
  EXPECT_LT(rel(got.model.h4_gain, m.h4_gain), 0.05);
  EXPECT_LT(rel(got.model.h5_gain, m.h5_gain), 0.05);
  EXPECT_LT(rel(got.model.h5_pole, m.h5_pole), 0.05);
  EXPECT_NEAR(got.actuator_delay_s, fc.vehicle.actuator_delay_s, 0.005);
  EXPECT_NE(slurp(out + "/fit_report.yaml").find("vaf_percent"), std::string::npos);
  EXPECT_NE(slurp(out + "/gains.yaml").find("f5: "), std::string::npos);

  // design_gains on the identified model; then margins that fail: one line, no file.
  const Result d = run(std::string(DESIGN_GAINS_EXE) + " " + out + "/model.yaml --out " + dir + "/gains2.yaml");
  std::printf("%s", d.out.c_str());
  EXPECT_EQ(d.code, 0) << d.err;
  EXPECT_TRUE(exists(dir + "/gains2.yaml"));
  const Result bad = run(std::string(DESIGN_GAINS_EXE) + " " + out + "/model.yaml --bandwidth 6 --delay-s 0.05 --out " +
                      dir + "/gains3.yaml");
  std::printf("%s", bad.err.c_str());
  EXPECT_NE(bad.code, 0);
  EXPECT_EQ(lines(bad.err), 1) << bad.err;
  EXPECT_NE(bad.err.find("gains refused"), std::string::npos) << bad.err;
  EXPECT_FALSE(exists(dir + "/gains3.yaml"));
  // The same through identify --design: nothing written at all.
  const std::string out2 = dir + "/out_refused";
  const Result bad2 = run(std::string(IDENTIFY_EXE) + " " + bag + " --out " + out2 +
                       " --design --bandwidth 6 --delay-s 0.05 --no-plots");
  std::printf("%s", bad2.err.c_str());
  EXPECT_NE(bad2.code, 0);
  EXPECT_EQ(lines(bad2.err), 1) << bad2.err;
  EXPECT_NE(bad2.err.find("gains refused"), std::string::npos) << bad2.err;
  EXPECT_FALSE(exists(out2 + "/model.yaml"));
  EXPECT_FALSE(exists(out2 + "/gains.yaml"));
}

TEST(IdentifyCommand, PaperModelDefaultDesignIsAccepted) {
  const Result d = run(std::string(DESIGN_GAINS_EXE) + " " + UAV_SOURCE_DIR + "/config/vehicles/paper.yaml --out " +
                    ::testing::TempDir() + "/paper_gains.yaml");
  std::printf("%s%s", d.out.c_str(), d.err.c_str());
  EXPECT_EQ(d.code, 0) << d.err;
  // The paper's way (design on H3) places Table I: its margins on the full model are refused.
  const Result p = run(std::string(DESIGN_GAINS_EXE) + " " + UAV_SOURCE_DIR +
                    "/config/vehicles/paper.yaml --design-model paper --out " + ::testing::TempDir() +
                    "/paper_h3_gains.yaml");
  std::printf("%s%s", p.out.c_str(), p.err.c_str());
  EXPECT_NE(p.code, 0);
  EXPECT_EQ(lines(p.err), 1) << p.err;
  // --check: the designed file accepted on the model it was designed on; Table I refused on it
  // with the same line as the design; a file that is not there named.
  const std::string paper = std::string(UAV_SOURCE_DIR) + "/config/vehicles/paper.yaml";
  const Result c = run(std::string(DESIGN_GAINS_EXE) + " " + paper + " --check " + ::testing::TempDir() +
                    "/paper_gains.yaml");
  std::printf("%s%s", c.out.c_str(), c.err.c_str());
  EXPECT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("nearest poles off the targets by"), std::string::npos);
  EXPECT_NE(c.out.find("gains accepted"), std::string::npos);
  {
    std::ofstream f(::testing::TempDir() + "/table_i.yaml");
    f << "f1: -0.3059\nf2: -0.4614\nf3: -0.0509\nf4: 0.0749\nf5: -0.4943\n";
  }
  const Result t = run(std::string(DESIGN_GAINS_EXE) + " " + paper + " --check " + ::testing::TempDir() +
                    "/table_i.yaml");
  std::printf("%s%s", t.out.c_str(), t.err.c_str());
  EXPECT_EQ(t.code, 1);
  EXPECT_EQ(lines(t.err), 1) << t.err;
  EXPECT_NE(t.err.find("gains refused: x/y phase margin 33.2 deg"), std::string::npos) << t.err;
  const Result m = run(std::string(DESIGN_GAINS_EXE) + " " + paper + " --check /nonexistent/gains.yaml");
  EXPECT_EQ(m.code, 1);
  EXPECT_EQ(lines(m.err), 1) << m.err;
  EXPECT_NE(m.err.find("/nonexistent/gains.yaml"), std::string::npos) << m.err;
}

TEST(IdentifyCommand, BadBagsOneLineNoFiles) {
  const std::string dir = tempDir("identify_bad");
  struct Case {
    std::string name;
    ident_flight::FlightLog log;
    bool with_status;
    std::string expect;
  };
  std::vector<Case> cases;
  cases.push_back({"no_status", colFlight(), false, "has no /ident/status"});
  cases.push_back({"short_sweep", colFlight(3.0), true, "col: the sweep is 3.0 s long, need >= 20 s"});
  cases.push_back({"tiny_excitation", colFlight(80.0, 1e-4), true, "points have coherence >= 0.6"});
  cases.push_back({"aborted", colFlight(80.0, 0.2, 30.0), true, "col: the flight was aborted before the channel finished"});
  for (const Case& c : cases) {
    const std::string bag = dir + "/" + c.name + ".bag", out = dir + "/" + c.name;
    writeBag(bag, c.log, c.with_status);
    const Result r = run(std::string(IDENTIFY_EXE) + " " + bag + " --channels col --out " + out + " --design");
    std::printf("[ figures  ] %s: exit %d: %s", c.name.c_str(), r.code, r.err.c_str());
    EXPECT_NE(r.code, 0) << c.name;
    EXPECT_EQ(lines(r.err), 1) << c.name << ": " << r.err;
    EXPECT_EQ(r.err.rfind("identify: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(exists(out + "/model.yaml")) << c.name;
    EXPECT_FALSE(exists(out + "/gains.yaml")) << c.name;
  }
  // A channel the flight did not excite.
  const Result r = run(std::string(IDENTIFY_EXE) + " " + dir + "/short_sweep.bag --channels lat --out " + dir + "/lat");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("lat: no `sweep lat` in /ident/status (swept: col)"), std::string::npos) << r.err;
  // Only col identified: a model with H5 alone, and no design (every loop is needed).
  const std::string good = dir + "/col_only.bag";
  writeBag(good, colFlight());
  const Result one = run(std::string(IDENTIFY_EXE) + " " + good + " --channels col --no-plots --out " + dir + "/col");
  EXPECT_EQ(one.code, 0) << one.err;
  EXPECT_NE(slurp(dir + "/col/model.yaml").find("identified_channels: [col]"), std::string::npos);
  const Result no_design =
      run(std::string(IDENTIFY_EXE) + " " + good + " --channels col --design --no-plots --out " + dir + "/col2");
  std::printf("[ figures  ] col only, --design: exit %d: %s", no_design.code, no_design.err.c_str());
  EXPECT_NE(no_design.code, 0);
  EXPECT_NE(no_design.err.find("design needs every loop identified"), std::string::npos) << no_design.err;
  EXPECT_FALSE(exists(dir + "/col2/model.yaml"));
}
