#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/FluidPressure.h>
#include <nav_msgs/Odometry.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <cstdio>
#include <map>
#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/estimator/state_estimator.h"
using namespace uav_indoor_nav;
int main(int argc, char** argv){
  rosbag::Bag bag(argv[1]);
  estimator::EstimatorConfig c; c.initial_height = 1.5;
  if (argc > 2 && std::string(argv[2]) == "paper") c.filter = estimator::FilterType::kPaper;
  estimator::StateEstimator e(c);
  std::map<long, estimator::EstimatorOutput> outs;
  double sx=2.5, sy=13.5;
  double sum=0; int n=0; double maxe=0, tmax=0;
  for (const auto& m : rosbag::View(bag)) {
    if (auto i = m.instantiate<sensor_msgs::Imu>()) {
      estimator::ImuSample s; s.t = i->header.stamp.toSec();
      s.q_ned_frd = frames::enuFluToNedFrd(Eigen::Quaterniond(i->orientation.w,i->orientation.x,i->orientation.y,i->orientation.z));
      s.specific_force_frd = frames::fluToFrd(Eigen::Vector3d(i->linear_acceleration.x,i->linear_acceleration.y,i->linear_acceleration.z));
      auto r = e.addImu(s);
      if (r.reset) printf("reset at %.3f\n", s.t);
      if (r.tick) outs[std::lround(e.output().t*1000)] = e.output();
    } else if (auto b = m.instantiate<sensor_msgs::FluidPressure>()) {
      e.addBaro(b->header.stamp.toSec(), b->fluid_pressure);
    } else if (auto f = m.instantiate<geometry_msgs::TwistWithCovarianceStamped>()) {
      estimator::FlowSample fs; fs.t = f->header.stamp.toSec();
      fs.velocity_frd = Eigen::Vector2d(f->twist.twist.linear.x, -f->twist.twist.linear.y);
      fs.covariance << f->twist.covariance[0], 0, 0, f->twist.covariance[7];
      e.addFlow(fs);
    } else if (auto o = m.instantiate<nav_msgs::Odometry>()) {
      long k = std::lround(o->header.stamp.toSec()*1000);
      auto it = outs.find(k); if (it == outs.end()) { continue; }
      Eigen::Quaterniond q(o->pose.pose.orientation.w,o->pose.pose.orientation.x,o->pose.pose.orientation.y,o->pose.pose.orientation.z);
      Eigen::Vector3d v_enu = q * Eigen::Vector3d(o->twist.twist.linear.x,o->twist.twist.linear.y,o->twist.twist.linear.z);
      Eigen::Vector3d ve = frames::nedToEnu(it->second.velocity_ned);
      Eigen::Vector3d pe = frames::nedToEnu(it->second.position_ned) + Eigen::Vector3d(sx,sy,0);
      double err = (ve - v_enu).head<2>().norm();
      sum += err*err; n++; if (err>maxe){maxe=err;tmax=k*1e-3;}
      if (k % 1000 == 0 || (k > 14900 && k < 15800 && k % 40 == 0)) printf("t %.2f verr %.3f  v_true %.3f %.3f v_est %.3f %.3f  z %.3f/%.3f  p_err %.3f\n", k*1e-3, err, v_enu.x(), v_enu.y(), ve.x(), ve.y(), pe.z(), o->pose.pose.position.z, (pe - Eigen::Vector3d(o->pose.pose.position.x,o->pose.pose.position.y,o->pose.pose.position.z)).head<2>().norm());
    }
  }
  auto& k = e.counters();
  printf("n %d rmse %.4f max %.3f at %.2f ticks %lu imu %lu baro %lu flow %lu gated baro %lu flow %lu forced %lu %lu too_old %lu back %lu nonpos %lu\n", n, std::sqrt(sum/n), maxe, tmax, k.ticks, k.imu, k.baro, k.flow, k.baro_gate_rejections, k.flow_gate_rejections, k.baro_forced, k.flow_forced, k.too_old, k.backwards, k.non_positive_dt);
}
