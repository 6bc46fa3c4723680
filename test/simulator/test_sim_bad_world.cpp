// Loads SimulatorNodelet through the nodelet loader with bad inputs: each load fails (the
// simulator does not start); a good world loads.
#include <gtest/gtest.h>

#include <fstream>

#include <nodelet/loader.h>
#include <ros/ros.h>

namespace {

std::string root() {
  std::string r;
  ros::NodeHandle("~").getParam("root", r);
  return r;
}

bool load(const std::string& name, const std::string& world, const std::string& texture = "",
          const std::string& camera = "") {
  ros::NodeHandle pnh(name);
  pnh.setParam("world", world);
  pnh.setParam("floor_texture", texture);
  pnh.setParam("camera_info_url", camera.empty() ? "file://" + root() + "/config/camera_down.yaml" : camera);
  pnh.setParam("lockstep", false);
  pnh.setParam("duration", 0.05);  // stop stepping quickly
  nodelet::Loader loader(false);
  const bool ok = loader.load(name, "uav_indoor_nav/SimulatorNodelet", {}, {});
  if (ok) loader.unload(name);
  return ok;
}

}  // namespace

TEST(SimulatorBadInputs, DoesNotStart) {
  const std::string hall = root() + "/worlds/hall.yaml";
  EXPECT_FALSE(load("/sim_missing_world", "/nonexistent/world.yaml"));
  EXPECT_FALSE(load("/sim_no_world", ""));
  const std::string bad = "/tmp/uav_sim_bad_world.yaml";
  std::ofstream(bad) << "image: hall.pgm\nresolution: -1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n";
  EXPECT_FALSE(load("/sim_bad_resolution", bad));
  EXPECT_FALSE(load("/sim_bad_texture", hall, "/nonexistent/texture.png"));
  EXPECT_FALSE(load("/sim_bad_camera", hall, "", "file:///nonexistent/camera.yaml"));
  EXPECT_TRUE(load("/sim_good", hall));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_bad_world");
  return RUN_ALL_TESTS();
}
