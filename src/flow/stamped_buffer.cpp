#include "uav_indoor_nav/flow/stamped_buffer.h"

#include <algorithm>
#include <cmath>

#include "uav_indoor_nav/common/frames.h"

namespace uav_indoor_nav {
namespace flow {

const char* lookupStatusName(LookupStatus s) {
  switch (s) {
    case LookupStatus::kOk: return "ok";
    case LookupStatus::kEmpty: return "no samples";
    case LookupStatus::kBeforeFirst: return "stamp before the oldest sample";
    case LookupStatus::kAfterLast: return "stamp too far after the newest sample";
    case LookupStatus::kGap: return "gap between samples";
  }
  return "?";
}

bool AttitudeBuffer::add(double t, const Eigen::Quaterniond& q, const Eigen::Vector3d& w) {
  if (!samples_.empty() && t <= samples_.back().t) return false;
  if (!frames::usableQuaternion(q) || !w.allFinite()) return false;
  samples_.push_back({t, q.normalized(), w});
  while (samples_.size() > 2 && samples_.front().t < t - keep_) samples_.pop_front();
  return true;
}

LookupStatus AttitudeBuffer::lookup(double t, Eigen::Quaterniond* q) const {
  if (samples_.empty()) return LookupStatus::kEmpty;
  if (t < samples_.front().t) return LookupStatus::kBeforeFirst;
  const Sample& last = samples_.back();
  if (t >= last.t) {
    const double dt = t - last.t;
    if (dt > max_extrap_) return LookupStatus::kAfterLast;
    const Eigen::Vector3d a = last.w * dt;  // body rates: q(t) = q_last * exp(w dt)
    const double n = a.norm();
    const Eigen::Quaterniond dq =
        n > 1e-12 ? Eigen::Quaterniond(Eigen::AngleAxisd(n, a / n)) : Eigen::Quaterniond::Identity();
    *q = (last.q * dq).normalized();
    return LookupStatus::kOk;
  }
  auto it = std::upper_bound(samples_.begin(), samples_.end(), t,
                             [](double s, const Sample& x) { return s < x.t; });
  const Sample& b = *it;
  const Sample& a = *(it - 1);
  if (b.t - a.t > max_gap_) return LookupStatus::kGap;
  const double s = (t - a.t) / (b.t - a.t);
  *q = a.q.slerp(s, b.q).normalized();
  return LookupStatus::kOk;
}

namespace {
Eigen::Quaterniond expMap(const Eigen::Vector3d& a) {
  const double n = a.norm();
  return n > 1e-15 ? Eigen::Quaterniond(Eigen::AngleAxisd(n, a / n)) : Eigen::Quaterniond::Identity();
}
}  // namespace

LookupStatus AttitudeBuffer::integrateRates(double t1, double t2, Eigen::Quaterniond* q12) const {
  if (samples_.empty()) return LookupStatus::kEmpty;
  if (t1 < samples_.front().t) return LookupStatus::kBeforeFirst;
  if (t2 > samples_.back().t + max_extrap_) return LookupStatus::kAfterLast;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  // rate at time t on the piecewise-linear interpolation of the samples
  auto it = std::upper_bound(samples_.begin(), samples_.end(), t1,
                             [](double s, const Sample& x) { return s < x.t; });
  double t = t1;
  while (t < t2) {
    if (it == samples_.end()) {  // past the newest sample: hold its rate
      q = q * expMap(samples_.back().w * (t2 - t));
      break;
    }
    const Sample& b = *it;
    const Sample& a = *(it - 1);
    if (b.t - a.t > max_gap_) return LookupStatus::kGap;
    const double te = std::min(t2, b.t);
    auto rate = [&](double tt) { return a.w + (b.w - a.w) * ((tt - a.t) / (b.t - a.t)); };
    q = q * expMap(0.5 * (rate(t) + rate(te)) * (te - t));
    t = te;
    ++it;
  }
  *q12 = q.normalized();
  return LookupStatus::kOk;
}

bool ScalarBuffer::add(double t, double v) {
  if (!samples_.empty() && t <= samples_.back().first) return false;
  if (!std::isfinite(v)) return false;
  samples_.emplace_back(t, v);
  while (samples_.size() > 2 && samples_.front().first < t - keep_) samples_.pop_front();
  return true;
}

LookupStatus ScalarBuffer::lookup(double t, double* v) const {
  if (samples_.empty()) return LookupStatus::kEmpty;
  if (t < samples_.front().first) return LookupStatus::kBeforeFirst;
  if (t >= samples_.back().first) {
    if (t - samples_.back().first > max_hold_) return LookupStatus::kAfterLast;
    *v = samples_.back().second;
    return LookupStatus::kOk;
  }
  auto it = std::upper_bound(samples_.begin(), samples_.end(), t,
                             [](double s, const std::pair<double, double>& x) { return s < x.first; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  if (b.first - a.first > max_gap_) return LookupStatus::kGap;
  const double s = (t - a.first) / (b.first - a.first);
  *v = a.second + s * (b.second - a.second);
  return LookupStatus::kOk;
}

}  // namespace flow
}  // namespace uav_indoor_nav
