#include "uav_indoor_nav/mavlink/url.h"

#include <cstdlib>

namespace uav_indoor_nav {
namespace mavlink {
namespace {

bool parseInt(const std::string& s, int lo, int hi, int* out) {
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 9) return false;
  const long v = std::strtol(s.c_str(), nullptr, 10);
  if (v < lo || v > hi) return false;
  *out = static_cast<int>(v);
  return true;
}

// "host:port" or ":port"; host may be empty.
bool parseHostPort(const std::string& s, std::string* host, int* port) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos) return false;
  *host = s.substr(0, colon);
  return parseInt(s.substr(colon + 1), 1, 65535, port);
}

}  // namespace

std::string Endpoint::toString() const {
  if (kind == Kind::Serial) return "serial://" + device + ":" + std::to_string(baud);
  std::string s = "udp://" + bind_host + ":" + std::to_string(bind_port);
  if (!remote_host.empty()) s += "@" + remote_host + ":" + std::to_string(remote_port);
  return s;
}

bool parseUrl(const std::string& url, Endpoint* out, std::string* error) {
  Endpoint e;
  const std::string serial = "serial://", udp = "udp://";
  if (url.compare(0, serial.size(), serial) == 0) {
    e.kind = Endpoint::Kind::Serial;
    const std::string rest = url.substr(serial.size());
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos || colon == 0 || rest[0] != '/') {
      *error = "serial url needs a device path and a baud rate, e.g. serial:///dev/ttyACM0:921600";
      return false;
    }
    e.device = rest.substr(0, colon);
    if (!parseInt(rest.substr(colon + 1), 1200, 4000000, &e.baud)) {
      *error = "serial url baud rate '" + rest.substr(colon + 1) + "' is not a number in [1200, 4000000]";
      return false;
    }
  } else if (url.compare(0, udp.size(), udp) == 0) {
    e.kind = Endpoint::Kind::Udp;
    std::string rest = url.substr(udp.size());
    const auto at = rest.find('@');
    if (at != std::string::npos) {
      if (!parseHostPort(rest.substr(at + 1), &e.remote_host, &e.remote_port) || e.remote_host.empty()) {
        *error = "udp url remote part '" + rest.substr(at + 1) + "' is not host:port";
        return false;
      }
      rest = rest.substr(0, at);
    }
    if (!parseHostPort(rest, &e.bind_host, &e.bind_port)) {
      *error = "udp url local part '" + rest + "' is not [host]:port with port in [1, 65535], e.g. udp://:14540";
      return false;
    }
  } else {
    *error = "url '" + url + "' is neither serial://<device>:<baud> nor udp://[host]:<port>[@<host>:<port>]";
    return false;
  }
  *out = e;
  return true;
}

}  // namespace mavlink
}  // namespace uav_indoor_nav
