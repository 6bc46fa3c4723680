#include "uav_indoor_nav/ident/identify_session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace uav_indoor_nav {
namespace ident {

namespace {

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// "" when lo < v <= hi (lo <= v <= hi with closed_lo), else "<name> = v outside (lo, hi]".
std::string inRange(const std::string& name, double v, double lo, double hi, bool closed_lo = false) {
  if (std::isfinite(v) && (closed_lo ? v >= lo : v > lo) && v <= hi) return "";
  return name + " = " + num(v) + " outside " + (closed_lo ? "[" : "(") + num(lo) + ", " + num(hi) + "]";
}

}  // namespace

ChannelPlan defaultPlan(StickChannel c) {
  ChannelPlan p;
  p.sweep.duration_s = 80.0;
  p.sweep.fade_s = 2.0;
  p.prbs.duration_s = 25.0;
  p.prbs.bit_period_s = 0.05;
  switch (c) {
    case StickChannel::kLat:
    case StickChannel::kLon:
      p.sweep.f0_hz = 0.1;
      p.sweep.f1_hz = 5.0;
      p.sweep.amplitude = 0.1;
      p.prbs.amplitude = 0.1;
      break;
    case StickChannel::kCol:  // as config/identify.yaml (0.08 from 0.2 Hz left the 0.5 m box)
      p.sweep.f0_hz = 0.25;
      p.sweep.f1_hz = 3.0;
      p.sweep.amplitude = 0.04;
      p.prbs.amplitude = 0.04;
      p.prbs.bit_period_s = 0.1;
      break;
    case StickChannel::kPed:
      p.sweep.f0_hz = 0.1;
      p.sweep.f1_hz = 5.0;
      p.sweep.amplitude = 0.12;
      p.prbs.amplitude = 0.12;
      break;
  }
  p.prbs.seed = static_cast<unsigned>(c) + 1u;
  return p;
}

std::string SessionConfig::check() const {
  if (channels.empty() || channels.size() > 8)
    return "channels: " + std::to_string(channels.size()) + " entries, need 1..8";
  for (const std::string& e :
       {inRange("start_settle_s", start_settle_s, 0.0, 600.0, true), inRange("settle_s", settle_s, 0.0, 60.0, true),
        inRange("max_hover_speed_mps", max_hover_speed_mps, 0.0, 2.0),
        inRange("max_amplitude", max_amplitude, 0.0, 1.0), inRange("box_horizontal_m", box_horizontal_m, 0.0, 50.0),
        inRange("box_vertical_m", box_vertical_m, 0.0, 10.0), inRange("max_tilt_deg", max_tilt_deg, 0.0, 80.0),
        inRange("max_channel_s", max_channel_s, 0.0, 3600.0), inRange("soft_tilt_fraction", soft_tilt_fraction, 0.0, 1.0),
        inRange("min_excitation_gain", min_excitation_gain, 0.0, 1.0, true),
        inRange("excitation_recover_s", excitation_recover_s, 0.0, 600.0)})
    if (!e.empty()) return e;
  if (!(std::isfinite(settle_timeout_s) && settle_timeout_s >= settle_s && settle_timeout_s <= 600.0))
    return "settle_timeout_s = " + num(settle_timeout_s) + " outside [settle_s = " + num(settle_s) + ", 600]";
  for (StickChannel c : channels) {
    const int i = static_cast<int>(c);
    if (i < 0 || i >= kStickChannels) return "channels: unknown channel " + std::to_string(i);
    const std::string n = toString(c);
    const ChannelPlan& p = plan[i];
    std::string e = p.sweep.check();
    if (!e.empty()) return n + ".sweep." + e;
    e = p.prbs.check();
    if (!e.empty()) return n + ".prbs." + e;
    if (p.sweep.amplitude > max_amplitude)
      return n + ".sweep.amplitude = " + num(p.sweep.amplitude) + " above max_amplitude = " + num(max_amplitude);
    if (p.prbs.amplitude > max_amplitude)
      return n + ".prbs.amplitude = " + num(p.prbs.amplitude) + " above max_amplitude = " + num(max_amplitude);
    const double total = 2.0 * settle_s + p.sweep.duration_s + p.prbs.duration_s;
    if (total > max_channel_s)
      return n + ": 2 settle_s + sweep.duration_s + prbs.duration_s = " + num(total) + " s above max_channel_s = " +
             num(max_channel_s) + " s";
  }
  return "";
}

double SessionConfig::plannedDuration() const {
  double t = start_settle_s;
  for (StickChannel c : channels) {
    const ChannelPlan& p = plan[static_cast<int>(c)];
    t += 2.0 * settle_s + p.sweep.duration_s + p.prbs.duration_s;
  }
  return t;
}

IdentifySession::IdentifySession(const SessionConfig& config) : c_(config) {
  const std::string e = c_.check();
  if (!e.empty()) throw std::invalid_argument("IdentifySession: " + e);
}

StickChannel IdentifySession::channel() const { return c_.channels[std::min(index_, c_.channels.size() - 1)]; }

std::string IdentifySession::status() const {
  const std::string ch = toString(channel());
  switch (phase_) {
    case Phase::kHold: return "hold";
    case Phase::kSettleBefore:
    case Phase::kSettleAfter: return "settle " + ch;
    case Phase::kSweep: return "sweep " + ch;
    case Phase::kPrbs: return "prbs " + ch;
    case Phase::kDone: return "done";
    case Phase::kAborted: return "aborted: " + reason_;
  }
  return "?";
}

bool IdentifySession::abort(const std::string& reason) {
  if (finished()) return false;
  reason_ = reason.empty() ? "aborted" : reason;
  phase_ = Phase::kAborted;
  sweep_.reset();
  prbs_.reset();
  return true;
}

void IdentifySession::enter(Phase p, double t0) {
  phase_ = p;
  phase_t0_ = t0;
  const ChannelPlan& plan = c_.plan[static_cast<int>(channel())];
  if (p == Phase::kSweep) {
    sweep_.reset(new FrequencySweep(plan.sweep));
    gain_ = min_gain_ = 1.0;  // each channel starts at the planned amplitude
  }
  if (p == Phase::kPrbs) prbs_.reset(new Prbs(plan.prbs));
}

void IdentifySession::nextChannelOrDone(double t0) {
  if (index_ + 1 < c_.channels.size()) {
    ++index_;
    enter(Phase::kSettleBefore, t0);
  } else {
    enter(Phase::kDone, t0);
  }
}

bool IdentifySession::checkLimits(const SessionSample& s) {
  if (!(s.position.allFinite() && s.velocity.allFinite() && std::isfinite(s.tilt_rad))) {
    abort("state not finite");
    return false;
  }
  if (!s.ready) {
    abort("not ready");
    return false;
  }
  if (box_->outside(s.position)) {
    const Eigen::Vector3d d = s.position - start_;
    const Eigen::Vector3d half(c_.box_horizontal_m, c_.box_horizontal_m, c_.box_vertical_m);
    int axis = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(d[i]) - half[i] > std::abs(d[axis]) - half[axis]) axis = i;
    char b[160];
    std::snprintf(b, sizeof b, "box (%c %+.2f m from the start, limit %.2f m)", "xyz"[axis], d[axis], half[axis]);
    abort(b);
    return false;
  }
  const double max_tilt = c_.max_tilt_deg * M_PI / 180.0;
  if (s.tilt_rad > max_tilt) {
    char b[120];
    std::snprintf(b, sizeof b, "tilt (%.1f deg, limit %.1f deg)", s.tilt_rad * 180.0 / M_PI, c_.max_tilt_deg);
    abort(b);
    return false;
  }
  return true;
}

SessionStep IdentifySession::step(const SessionSample& s, const Sticks& stick) {
  SessionStep out;
  out.sticks = stick;
  const std::string before = status();
  const double t = s.t;
  const bool active = !finished() && phase_ != Phase::kHold;
  const double dt = have_t_ && std::isfinite(t) && t > last_t_ ? t - last_t_ : 0.0;

  if (!std::isfinite(t) || (have_t_ && t < last_t_)) {
    if (active) abort(std::isfinite(t) ? "time went back" : "time not finite");
  } else {
    have_t_ = true;
    last_t_ = t;
    const double speed = s.velocity.norm();  // NaN when not finite: never steady
    if (phase_ == Phase::kHold) {
      const bool usable = s.ready && s.position.allFinite() && s.velocity.allFinite();
      if (!usable) {
        ready_since_ = -1.0;
      } else {
        if (ready_since_ < 0.0) ready_since_ = t;
        if (t - ready_since_ >= c_.start_settle_s && speed <= c_.max_hover_speed_mps) {
          start_ = s.position;
          box_.reset(new ExcursionBox(start_, Eigen::Vector3d(c_.box_horizontal_m, c_.box_horizontal_m,
                                                              c_.box_vertical_m)));
          index_ = 0;
          enter(Phase::kSettleBefore, t);
        }
      }
    }
    if (!finished() && phase_ != Phase::kHold && checkLimits(s)) {
      // Advance through every phase that has ended by t (a zero settle ends at once).
      for (int guard = 0; guard < 8 && !finished(); ++guard) {
        const ChannelPlan& plan = c_.plan[static_cast<int>(channel())];
        const double in_phase = t - phase_t0_;
        if (phase_ == Phase::kSettleBefore || phase_ == Phase::kSettleAfter) {
          if (in_phase < c_.settle_s) break;
          if (!(speed <= c_.max_hover_speed_mps)) {
            if (in_phase > c_.settle_timeout_s) {
              char b[120];
              std::snprintf(b, sizeof b, "settle timeout (%.2f m/s after %.0f s, limit %.2f m/s)", speed, in_phase,
                            c_.max_hover_speed_mps);
              abort(b);
            }
            break;
          }
          // Steady: the next phase starts when the settle's minimum ended, if that is this sample's
          // interval (exact timing), else now.
          const double end = phase_t0_ + c_.settle_s;
          const double t0 = (t - end < 0.1) ? end : t;
          if (phase_ == Phase::kSettleBefore)
            enter(Phase::kSweep, t0);
          else
            nextChannelOrDone(t0);
        } else if (phase_ == Phase::kSweep) {
          if (in_phase < plan.sweep.duration_s) break;
          enter(Phase::kPrbs, phase_t0_ + plan.sweep.duration_s);
        } else if (phase_ == Phase::kPrbs) {
          if (in_phase < plan.prbs.duration_s) break;
          enter(Phase::kSettleAfter, phase_t0_ + plan.prbs.duration_s);
        } else {
          break;
        }
      }
    }
  }

  bool finite_stick = true;
  for (double v : stick) finite_stick = finite_stick && std::isfinite(v);
  out.stick_not_finite = !finite_stick;
  double e = 0.0;
  if (phase_ == Phase::kSweep && sweep_) e = sweep_->value(t - phase_t0_);
  if (phase_ == Phase::kPrbs && prbs_) e = prbs_->value(t - phase_t0_);
  const bool exciting = phase_ == Phase::kSweep || phase_ == Phase::kPrbs;
  if (exciting) {
    const double soft = c_.soft_tilt_fraction * c_.max_tilt_deg * M_PI / 180.0;
    if (c_.soft_tilt_fraction < 1.0 && s.tilt_rad > soft)
      gain_ = std::max(c_.min_excitation_gain, gain_ * std::pow(soft / s.tilt_rad, dt / 0.1));
    else
      gain_ += (1.0 - gain_) * std::min(1.0, dt / c_.excitation_recover_s);
    min_gain_ = std::min(min_gain_, gain_);
    e *= gain_;
  }
  out.excitation_gain = exciting ? gain_ : 1.0;
  e = std::clamp(e, -c_.max_amplitude, c_.max_amplitude);
  if (finite_stick && e != 0.0) {
    const int i = static_cast<int>(channel());
    out.excitation[i] = e;
    const double sum = stick[i] + e;
    out.sticks[i] = std::clamp(sum, -1.0, 1.0);
    out.saturated = out.sticks[i] != sum;
  }
  out.status_changed = status() != before;
  return out;
}

}  // namespace ident
}  // namespace uav_indoor_nav
