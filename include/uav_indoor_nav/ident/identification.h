// One channel's identification from a flight (docs/identification.md), ROS-free:
//   lat / lon: stick -> angle (H1, fourth order + delay) and angle -> velocity (H2, first order),
//   col: stick -> down velocity (H5, first order + delay), ped: stick -> yaw (H4, integrator + delay);
// frequency responses with coherence on the fit part, coherence-weighted Ceres fits, VAF on the
// held-out part. All signals in the paper's stick sense (a positive stick gives a positive angle
// and velocity; col: down velocity, so H5's gain is negative; ped: NED yaw).
#pragma once

#include <string>
#include <vector>

#include "uav_indoor_nav/ident/excitation.h"
#include "uav_indoor_nav/ident/frequency_response.h"
#include "uav_indoor_nav/ident/transfer_function_fit.h"
#include "uav_indoor_nav/model/vehicle.h"

namespace uav_indoor_nav {
namespace ident {

struct ChannelData {
  Channel channel = Channel::kLat;
  double dt = 0.01;               // [s]
  std::vector<double> stick;      // the stick the vehicle got
  std::vector<double> angle;      // lat/lon: the H1 output [rad] (empty otherwise)
  std::vector<double> response;   // lat/lon: velocity along the axis [m/s]; col: down velocity
                                  // [m/s]; ped: NED yaw, unwrapped [rad]
  std::size_t fit_begin = 0, fit_end = 0;   // samples of the fit part [begin, end)
  std::size_t val_begin = 0, val_end = 0;   // samples of the held-out part
};

struct IdentifyConfig {
  FrfConfig frf;
  double min_coherence = 0.6;
  double min_mean_coherence = 0.5;  // below this over the band: "too short or too small"
  double min_fit_s = 10.0;          // a shorter fit part is refused [s]
};

/// One input -> output pair: its frequency response, fit and held-out VAF.
struct PairResult {
  std::string name;               // "stick->angle", "angle->velocity", "stick->down_velocity", "stick->yaw"
  FrequencyResponse frf;
  FitResult fit;                  // the model: refined in the time domain when that helped
  FitResult fit_frequency_domain;  // the coherence-weighted frequency-domain fit it started from
  double vaf_percent = std::nan("");
  std::string note;                // e.g. why the time-domain refinement was not kept
};

struct ChannelResult {
  Channel channel = Channel::kLat;
  std::vector<PairResult> pairs;
  std::string error;              // one line when the channel could not be identified
  std::string held_out_note;      // set when the held-out part is not the PRBS
  bool ok() const { return error.empty(); }
};

ChannelResult identifyChannel(const ChannelData& d, const IdentifyConfig& c = {});

/// The vehicle-file model from the channels identified (lat preferred over lon for H1/H2);
/// channels not given keep the paper's values and are listed in `missing`. `delay_s` gets the
/// stick -> response delay (the largest identified).
model::VehicleParams toVehicle(const std::vector<ChannelResult>& results, std::vector<std::string>& missing,
                               double& delay_s);

/// Relative errors of the identified figures against a known vehicle (tests, reports): for H1 the
/// complex pair's natural frequency and damping, the two real poles and the DC gain; H2's pole and
/// DC gain (k/p); H5's pole and DC gain; H4's gain. Key -> |identified / true - 1|.
std::vector<std::pair<std::string, double>> compareWithVehicle(const ChannelResult& r, const model::ModelParams& truth);

/// Natural frequency and damping of H1's complex pair and its two real poles (positive numbers).
struct H1Figures {
  double wn = 0.0, zeta = 0.0, a = 0.0, b = 0.0, dc = 0.0;
};
H1Figures h1Figures(const model::TransferFunction& h1);

}  // namespace ident
}  // namespace uav_indoor_nav
