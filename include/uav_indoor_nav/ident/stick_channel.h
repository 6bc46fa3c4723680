// The four sticks of uav_indoor_nav/ControlInput, for the identification flight and the offline
// tool alike. ROS-free.
#pragma once

#include <string>

namespace uav_indoor_nav {
namespace ident {

/// In msg/ControlInput.msg's order.
enum class StickChannel { kLat = 0, kLon = 1, kCol = 2, kPed = 3 };
constexpr int kStickChannels = 4;
/// "lat", "lon", "col", "ped".
const char* toString(StickChannel c);
/// Parses "lat" | "lon" | "col" | "ped"; false for anything else.
bool parseStickChannel(const std::string& name, StickChannel* out);

}  // namespace ident
}  // namespace uav_indoor_nav
