// Static sensor mountings for the vehicle (onboard.launch): base_link -> laser and
// base_link -> camera_optical, each from a parameter [x, y, z, roll, pitch, yaw] in metres and
// radians (REP-103, FLU base_link). The simulator publishes its own; this is for real vehicles.
#include <geometry_msgs/TransformStamped.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <cmath>
#include <vector>

namespace uav_indoor_nav {

class MountsNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    const std::string base = pnh.param<std::string>("base_frame", "base_link");
    std::vector<geometry_msgs::TransformStamped> tfs;
    // Defaults: laser at the body centre, 10 cm up; camera looking straight down, image x to
    // the body's right (-y), image y backwards (-x).
    add(tfs, base, pnh.param<std::string>("laser_frame", "laser"), "laser_mount", {0.0, 0.0, 0.10, 0.0, 0.0, 0.0});
    add(tfs, base, pnh.param<std::string>("camera_frame", "camera_optical"), "camera_mount",
        {0.0, 0.0, 0.0, M_PI, 0.0, -M_PI_2});
    broadcaster_.sendTransform(tfs);
  }

  void add(std::vector<geometry_msgs::TransformStamped>& tfs, const std::string& parent, const std::string& child,
           const std::string& param, const std::vector<double>& fallback) {
    std::vector<double> v = getPrivateNodeHandle().param(param, fallback);
    bool finite = v.size() == 6;
    for (double x : v) finite = finite && std::isfinite(x);
    if (!finite) {
      NODELET_ERROR("mounts: ~%s must be 6 finite numbers [x, y, z, roll, pitch, yaw] (m, rad); using the default",
                    param.c_str());
      v = fallback;
    }
    geometry_msgs::TransformStamped t;
    t.header.stamp = ros::Time::now();
    t.header.frame_id = parent;
    t.child_frame_id = child;
    t.transform.translation.x = v[0];
    t.transform.translation.y = v[1];
    t.transform.translation.z = v[2];
    tf2::Quaternion q;
    q.setRPY(v[3], v[4], v[5]);
    t.transform.rotation.x = q.x();
    t.transform.rotation.y = q.y();
    t.transform.rotation.z = q.z();
    t.transform.rotation.w = q.w();
    tfs.push_back(t);
  }

  tf2_ros::StaticTransformBroadcaster broadcaster_;
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::MountsNodelet, nodelet::Nodelet)
