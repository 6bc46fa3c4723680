// CARMEN log reader, TUM writer and the carmen_laser_odom command on its own small log.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "uav_indoor_nav/laser_odom/carmen_log.h"

using namespace uav_indoor_nav::laser_odom;

#ifndef UAV_CARMEN_TOOL
#error "UAV_CARMEN_TOOL (path of carmen_laser_odom) must be defined"
#endif
#ifndef UAV_MAKE_CARMEN_LOG
#error "UAV_MAKE_CARMEN_LOG must be defined"
#endif

TEST(CarmenLog, ParsesAndRoundTrips) {
  std::istringstream in(
      "# comment\nPARAM robot_width 0.5\n"
      "FLASER 3 1.0 2.5 81.91 0.1 0.2 0.3 0.1 0.2 0.3 1000.5 host 1000.6\n"
      "ODOM 0 0 0 0 0 0 1000.7 host 1000.7\n"
      "FLASER 3 1.1 2.4 3.0 0.2 0.2 0.3 0.2 0.2 0.3 1000.6 host 1000.7\n");
  const CarmenReadResult r = readCarmenLog(in);
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.scans.size(), 2u);
  EXPECT_EQ(r.skipped_lines, 2u);
  EXPECT_FLOAT_EQ(r.scans[0].ranges[1], 2.5f);
  EXPECT_DOUBLE_EQ(r.scans[0].pose.yaw, 0.3);
  EXPECT_DOUBLE_EQ(r.scans[0].timestamp, 1000.5);
  const Scan s = carmenToScan(r.scans[0], M_PI, 40.0);
  EXPECT_NEAR(s.angle_min, -M_PI / 2, 1e-12);
  EXPECT_NEAR(s.angle_increment, M_PI / 2, 1e-12);
  EXPECT_FALSE(std::isfinite(carmenToScan(r.scans[0], M_PI, 50.0).ranges[2]));
  std::ostringstream o;
  writeCarmenLaser(o, r.scans[1]);
  std::istringstream back(o.str());
  const CarmenReadResult r2 = readCarmenLog(back);
  ASSERT_EQ(r2.scans.size(), 1u);
  EXPECT_FLOAT_EQ(r2.scans[0].ranges[2], 3.0f);
}

TEST(CarmenLog, MalformedLinesAreNamed) {
  auto err = [](const std::string& text) {
    std::istringstream in(text);
    return readCarmenLog(in).error;
  };
  EXPECT_NE(err("FLASER 5 1 2 3\n").find("line 1: FLASER has fewer"), std::string::npos);
  EXPECT_NE(err("FLASER x\n").find("reading count"), std::string::npos);
  EXPECT_NE(err("FLASER 1 -2 0 0 0 0 0 0 1 h 1\n").find("range 1 is negative"), std::string::npos);
  EXPECT_NE(err("FLASER 1 1 0 0 0 0 0 0\n").find("ipc_timestamp missing"), std::string::npos);
  EXPECT_NE(err("FLASER 1 1 0 0 0 0 0 0 5 h 5\nFLASER 1 1 0 0 0 0 0 0 4 h 4\n").find("line 2: FLASER ipc_timestamp"),
            std::string::npos);
}

TEST(CarmenLog, CommandOnItsOwnLog) {
  const std::string dir = ::testing::TempDir();
  const std::string log = dir + "/carmen_room.log", tum = dir + "/carmen_room.tum", ref = dir + "/carmen_ref.tum";
  ASSERT_EQ(std::system((std::string(UAV_MAKE_CARMEN_LOG) + " --out " + log + " --seconds 30 --seed 3").c_str()), 0);
  ASSERT_EQ(std::system((std::string(UAV_CARMEN_TOOL) + " --log " + log + " --out " + tum + " --reference " + ref)
                            .c_str()),
            0);
  std::ifstream a(tum), b(ref);
  double t, x, y, z, qx, qy, qz, qw, t2, x2, y2, qz2, qw2;
  int n = 0;
  double max_err = 0.0, max_yaw = 0.0, last_t = -1.0;
  while (a >> t >> x >> y >> z >> qx >> qy >> qz >> qw) {
    ASSERT_TRUE(b >> t2 >> x2 >> y2 >> z >> qx >> qy >> qz2 >> qw2);
    EXPECT_DOUBLE_EQ(t, t2);
    EXPECT_GT(t, last_t);
    last_t = t;
    EXPECT_NEAR(qx * qx + qy * qy + qz * qz + qw * qw, 1.0, 1e-6);
    max_err = std::max(max_err, std::hypot(x - x2, y - y2));
    max_yaw = std::max(max_yaw, std::abs(std::remainder(2 * std::atan2(qz, qw) - 2 * std::atan2(qz2, qw2), 2 * M_PI)));
    ++n;
  }
  EXPECT_EQ(n, 301);
  // About 24 m flown (one loop of the room) at 10 Hz with 1 deg beams.
  EXPECT_LT(max_err, 0.12);
  EXPECT_LT(max_yaw, 1.0 * M_PI / 180.0);
  // A missing file and a malformed file fail with a message, not a trajectory.
  EXPECT_NE(std::system((std::string(UAV_CARMEN_TOOL) + " --log " + dir + "/none.log --out " + tum + " 2>/dev/null")
                            .c_str()),
            0);
  {
    std::ofstream bad(dir + "/bad.log");
    bad << "FLASER 4 1 2\n";
  }
  EXPECT_NE(std::system((std::string(UAV_CARMEN_TOOL) + " --log " + dir + "/bad.log --out " + tum + " 2>/dev/null")
                            .c_str()),
            0);
}
