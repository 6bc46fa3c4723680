// The three vehicle files under the paper's Table I gains (config/vehicles/*.yaml): stable on
// every one (flights must not crash), and clearly worse on 'light' than on 'paper' (issue 14:
// a lighter, faster airframe whose dynamics the paper's gains do not suit).
#include <gtest/gtest.h>

#include <string>

#include "uav_indoor_nav/ident/gain_design.h"
#include "uav_indoor_nav/model/vehicle.h"

using namespace uav_indoor_nav;

namespace {

ident::GainAnalysis tableIOn(const std::string& name) {
  const model::VehicleParams v = model::readVehicle(std::string(UAV_SOURCE_DIR) + "/config/vehicles/" + name + ".yaml");
  EXPECT_EQ(v.name, name);
  return ident::analyzeGains(controller::Gains{}, v.model, v.actuator_delay_s);
}

}  // namespace

TEST(VehicleMargins, TableIStableOnEveryVehicle) {
  for (const char* name : {"paper", "airframe_a", "heavy", "light"}) {
    const ident::GainAnalysis a = tableIOn(name);
    for (const ident::ChannelAnalysis& ch : a.channels) {
      ASSERT_GT(ch.poles.size(), 0) << name;
      EXPECT_LT(ch.poles.real().maxCoeff(), -0.3) << name << " " << ident::toString(ch.channel);
      EXPECT_GT(ch.margins.gain_margin_db, 3.0) << name << " " << ident::toString(ch.channel);
      EXPECT_GT(ch.margins.phase_margin_deg, 15.0) << name << " " << ident::toString(ch.channel);
    }
  }
}

TEST(VehicleMargins, TableIClearlyWorseOnLightAndHeavy) {
  const ident::Margins paper = tableIOn("paper").channels[0].margins;  // x/y
  const ident::Margins light = tableIOn("light").channels[0].margins;
  const ident::Margins heavy = tableIOn("heavy").channels[0].margins;
  // paper 11.1 dB / 33.2 deg; light 6.8 dB / 24.7 deg; heavy 9.0 dB / 26.4 deg.
  EXPECT_LT(light.gain_margin_db, paper.gain_margin_db - 3.0);
  EXPECT_LT(light.phase_margin_deg, paper.phase_margin_deg - 6.0);
  EXPECT_LT(heavy.phase_margin_deg, paper.phase_margin_deg - 5.0);
  EXPECT_LT(heavy.gain_margin_db, paper.gain_margin_db - 1.0);
}
