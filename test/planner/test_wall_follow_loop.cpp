// Closed loop without ROS: planner + identified QuadrotorModel + (harness-only) Table I
// feedback, on the procedural worlds of loop_harness.h, following the left and the right wall.
#include <gtest/gtest.h>

#include "loop_harness.h"

using namespace uav_indoor_nav::planner;

namespace {
void flyLoop(const harness::Grid& g, Side side, const char* name) {
  WallFollowParams p;
  p.side = side;
  const harness::Result r = harness::fly(g, p, 240.0);
  SCOPED_TRACE(std::string(name) + (side == Side::kLeft ? " left" : " right"));
  EXPECT_TRUE(r.finite);
  EXPECT_TRUE(r.loop_closed) << "flown " << r.distance << " m in " << r.time << " s";
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GE(r.min_clearance, 0.6);
  EXPECT_LE(r.max_speed, 1.1);
  std::printf("[ loop ] %s %s: loop_closed=%d collisions=%d min_clearance=%.3f m distance=%.1f m time=%.1f s\n",
              name, side == Side::kLeft ? "left" : "right", r.loop_closed, r.collisions, r.min_clearance,
              r.distance, r.time);
}
}  // namespace

TEST(WallFollowLoop, HallLeft) { flyLoop(harness::hall(), Side::kLeft, "hall"); }
TEST(WallFollowLoop, HallRight) { flyLoop(harness::hall(), Side::kRight, "hall"); }
TEST(WallFollowLoop, CorridorLoopLeft) { flyLoop(harness::corridorLoop(), Side::kLeft, "corridor_loop"); }
TEST(WallFollowLoop, CorridorLoopRight) { flyLoop(harness::corridorLoop(), Side::kRight, "corridor_loop"); }
TEST(WallFollowLoop, LRoomLeft) { flyLoop(harness::lRoom(), Side::kLeft, "l_room"); }
TEST(WallFollowLoop, LRoomRight) { flyLoop(harness::lRoom(), Side::kRight, "l_room"); }
