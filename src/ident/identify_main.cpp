// identify <bag> [--out DIR] [--vehicle-ground-truth] [--channels lat,lon,col,ped]
//          [--design [targets.yaml]] [--delay-s X] [--bandwidth B] [--damping Z]
//          [--design-model full|paper] [--name NAME] [--no-plots]
// Reads an identification flight (mode:=identify) with the rosbag API, hands each channel's
// series to ident::identifyChannel (ROS-free, identify.h) and writes to DIR: model.yaml (format of
// config/vehicles/*.yaml), fit_report.yaml, <ch>_<H>_response.csv and _prbs.csv, Bode plots
// <ch>_<H>_bode.png (scripts/plot_bode.py) and, with --design, gains.yaml. Any failure: exit 1
// with one line, and no model or gains file (docs/identify.md).
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/String.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "design_command.h"
#include "uav_indoor_nav/ControlInput.h"
#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/ident/identify.h"

using namespace uav_indoor_nav;
using ident::StickChannel;

namespace {

struct Failure {
  std::string line;
};

int usage() {
  std::fprintf(stderr,
               "usage: identify <bag> [--out DIR] [--vehicle-ground-truth] [--channels lat,lon,col,ped] "
               "[--design [targets.yaml]] [--delay-s X] [--bandwidth B] [--damping Z] "
               "[--design-model full|paper] [--name NAME] [--no-plots]\n");
  return 2;
}

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

std::string normal(const std::string& topic) { return topic.empty() || topic[0] == '/' ? topic : "/" + topic; }

double stampOr(const ros::Time& stamp, const ros::Time& bag_time) {
  return stamp.isZero() ? bag_time.toSec() : stamp.toSec();
}

struct Series {
  std::vector<double> t;
  std::vector<std::vector<double>> v;  // channels
  explicit Series(int n = 0) : v(n) {}
};

struct BagData {
  Series control{4}, excitation{4}, imu{3}, odom{3};  // imu: roll, -pitch, yaw (unwrapped); odom: right, fwd, down
  std::vector<std::pair<double, std::string>> status;
};

BagData readBag(const std::string& path, const std::string& velocity_topic) {
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw Failure{"cannot read bag " + path + ": " + e.what()};
  }
  rosbag::View all(bag);
  std::set<std::string> topics;
  for (const rosbag::ConnectionInfo* c : all.getConnections()) topics.insert(normal(c->topic));
  const std::vector<std::pair<std::string, std::string>> needed{
      {"/ident/status", "the phases of an identification flight (mode:=identify)"},
      {"/control/input", "the stick sent"},
      {"/ident/excitation", "the injected excitation"},
      {"/imu/data", "roll, pitch and yaw"},
      {velocity_topic, "the velocities"}};
  for (const auto& [t, why] : needed)
    if (!topics.count(t)) throw Failure{"bag " + path + " has no " + t + " (" + why + ")"};

  BagData d;
  double last_yaw = 0.0, yaw = 0.0;
  for (const rosbag::MessageInstance& m : all) {
    const std::string topic = normal(m.getTopic());
    if (topic == "/ident/status") {
      if (auto s = m.instantiate<std_msgs::String>()) d.status.push_back({m.getTime().toSec(), s->data});
    } else if (topic == "/control/input" || topic == "/ident/excitation") {
      auto c = m.instantiate<uav_indoor_nav::ControlInput>();
      if (!c) throw Failure{topic + " in " + path + " is not a uav_indoor_nav/ControlInput"};
      Series& s = topic == "/control/input" ? d.control : d.excitation;
      const double t = stampOr(c->header.stamp, m.getTime());
      if (!s.t.empty() && t <= s.t.back()) continue;  // out of order or repeated stamp: keep the first
      s.t.push_back(t);
      s.v[0].push_back(c->lat);
      s.v[1].push_back(c->lon);
      s.v[2].push_back(c->col);
      s.v[3].push_back(c->ped);
    } else if (topic == "/imu/data") {
      auto imu = m.instantiate<sensor_msgs::Imu>();
      if (!imu) throw Failure{"/imu/data in " + path + " is not a sensor_msgs/Imu"};
      const Eigen::Quaterniond q(imu->orientation.w, imu->orientation.x, imu->orientation.y, imu->orientation.z);
      if (!frames::usableQuaternion(q)) continue;
      const double t = stampOr(imu->header.stamp, m.getTime());
      if (!d.imu.t.empty() && t <= d.imu.t.back()) continue;
      const frames::Euler e = frames::matrixToEuler(frames::enuFluToNedFrd(q.normalized()).toRotationMatrix());
      yaw = d.imu.t.empty() ? e.yaw : yaw + std::remainder(e.yaw - last_yaw, 2.0 * M_PI);
      last_yaw = e.yaw;
      d.imu.t.push_back(t);
      d.imu.v[0].push_back(e.roll);
      d.imu.v[1].push_back(-e.pitch);
      d.imu.v[2].push_back(yaw);
    } else if (topic == velocity_topic) {
      auto o = m.instantiate<nav_msgs::Odometry>();
      if (!o) throw Failure{velocity_topic + " in " + path + " is not a nav_msgs/Odometry"};
      const auto& p = o->pose.pose.orientation;
      const Eigen::Quaterniond q(p.w, p.x, p.y, p.z);
      if (!frames::usableQuaternion(q)) continue;
      const double t = stampOr(o->header.stamp, m.getTime());
      if (!d.odom.t.empty() && t <= d.odom.t.back()) continue;
      // Body FLU twist -> NED world -> the level heading frame (forward, right, down).
      const Eigen::Matrix3d r = frames::enuFluToNedFrd(q.normalized()).toRotationMatrix();
      const Eigen::Vector3d v_ned =
          r * frames::fluToFrd(Eigen::Vector3d(o->twist.twist.linear.x, o->twist.twist.linear.y,
                                               o->twist.twist.linear.z));
      const double psi = frames::matrixYaw(r);
      d.odom.t.push_back(t);
      d.odom.v[0].push_back(-std::sin(psi) * v_ned.x() + std::cos(psi) * v_ned.y());
      d.odom.v[1].push_back(std::cos(psi) * v_ned.x() + std::sin(psi) * v_ned.y());
      d.odom.v[2].push_back(v_ned.z());
    }
  }
  if (d.status.empty()) throw Failure{"bag " + path + ": /ident/status has no messages"};
  for (const auto& [name, s] : std::vector<std::pair<std::string, const Series*>>{
           {"/control/input", &d.control}, {"/ident/excitation", &d.excitation}, {"/imu/data", &d.imu},
           {velocity_topic, &d.odom}})
    if (s->t.size() < 2) throw Failure{"bag " + path + ": " + name + " has fewer than 2 usable messages"};
  return d;
}

// The `sweep <ch>` and `prbs <ch>` windows [s] from /ident/status, with the abort check.
struct Windows {
  double sweep0, sweep1, prbs0, prbs1;
};
Windows windowsOf(const BagData& d, StickChannel c) {
  const std::string ch = ident::toString(c);
  double w[4] = {NAN, NAN, NAN, NAN};
  std::string present;
  for (size_t i = 0; i < d.status.size(); ++i) {
    const std::string& s = d.status[i].second;
    for (int k = 0; k < 2; ++k) {
      if (s != std::string(k == 0 ? "sweep " : "prbs ") + ch) continue;
      w[2 * k] = d.status[i].first;
      if (i + 1 == d.status.size())
        throw Failure{ch + ": `" + s + "` has no end (no later /ident/status; the bag stops before `done`)"};
      w[2 * k + 1] = d.status[i + 1].first;
    }
    if (s.rfind("sweep ", 0) == 0) present += (present.empty() ? "" : ", ") + s.substr(6);
  }
  for (const auto& [t, s] : d.status)
    if (s.rfind("aborted", 0) == 0 && (std::isnan(w[3]) || t < w[3]))
      throw Failure{ch + ": the flight was aborted before the channel finished (at " + fmt("%.1f", t) +
                    " s: `" + s + "`)"};
  if (std::isnan(w[0]))
    throw Failure{ch + ": no `sweep " + ch + "` in /ident/status (swept: " + (present.empty() ? "none" : present) +
                  ")"};
  if (std::isnan(w[2])) throw Failure{ch + ": no `prbs " + ch + "` in /ident/status"};
  return {w[0], w[1], w[2], w[3]};
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

ident::ChannelRecord recordOf(const BagData& d, StickChannel c, const std::string& velocity_topic) {
  const Windows w = windowsOf(d, c);
  const std::string ch = ident::toString(c);
  const int idx = static_cast<int>(c);
  const double t_begin = std::min(w.sweep0, w.prbs0), t_end = std::max(w.sweep1, w.prbs1);
  // The grid: the stick's own rate, from its first message in the span.
  const auto& ct = d.control.t;
  auto first = std::lower_bound(ct.begin(), ct.end(), t_begin);
  std::vector<double> dt;
  for (auto it = first; it + 1 != ct.end() && *(it + 1) <= t_end; ++it) dt.push_back(*(it + 1) - *it);
  if (dt.size() < 10) throw Failure{ch + ": /control/input has " + std::to_string(dt.size()) + " messages in the channel's windows"};
  ident::ChannelRecord rec;
  rec.channel = c;
  rec.sample_rate_hz = 1.0 / median(dt);
  const double fs = rec.sample_rate_hz, t0 = *first;
  rec.t0_s = t0;
  const size_t n = static_cast<size_t>(std::floor((t_end - t0) * fs + 1e-6));
  // Stick and excitation are held commands: the latest message at or before each grid time.
  auto held = [&](const Series& s, const char* name) {
    std::vector<double> out(n);
    size_t j = 0;
    for (size_t k = 0; k < n; ++k) {
      const double t = t0 + k / fs;
      while (j + 1 < s.t.size() && s.t[j + 1] <= t + 0.25 / fs) ++j;
      if (s.t[j] > t + 0.25 / fs || t - s.t[j] > 0.25)
        throw Failure{ch + ": " + name + " has no message within 0.25 s before t = " + fmt("%.2f", t) + " s"};
      out[k] = s.v[idx][j];
    }
    return out;
  };
  rec.stick = held(d.control, "/control/input");
  rec.excitation = held(d.excitation, "/ident/excitation");
  auto linear = [&](const Series& s, int which, const std::string& name) {
    const ident::UniformSeries u = ident::resampleUniform(s.t, s.v[which], t0, t0 + (n - 1) / fs, fs, 0.25);
    if (!u.ok()) throw Failure{ch + ": " + name + ": " + u.error};
    return u.values;
  };
  switch (c) {
    case StickChannel::kLat:
      rec.output = linear(d.imu, 0, "/imu/data");
      rec.velocity = linear(d.odom, 0, velocity_topic);
      break;
    case StickChannel::kLon:
      rec.output = linear(d.imu, 1, "/imu/data");
      rec.velocity = linear(d.odom, 1, velocity_topic);
      break;
    case StickChannel::kCol:
      rec.output = linear(d.odom, 2, velocity_topic);
      break;
    case StickChannel::kPed:
      rec.output = linear(d.imu, 2, "/imu/data");
      break;
  }
  auto index = [&](double t) { return static_cast<size_t>(std::max(0.0, std::ceil((t - t0) * fs - 1e-6))); };
  rec.sweep = {index(w.sweep0), std::min(n, index(w.sweep1))};
  rec.prbs = {index(w.prbs0), std::min(n, index(w.prbs1))};
  return rec;
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  if (!(f << text)) throw Failure{"cannot write " + path};
}

std::string plotScript() {
  if (const char* e = std::getenv("UAV_PLOT_BODE")) return e;
  return UAV_PLOT_BODE_SCRIPT;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  std::string bag, out, name = "identified";
  bool truth = false, design = false, plots = true;
  std::vector<StickChannel> channels{StickChannel::kLat, StickChannel::kLon, StickChannel::kCol, StickChannel::kPed};
  ident::DesignOptions dopt;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= argc) throw Failure{a + " needs a value"};
        return argv[++i];
      };
      if (a == "--out") {
        out = next();
      } else if (a == "--vehicle-ground-truth") {
        truth = true;
      } else if (a == "--channels") {
        channels.clear();
        std::stringstream ss(next());
        std::string item;
        while (std::getline(ss, item, ',')) {
          StickChannel c;
          if (!ident::parseStickChannel(item, &c)) throw Failure{"--channels: '" + item + "' is not lat, lon, col or ped"};
          channels.push_back(c);
        }
        if (channels.empty()) throw Failure{"--channels: none given"};
      } else if (a == "--design") {
        design = true;
        if (i + 1 < argc && argv[i + 1][0] != '-') dopt.targets_yaml = argv[++i];
      } else if (a == "--delay-s") {
        try {
          dopt.delay_s = std::stod(next());
        } catch (const std::invalid_argument&) {
          throw Failure{"--delay-s needs a number [s]"};
        }
      } else if (a == "--bandwidth" || a == "--damping") {
        const std::string e =
            ident::parsePerChannel(next(), a.c_str() + 2, a == "--bandwidth" ? dopt.bandwidth : dopt.damping);
        if (!e.empty()) throw Failure{e};
      } else if (a == "--design-model") {
        const std::string m = next();
        if (m != "full" && m != "paper") throw Failure{"--design-model must be full or paper, not '" + m + "'"};
        dopt.on = m == "paper" ? ident::DesignModel::kPaper : ident::DesignModel::kFull;
      } else if (a == "--name") {
        name = next();
      } else if (a == "--no-plots") {
        plots = false;
      } else if (a == "-h" || a == "--help") {
        return usage();
      } else if (!a.empty() && a[0] != '-' && bag.empty()) {
        bag = a;
      } else {
        throw Failure{"unknown argument '" + a + "'"};
      }
    }
    if (bag.empty()) return usage();
    if (out.empty()) out = (bag.size() > 4 && bag.substr(bag.size() - 4) == ".bag" ? bag.substr(0, bag.size() - 4) : bag) + "_ident";
    if ((!std::isnan(dopt.delay_s) || !std::isnan(dopt.bandwidth[0]) || !std::isnan(dopt.bandwidth[1]) ||
         !std::isnan(dopt.bandwidth[2])) && !design)
      throw Failure{"--delay-s and --bandwidth apply to --design"};

    const std::string velocity_topic = truth ? "/ground_truth/odom" : "/odom";
    const BagData data = readBag(bag, velocity_topic);
    std::vector<ident::ChannelResult> results;
    for (StickChannel c : channels) {
      const ident::ChannelRecord rec = recordOf(data, c, velocity_topic);
      results.push_back(ident::identifyChannel(rec));
      if (!results.back().ok()) throw Failure{results.back().error};
    }
    const ident::IdentifiedVehicle v = ident::combineChannels(results, name);
    const std::string source = "from " + bag + ", velocities from " + velocity_topic;
    std::printf("%s", ident::summaryTable(results).c_str());

    // The design, before anything is written (a refusal writes nothing).
    ident::DesignOutcome d;
    if (design) {
      std::vector<std::string> ids;
      for (StickChannel c : v.channels) ids.push_back(ident::toString(c));
      d = ident::designOnVehicle(v.vehicle, dopt, ids);
      std::printf("%s", d.report.c_str());
      if (!d.ok) throw Failure{d.error + "; no model or gains written"};
    }

    if (mkdir(out.c_str(), 0755) != 0 && errno != EEXIST) throw Failure{"cannot create " + out};
    for (const ident::ChannelResult& r : results)
      for (const ident::Identified* id : {&r.primary, &r.velocity}) {
        if (id->name.empty()) continue;
        const std::string stem = out + "/" + ident::toString(r.channel) + "_" + id->name;
        writeFile(stem + "_response.csv", ident::responseCsv(*id));
        writeFile(stem + "_prbs.csv", ident::prbsCsv(*id));
      }
    writeFile(out + "/fit_report.yaml", ident::fitReportYaml(v, results, source));
    const std::string model_path = out + "/model.yaml", gains_path = out + "/gains.yaml";
    auto remove_outputs = [&] {
      std::remove(model_path.c_str());
      std::remove(gains_path.c_str());
    };
    writeFile(model_path, ident::vehicleYaml(v, results, source));
    try {
      model::readVehicle(model_path);  // what a flight or design_gains will read
    } catch (const std::exception& e) {
      remove_outputs();
      throw Failure{std::string("the identified model is not a valid vehicle file: ") + e.what()};
    }
    if (design) writeFile(gains_path, d.yaml);
    if (plots) {
      const std::string cmd = "/usr/bin/python3 '" + plotScript() + "' '" + out + "'";
      if (std::system(cmd.c_str()) != 0) {
        remove_outputs();
        throw Failure{"Bode plots failed (" + cmd + "); no model or gains written (--no-plots skips them)"};
      }
    }
    std::printf("wrote %s/model.yaml, fit_report.yaml%s, CSVs%s\n", out.c_str(), design ? ", gains.yaml" : "",
                plots ? " and Bode plots" : "");
  } catch (const Failure& f) {
    std::fprintf(stderr, "identify: %s\n", f.line.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "identify: %s\n", e.what());
    return 1;
  }
  return 0;
}
