// Endpoint of the MAVLink link, from a url: serial:///dev/ttyACM0:921600 or
// udp://[bind_host]:bind_port[@remote_host:remote_port]. ROS-free.
#pragma once

#include <string>

namespace uav_indoor_nav {
namespace mavlink {

struct Endpoint {
  enum class Kind { Serial, Udp } kind{Kind::Udp};
  std::string device;         // serial: device path
  int baud{0};                // serial: baud rate
  std::string bind_host;      // udp: local address ("" = any)
  int bind_port{0};           // udp: local port
  std::string remote_host;    // udp: peer address ("" = reply to whoever sent last)
  int remote_port{0};
  std::string toString() const;
};

/// Parses a url; on failure returns false and says why in *error.
bool parseUrl(const std::string& url, Endpoint* out, std::string* error);

}  // namespace mavlink
}  // namespace uav_indoor_nav
