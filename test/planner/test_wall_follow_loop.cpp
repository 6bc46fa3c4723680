// Closed loop without ROS: planner + identified QuadrotorModel + (harness-only) Table I
// feedback, on the procedural worlds of loop_harness.h, following the left and the right wall.
#include <gtest/gtest.h>

#include "loop_harness.h"

using namespace uav_indoor_nav::planner;

namespace {
void flyLoop(const harness::Grid& g, Side side, const char* name, double t_max = 240.0) {
  WallFollowParams p;
  p.side = side;
  const harness::Result r = harness::fly(g, p, t_max);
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

// The shipped worlds (worlds/*.yaml) from their start_pose; the right-wall follower first
// searches for a wall on its right.
#ifdef UAV_WORLDS_DIR
TEST(WallFollowLoop, ShippedHallLeft) { flyLoop(harness::loadMapServer(UAV_WORLDS_DIR "/hall.yaml"), Side::kLeft, "worlds/hall", 300); }
TEST(WallFollowLoop, ShippedHallRight) { flyLoop(harness::loadMapServer(UAV_WORLDS_DIR "/hall.yaml"), Side::kRight, "worlds/hall", 300); }
TEST(WallFollowLoop, ShippedCorridorLoopLeft) {
  flyLoop(harness::loadMapServer(UAV_WORLDS_DIR "/corridor_loop.yaml"), Side::kLeft, "worlds/corridor_loop", 300);
}
TEST(WallFollowLoop, ShippedCorridorLoopRight) {
  flyLoop(harness::loadMapServer(UAV_WORLDS_DIR "/corridor_loop.yaml"), Side::kRight, "worlds/corridor_loop", 300);
}
TEST(WallFollowLoop, ShippedLRoomLeft) { flyLoop(harness::loadMapServer(UAV_WORLDS_DIR "/l_room.yaml"), Side::kLeft, "worlds/l_room", 300); }
TEST(WallFollowLoop, ShippedLRoomRight) { flyLoop(harness::loadMapServer(UAV_WORLDS_DIR "/l_room.yaml"), Side::kRight, "worlds/l_room", 300); }
#endif
