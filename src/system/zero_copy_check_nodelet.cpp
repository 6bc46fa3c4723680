// Reports, from inside the nodelet manager, how many of the messages that each nodelet received
// were the very objects a nodelet of this process published (ZeroCopyLedger: the same
// shared_ptr control block while the message is alive, not merely the same address). Publishes a JSON
// line on zero_copy/report (std_msgs/String) every `period` seconds (ROS time). Diagnostic only:
// not part of the lock-stepped data path.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include <sstream>

#include "uav_indoor_nav/common/checked_param.h"
#include "uav_indoor_nav/common/zero_copy_ledger.h"

namespace uav_indoor_nav {

class ZeroCopyCheckNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    const double period = checkedParam(getPrivateNodeHandle(), "zero_copy_check", "period", 1.0, 0.01, 3600.0);  // [s]
    pub_ = nh.advertise<std_msgs::String>("zero_copy/report", 1, true);
    timer_ = nh.createTimer(ros::Duration(period), &ZeroCopyCheckNodelet::report, this);
  }

  void report(const ros::TimerEvent&) {
    const ZeroCopyLedger& ledger = ZeroCopyLedger::instance();
    std::ostringstream js;
    js << "{\"received\": [";
    bool first = true;
    for (const auto& kv : ledger.received()) {
      js << (first ? "" : ", ") << "{\"topic\": \"" << kv.first.first << "\", \"receiver\": \"" << kv.first.second
         << "\", \"published\": " << ledger.published(kv.first.first) << ", \"received\": " << kv.second.received
         << ", \"identical\": " << kv.second.identical << "}";
      first = false;
    }
    js << "]}";
    std_msgs::StringPtr msg(new std_msgs::String);
    msg->data = js.str();
    pub_.publish(msg);
  }

  ros::Publisher pub_;
  ros::Timer timer_;
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::ZeroCopyCheckNodelet, nodelet::Nodelet)
