#pragma once
// Throttled warnings that work on sim time too: one throttle per key (a topic and a reason, say),
// timed on the steady wall clock. ROS's *_THROTTLE macros use ROS time, so on sim time they stay
// silent until the first /clock and while the clock stands still, and one call site shares a
// single throttle across every topic and reason it reports.
#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <mutex>
#include <string>

namespace uav_indoor_nav {

class LogThrottle {
 public:
  using Clock = std::function<double()>;  // seconds, monotonic

  /// period_s: at most one message per key per period [s], > 0 (non-positive: every message).
  explicit LogThrottle(double period_s, Clock now = steadySeconds) : period_s_(period_s), now_(std::move(now)) {}

  /// True when a message for `key` may be logged now. `suppressed` (optional) receives how many
  /// messages for that key were held back since the last one that was allowed.
  bool allow(const std::string& key, std::size_t* suppressed = nullptr) { return allow(key, period_s_, suppressed); }

  /// The same with a period of this key's own [s] (non-positive: every message).
  bool allow(const std::string& key, double period_s, std::size_t* suppressed = nullptr) {
    const double t = now_();
    std::lock_guard<std::mutex> lock(mutex_);
    Entry& e = entries_[key];
    if (e.ever && t - e.last_s < period_s) {
      ++e.suppressed;
      return false;
    }
    if (suppressed) *suppressed = e.suppressed;
    e = Entry{t, 0, true};
    return true;
  }

  /// A message's kind without its numbers (digits, '.', '-' dropped; the first 80 characters), to
  /// key a throttle on a reason that carries values ("3 of 40 points" and "5 of 40 points" alike).
  static std::string kind(const std::string& message) {
    std::string k;
    for (char c : message.substr(0, 80))
      if (!(c >= '0' && c <= '9') && c != '.' && c != '-') k += c;
    return k;
  }

  static double steadySeconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }

 private:
  struct Entry {
    double last_s{0.0};
    std::size_t suppressed{0};
    bool ever{false};
  };
  double period_s_;
  Clock now_;
  std::mutex mutex_;
  std::map<std::string, Entry> entries_;
};

}  // namespace uav_indoor_nav
