#include "uav_indoor_nav/system/image_throttle_ros.h"

#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/image_encodings.h>

#include <stdexcept>

#include "uav_indoor_nav/common/zero_copy_ledger.h"

namespace uav_indoor_nav {
namespace system {

namespace {
ImageThrottleConfig readConfig(ros::NodeHandle& pnh) {
  ImageThrottleConfig c;
  pnh.param("max_rate_hz", c.max_rate_hz, c.max_rate_hz);
  pnh.param("downscale", c.downscale, c.downscale);
  const std::string bad = c.check();
  if (!bad.empty()) {
    ROS_FATAL("image_throttle: ~%s", bad.c_str());
    throw std::invalid_argument("image_throttle: ~" + bad);
  }
  return c;
}
}  // namespace

ImageThrottleRos::ImageThrottleRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), cfg_(readConfig(pnh)), gate_(cfg_.max_rate_hz) {
  std::lock_guard<std::mutex> lock(mutex_);  // a connect callback may come before pub_ is set
  auto changed = [this](const ros::SingleSubscriberPublisher&) { connectionChanged(); };
  pub_ = nh_.advertise<sensor_msgs::Image>("offboard/camera/image", 1, changed, changed);
  ROS_INFO("image_throttle: %s -> %s at most %.1f Hz, 1/%d size, only while someone subscribes",
           nh_.resolveName("camera/image_raw").c_str(), pub_.getTopic().c_str(), cfg_.max_rate_hz, cfg_.downscale);
}

void ImageThrottleRos::connectionChanged() {
  ros::Subscriber gone;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!pub_) return;
    const uint32_t n = pub_.getNumSubscribers();
    if (n > 0 && !sub_) {
      sub_ = nh_.subscribe("camera/image_raw", 1, &ImageThrottleRos::imageCb, this);
      ROS_INFO("image_throttle: %u subscriber(s) to %s: subscribed to %s", n, pub_.getTopic().c_str(),
               sub_.getTopic().c_str());
    } else if (n == 0 && sub_) {
      ROS_INFO("image_throttle: no subscriber to %s: unsubscribed from %s", pub_.getTopic().c_str(),
               sub_.getTopic().c_str());
      gone = sub_;
      sub_ = ros::Subscriber();
    }
  }
  gone.shutdown();  // outside the lock: it waits for a running imageCb
}

void ImageThrottleRos::imageCb(const sensor_msgs::ImageConstPtr& msg) {
  ZeroCopyLedger::instance().noteReceived(nh_.resolveName("camera/image_raw"), "image_throttle", msg);
  try {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!sub_ || !gate_.pass(msg->header.stamp.toSec())) return;  // unsubscribed meanwhile, or not due
  } catch (const std::invalid_argument& e) {
    if (warn_.allow("rate")) ROS_WARN("image_throttle: %s; frame dropped", e.what());
    return;
  }
  if (sensor_msgs::image_encodings::isBayer(msg->encoding) || msg->encoding.empty()) {
    if (warn_.allow("encoding " + msg->encoding))
      ROS_WARN("image_throttle: encoding '%s' cannot be averaged (debayer first); frame dropped", msg->encoding.c_str());
    return;
  }
  cv_bridge::CvImageConstPtr in;
  try {
    in = cv_bridge::toCvShare(msg);  // no copy of the camera's buffer
  } catch (const cv_bridge::Exception& e) {
    if (warn_.allow("cv_bridge")) ROS_WARN("image_throttle: %s; frame dropped", e.what());
    return;
  }
  if (in->image.empty()) {
    if (warn_.allow("empty")) ROS_WARN("image_throttle: empty image (%ux%u); frame dropped", msg->width, msg->height);
    return;
  }
  cv_bridge::CvImage out(msg->header, msg->encoding, downscale(in->image, cfg_.downscale));
  pub_.publish(out.toImageMsg());
}

}  // namespace system
}  // namespace uav_indoor_nav
