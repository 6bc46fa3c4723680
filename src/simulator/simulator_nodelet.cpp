// SimulatorNodelet: steps the ROS-free Simulation at 1 ms of sim time as fast as the CPU allows,
// publishes /clock, the sensors and the ground truth, lock-stepped with the data-driven
// nodelets as docs/CONTRACT.md says. All ROS I/O lives here; the physics and sensors do not.
// Order within one 1 ms step at time t (fixed, so that a flight is deterministic for a seed):
//   model step with the last valid control/input -> /clock t
//   -> scan (t % 25 ms) and camera/image_raw + camera_info (frame n at round(n*1000/30) ms)
//   -> wait for reference(t) and laser_odom/status(t) after a scan, flow/status(t) after an image
//   -> imu/data (10 ms), baro/pressure (20 ms), ground_truth/odom + clearance + TF (20 ms)
//   -> after a 20 ms tick, wait for the estimate odom(t) (if its IMU sample went out), then
//      control/input(t).
// Each wait only while that topic has a publisher connected (odom and laser_odom/status: and
// has answered once, so that a part that is loaded but silent does not stall every step);
// ~lockstep_timeout (wall) bounds it, and every wait that times out is counted on
// simulator/lockstep_timeouts (latched UInt32). Every data-driven part of the loop is waited for,
// the estimator and the laser odometry too when they do not feed the controller (a flight on
// ground truth), so that no failsafe or fusion depends on how fast this machine is.
// Realism (~realism_file, config/realism/<profile>.yaml): images are released camera_latency
// after mid-exposure (stamped at mid-exposure + the hidden camera clock offset), imu/data
// ahrs_latency after its stamp, and a control/input stamped t acts from t + control delay +
// the vehicle's actuator delay (~vehicle_file). The flow wait follows each image's release,
// the control wait the release of the IMU sample of its 20 ms tick. The onboard side gets the
// calibration (static TF, camera_info with plumb_bob D) the realism's calibration part gives.
#include <array>
#include <cmath>
#include <atomic>
#include <condition_variable>
#include <chrono>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

#include <camera_calibration_parsers/parse.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/Range.h>
#include <sensor_msgs/image_encodings.h>
#include <std_msgs/Float64.h>
#include <std_msgs/UInt32.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include "uav_indoor_nav/common/checked_param.h"
#include "uav_indoor_nav/ControlInput.h"
#include "uav_indoor_nav/FlowStatus.h"
#include "uav_indoor_nav/LaserOdomStatus.h"
#include "uav_indoor_nav/Reference.h"
#include "uav_indoor_nav/common/zero_copy_ledger.h"
#include "uav_indoor_nav/simulator/fault_injector.h"
#include "uav_indoor_nav/simulator/simulation.h"

namespace uav_indoor_nav {

namespace {

geometry_msgs::TransformStamped toTf(const Eigen::Isometry3d& T, const std::string& parent, const std::string& child,
                                     const ros::Time& stamp) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = stamp;
  m.header.frame_id = parent;
  m.child_frame_id = child;
  m.transform.translation.x = T.translation().x();
  m.transform.translation.y = T.translation().y();
  m.transform.translation.z = T.translation().z();
  const Eigen::Quaterniond q(T.linear());
  m.transform.rotation.x = q.x();
  m.transform.rotation.y = q.y();
  m.transform.rotation.z = q.z();
  m.transform.rotation.w = q.w();
  return m;
}

std::string stripFileUrl(const std::string& url) {
  const std::string file = "file://";
  return url.compare(0, file.size(), file) == 0 ? url.substr(file.size()) : url;
}

// The latest stamp a lock-stepped topic answered with; the stepping thread waits on it.
struct StampLatch {
  std::mutex m;
  std::condition_variable cv;
  ros::Time latest;
  void set(const ros::Time& t) {
    {
      std::lock_guard<std::mutex> l(m);
      if (t > latest) latest = t;
    }
    cv.notify_all();
  }
};

}  // namespace

class SimulatorNodelet : public nodelet::Nodelet {
 public:
  ~SimulatorNodelet() override {
    stop_ = true;
    for (StampLatch* l : {&flow_latch_, &reference_latch_, &control_latch_, &estimate_latch_, &laser_odom_latch_})
      l->cv.notify_all();
    if (thread_.joinable()) thread_.join();
  }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    bool use_sim_time = false;
    ros::param::get("/use_sim_time", use_sim_time);
    if (!use_sim_time) NODELET_WARN("simulator: /use_sim_time is not true; other nodes will not follow /clock");

    std::string world_path, texture_override, camera_info_url;
    pnh.param<std::string>("world", world_path, "");
    pnh.param<std::string>("floor_texture", texture_override, "");
    pnh.param<std::string>("camera_info_url", camera_info_url, "");
    int seed = 1;
    pnh.param("seed", seed, 1);
    simulator::SimulationConfig cfg;
    cfg.seed = static_cast<unsigned>(seed);
    pnh.param("flight_height", cfg.flight_height, cfg.flight_height);
    // Optional downward ToF rangefinder on range/down (none | tof).
    std::string range_kind;
    pnh.param<std::string>("range_down", range_kind, "none");
    if (range_kind != "none" && range_kind != "tof") {
      NODELET_FATAL("simulator: range_down '%s' is not one of none, tof", range_kind.c_str());
      throw std::runtime_error("bad range_down");
    }
    range_on_ = range_kind == "tof";
    range_rng_.seed(cfg.seed * 7919u + 211u);
    // Optional height mirror (docs/laser_odometry.md): ~laser_height and its geometry, the
    // same parameters the onboard mirror_height nodelet reads (config/laser_mirror.yaml).
    std::string laser_height;
    pnh.param<std::string>("laser_height", laser_height, "none");
    if (laser_height != "none" && laser_height != "mirror") {
      NODELET_FATAL("simulator: laser_height '%s' is not one of none, mirror", laser_height.c_str());
      throw std::runtime_error("bad laser_height");
    }
    cfg.laser_mirror = laser_height == "mirror";
    cfg.mirror.readParams(pnh);
    pnh.param("push_at", cfg.push_at, cfg.push_at);
    pnh.param("push_speed", cfg.push_speed, cfg.push_speed);
    pnh.param("push_direction", cfg.push_direction, cfg.push_direction);
    pnh.param("push_duration", cfg.push_duration, cfg.push_duration);
    pnh.param("noise", cfg.noise, cfg.noise);
    std::string realism_file, vehicle_file;
    pnh.param<std::string>("realism_file", realism_file, "");
    pnh.param<std::string>("vehicle_file", vehicle_file, "");
    pnh.param("camera", cfg.camera, cfg.camera);
    pnh.param("lockstep", lockstep_, true);
    lockstep_timeout_ = checkedParam(pnh, "simulator", "lockstep_timeout", 2.0, 1e-3, 600.0);  // [s] wall
    pnh.param("duration", duration_, 0.0);
    pnh.param("real_time_factor_limit", rtf_limit_, 0.0);
    pnh.param("start_timeout", start_timeout_, 30.0);
    pnh.param("start_delay", start_delay_, 1.0);
    pnh.getParam("start_after_publishers", start_after_publishers_);

    // Bad world / texture / intrinsics: one clear line, and the simulator does not start.
    auto fatal = [&](const std::string& what) {
      NODELET_FATAL_STREAM("simulator: " << what);
      throw std::runtime_error("simulator: " + what);
    };
    // Optional sensor mountings, as onboard.launch's laser_mount / camera_mount: [x, y, z, roll,
    // pitch, yaw] (m, rad; base_link FLU, fixed-axis RPY as tf2's setRPY); absent: the defaults.
    auto mount = [&](const std::string& name, Eigen::Isometry3d& T) {
      std::vector<double> v;
      if (!pnh.getParam(name, v)) return;
      bool ok = v.size() == 6;
      for (double x : v) ok = ok && std::isfinite(x);
      if (!ok) fatal("parameter ~" + name + " must be 6 finite numbers [x, y, z, roll, pitch, yaw] (m, rad)");
      T = Eigen::Translation3d(v[0], v[1], v[2]) * Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX());
    };
    mount("laser_mount", cfg.base_to_laser);
    mount("camera_mount", cfg.base_to_camera);
    if (world_path.empty()) fatal("parameter ~world (map_server YAML) is not set");
    try {
      if (!realism_file.empty()) cfg.realism = simulator::readRealism(realism_file);
      if (!vehicle_file.empty()) cfg.vehicle = model::readVehicle(vehicle_file);
    } catch (const std::runtime_error& e) {
      fatal(e.what());
    }
    std::string faults_path;  // scripted sensor faults (fault_injector.h)
    if (pnh.getParam("faults", faults_path) && !faults_path.empty()) try {
        faults_ = simulator::FaultInjector::load(faults_path, cfg.seed);
      } catch (const simulator::FaultError& e) {
        fatal(e.what());
      }
    std::unique_ptr<simulator::World> world;
    try {
      world = std::make_unique<simulator::World>(simulator::World::load(world_path, texture_override));
    } catch (const simulator::WorldError& e) {
      fatal(e.what());
    }
    simulator::CameraIntrinsics K;
    if (cfg.camera) {
      if (camera_info_url.empty()) fatal("parameter ~camera_info_url is not set");
      const std::string cam_path = stripFileUrl(camera_info_url);
      try {
        K = simulator::readCameraIntrinsics(cam_path);
      } catch (const std::runtime_error& e) {
        fatal(e.what());
      }
      std::string name;
      if (!camera_calibration_parsers::readCalibration(cam_path, name, camera_info_))
        fatal("camera intrinsics " + cam_path + ": camera_calibration_parsers cannot read it");
      camera_info_.header.frame_id = "camera_optical";
    }

    // The world as a latched map (frame map) for rviz; the onboard nodelets never read it.
    map_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
    map_pub_.publish(toOccupancyGrid(*world));
    clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    // Deep publisher queues: an out-of-process subscriber (rosbag record, rviz) that stalls for
    // a moment while the simulator runs faster than real time must not lose messages (each
    // queue only holds pointers; nodelets in this manager get the messages directly).
    imu_pub_ = nh.advertise<sensor_msgs::Imu>("imu/data", 1000);
    baro_pub_ = nh.advertise<sensor_msgs::FluidPressure>("baro/pressure", 500);
    image_pub_ = nh.advertise<sensor_msgs::Image>("camera/image_raw", 30);
    info_pub_ = nh.advertise<sensor_msgs::CameraInfo>("camera/camera_info", 30);
    scan_pub_ = nh.advertise<sensor_msgs::LaserScan>("scan", 100);
    truth_pub_ = nh.advertise<nav_msgs::Odometry>("ground_truth/odom", 500);
    clearance_pub_ = nh.advertise<std_msgs::Float64>("ground_truth/clearance", 500);
    if (range_on_) range_pub_ = nh.advertise<sensor_msgs::Range>("range/down", 200);
    timeouts_pub_ = nh.advertise<std_msgs::UInt32>("simulator/lockstep_timeouts", 1, true);
    publishTimeouts();
    control_sub_ = nh.subscribe("control/input", 10, &SimulatorNodelet::onControl, this);
    flow_sub_ = nh.subscribe("flow/status", 10, &SimulatorNodelet::onFlowStatus, this);
    reference_sub_ = nh.subscribe("reference", 10, &SimulatorNodelet::onReference, this);
    estimate_sub_ = nh.subscribe("odom", 10, &SimulatorNodelet::onEstimate, this);
    laser_odom_sub_ = nh.subscribe("laser_odom/status", 10, &SimulatorNodelet::onLaserOdomStatus, this);
    tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();
    static_tf_ = std::make_unique<tf2_ros::StaticTransformBroadcaster>();

    // The EGL context belongs to the thread that renders: build the simulation there and wait
    // here for the outcome, so a renderer failure is reported from onInit too.
    std::promise<std::string> started;
    std::future<std::string> result = started.get_future();
    thread_ = std::thread([this, cfg, K, w = std::move(world), p = std::move(started)]() mutable {
      try {
        sim_ = std::make_unique<simulator::Simulation>(std::move(*w), K, cfg);
      } catch (const std::exception& e) {
        p.set_value(e.what());
        return;
      }
      const simulator::Pose2D& s = sim_->world().start_pose;
      NODELET_INFO("simulator: world %s (%.1f x %.1f m), start (%.2f, %.2f, %.1f deg) at %.2f m, seed %u, lockstep %s%s, "
                   "realism %s, vehicle %s%s",
                   sim_->world().yaml_path.c_str(), sim_->world().widthM(), sim_->world().heightM(), s.x, s.y,
                   s.yaw * 180.0 / M_PI, cfg.flight_height, cfg.seed, lockstep_ ? "on" : "off",
                   cfg.noise ? "" : ", NOISE OFF", cfg.realism.profile.c_str(), cfg.vehicle.name.c_str(),
                   cfg.laser_mirror ? ", height mirror on the laser" : "");
      p.set_value("");
      run();
      sim_.reset();  // the renderer's EGL context goes with the thread that made it
    });
    const std::string err = result.get();
    if (!err.empty()) {
      thread_.join();
      fatal(err);
    }
  }

  void onFlowStatus(const FlowStatus::ConstPtr& m) { flow_latch_.set(m->header.stamp); }
  void onReference(const Reference::ConstPtr& m) { reference_latch_.set(m->header.stamp); }
  void onEstimate(const nav_msgs::Odometry::ConstPtr& m) { estimate_latch_.set(m->header.stamp); }
  void onLaserOdomStatus(const LaserOdomStatus::ConstPtr& m) { laser_odom_latch_.set(m->header.stamp); }

  void onControl(const ControlInput::ConstPtr& m) {
    model::StickInput u{m->lat, m->lon, m->col, m->ped};
    if (u.valid()) {
      std::lock_guard<std::mutex> l(input_mutex_);
      inputs_.emplace_back(static_cast<int64_t>(m->header.stamp.toNSec()), u);
    } else {
      const uint64_t n = ++rejected_inputs_;
      // Throttled on the wall clock (the first one at once; ROS throttling would use sim time).
      const auto now = std::chrono::steady_clock::now();
      std::lock_guard<std::mutex> l(warn_mutex_);
      if (n == 1 || now - last_reject_warning_ > std::chrono::seconds(1)) {
        last_reject_warning_ = now;
        NODELET_WARN("simulator: rejected control/input (lat %g, lon %g, col %g, ped %g): each must be finite "
                     "and in [-1, 1]; keeping the last valid input (%lu rejected so far)",
                     m->lat, m->lon, m->col, m->ped, static_cast<unsigned long>(n));
      }
    }
    control_latch_.set(m->header.stamp);  // answered, even if rejected
  }

  // Waits (wall clock, bounded) for a lock-stepped topic to answer stamp t, only while it has
  // a publisher connected (and, if once_answered, once it has answered anything).
  void await(StampLatch& latch, const ros::Subscriber& sub, const ros::Time& t, const char* topic,
             bool once_answered = false) {
    if (!lockstep_ || sub.getNumPublishers() == 0) return;
    std::unique_lock<std::mutex> l(latch.m);
    if (once_answered && latch.latest.isZero()) return;
    const bool ok = latch.cv.wait_for(l, std::chrono::duration<double>(lockstep_timeout_),
                                      [&] { return stop_ || latch.latest >= t; });
    if (!ok) {
      ++lockstep_timeouts_;
      NODELET_WARN("simulator: lockstep: no %s with stamp %.3f within %.1f s (wall); continuing without it "
                   "(%u lockstep timeouts: this flight is not deterministic)",
                   topic, t.toSec(), lockstep_timeout_, lockstep_timeouts_);
      l.unlock();
      publishTimeouts();
    }
  }

  void publishTimeouts() {
    std_msgs::UInt32Ptr m(new std_msgs::UInt32);
    m->data = lockstep_timeouts_;
    timeouts_pub_.publish(m);
  }

  // Waits (wall clock, bounded by ~start_timeout) until every topic of ~start_after_publishers
  // has a publisher registered, so that a flight starts with every nodelet listening.
  void waitForStartPublishers() {
    if (start_after_publishers_.empty()) return;
    ros::NodeHandle& nh = getNodeHandle();
    const auto t0 = std::chrono::steady_clock::now();
    while (!stop_ && ros::ok()) {
      ros::master::V_TopicInfo topics;
      ros::master::getTopics(topics);
      std::string missing;
      for (const auto& want : start_after_publishers_) {
        const std::string name = nh.resolveName(want);
        bool found = false;
        for (const auto& ti : topics) found = found || ti.name == name;
        if (!found) missing += (missing.empty() ? "" : ", ") + name;
      }
      if (missing.empty()) {
        // Our own lock-stepped subscriptions connected too, then a settling delay so that the
        // other nodes' subscriptions to our outputs are connected before the first tick.
        bool connected = true;
        for (const auto& want : start_after_publishers_) {
          if (want == "control/input") connected = connected && control_sub_.getNumPublishers() > 0;
          if (want == "flow/status") connected = connected && flow_sub_.getNumPublishers() > 0;
          if (want == "reference") connected = connected && reference_sub_.getNumPublishers() > 0;
          if (want == "odom") connected = connected && estimate_sub_.getNumPublishers() > 0;
          if (want == "laser_odom/status") connected = connected && laser_odom_sub_.getNumPublishers() > 0;
        }
        if (connected) {
          std::this_thread::sleep_for(std::chrono::duration<double>(start_delay_));
          NODELET_INFO("simulator: every topic of ~start_after_publishers has a publisher; starting");
          return;
        }
      }
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > start_timeout_) {
        NODELET_WARN("simulator: %s not connected after %.1f s (wall); starting anyway",
                     missing.empty() ? "a lock-stepped topic is" : (missing + " has no publisher,").c_str(), start_timeout_);
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  void publishStatic() {
    const ros::Time t0(0, 1000000);
    const simulator::Pose2D& s = sim_->world().start_pose;
    Eigen::Isometry3d map_odom = Eigen::Isometry3d::Identity();
    map_odom.translation() = Eigen::Vector3d(s.x, s.y, 0.0);
    map_odom.linear() = Eigen::AngleAxisd(s.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    std::vector<geometry_msgs::TransformStamped> st{
        toTf(map_odom, "map", "odom", t0), toTf(sim_->onboardLaserMount(), "base_link", "laser", t0),
        toTf(sim_->onboardCameraMount(), "base_link", "camera_optical", t0)};
    static_tf_->sendTransform(st);
  }

  void run() {
    waitForStartPublishers();
    publishStatic();
    {
      rosgraph_msgs::ClockPtr c(new rosgraph_msgs::Clock);
      clock_pub_.publish(c);  // time 0
    }
    // camera_info as the onboard side is told: the calibration's intrinsics, the lens's D.
    if (sim_->config().camera) {
      const simulator::CameraIntrinsics& K = sim_->onboardIntrinsics();
      camera_info_.K = {K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0};
      camera_info_.P = {K.fx, 0.0, K.cx, 0.0, 0.0, K.fy, K.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
      camera_info_.distortion_model = "plumb_bob";
      const std::array<double, 5> D = sim_->distortion();
      camera_info_.D.assign(D.begin(), D.end());
    }
    const auto wall0 = std::chrono::steady_clock::now();
    double last_report = 0.0;
    std::vector<float> ranges;
    const simulator::ImuConfig& ic = sim_->config().imu;
    const simulator::RealismConfig& rc = sim_->config().realism;
    // Messages on their way to the onboard side: (release time [ns], publish).
    struct Pending {
      int64_t release_ns;
      std::function<void()> publish;
      ros::Time wait_stamp;  // flow/status (images) or control/input (IMU of a 20 ms tick) to wait for
      bool wait = false;
    };
    std::deque<Pending> images, imus;
    struct TickWait {
      int64_t release_ns;  // release of the tick's IMU sample
      ros::Time stamp;
      bool estimate;  // that sample went out: the estimator answers it with odom
    };
    std::deque<TickWait> control_waits;
    while (!stop_ && ros::ok()) {
      {
        std::lock_guard<std::mutex> l(input_mutex_);
        for (const auto& in : inputs_) sim_->command(in.second, in.first);
        inputs_.clear();
      }
      simulator::Due due = sim_->step();
      const int64_t now_ns = static_cast<int64_t>(sim_->timeNs());
      ros::Time t;
      t.fromNSec(sim_->timeNs());
      {
        rosgraph_msgs::ClockPtr c(new rosgraph_msgs::Clock);
        c->clock = t;
        clock_pub_.publish(c);
      }
      const double fault_t = sim_->time();  // scripted faults: what is not published, and what is altered
      for (const std::string& e : faults_.events(fault_t - sim_->config().dt, fault_t)) NODELET_WARN("simulator: %s", e.c_str());
      due.scan = due.scan && !faults_.suppressed("scan", fault_t);
      due.image = due.image && !faults_.suppressed("camera/image_raw", fault_t);
      if (due.push) NODELET_INFO("simulator: push of %.2f m/s at t = %.3f s", sim_->config().push_speed, t.toSec());

      // 1) exteroceptive data, answered by the planner and the flow nodelet.
      if (due.scan) {
        sim_->scan(ranges);
        faults_.applyScan(fault_t, ranges, 0.5f * static_cast<float>(sim_->laser().config().range_min));
        sensor_msgs::LaserScanPtr m(new sensor_msgs::LaserScan);
        m->header.stamp = t;
        m->header.frame_id = "laser";
        const simulator::LaserConfig& lc = sim_->laser().config();
        m->angle_min = static_cast<float>(sim_->laser().angleMin());
        m->angle_increment = static_cast<float>(sim_->laser().angleIncrement());
        m->angle_max = static_cast<float>(sim_->laser().angleMin() + (lc.beams - 1) * sim_->laser().angleIncrement());
        m->scan_time = static_cast<float>(sim_->config().scan_every * sim_->config().dt);
        m->time_increment = 0.0f;  // all beams at the stamp
        m->range_min = static_cast<float>(lc.range_min);
        m->range_max = static_cast<float>(lc.range_max);
        m->ranges = ranges;
        ZeroCopyLedger::instance().notePublished(scan_pub_.getTopic(), m);
        scan_pub_.publish(m);
      }
      if (due.image) {
        const simulator::CameraIntrinsics& K = sim_->intrinsics();
        const simulator::FrameTiming ft = sim_->frameTiming();
        sensor_msgs::ImagePtr img(new sensor_msgs::Image);
        img->header.stamp.fromNSec(static_cast<uint64_t>(std::max<int64_t>(ft.stamp_ns, 0)));
        img->header.frame_id = "camera_optical";
        img->width = static_cast<uint32_t>(K.width);
        img->height = static_cast<uint32_t>(K.height);
        img->encoding = sensor_msgs::image_encodings::MONO8;
        img->step = img->width;
        img->data.resize(static_cast<size_t>(K.width) * K.height);
        cv::Mat view(K.height, K.width, CV_8UC1, img->data.data());  // rendered in place
        sim_->render(view);
        faults_.applyImage(fault_t, view);
        sensor_msgs::CameraInfoPtr info(new sensor_msgs::CameraInfo(camera_info_));
        info->header = img->header;
        Pending p;
        p.release_ns = ft.release_ns;
        p.wait_stamp = img->header.stamp;
        p.wait = true;
        p.publish = [this, img, info]() {
          ZeroCopyLedger::instance().notePublished(image_pub_.getTopic(), img);
          image_pub_.publish(img);
          info_pub_.publish(info);
        };
        images.push_back(std::move(p));
      }
      std::vector<ros::Time> flow_waits;
      while (!images.empty() && images.front().release_ns <= now_ns) {
        images.front().publish();
        flow_waits.push_back(images.front().wait_stamp);
        images.pop_front();
      }
      if (due.scan) {
        await(reference_latch_, reference_sub_, t, "reference");
        await(laser_odom_latch_, laser_odom_sub_, t, "laser_odom/status", true);
      }
      for (const ros::Time& s : flow_waits) await(flow_latch_, flow_sub_, s, "flow/status");

      // 2) proprioceptive data and ground truth; the estimator's tick, then the controller's.
      bool imu_out = false;  // this step's IMU sample was queued
      if (due.imu) {
        const simulator::ImuSample s = sim_->imu();
        sensor_msgs::ImuPtr m(new sensor_msgs::Imu);
        m->header.stamp = t;
        m->header.frame_id = "base_link";
        const Eigen::Quaterniond q = s.orientationEnuFlu();
        const Eigen::Vector3d w = s.angularVelocityFlu(), f = s.linearAccelerationFlu();
        m->orientation.x = q.x();
        m->orientation.y = q.y();
        m->orientation.z = q.z();
        m->orientation.w = q.w();
        m->angular_velocity.x = w.x();
        m->angular_velocity.y = w.y();
        m->angular_velocity.z = w.z();
        m->linear_acceleration.x = f.x();
        m->linear_acceleration.y = f.y();
        m->linear_acceleration.z = f.z();
        // Covariances: the white floor plus the bias bound; with AHRS realism its tilt RMS and
        // the vibration's RMS (a/sqrt 2).
        double rp = std::pow(ic.roll_pitch_sigma + ic.roll_pitch_bias_max, 2), yw = std::pow(ic.yaw_sigma, 2);
        double a = std::pow(ic.accel_sigma, 2) + std::pow(ic.accel_bias_max, 2), g = std::pow(ic.gyro_sigma, 2) + std::pow(ic.gyro_bias_max, 2);
        if (rc.ahrs.enabled) {
          rp = std::pow(rc.ahrs.tilt_error_rms_deg * M_PI / 180.0, 2);
          a += 0.5 * std::pow(rc.ahrs.accel_vibration_mps2, 2);
          g += 0.5 * std::pow(rc.ahrs.gyro_vibration_radps, 2);
        }
        m->orientation_covariance = {rp, 0, 0, 0, rp, 0, 0, 0, yw};
        m->angular_velocity_covariance = {g, 0, 0, 0, g, 0, 0, 0, g};
        m->linear_acceleration_covariance = {a, 0, 0, 0, a, 0, 0, 0, a};
        imu_out = !faults_.suppressed("imu/data", fault_t);
        if (imu_out) {
          Pending p;
          p.release_ns = now_ns + sim_->imuLatencyNs();
          p.publish = [this, m]() { imu_pub_.publish(m); };
          imus.push_back(std::move(p));
        }
      }
      while (!imus.empty() && imus.front().release_ns <= now_ns) {
        imus.front().publish();
        imus.pop_front();
      }
      if (due.baro) {
        sensor_msgs::FluidPressurePtr m(new sensor_msgs::FluidPressure);
        m->header.stamp = t;
        m->header.frame_id = "base_link";
        m->fluid_pressure = sim_->pressure() + faults_.baroOffsetPa(fault_t);
        m->variance = std::pow(sim_->config().baro.sigma, 2);
        if (rc.baro.enabled) m->variance += std::pow(rc.baro.ventilation_rms_pa, 2);
        if (!faults_.suppressed("baro/pressure", fault_t)) baro_pub_.publish(m);
      }
      if (range_on_ && due.truth && (++range_count_ % 5 == 0 || range_count_ == 1)) {  // 10 Hz, as ToF sensors of this class
        const simulator::Truth tr = sim_->truth();
        sensor_msgs::RangePtr m(new sensor_msgs::Range);
        m->header.stamp = t;
        m->header.frame_id = "base_link";
        m->radiation_type = sensor_msgs::Range::INFRARED;
        m->field_of_view = 0.47;  // 27 deg
        m->min_range = static_cast<float>(range_cfg_.min_m);
        m->max_range = static_cast<float>(range_cfg_.max_m);
        m->range = static_cast<float>(simulator::downwardRange(tr.position, tr.orientation, range_cfg_, range_rng_));
        if (!faults_.suppressed("range/down", fault_t)) range_pub_.publish(m);
      }
      if (due.truth) {
        const simulator::Truth tr = sim_->truth();
        nav_msgs::OdometryPtr m(new nav_msgs::Odometry);
        m->header.stamp = t;
        m->header.frame_id = "map";
        m->child_frame_id = "base_link_truth";
        m->pose.pose.position.x = tr.position.x();
        m->pose.pose.position.y = tr.position.y();
        m->pose.pose.position.z = tr.position.z();
        m->pose.pose.orientation.x = tr.orientation.x();
        m->pose.pose.orientation.y = tr.orientation.y();
        m->pose.pose.orientation.z = tr.orientation.z();
        m->pose.pose.orientation.w = tr.orientation.w();
        m->twist.twist.linear.x = tr.linear_velocity_body.x();
        m->twist.twist.linear.y = tr.linear_velocity_body.y();
        m->twist.twist.linear.z = tr.linear_velocity_body.z();
        m->twist.twist.angular.x = tr.angular_velocity_body.x();
        m->twist.twist.angular.y = tr.angular_velocity_body.y();
        m->twist.twist.angular.z = tr.angular_velocity_body.z();
        truth_pub_.publish(m);
        std_msgs::Float64Ptr c(new std_msgs::Float64);
        c->data = tr.clearance;
        clearance_pub_.publish(c);
        tf_->sendTransform(toTf(sim_->bodyPose(), "map", "base_link_truth", t));
        control_waits.push_back({now_ns + sim_->imuLatencyNs(), t, imu_out});
      }
      // The controller answers the tick once the estimator has had the tick's IMU sample.
      while (!control_waits.empty() && control_waits.front().release_ns <= now_ns) {
        const TickWait& w = control_waits.front();
        if (w.estimate) await(estimate_latch_, estimate_sub_, w.stamp, "odom", true);
        await(control_latch_, control_sub_, w.stamp, "control/input");
        control_waits.pop_front();
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      const double sim_s = sim_->time();
      if (rtf_limit_ > 0.0 && sim_s / rtf_limit_ > wall)
        std::this_thread::sleep_for(std::chrono::duration<double>(sim_s / rtf_limit_ - wall));
      if (sim_s - last_report >= 10.0 - 1e-9) {
        last_report = sim_s;
        NODELET_INFO("simulator: t = %.0f s (sim), real-time factor %.2f, %lu rejected inputs", sim_s,
                     sim_s / std::max(wall, 1e-9), static_cast<unsigned long>(rejected_inputs_.load()));
      }
      if (duration_ > 0.0 && sim_s >= duration_ - 1e-9) {
        NODELET_INFO("simulator: reached duration %.3f s (sim); stepping stopped", duration_);
        break;
      }
    }
  }

  std::unique_ptr<simulator::Simulation> sim_;
  simulator::FaultInjector faults_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  bool lockstep_ = true;
  double lockstep_timeout_ = 2.0, duration_ = 0.0, rtf_limit_ = 0.0, start_timeout_ = 30.0, start_delay_ = 1.0;
  std::vector<std::string> start_after_publishers_;
  sensor_msgs::CameraInfo camera_info_;
  static nav_msgs::OccupancyGridPtr toOccupancyGrid(const simulator::World& w) {
    nav_msgs::OccupancyGridPtr m(new nav_msgs::OccupancyGrid);
    m->header.frame_id = "map";
    m->info.resolution = static_cast<float>(w.resolution());
    m->info.width = static_cast<uint32_t>(w.widthCells());
    m->info.height = static_cast<uint32_t>(w.heightCells());
    m->info.origin.position.x = w.originX();
    m->info.origin.position.y = w.originY();
    m->info.origin.orientation.w = 1.0;
    m->data.resize(m->info.width * m->info.height);
    for (int r = 0; r < w.heightCells(); ++r)  // grid row 0 = bottom; image row 0 = top
      for (int c = 0; c < w.widthCells(); ++c) {
        const auto cell = static_cast<simulator::Cell>(w.cells().at<uchar>(w.heightCells() - 1 - r, c));
        m->data[r * w.widthCells() + c] =
            cell == simulator::Cell::Occupied ? 100 : cell == simulator::Cell::Free ? 0 : -1;
      }
    return m;
  }

  ros::Publisher map_pub_;
  bool range_on_ = false;
  std::uint64_t range_count_ = 0;
  simulator::RangeConfig range_cfg_;
  std::mt19937 range_rng_;
  ros::Publisher range_pub_;
  ros::Publisher clock_pub_, imu_pub_, baro_pub_, image_pub_, info_pub_, scan_pub_, truth_pub_, clearance_pub_;
  ros::Subscriber control_sub_, flow_sub_, reference_sub_, estimate_sub_, laser_odom_sub_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_;
  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> static_tf_;
  std::mutex input_mutex_;
  std::vector<std::pair<int64_t, model::StickInput>> inputs_;  // (stamp [ns], input) not yet handed to sim_
  ros::Publisher timeouts_pub_;
  uint32_t lockstep_timeouts_ = 0;
  std::atomic<uint64_t> rejected_inputs_{0};
  std::mutex warn_mutex_;
  std::chrono::steady_clock::time_point last_reject_warning_;
  StampLatch flow_latch_, reference_latch_, control_latch_, estimate_latch_, laser_odom_latch_;
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::SimulatorNodelet, nodelet::Nodelet)
