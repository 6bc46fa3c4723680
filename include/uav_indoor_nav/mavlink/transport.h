// Byte links to the autopilot: UDP (bound port, replies to the last sender or a fixed peer)
// and serial (termios, raw; reopened when the device disappears and returns). ROS-free.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "uav_indoor_nav/mavlink/url.h"

namespace uav_indoor_nav {
namespace mavlink {

class Transport {
 public:
  virtual ~Transport() = default;
  /// Opens (or reopens) the link; false with *error if it cannot now.
  virtual bool open(std::string* error) = 0;
  virtual bool isOpen() const = 0;
  virtual void close() = 0;
  /// Waits up to timeout_ms for bytes. Returns bytes read (0 on timeout); -1 if the link
  /// failed (closed; call open() again), with *error.
  virtual int read(uint8_t* buf, int size, int timeout_ms, std::string* error) = 0;
  /// Sends one frame; false (dropped) if the link is down or has no peer yet.
  virtual bool write(const std::vector<uint8_t>& frame) = 0;
  /// Wakes a read() in another thread (for shutdown).
  virtual void interrupt() = 0;
};

std::unique_ptr<Transport> makeTransport(const Endpoint& endpoint);

}  // namespace mavlink
}  // namespace uav_indoor_nav
