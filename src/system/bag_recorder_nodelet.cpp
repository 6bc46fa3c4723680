// Records topics to a bag from inside the nodelet manager (sim.launch, replay.launch).
// rosbag record runs in its own process with 100-message subscriber queues: when the simulator
// steps faster than real time and the machine is loaded, it drops messages (CI lost 2.2 s of
// IMU). In the manager the messages arrive intra-process, the queues here are unbounded
// (queue_size 0) and the lock-stepped simulator cannot outrun the writer by more than memory:
// nothing is dropped. The bag is written as <path>.active and renamed to <path> when closed.
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/names.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <std_msgs/String.h>
#include <topic_tools/shape_shifter.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "uav_indoor_nav/common/checked_param.h"

namespace uav_indoor_nav {

class BagRecorderNodelet : public nodelet::Nodelet {
 public:
  ~BagRecorderNodelet() override { close(); }

 private:
  void onInit() override {
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    path_ = pnh.param<std::string>("path", "");
    const std::vector<std::string> topics = names(pnh, "topics", "");
    const std::string compression = pnh.param<std::string>("compression", "lz4");
    if (path_.empty() || topics.empty()) {
      NODELET_FATAL("bag_recorder: ~path (the bag file) and ~topics (a list of names) are required; recording nothing");
      return;
    }
    for (const std::string& topic : topics) {
      std::string why;
      if (!ros::names::validate(topic, why)) {
        NODELET_FATAL("bag_recorder: ~topics: '%s' is not a valid topic name (%s); recording nothing", topic.c_str(),
                      why.c_str());
        return;
      }
    }
    const std::map<std::string, rosbag::compression::CompressionType> kinds = {
        {"none", rosbag::compression::Uncompressed}, {"lz4", rosbag::compression::LZ4}, {"bz2", rosbag::compression::BZ2}};
    if (!kinds.count(compression)) {
      NODELET_FATAL("bag_recorder: ~compression must be none, lz4 or bz2, not '%s'; recording nothing",
                    compression.c_str());
      return;
    }
    try {
      const std::filesystem::path dir = std::filesystem::path(path_).parent_path();
      if (!dir.empty()) std::filesystem::create_directories(dir);
      bag_.setCompression(kinds.at(compression));
      bag_.open(path_ + ".active", rosbag::bagmode::Write);
    } catch (const std::exception& e) {
      NODELET_FATAL("bag_recorder: cannot open %s.active for writing: %s; recording nothing", path_.c_str(), e.what());
      return;
    }
    open_ = true;
    ros::NodeHandle& nh = getNodeHandle();
    // Intra-process connection headers carry no "latching": rosbag play latches a topic only
    // if its recorded header says so, so it is set here for the ~latched ones.
    for (const std::string& topic : names(pnh, "latched", "/tf_static /map")) latched_.insert(nh.resolveName(topic));
    for (const std::string& topic : topics) {
      const std::string name = nh.resolveName(topic);
      counts_[name] = 0;
      // queue_size 0: unbounded, never drops.
      // The event (not the bare pointer) carries the connection header: type, definition, latching.
      const boost::function<void(const ros::MessageEvent<topic_tools::ShapeShifter const>&)> cb =
          [this, name](const ros::MessageEvent<topic_tools::ShapeShifter const>& e) { onMessage(name, e); };
      subs_.push_back(nh.subscribe<topic_tools::ShapeShifter>(name, 0, cb));
    }
    // Diagnostics on a wall timer (they keep coming when sim time stops): messages per topic.
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh);
    updater_->setHardwareID("bag_recorder");
    updater_->add("bag_recorder", this, &BagRecorderNodelet::diagnose);
    diag_timer_ = nh.createWallTimer(ros::WallDuration(checkedParam(pnh, "bag_recorder", "diagnostic_period", 1.0, 0.01, 3600.0)),
                                     [this](const ros::WallTimerEvent&) { updater_->force_update(); });
    // Latched, advertised once every subscription exists: sim.launch lists it in the simulator's
    // ~start_after_publishers, so the flight (and its latched /tf_static) starts after this.
    // (A latched message published before this subscribed is lost when another nodelet of the
    // manager already subscribed to that topic: intra-process links are not marked latched.)
    bag_pub_ = pnh.advertise<std_msgs::String>("bag", 1, true);
    std_msgs::String m;
    m.data = path_;
    bag_pub_.publish(m);
    NODELET_INFO("bag_recorder: recording %zu topics to %s (%s)", topics.size(), path_.c_str(), compression.c_str());
  }

  void onMessage(const std::string& topic, const ros::MessageEvent<topic_tools::ShapeShifter const>& event) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!open_) return;
    try {
      // The bag copies the header itself; only a latched topic needs its own, marked, copy.
      boost::shared_ptr<ros::M_string> header = event.getConnectionHeaderPtr();
      if (header && latched_.count(topic)) {
        header = boost::make_shared<ros::M_string>(*header);
        (*header)["latching"] = "1";
      }
      // Before the first /clock, sim time is 0, which a bag cannot hold (the simulator's
      // /tf_static comes then): such messages are written at the earliest time a bag can.
      const ros::Time t = std::max(event.getReceiptTime(), ros::TIME_MIN);
      bag_.write(topic, t, event.getConstMessage(), header);
      ++counts_[topic];
    } catch (const std::exception& e) {
      // Not throttled by ROS time: that stands still at 0 before the first /clock.
      if (errors_++ == 0 || errors_ % 1000 == 0)
        NODELET_ERROR("bag_recorder: writing %s to %s failed (%ld failures so far): %s", topic.c_str(), path_.c_str(),
                      errors_, e.what());
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    long total = 0;
    for (const auto& [topic, n] : counts_) {
      stat.add(topic, n);
      total += n;
    }
    stat.add("path", path_ + (open_ ? ".active" : ""));
    stat.add("write failures", errors_);
    if (errors_ > 0)
      stat.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "%ld messages could not be written", errors_);
    else if (open_)
      stat.summaryf(diagnostic_msgs::DiagnosticStatus::OK, "recording: %ld messages", total);
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "closed");
  }

  // A list parameter, or one string of names separated by spaces (from a launch arg).
  static std::vector<std::string> names(ros::NodeHandle& pnh, const std::string& key, const std::string& fallback) {
    std::vector<std::string> out;
    std::string joined = fallback;
    if (!pnh.getParam(key, out)) {
      pnh.getParam(key, joined);
      std::istringstream words(joined);
      for (std::string w; words >> w;) out.push_back(w);
    }
    return out;
  }

  void close() {
    diag_timer_.stop();
    for (ros::Subscriber& s : subs_) s.shutdown();
    std::lock_guard<std::mutex> lock(mutex_);
    if (!open_) return;
    open_ = false;
    bag_.close();
    std::string summary;
    for (const auto& [topic, n] : counts_) summary += " " + topic + ":" + std::to_string(n);
    if (std::rename((path_ + ".active").c_str(), path_.c_str()) != 0)
      NODELET_ERROR("bag_recorder: could not rename %s.active to %s", path_.c_str(), path_.c_str());
    // stdout too: at shutdown rosout may be gone already.
    std::printf("bag_recorder: closed %s; messages per topic:%s\n", path_.c_str(), summary.c_str());
    std::fflush(stdout);
  }

  std::string path_;
  rosbag::Bag bag_;
  bool open_ = false;
  std::mutex mutex_;
  std::map<std::string, long> counts_;
  long errors_ = 0;
  std::set<std::string> latched_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::WallTimer diag_timer_;
  std::vector<ros::Subscriber> subs_;
  ros::Publisher bag_pub_;
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::BagRecorderNodelet, nodelet::Nodelet)
