// Identification of the airframe from an identification flight (the paper's section III): per
// stick channel, the frequency responses of the paper's structures with their coherence, their
// fits, and each fit's check on held-out data. ROS-free: the `identify` command reads the bag and
// hands its series here (src/ident/identify_main.cpp).
//
// The flight (mode:=identify) closes a position hold around the vehicle while it excites one
// channel, so the stick u is the controller's output plus the excitation r. Noise and
// disturbances then reach u through the feedback, and the open-loop estimate Syu / Suu is
// biased towards -1 / controller; the excitation is the instrument instead: H = Sry / Sru
// (estimateFrequencyResponse with r), which only the part of u that r explains enters.
//
// Per channel, in the paper's frames (NED world, FRD body; model/quadrotor_model.h):
//   lat: H1 lat stick -> roll phi [rad];  H2 roll -> right velocity in the level body frame [m/s]
//   lon: H1 lon stick -> -pitch (nose down positive, the H1 output) [rad];
//        H2 -pitch -> forward velocity in the level body frame [m/s]
//   col: H5 col stick -> down velocity [m/s] (first order, negative gain: col > 0 climbs)
//   ped: H4 ped stick -> NED yaw [rad] (K / s: the constant K from stick to yaw rate)
// Fitted on the `sweep <ch>` window, checked (VAF) on the `prbs <ch>` window by simulating the
// fit on the measured input (the input de-meaned; from up to vaf_warmup_s earlier in the record
// so the fit's initial state has died out, the integrator from the window's start, where its
// state only adds an offset the VAF ignores).
//
// Errors: nothing throws; a result carries `error`, one line naming the channel and the problem.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "uav_indoor_nav/ident/frequency_response.h"
#include "uav_indoor_nav/ident/stick_channel.h"
#include "uav_indoor_nav/ident/tf_fit.h"
#include "uav_indoor_nav/model/vehicle.h"

namespace uav_indoor_nav {
namespace ident {

/// Samples [begin, end) of a record.
struct Window {
  size_t begin = 0, end = 0;
  size_t size() const { return end > begin ? end - begin : 0; }
};

/// One channel's record on a uniform grid, from the start of its first window to the end of its
/// last, in the frames listed above.
struct ChannelRecord {
  StickChannel channel = StickChannel::kLat;
  double sample_rate_hz = 0.0;  // [Hz]
  double t0_s = 0.0;            // time of sample 0 (bag time) [s], for the CSVs
  std::vector<double> stick;       // u: the stick sent on this channel (controller + excitation)
  std::vector<double> excitation;  // r: the injected signal on this channel
  std::vector<double> output;      // roll, -pitch [rad]; down velocity [m/s]; NED yaw unwrapped [rad]
  std::vector<double> velocity;    // lat: right, lon: forward velocity [m/s]; empty for col and ped
  Window sweep, prbs;
};

struct IdentifyConfig {
  // Welch segment [s]; for a sweep shorter than 2.5 segments, sweep / 2.5. The band's low end is
  // then at least min_bins / segment.
  double segment_s = 20.0;
  // H1, H4, H5: the Hann window's main lobe spans +-2 bins, and at the lowest bins a steep
  // response (H4's integrator) leaks in from above and reads low (airframe_a: H4's gain -1.7 %
  // with 2 bins, -0.3 % with 4). At least 2. H2 keeps 2: its pole rests on the lowest bins.
  double min_bins = 4.0;
  // H2's Welch segment [s] (also at most sweep / 2.5). H2's pole (~0.1 1/s, ~0.015 Hz) lies far
  // below the band: at 0.1 Hz its phase is only ~10 deg off an integrator's, so the pole (and the
  // DC gain K / a) rests on a few degrees of phase and moves with the segment length and the
  // sweep's start (noise-free airframe_a flights: 0.102 with 20 s, 0.053 with 32 s segments, truth
  // 0.110); K, which sets the x/y loop at its crossover, is well identified. See docs/identify.md.
  double velocity_segment_s = 20.0;
  double min_sweep_s = 20.0;  // a shorter sweep window is refused [s]
  double min_prbs_s = 5.0;    // a shorter PRBS window is refused [s]
  double f_min_hz = 0.1;      // band of H1, H4, H5 [Hz]
  double f_max_hz = 5.0;
  double velocity_f_max_hz = 1.5;  // top of H2's band (the velocity falls as 1/f) [Hz]
  int points = 60;                 // log-spaced frequencies in a band
  double min_coherence = 0.6;      // points below (r -> y) are not fitted
  bool fit_delay = true;           // fit a delay on the stick channels (H1, H4, H5)
  double vaf_warmup_s = 60.0;      // see above [s]
  /// Empty when valid, else one line naming the bad parameter.
  std::string check() const;
};

/// One identified transfer function.
struct Identified {
  std::string name;    // "H1", "H2", "H4", "H5"
  std::string input;   // e.g. "lat stick"
  std::string output;  // e.g. "roll [rad]"
  FrequencyResponse response;  // Sry / Sru on the sweep window
  TfFit fit;
  double vaf_percent = std::numeric_limits<double>::quiet_NaN();  // on the PRBS window
  double prbs_t0_s = 0.0;                                         // time of the series below [s]
  std::vector<double> prbs_measured, prbs_simulated;              // the VAF's two series
  bool ok() const { return fit.ok() && !name.empty(); }
};

struct ChannelResult {
  StickChannel channel = StickChannel::kLat;
  Identified primary;   // H1 (lat, lon), H5 (col), H4 (ped)
  Identified velocity;  // H2 (lat, lon); name empty otherwise
  std::string error;    // "" when ok
  bool ok() const { return error.empty(); }
};

/// Identifies one channel (see above).
ChannelResult identifyChannel(const ChannelRecord& record, const IdentifyConfig& config = {});

/// The vehicle made from the channel results, in config/vehicles/<name>.yaml's terms: H1 and H2
/// the mean of the lat and lon fits' parameters (the model has one per airframe) or the one
/// identified; the actuator delay the mean of the fitted delays of H1 (else of H5 and H4).
/// Channels not identified keep the paper's values in `vehicle` and are left out of the YAML.
struct IdentifiedVehicle {
  model::VehicleParams vehicle;
  std::vector<StickChannel> channels;  // identified
  bool has_h1 = false, has_h2 = false, has_h4 = false, has_h5 = false;
  /// True when H1, H2, H4 and H5 are all identified (a design needs every loop).
  bool complete() const { return has_h1 && has_h2 && has_h4 && has_h5; }
};
IdentifiedVehicle combineChannels(const std::vector<ChannelResult>& results, const std::string& name);

/// model.yaml: the keys readVehicle() reads (only the identified ones), `identified_channels`, and
/// the fit statistics as comments. `source` is a comment line (e.g. the bag and the velocity topic).
std::string vehicleYaml(const IdentifiedVehicle& v, const std::vector<ChannelResult>& results,
                        const std::string& source);
/// fit_report.yaml: per channel and transfer function, band, points, coherent points, the fitted
/// parameters and DC gain with 95 % intervals, poles (re, im; complex pairs also as wn, zeta),
/// zeros (none in these structures), delay, VAF.
std::string fitReportYaml(const IdentifiedVehicle& v, const std::vector<ChannelResult>& results,
                          const std::string& source);
/// CSV of a frequency response and its fit: f_hz, mag_db, phase_deg, coherence, input_coherence,
/// fit_mag_db, fit_phase_deg (the fit with its delay and, for a held input, its hold).
std::string responseCsv(const Identified& id);
/// CSV of the VAF check: t_s, measured, simulated.
std::string prbsCsv(const Identified& id);
/// The short table the command prints: one line per transfer function.
std::string summaryTable(const std::vector<ChannelResult>& results);

}  // namespace ident
}  // namespace uav_indoor_nav
