// Offset between the autopilot's clock (time since its boot) and the onboard clock, from
// TIMESYNC round trips (NTP-style: the sample of smallest round trip in a sliding window) or,
// until the first round trip, from SYSTEM_TIME (one-way, biased by the link latency). ROS-free.
#pragma once

#include <cstdint>
#include <deque>

namespace uav_indoor_nav {
namespace mavlink {

class ClockOffset {
 public:
  enum class Source { None, SystemTime, Timesync };
  struct Config {
    int window{16};                     // TIMESYNC samples kept
    int64_t max_round_trip_ns{50000000};  // round trips above this are ignored [ns]
    int64_t reboot_jump_ns{1000000000};   // autopilot clock going back by this means a reboot [ns]
  };
  ClockOffset() : ClockOffset(Config{}) {}
  explicit ClockOffset(const Config& cfg) : cfg_(cfg) {}

  /// A TIMESYNC reply: our request left at local_sent_ns, the autopilot stamped it remote_ns,
  /// it came back at local_received_ns. Returns false if rejected (say why in reject counters).
  bool addRoundTrip(int64_t local_sent_ns, int64_t remote_ns, int64_t local_received_ns);
  /// SYSTEM_TIME's time_boot_ms received at local_received_ns (used while no round trip exists).
  void addSystemTime(uint32_t time_boot_ms, int64_t local_received_ns);

  bool valid() const { return source_ != Source::None; }
  Source source() const { return source_; }
  /// remote - local [ns].
  int64_t offsetNs() const { return offset_ns_; }
  /// Round trip of the sample in use [ns] (0 for SYSTEM_TIME).
  int64_t roundTripNs() const { return round_trip_ns_; }
  /// Onboard time [ns] of an autopilot boot-time stamp [ns].
  int64_t toLocalNs(int64_t remote_ns) const { return remote_ns - offset_ns_; }
  int rejected() const { return rejected_; }
  int reboots() const { return reboots_; }

 private:
  struct Sample {
    int64_t offset_ns, round_trip_ns, local_ns;
  };
  void checkReboot(int64_t remote_ns, int64_t local_ns);
  Config cfg_;
  std::deque<Sample> samples_;
  Source source_{Source::None};
  int64_t offset_ns_{0}, round_trip_ns_{0};
  int64_t last_remote_ns_{0}, last_local_ns_{0};
  bool have_last_{false};
  int rejected_{0}, reboots_{0};
};

}  // namespace mavlink
}  // namespace uav_indoor_nav
