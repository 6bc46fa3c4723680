#include "uav_indoor_nav/ident/stick_channel.h"

namespace uav_indoor_nav {
namespace ident {

const char* toString(StickChannel c) {
  switch (c) {
    case StickChannel::kLat: return "lat";
    case StickChannel::kLon: return "lon";
    case StickChannel::kCol: return "col";
    case StickChannel::kPed: return "ped";
  }
  return "?";
}

bool parseStickChannel(const std::string& name, StickChannel* out) {
  for (StickChannel c : {StickChannel::kLat, StickChannel::kLon, StickChannel::kCol, StickChannel::kPed})
    if (name == toString(c)) {
      *out = c;
      return true;
    }
  return false;
}

}  // namespace ident
}  // namespace uav_indoor_nav
