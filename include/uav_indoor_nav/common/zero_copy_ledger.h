// Process-wide record of message buffers, to prove zero-copy delivery between nodelets:
// a publisher notes the address of each message it publishes, a subscriber notes the address
// it received; inside one nodelet manager the two are the same object when nothing was copied
// or serialized. ROS-free; thread-safe; bounded memory (the last kWindow publications per topic).
#pragma once

#include <cstddef>
#include <deque>
#include <map>
#include <mutex>
#include <string>

namespace uav_indoor_nav {

class ZeroCopyLedger {
 public:
  static constexpr std::size_t kWindow = 512;
  struct Count {
    std::size_t received = 0;  // messages a receiver noted
    std::size_t identical = 0; // of those, the very buffer a publisher in this process noted
  };

  /// The one ledger of this process (lives in libuav_common.so, shared by all nodelets).
  static ZeroCopyLedger& instance();

  void notePublished(const std::string& topic, const void* msg);
  void noteReceived(const std::string& topic, const std::string& receiver, const void* msg);
  std::size_t published(const std::string& topic) const;
  /// Per (topic, receiver) counts.
  std::map<std::pair<std::string, std::string>, Count> received() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::deque<const void*>> recent_;
  std::map<std::string, std::size_t> published_;
  std::map<std::pair<std::string, std::string>, Count> received_;
};

}  // namespace uav_indoor_nav
