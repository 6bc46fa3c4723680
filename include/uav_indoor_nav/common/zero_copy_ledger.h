// Process-wide record of published messages, to prove zero-copy delivery between nodelets:
// a publisher notes each message it publishes (the ledger keeps a weak_ptr to it), a subscriber
// notes the message it received. The two are the same object when nothing was copied or
// serialized: the received pointer shares the published one's control block while it is alive.
// A raw address is not enough (a copy may land where a freed message was); a control block
// cannot be reused while the ledger's weak_ptr to it exists.
// ROS-free (boost::shared_ptr is what ROS 1 messages are held by); thread-safe; bounded memory
// (the last kWindow publications per topic; a weak_ptr keeps only the control block alive).
#pragma once

#include <boost/shared_ptr.hpp>
#include <boost/weak_ptr.hpp>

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
    std::size_t identical = 0; // of those, the very object a publisher in this process noted
  };

  /// The one ledger of this process (lives in libuav_common.so, shared by all nodelets).
  static ZeroCopyLedger& instance();

  void notePublished(const std::string& topic, const boost::shared_ptr<const void>& msg);
  void noteReceived(const std::string& topic, const std::string& receiver, const boost::shared_ptr<const void>& msg);
  std::size_t published(const std::string& topic) const;
  /// Per (topic, receiver) counts.
  std::map<std::pair<std::string, std::string>, Count> received() const;

 private:
  struct Published {
    boost::weak_ptr<const void> owner;
    const void* address;
  };
  mutable std::mutex mutex_;
  std::map<std::string, std::deque<Published>> recent_;
  std::map<std::string, std::size_t> published_;
  std::map<std::pair<std::string, std::string>, Count> received_;
};

}  // namespace uav_indoor_nav
