// identify: the vehicle's transfer functions from identification flights (docs/identification.md).
//   rosrun uav_indoor_nav identify --bag lat.bag [--bag col.bag ...] --out DIR
//          [--velocity_topic /odom] [--f_min_hz F] [--f_max_hz F] [--no_plots]
// Per bag (one channel each, flown with mode:=identify): frequency responses with coherence,
// coherence-weighted Ceres fits of the paper's structures, refined in the time domain, the VAF on
// the held-out part; writes DIR/identified.yaml (a vehicle file with the intervals as comments),
// DIR/frf_<channel>_<pair>.csv and, through bode_plot.py, DIR/bode_<channel>_<pair>.png.
// A bag without the topics, or a sweep too short or too small for coherence: one line, exit 2,
// nothing written.
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/String.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "uav_indoor_nav/ControlInput.h"
#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/ident/identification.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::ident;

namespace {

struct Failure {
  std::string what;
};

struct Stamped {
  double t;
  Eigen::Vector3d v;  // imu: (roll, pitch, yaw) FRD/NED; odom: NED velocity
};

// Linear interpolation of a stamped series at t (clamped at the ends).
Eigen::Vector3d at(const std::vector<Stamped>& s, double t, std::size_t& hint) {
  while (hint + 1 < s.size() && s[hint + 1].t <= t) ++hint;
  if (hint + 1 >= s.size() || t <= s[hint].t) return s[hint].v;
  const double f = (t - s[hint].t) / (s[hint + 1].t - s[hint].t);
  Eigen::Vector3d a = s[hint].v, b = s[hint + 1].v;
  b.z() = a.z() + std::remainder(b.z() - a.z(), 2.0 * M_PI);  // yaw / third value: no jump across the wrap
  return a + f * (b - a);
}

ChannelData readBag(const std::string& path, const std::string& velocity_topic, std::string& sweep_line) {
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw Failure{"cannot open the bag " + path + " (" + e.what() + ")"};
  }
  std::map<std::string, int> count;
  std::vector<std::pair<double, uav_indoor_nav::ControlInput>> sticks;
  std::vector<std::pair<double, std::string>> phases;  // excitation stamps and "<channel>/<phase>"
  std::vector<Stamped> imu, odom;
  rosbag::View view(bag, rosbag::TopicQuery({"/control/input", "/identify/excitation", "/identify/status", "/imu/data", velocity_topic}));
  for (const rosbag::MessageInstance& mi : view) {
    const std::string& topic = mi.getTopic();
    ++count[topic];
    if (topic == "/control/input") {
      if (auto m = mi.instantiate<uav_indoor_nav::ControlInput>()) sticks.push_back({m->header.stamp.toSec(), *m});
    } else if (topic == "/identify/excitation") {
      if (auto m = mi.instantiate<uav_indoor_nav::ControlInput>()) phases.push_back({m->header.stamp.toSec(), m->header.frame_id});
    } else if (topic == "/identify/status") {
      if (auto m = mi.instantiate<std_msgs::String>())
        if (sweep_line.empty() && m->data.find(" Hz, amplitude") != std::string::npos) sweep_line = m->data;
    } else if (topic == "/imu/data") {
      if (auto m = mi.instantiate<sensor_msgs::Imu>()) {
        const auto& q = m->orientation;
        const Eigen::Quaterniond qn = frames::enuFluToNedFrd(Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized());
        const frames::Euler e = frames::matrixToEuler(qn.toRotationMatrix());
        imu.push_back({m->header.stamp.toSec(), {e.roll, e.pitch, e.yaw}});
      }
    } else if (topic == velocity_topic) {
      if (auto m = mi.instantiate<nav_msgs::Odometry>()) {
        const auto& o = m->pose.pose.orientation;
        const auto& v = m->twist.twist.linear;
        const Eigen::Vector3d v_enu = Eigen::Quaterniond(o.w, o.x, o.y, o.z).normalized() * Eigen::Vector3d(v.x, v.y, v.z);
        odom.push_back({m->header.stamp.toSec(), frames::enuToNed(v_enu)});
      }
    }
  }
  std::vector<std::string> missing;
  for (const std::string& t : {std::string("/control/input"), std::string("/identify/excitation"), std::string("/imu/data"), velocity_topic})
    if (count[t] == 0) missing.push_back(t);
  if (!missing.empty()) {
    std::string l;
    for (const auto& m : missing) l += (l.empty() ? "" : ", ") + m;
    throw Failure{"the bag " + path + " has no " + l + " (record an identification flight: sim.launch mode:=identify)"};
  }
  auto byTime = [](const auto& a, const auto& b) { return a.t < b.t; };
  std::sort(imu.begin(), imu.end(), byTime);
  std::sort(odom.begin(), odom.end(), byTime);
  std::sort(sticks.begin(), sticks.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::sort(phases.begin(), phases.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  // The channel: from the excitation's frame_id "<channel>/<phase>".
  ChannelData d;
  const std::string first = phases.front().second;
  if (!parseChannel(first.substr(0, first.find('/')), d.channel))
    throw Failure{"the bag " + path + ": /identify/excitation names no channel ('" + first + "')"};
  // One sample per stick message on the control grid, the measurements interpolated to its stamp.
  std::size_t hi = 0, ho = 0, hp = 0;
  std::string last_phase = "waiting";
  double yaw_unwrapped = 0.0, last_yaw = 0.0;
  bool first_sample = true;
  double prev_t = -1e300, dt_sum = 0.0;
  int dt_n = 0;
  for (const auto& s : sticks) {
    const double t = s.first;
    if (t <= prev_t) continue;  // duplicates or out-of-order stamps
    if (t < imu.front().t || t < odom.front().t) continue;
    while (hp + 1 < phases.size() && phases[hp + 1].first <= t) ++hp;
    const std::string ph = phases[hp].first <= t ? phases[hp].second.substr(phases[hp].second.find('/') + 1) : "waiting";
    const Eigen::Vector3d att = at(imu, t, hi), vel = at(odom, t, ho);
    const double psi = att.z();
    if (first_sample) last_yaw = psi;
    yaw_unwrapped += std::remainder(psi - last_yaw, 2.0 * M_PI);
    last_yaw = psi;
    const std::size_t i = d.stick.size();
    if (ph == "fit" && last_phase != "fit") d.fit_begin = i;
    if (ph != "fit" && last_phase == "fit") d.fit_end = i;
    if (ph == "validation" && last_phase != "validation") d.val_begin = i;
    if (ph != "validation" && last_phase == "validation") d.val_end = i;
    last_phase = ph;
    const auto& u = s.second;
    switch (d.channel) {
      case Channel::kLat:
        d.stick.push_back(u.lat);
        d.angle.push_back(att.x());
        d.response.push_back(-std::sin(psi) * vel.x() + std::cos(psi) * vel.y());
        break;
      case Channel::kLon:
        d.stick.push_back(u.lon);
        d.angle.push_back(-att.y());
        d.response.push_back(std::cos(psi) * vel.x() + std::sin(psi) * vel.y());
        break;
      case Channel::kCol:
        d.stick.push_back(u.col);
        d.response.push_back(vel.z());
        break;
      case Channel::kPed:
        d.stick.push_back(u.ped);
        d.response.push_back(yaw_unwrapped);
        break;
    }
    if (!first_sample) {
      dt_sum += t - prev_t;
      ++dt_n;
    }
    first_sample = false;
    prev_t = t;
  }
  if (last_phase == "fit") d.fit_end = d.stick.size();
  if (last_phase == "validation") d.val_end = d.stick.size();
  if (dt_n < 10) throw Failure{"the bag " + path + " has too few control samples"};
  d.dt = dt_sum / dt_n;
  if (d.fit_end <= d.fit_begin)
    throw Failure{"the bag " + path + ": the excitation never reached its fit part (" + last_phase +
                  "): the flight was too short or the excitation stopped (see /identify/status)"};
  return d;
}

void writeCsv(const std::string& path, const PairResult& p) {
  std::ofstream f(path);
  f << "# w_rad_s,mag,phase_deg,coherence,fit_mag,fit_phase_deg\n" << std::setprecision(8);
  double prev = 0.0, prevf = 0.0;
  for (std::size_t i = 0; i < p.frf.size(); ++i) {
    const std::complex<double> h = p.frf.H[i], g = evaluateWithDelay(p.fit.tf, p.fit.delay_s, p.frf.w[i]);
    double ph = std::arg(h) * 180.0 / M_PI, pf = std::arg(g) * 180.0 / M_PI;
    if (i > 0) {
      ph += 360.0 * std::round((prev - ph) / 360.0);
      pf += 360.0 * std::round((prevf - pf) / 360.0);
    }
    prev = ph;
    prevf = pf;
    f << p.frf.w[i] << "," << std::abs(h) << "," << ph << "," << p.frf.coherence[i] << "," << std::abs(g) << "," << pf << "\n";
  }
}

std::string describePair(Channel ch, const PairResult& p) {
  std::ostringstream o;
  o << std::setprecision(4);
  o << toString(ch) << " " << p.name << " (" << toString(p.fit.structure) << ", " << p.fit.points_used << " of "
    << p.frf.size() << " frequencies, mean coherence^2 " << p.fit.mean_coherence << "):";
  for (std::size_t i = 0; i < p.fit.names.size(); ++i)
    o << " " << p.fit.names[i] << " = " << p.fit.values[i] << " +- " << p.fit.ci95[i];
  o << "; DC gain " << p.fit.dc_gain << " +- " << p.fit.dc_gain_ci95 << "; held-out VAF ";
  if (std::isfinite(p.vaf_percent)) o << std::setprecision(3) << p.vaf_percent << " %";
  else o << "none";
  if (!p.note.empty()) o << "; " << p.note;
  if (p.fit.time_domain) {
    o << std::setprecision(4) << "; frequency-domain fit before the time-domain refinement:";
    for (std::size_t i = 0; i < p.fit_frequency_domain.names.size(); ++i)
      o << " " << p.fit_frequency_domain.names[i] << " = " << p.fit_frequency_domain.values[i] << " +- "
        << p.fit_frequency_domain.ci95[i];
  }
  if (p.fit.structure == Structure::kFourthOrder) {
    const H1Figures f = h1Figures(p.fit.tf);
    o << std::setprecision(4) << "; poles -" << f.zeta * f.wn << " +- " << f.wn * std::sqrt(std::max(0.0, 1 - f.zeta * f.zeta))
      << "i (wn " << f.wn << ", zeta " << f.zeta << "), -" << f.a << ", -" << f.b;
  }
  return o.str();
}

int usage() {
  std::cerr << "usage: identify --bag FLIGHT.bag [--bag ...] --out DIR [--velocity_topic /odom] [--f_min_hz F] "
               "[--f_max_hz F] [--no_plots]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> bags;
  std::string out, velocity_topic = "/odom";
  double f_min = 0.0, f_max = 0.0;
  bool plots = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw Failure{a + " needs a value"};
      return argv[++i];
    };
    try {
      if (a == "--bag") bags.push_back(next());
      else if (a == "--out") out = next();
      else if (a == "--velocity_topic") velocity_topic = next();
      else if (a == "--f_min_hz") f_min = std::stod(next());
      else if (a == "--f_max_hz") f_max = std::stod(next());
      else if (a == "--no_plots") plots = false;
      else return usage();
    } catch (const std::exception&) {
      return usage();
    } catch (const Failure& f) {
      std::cerr << "identify: " << f.what << "\n";
      return 2;
    }
  }
  if (bags.empty() || out.empty()) return usage();
  std::vector<ChannelResult> results;
  std::vector<std::string> report;
  try {
    for (const std::string& b : bags) {
      std::string sweep_line;
      const ChannelData d = readBag(b, velocity_topic, sweep_line);
      IdentifyConfig c;
      // The band: the sweep's own (from /identify/status), unless given.
      double smin = 0.1, smax = 5.0;
      const auto hz = sweep_line.find(" Hz, amplitude");
      if (hz != std::string::npos) {
        const auto sp = sweep_line.rfind(' ', hz - 1);
        std::sscanf(sweep_line.c_str() + sp + 1, "%lf-%lf", &smin, &smax);
      }
      c.frf.f_min_hz = f_min > 0.0 ? f_min : smin;
      c.frf.f_max_hz = f_max > 0.0 ? f_max : smax;
      const ChannelResult r = identifyChannel(d, c);
      if (!r.ok()) throw Failure{r.error};
      for (const auto& p : r.pairs) report.push_back(describePair(r.channel, p));
      if (!r.held_out_note.empty()) report.push_back(std::string(toString(r.channel)) + ": " + r.held_out_note);
      results.push_back(r);
    }
  } catch (const Failure& f) {
    std::cerr << "identify: " << f.what << "; nothing written\n";
    return 2;
  }
  std::vector<std::string> missing;
  double delay = 0.0;
  const model::VehicleParams v = toVehicle(results, missing, delay);
  if (access(out.c_str(), F_OK) != 0 && std::system(("mkdir -p '" + out + "'").c_str()) != 0) {
    std::cerr << "identify: cannot create " << out << "\n";
    return 2;
  }
  for (const std::string& l : report) std::cout << l << "\n";
  for (const ChannelResult& r : results)
    for (const PairResult& p : r.pairs) {
      std::string n = p.name;
      std::replace(n.begin(), n.end(), '>', '_');
      n.erase(std::remove(n.begin(), n.end(), '-'), n.end());
      writeCsv(out + "/frf_" + toString(r.channel) + "_" + n + ".csv", p);
    }
  const std::string yaml = out + "/identified.yaml";
  std::ofstream f(yaml);
  f << std::setprecision(8);
  f << "# Identified by `identify` from:";
  for (const auto& b : bags) f << " " << b;
  f << "\n";
  for (const std::string& l : report) f << "# " << l << "\n";
  if (!missing.empty()) {
    f << "# Not identified (the paper's values kept):";
    for (const auto& m : missing) f << " " << m;
    f << "\n";
  }
  f << "name: identified\n";
  f << "h1_num: [" << v.model.h1.num[0] << "]\nh1_den: [";
  for (std::size_t i = 0; i < v.model.h1.den.size(); ++i) f << (i ? ", " : "") << v.model.h1.den[i];
  f << "]\nh2_gain: " << v.model.h2_gain << "\nh2_pole_per_s: " << v.model.h2_pole << "\nh4_gain: " << v.model.h4_gain
    << "\nh5_gain: " << v.model.h5_gain << "\nh5_pole_per_s: " << v.model.h5_pole << "\n";
  f << "# The stick-to-response delay found (the zero-order hold's half sample included): design_gains\n"
       "# checks the margins with it. actuator_delay_s: the same without the half sample.\n";
  f << "identified_delay_s: " << delay << "\nactuator_delay_s: " << std::max(0.0, std::min(0.2, delay - 0.01)) << "\n";
  f.close();
  std::cout << "identify: wrote " << yaml;
  if (!missing.empty()) {
    std::cout << " (not identified, the paper's values kept:";
    for (const auto& m : missing) std::cout << " " << m;
    std::cout << ")";
  }
  std::cout << "\n";
  if (plots) {
    char self[4096] = {0};
    const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
    std::string dir = n > 0 ? std::string(self, n) : std::string();
    dir = dir.substr(0, dir.rfind('/'));
    const std::string cmd = "'" + dir + "/bode_plot.py' '" + out + "'";
    if (std::system(cmd.c_str()) != 0) std::cerr << "identify: the Bode plots failed (" << cmd << ")\n";
  }
  return 0;
}
