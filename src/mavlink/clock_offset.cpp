#include "uav_indoor_nav/mavlink/clock_offset.h"

#include <algorithm>

namespace uav_indoor_nav {
namespace mavlink {

void ClockOffset::checkReboot(int64_t remote_ns, int64_t local_ns) {
  // The autopilot's boot clock runs with ours; going back by more than a jump is a reboot.
  if (have_last_ && (remote_ns - last_remote_ns_) - (local_ns - last_local_ns_) < -cfg_.reboot_jump_ns) {
    samples_.clear();
    source_ = Source::None;
    ++reboots_;
  }
  last_remote_ns_ = remote_ns;
  last_local_ns_ = local_ns;
  have_last_ = true;
}

bool ClockOffset::addRoundTrip(int64_t local_sent_ns, int64_t remote_ns, int64_t local_received_ns) {
  const int64_t rtt = local_received_ns - local_sent_ns;
  if (rtt < 0 || rtt > cfg_.max_round_trip_ns) {
    ++rejected_;
    return false;
  }
  const int64_t mid = local_sent_ns + rtt / 2;
  checkReboot(remote_ns, mid);
  samples_.push_back({remote_ns - mid, rtt, mid});
  while (static_cast<int>(samples_.size()) > cfg_.window) samples_.pop_front();
  // The sample of smallest round trip has the smallest error bound (rtt / 2).
  const Sample& best = *std::min_element(samples_.begin(), samples_.end(),
                                         [](const Sample& a, const Sample& b) { return a.round_trip_ns < b.round_trip_ns; });
  offset_ns_ = best.offset_ns;
  round_trip_ns_ = best.round_trip_ns;
  source_ = Source::Timesync;
  return true;
}

void ClockOffset::addSystemTime(uint32_t time_boot_ms, int64_t local_received_ns) {
  const int64_t remote_ns = static_cast<int64_t>(time_boot_ms) * 1000000;
  checkReboot(remote_ns, local_received_ns);
  if (source_ == Source::Timesync) return;
  offset_ns_ = remote_ns - local_received_ns;
  round_trip_ns_ = 0;
  source_ = Source::SystemTime;
}

}  // namespace mavlink
}  // namespace uav_indoor_nav
