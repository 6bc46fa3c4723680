#include "uav_indoor_nav/ident/excitation.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace uav_indoor_nav {
namespace ident {

const char* toString(Channel c) {
  switch (c) {
    case Channel::kLat: return "lat";
    case Channel::kLon: return "lon";
    case Channel::kCol: return "col";
    case Channel::kPed: return "ped";
  }
  return "?";
}

bool parseChannel(const std::string& name, Channel& out) {
  for (Channel c : {Channel::kLat, Channel::kLon, Channel::kCol, Channel::kPed})
    if (name == toString(c)) {
      out = c;
      return true;
    }
  return false;
}

const char* toString(Phase p) {
  switch (p) {
    case Phase::kWaiting: return "waiting";
    case Phase::kFit: return "fit";
    case Phase::kValidation: return "validation";
    case Phase::kDone: return "done";
    case Phase::kStopped: return "stopped";
  }
  return "?";
}

std::string ExcitationConfig::validate() const {
  std::ostringstream e;
  auto bad = [&](const char* name, double v, const char* range) {
    e << "identify: parameter " << name << " = " << v << " is out of range " << range;
  };
  if (kind != "sweep" && kind != "prbs") e << "identify: parameter kind = '" << kind << "' must be sweep or prbs";
  else if (!(f_max_hz > 0.0 && f_max_hz <= 20.0)) bad("f_max_hz", f_max_hz, "(0, 20]");
  else if (!(f_min_hz > 0.0 && f_min_hz < f_max_hz)) bad("f_min_hz", f_min_hz, "(0, f_max_hz)");
  else if (!(max_amplitude > 0.0 && max_amplitude <= 1.0)) bad("max_amplitude", max_amplitude, "(0, 1]");
  else if (!(amplitude > 0.0 && amplitude <= max_amplitude)) bad("amplitude", amplitude, "(0, max_amplitude]");
  else if (!(fit_duration_s >= 5.0 && fit_duration_s <= 3600.0)) bad("fit_duration_s", fit_duration_s, "[5, 3600]");
  else if (!(validation_s >= 0.0 && validation_s <= 3600.0)) bad("validation_s", validation_s, "[0, 3600]");
  else if (!(prbs_bit_s > 0.0 && prbs_bit_s <= 2.0)) bad("prbs_bit_s", prbs_bit_s, "(0, 2]");
  else if (!(fade_s >= 0.0 && 2.0 * fade_s < fit_duration_s)) bad("fade_s", fade_s, "[0, fit_duration_s / 2)");
  else if (!(settle_s >= 0.0 && settle_s <= 600.0)) bad("settle_s", settle_s, "[0, 600]");
  else if (!(box_half_m > 0.0 && box_half_m <= 100.0)) bad("box_half_m", box_half_m, "(0, 100]");
  else if (!(box_half_height_m > 0.0 && box_half_height_m <= 10.0)) bad("box_half_height_m", box_half_height_m, "(0, 10]");
  else if (!(max_yaw_excursion_rad > 0.0 && max_yaw_excursion_rad <= 3.2))
    bad("max_yaw_excursion_rad", max_yaw_excursion_rad, "(0, 3.2]");
  return e.str();
}

namespace {
constexpr double kC1 = 4.0;  // CIFER's sweep constants
const double kC2 = 1.0 / (std::exp(kC1) - 1.0);
}  // namespace

// Two periods at f_min first (the lowest frequencies need whole cycles), then the schedule.
double lowHold(const ExcitationConfig& c) { return std::min(2.0 / c.f_min_hz, 0.3 * c.fit_duration_s); }

double sweepFrequencyHz(const ExcitationConfig& c, double t) {
  const double h = lowHold(c);
  if (t <= h) return c.f_min_hz;
  const double K = kC2 * (std::exp(kC1 * (t - h) / (c.fit_duration_s - h)) - 1.0);
  return c.f_min_hz + K * (c.f_max_hz - c.f_min_hz);
}

double sweepSignal(const ExcitationConfig& c, double t) {
  if (t < 0.0 || t > c.fit_duration_s) return 0.0;
  // Phase = 2 pi * integral of f: f_min t + (f_max - f_min) C2 (T'/C1 (e^{C1 t'/T'} - 1) - t'),
  // t' = t - hold, T' = T - hold.
  const double T = c.fit_duration_s, h = lowHold(c), Tp = T - h, tp = std::max(0.0, t - h);
  const double phase = 2.0 * M_PI * (c.f_min_hz * t + (c.f_max_hz - c.f_min_hz) * kC2 *
                                                          (Tp / kC1 * (std::exp(kC1 * tp / Tp) - 1.0) - tp));
  double a = c.amplitude;
  if (c.fade_s > 0.0) a *= std::min(1.0, std::min(t, T - t) / c.fade_s);
  return a * std::sin(phase);
}

Excitation::Excitation(const ExcitationConfig& config) : c_(config), rng_(config.seed) {
  const std::string err = c_.validate();
  if (!err.empty()) throw std::invalid_argument(err);
}

void Excitation::start(double t, const Eigen::Vector3d& position, double yaw) {
  started_ = true;
  t0_ = t;
  p0_ = position;
  yaw0_ = yaw;
  phase_ = Phase::kWaiting;
  stop_reason_.clear();
  rng_.seed(c_.seed);
  bit_index_ = -1;
}

double Excitation::prbs(double t_local, double bit_s) {
  // A random +-1 bit every bit_s (seeded), in order of time.
  const long k = static_cast<long>(std::floor(t_local / bit_s));
  while (bit_index_ < k) {
    bit_value_ = (rng_() & 1u) ? 1.0 : -1.0;
    ++bit_index_;
  }
  return bit_value_;
}

double Excitation::update(double t, const Eigen::Vector3d& position, double yaw) {
  if (!started_ || phase_ == Phase::kStopped || phase_ == Phase::kDone) return 0.0;
  if (t < last_t_) return last_value_;
  last_t_ = t;
  // The box around the start: leaving it stops the excitation for good.
  const Eigen::Vector3d d = position - p0_;
  double dyaw = std::remainder(yaw - yaw0_, 2.0 * M_PI);
  std::ostringstream why;
  if (!position.allFinite() || !std::isfinite(yaw)) why << "non-finite state";
  else if (d.head<2>().norm() > c_.box_half_m)
    why << "left the box: " << d.head<2>().norm() << " m horizontally from the start (limit " << c_.box_half_m << " m)";
  else if (std::abs(d.z()) > c_.box_half_height_m)
    why << "left the box: " << d.z() << " m vertically from the start (limit " << c_.box_half_height_m << " m)";
  else if (std::abs(dyaw) > c_.max_yaw_excursion_rad)
    why << "left the box: yaw " << dyaw << " rad from the start (limit " << c_.max_yaw_excursion_rad << " rad)";
  if (!why.str().empty()) {
    phase_ = Phase::kStopped;
    stop_reason_ = why.str();
    last_value_ = 0.0;
    return 0.0;
  }
  const double tl = t - t0_ - c_.settle_s;
  double v = 0.0;
  if (tl < 0.0) {
    phase_ = Phase::kWaiting;
  } else if (tl < c_.fit_duration_s) {
    phase_ = Phase::kFit;
    if (c_.kind == "sweep") {
      v = sweepSignal(c_, tl);
    } else {
      double a = c_.amplitude;
      if (c_.fade_s > 0.0) a *= std::min(1.0, std::min(tl, c_.fit_duration_s - tl) / c_.fade_s);
      v = a * prbs(tl, c_.prbs_bit_s);
    }
  } else if (tl < c_.fit_duration_s + c_.validation_s) {
    phase_ = Phase::kValidation;
    v = c_.amplitude * prbs(tl, c_.prbs_bit_s);
  } else {
    phase_ = Phase::kDone;
  }
  // The enforced limit, whatever the signal.
  v = std::max(-c_.max_amplitude, std::min(c_.max_amplitude, v));
  last_value_ = v;
  return v;
}

}  // namespace ident
}  // namespace uav_indoor_nav
