#include "uav_indoor_nav/common/zero_copy_ledger.h"

#include <algorithm>

namespace uav_indoor_nav {

ZeroCopyLedger& ZeroCopyLedger::instance() {
  static ZeroCopyLedger ledger;
  return ledger;
}

void ZeroCopyLedger::notePublished(const std::string& topic, const boost::shared_ptr<const void>& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto& q = recent_[topic];
  q.push_back(Published{msg, msg.get()});
  if (q.size() > kWindow) q.pop_front();
  ++published_[topic];
}

void ZeroCopyLedger::noteReceived(const std::string& topic, const std::string& receiver,
                                  const boost::shared_ptr<const void>& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  Count& c = received_[{topic, receiver}];
  ++c.received;
  const auto it = recent_.find(topic);
  if (it == recent_.end() || !msg) return;
  // Same control block (neither orders before the other), the same object within it, and
  // alive (msg holds it, so a published weak_ptr sharing its block cannot have expired).
  const bool same = std::any_of(it->second.rbegin(), it->second.rend(), [&](const Published& p) {
    return !p.owner.owner_before(msg) && !msg.owner_before(p.owner) && p.address == msg.get() && !p.owner.expired();
  });
  if (same) ++c.identical;
}

std::size_t ZeroCopyLedger::published(const std::string& topic) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = published_.find(topic);
  return it == published_.end() ? 0 : it->second;
}

std::map<std::pair<std::string, std::string>, ZeroCopyLedger::Count> ZeroCopyLedger::received() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return received_;
}

}  // namespace uav_indoor_nav
