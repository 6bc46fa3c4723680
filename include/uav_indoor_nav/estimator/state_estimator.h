// The 50 Hz state estimator: barometer height (eq. 13), IMU specific force rotated to NED with
// gravity removed as the input, flow velocity rotated from body to NED, fused by the paper's
// Kalman filter (eq. 14) or the bias variant. ROS-free; NED/FRD throughout (the ROS layer
// converts with common/frames.h), plain double seconds.
//
// Timing (docs/CONTRACT.md): one filter cycle per tick of the 1/rate grid, triggered by the
// IMU sample that reaches the tick. Baro and flow are buffered and fused in stamp order. A
// measurement stamped before the last tick (flow is stamped at the middle of its frame
// interval, ~17 ms before it arrives) is fused against the state at its stamp: the filter
// keeps the last `history_s` of ticks (state, covariance, input, measurements), rolls back to
// the tick before the stamp and re-runs to the present. The input is held constant over a
// tick interval (the trapezoidal mean of the IMU samples in it), so splitting an interval at
// measurement stamps is exact.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <deque>
#include <vector>

#include "uav_indoor_nav/common/imu_sample.h"
#include "uav_indoor_nav/estimator/baro_height.h"
#include "uav_indoor_nav/estimator/kalman_filter.h"

namespace uav_indoor_nav {
namespace estimator {

enum class FilterType { kPaper, kBias };

struct EstimatorConfig {
  FilterType filter = FilterType::kBias;
  double rate_hz = 50.0;  // filter and output rate (paper: 50 Hz)
  // Q (diagonal, per second) for each filter; identified from simulated logs, see src/estimator/README.md.
  ProcessNoise paper_noise{1e-6, 1.4e-3, 0.0};
  ProcessNoise bias_noise{3e-5, 1.8e-5, 3e-6};
  InitialUncertainty initial;
  double baro_sigma_m = 0.09;      // R for z [m]
  double flow_sigma_mps = 0.03;    // R for (u, v) when flow/twist carries no covariance [m/s]
  bool use_flow_covariance = true; // take R from flow/twist when it is present
  double baro_gate_chi2 = 10.83;   // Mahalanobis gate, chi^2 1 dof 99.9 % (<= 0: off)
  double flow_gate_chi2 = 13.82;   // chi^2 2 dof 99.9 % (<= 0: off)
  int max_consecutive_rejections = 10;  // then fuse with the covariance widened by the innovation
  // Also fuse (widened) when this many consecutive gated innovations agree with each other
  // within the gate (a real step such as a push, not outliers); 0: off.
  int consistent_rejections = 2;
  double initial_height = 0.0;     // [m, up] added to the baro height (start height in the simulator)
  double p0_pa = 0.0;              // > 0: fixed P0 [Pa]; otherwise the mean of the first samples
  int baro_init_samples = 25;      // samples at rest averaged for P0
  double history_s = 0.3;          // how far in the past a measurement stamp may lie [s]
  double time_jump_reset_s = 0.5;  // IMU stamps going back by more than this reset the filter [s]
  double max_gap_s = 1.0;          // a forward IMU gap longer than this resets the filter [s]
  double gravity = 9.80665;        // [m/s^2]
  // Laser odometry (laser_odom/odom), fused by the bias filter only (filter:=paper stays the
  // paper's: it ignores the laser).
  bool use_laser = true;
  double laser_max_gap_s = 0.1;          // increments further apart are not used as a velocity [s]
  double laser_min_sigma_mps = 0.004;    // floor on the laser velocity sigma [m/s]
  double laser_gate_chi2 = 13.82;        // chi^2 2 dof 99.9 % (<= 0: off)
  // The per-scan velocity is noisy (two matches over 25 ms); the displacement over a window,
  // both ends matched against the same keyframe chain, is not: one velocity per window.
  double laser_window_s = 0.15;          // [s]
  // Heading: the AHRS yaw corrected by an offset that the laser heading observes.
  double heading_drift_sigma = 0.002;    // AHRS yaw random walk [rad/sqrt(s)]
  double heading_meas_sigma = 0.0035;    // AHRS yaw white noise + laser heading [rad]
  // A heading innovation beyond this (the AHRS off in a turn, or a wrong match turning the
  // laser heading) is not fused; 2 s of them restart the laser heading from the corrected one [rad].
  double heading_gate_rad = 0.0175;
  // Over the first this long of laser, the laser heading's start is taken as the mean of the
  // AHRS yaws (not the first one, which carries the AHRS's white noise) [s].
  double heading_init_s = 3.0;
  // The corrected heading, smoothed: propagated by the gyro and pulled to AHRS yaw + offset with
  // this time constant, so the AHRS yaw's white noise (0.2 deg a sample) stays out of the
  // attitude [s] (0: AHRS yaw + offset as it comes).
  double heading_smoothing_s = 0.3;
  // Laser position: the laser odometry's displacement since an anchor (the first scan, or the
  // first after a gap), rotated to NED by the corrected heading at the anchor and added to the
  // estimate there: the flow's velocity errors do not integrate into the position while the
  // laser matches. Off: one velocity per laser_window_s, as before.
  bool laser_position = true;
  double laser_position_min_sigma_m = 0.01;  // floor on its sigma [m]
  // This many consecutive gated positions re-anchor at the estimate (a wrong match is not
  // forced into the state) [count].
  int laser_reanchor_rejections = 20;
  double laser_force_max_m = 0.15;  // gated positions further off than this are never forced [m]
  // A gated streak with a jump of the chain in it (the innovation moved beyond the gate, on two
  // matches' covariance and the floor, from any within the last laser_jump_window_s: a match
  // that slid over a few scans, not the flow's scale pulling the state off) is never forced;
  // after laser_jump_reanchor_rejections of them that agree, the chain starts again from the
  // estimate [s], [count] (window 0: the previous position only, and the streak forced as before).
  double laser_jump_window_s = 0.25;
  int laser_jump_reanchor_rejections = 4;
  // A laser position's axis whose sigma since the anchor exceeds this carries no information
  // (the flow carries it); the first well matched scan after such a stretch re-anchors [m] (0: off).
  double laser_weak_sigma_m = 3.0;
  // Height from the ratio of laser to flow displacement over a window (the flow scales its
  // angular rate by the estimated height): one height measurement per window.
  bool laser_flow_height = true;
  double scale_window_s = 1.0;           // [s]
  double scale_min_distance_m = 0.3;     // flow displacement over the window at least this [m]
  double scale_height_min_sigma_m = 0.02;  // floor on the height measurement sigma [m]
  double scale_gate_chi2 = 10.83;
  int scale_force_after = 4;  // gated heights forced after this many in a row agree (0: never) [count]
  // The chain's error over a window relative to its displacement, beyond the matches' sigma (1 s
  // windows on the realistic twin's recorded flights: median 0.4-0.6 %, 90th percentile 1.3-2.9 %,
  // the matches claiming 0.07-0.13 %) [1].
  double scale_height_rel_sigma = 0.015;
  // A window whose height ratio is more uncertain than this (relative sigma) is skipped: the
  // laser does not see the motion along the flow's (a corridor the scans slide along) [1] (0: never).
  double scale_max_rel_sigma = 1.0;
  // That covariance overstates the error where the matches hold (50-fold along corridor_loop's
  // corridors) but grows where they slide: this fraction of its relative sigma joins the window's
  // (corridor_loop left seed 8: windows at 46 % of it read the height 9-14 % off, each at 2 %) [1].
  double scale_laser_sigma_fraction = 0.05;
  // A window is skipped when a laser position in it was gated as a jump (its innovation differs
  // from the one before beyond the gate). true: a steady gated offset (the flow's scale error
  // pulling the state off the laser) does not skip it; false: any gated position skips it.
  bool scale_steady_laser_offset = true;
  // Downward range (range/down: a ToF sensor, or laser beams deflected by a mirror): height above
  // the floor along the body's down axis, tilt-compensated; gated (a table or a sill under the
  // beam is skipped). Gated ranges are forced when range_force_after of them in a row agree
  // with each other and either the range has run without a step since the last accepted one (or
  // the first: no table came under it, the state's height is what moved) or it reads longer
  // than the state's height (furniture only shortens it).
  bool use_range = true;
  double range_min_sigma_m = 0.01;       // [m]
  double range_gate_chi2 = 10.83;
  double range_step_m = 0.08;            // a change between two ranges beyond this (and the climb) is a step [m]
  int range_force_after = 10;            // [count] (0: never forced)
  // While a range was accepted within this long, no laser/flow height is made: the range
  // measures the height itself, the laser/flow ratio only through the laser's matches [s] (0: both).
  double scale_skip_with_range_s = 0.5;
  // Barometer offset (bias filter, from the first height of a second source: the laser/flow
  // height, or range/down): a random walk for HVAC wander, temperature drift and doors.
  double baro_offset_noise = 0.004;      // [m^2/s] (1.5 Pa RMS wander, tau 8 s: 2 sigma^2 / tau)
  double baro_offset_sigma0_m = 0.1;     // initial [m]
  // Correlation time of the offset: 0 a random walk; > 0 first-order Gauss-Markov, its
  // stationary sigma sqrt(baro_offset_noise * tau / 2) (8 s: 0.126 m, the wander the noise was
  // derived from), until a range (ToF, mirror) is fused: from then a random walk [s].
  double baro_offset_tau_s = 8.0;
  // The floor (use_floor): the body's height standing on it (the landing gear) [m]; the
  // estimate never goes below it (at a tick reading lower, a height update to it with
  // floor_sigma_m and a zero climb rate: the baro's ground effect near the floor, a touchdown
  // seen late). A flight down
  // a stairwell or below the take-off floor needs it off.
  bool use_floor = false;
  double floor_height_m = 0.0;
  double floor_sigma_m = 0.02;
  double floor_sigma_mps = 0.02;  // the climb rate there (0) [m/s]
  // Flow climb rate: the body z velocity of flow/twist (the homography's translation along the
  // optical axis: the floor's expansion, scaled by the height) fused as the NED climb rate (bias
  // filter). It observes the height's changes, so the baro's offset is estimated from the first
  // one: the baro's wander (ventilation, doors) no longer moves the height where the laser/flow
  // height is not made (take-off, hover, landing).
  bool use_flow_climb = true;
  double climb_min_sigma_mps = 0.01;     // floor on its sigma [m/s]
  // The camera's mounting error (calibration) leaks the horizontal velocity into the body z one:
  // not used above this horizontal speed (the laser/flow height holds the height there), and
  // its sigma grows by climb_mount_sigma_rad times the speed below it.
  double climb_max_speed_mps = 0.3;      // [m/s]
  // ... except where neither a laser/flow height nor a range came for this long (a corridor the
  // scans slide along): there the leak is smaller than the baro's errors [s] (0: never).
  double climb_cruise_after_s = 3.0;
  // Nor where it climbs or descends faster than this [m/s]. The flow's velocity is the
  // expansion rate times our height: the update models that (a climb measures the height); a
  // plain w would keep the height's relative error through a climb (3 cm off at 0.1 m: 30 %).
  double climb_max_rate_mps = 1.0;
  double climb_mount_sigma_rad = 0.0175; // [rad] (1 deg)
  // The mount's leak calibrated in flight: while a laser/flow height or a range came within the
  // last second and the vehicle moves faster than climb_max_speed_mps, the climb rate's
  // difference from the estimate's (body z) is regressed on the flow's body velocity, forgetting
  // with climb_leak_tau_s; once the regression has climb_leak_min_excitation of (speed^2 x time)
  // along an axis, its leak along that axis is taken off every climb rate (cruise included)
  // [s] (0: off), [(m/s)^2 s].
  double climb_leak_tau_s = 60.0;
  double climb_leak_min_excitation = 1.0;
  double climb_gate_chi2 = 10.83;        // chi^2 1 dof 99.9 % (<= 0: off)
  // At rest on the floor (setAtRest: the flight manager's disarmed, armed and landed states,
  // sticks idle): a zero-velocity update at every tick with this sigma per axis, so the
  // velocity and position do not drift while the vehicle waits and the accelerometer bias is
  // observed there [m/s] (0: off).
  double at_rest_sigma_mps = 0.01;
};

/// One laser odometry message: the laser's mean velocity since the previous scan in its own
/// FLU frame (mounted level and yaw-aligned with the body), its covariance, and the laser
/// heading (ENU yaw of the laser odometry frame, only its changes are used) at stamp t.
struct LaserSample {
  double t = 0.0;
  Eigen::Vector2d velocity_flu = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  double yaw_enu = 0.0;
  double dt = 0.0;  // the interval the velocity spans [s] (<= 0: the gap to the previous sample)
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // base_link in the laser odometry frame [m]
  Eigen::Matrix2d position_covariance = Eigen::Matrix2d::Zero();  // accumulated over the keyframe chain [m^2]
  bool has_position = false;  // fuse the position (laser_position) or the windowed displacement
};

/// One downward range (sensor_msgs/Range along the body's down axis) [m] at stamp t.
struct RangeSample {
  double t = 0.0;
  double range_m = 0.0;
  double sigma_m = 0.0;  // <= 0: range_min_sigma_m
  double min_range_m = 0.0, max_range_m = 0.0;  // outside: not a height (no return)
  double offset_m = 0.0;  // the sensor's origin below the body origin, along the body's down axis [m]
};

/// One AHRS sample: attitude of the FRD body in NED, specific force and rates in FRD
/// (common/imu_sample.h, the type the simulator's AHRS makes).
using uav_indoor_nav::ImuSample;

/// One flow velocity: the FRD body's horizontal body-axis velocity (x, y) [m/s] at stamp t (the
/// middle of the frame interval), with covariance (zero matrix: not given).
struct FlowSample {
  double t = 0.0;
  Eigen::Vector2d velocity_frd = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  double climb_frd = 0.0;  // body z velocity (FRD, down) [m/s]
  double climb_var = 0.0;  // its variance [(m/s)^2] (<= 0: not measured)
};

enum class InputStatus {
  kAccepted,             // stored (baro/flow buffered; IMU accumulated)
  kRejectedNonFinite,    // NaN/inf or physically impossible value (pressure <= 0, zero quaternion)
  kRejectedNonPositiveDt,// same stamp as the previous sample of that sensor
  kRejectedBackwards,    // stamp earlier than the previous sample of that sensor
  kRejectedTooOld,       // stamp older than the kept history
};

struct EstimatorCounters {
  std::uint64_t imu = 0, baro = 0, flow = 0, ticks = 0;
  std::uint64_t non_finite = 0, non_positive_dt = 0, backwards = 0, too_old = 0, resets = 0;
  std::uint64_t imu_gaps = 0;  // intervals over 3 times the usual (samples lost), below max_gap_s
  std::uint64_t baro_gate_rejections = 0, flow_gate_rejections = 0;
  std::uint64_t baro_forced = 0, flow_forced = 0;
  std::uint64_t laser = 0, laser_gaps = 0, laser_gate_rejections = 0, laser_forced = 0;
  std::uint64_t scale_heights = 0, scale_gate_rejections = 0, scale_forced = 0, heading_rejections = 0;
  std::uint64_t laser_anchors = 0, range = 0, range_out_of_limits = 0, range_gate_rejections = 0;
  std::uint64_t range_forced = 0;
  std::uint64_t scale_skipped_range = 0, scale_skipped_laser_gated = 0;  // laser/flow windows not used
  std::uint64_t scale_skipped_weak = 0;  // the laser's displacement too uncertain along the flow's
  std::uint64_t laser_weak_positions = 0;  // laser positions fused along their strong axis only
  std::uint64_t laser_weak_reanchors = 0;  // re-anchored at a good match after a weak stretch
  std::uint64_t laser_position_forced = 0;  // gated laser positions fused, widened (a steady offset)
  std::uint64_t laser_jump_reanchors = 0;   // re-anchored after a jump of the chain
  std::uint64_t at_rest_updates = 0;  // zero-velocity updates (ticks at rest)
  std::uint64_t climb = 0, climb_gate_rejections = 0;  // flow climb rates (never forced)
  std::uint64_t climb_skipped_moving = 0;
  std::uint64_t floor_constraints = 0;  // ticks at which the estimate read below the floor  // not used: faster than climb_max_speed_mps or climb_max_rate_mps
};

/// The state at a tick, NED/FRD.
struct EstimatorOutput {
  double t = 0.0;
  Eigen::Vector3d position_ned = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ned = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_frd = Eigen::Vector3d::Zero();
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d velocity_covariance = Eigen::Matrix3d::Zero();
  Eigen::Quaterniond q_ned_frd = Eigen::Quaterniond::Identity();  // latest AHRS attitude
  Eigen::Vector3d angular_velocity_frd = Eigen::Vector3d::Zero();
  double heading_offset = 0.0;      // laser correction added to the AHRS yaw (NED) [rad]
  double heading_variance = 0.0;    // of the corrected heading [rad^2]
  double flow_scale = 1.0;          // last laser/flow displacement ratio (1: none yet)
  double baro_offset = 0.0;         // estimated baro offset (NED z) [m]
  Eigen::Vector2d climb_leak = Eigen::Vector2d::Zero();  // climb-rate leak per body (x, y) speed [m/s per m/s]
  double baro_offset_variance = 0.0;
};

class StateEstimator {
 public:
  explicit StateEstimator(const EstimatorConfig& config = {});

  /// Changes the configuration; a different filter type, rate or P0 source resets the filter.
  void setConfig(const EstimatorConfig& config);
  const EstimatorConfig& config() const { return cfg_; }
  /// Back to the state before the first sample (P0 re-estimated unless fixed).
  void reset();
  /// Takes P0 again from the next baro_init_samples pressures (vehicle at rest).
  void recalibrateBaro();

  struct ImuResult {
    InputStatus status = InputStatus::kAccepted;
    bool tick = false;   // a filter cycle ran; output() holds the state at the tick
    bool reset = false;  // the filter was reset by a time jump before this sample
    double gap = 0.0;    // > 0: the IMU interval before this sample was a gap (samples lost) [s]
  };
  ImuResult addImu(const ImuSample& s);
  InputStatus addBaro(double t, double pressure_pa);
  InputStatus addFlow(const FlowSample& s);
  InputStatus addLaser(const LaserSample& s);
  InputStatus addRange(const RangeSample& s);
  /// The vehicle stands still on the floor from the next tick on (true) or may move (false).
  void setAtRest(bool at_rest) { at_rest_ = at_rest; }
  bool atRest() const { return at_rest_; }

  bool initialized() const { return initialized_; }
  const EstimatorOutput& output() const { return out_; }
  const EstimatorCounters& counters() const { return counters_; }
  bool baroCalibrated() const { return baro_ref_.calibrated(); }
  double p0() const { return baro_ref_.p0(); }
  /// Stamp of the last accepted flow sample (-inf if none).
  double lastFlowTime() const { return last_flow_t_; }
  double lastImuTime() const { return last_imu_t_; }
  /// Negative log-likelihood of the fused innovations, sum of (d^2 + log det S) over the
  /// accepted updates since the last reset (used to identify Q from logs), and their count.
  double innovationNll() const { return nll_; }
  std::uint64_t innovationCount() const { return nll_count_; }

 private:
  enum class Kind { kBaro, kFlow, kLaser, kHeight, kLaserPosition, kRange, kAtRest, kClimb };
  enum class Decision { kNone, kAccepted, kForced, kGated, kInvalid };
  struct Measurement {
    Kind kind;
    double t;
    double z = 0.0;                 // baro, height: NED z [m]
    double var = 0.0;               // height: variance [m^2]
    double h_used = 0.0;            // climb: the height the flow scaled it by [m] (0: unknown)
    Eigen::Vector2d v = Eigen::Vector2d::Zero();  // flow: FRD body (x, y) [m/s]
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    // Laser position: the covariance of its change from a position a few scans before (two
    // matches and the floor, not the chain's covariance since the anchor, which they share).
    Eigen::Matrix2d step_cov = Eigen::Matrix2d::Zero();
    Eigen::Matrix3d r_ned_frd = Eigen::Matrix3d::Identity();  // attitude at the stamp
    Decision decision = Decision::kNone;
    double nll = 0.0;  // this measurement's share of nll_
    bool in_nll = false;
  };
  // Consecutive gated innovations of a scalar measurement, and how many of them agree with the
  // one before (their difference within the gate on 2 R): a streak long enough says the state
  // is what is wrong.
  struct GatedStreak {
    int rejections = 0, agreeing = 0;
    double nu = 0.0;  // the last gated innovation
    /// One more gated innovation; it extends the streak only if `counts`. Returns its length.
    int add(double nu_new, double var, double gate, bool counts = true) {
      const bool agrees = rejections > 0 && (nu_new - nu) * (nu_new - nu) / (2.0 * var) <= gate;
      nu = nu_new;
      ++rejections;
      agreeing = agrees && counts ? agreeing + 1 : 0;
      return agreeing + 1;
    }
    void reset() { rejections = agreeing = 0; }
  };
  struct Snapshot {
    PaperKalmanFilter paper;
    BiasKalmanFilter bias;
    int baro_rejections = 0, flow_rejections = 0;  // consecutive gate rejections
    int baro_agreeing = 0, flow_agreeing = 0;      // of which agree with the one before
    double baro_nu = 0.0;                          // last gated innovations
    Eigen::Vector2d flow_nu = Eigen::Vector2d::Zero();
    int laser_rejections = 0, laser_agreeing = 0;
    Eigen::Vector2d laser_nu = Eigen::Vector2d::Zero();
    int laser_position_rejections = 0;  // consecutive
    Eigen::Vector2d laser_position_nu = Eigen::Vector2d::Zero();  // the last laser position's innovation
    bool have_laser_position_nu = false;
    // The laser positions' recent innovations (a ring, the newest at laser_nu_head - 1), and
    // whether the current gated streak began with (or met) a jump of the chain.
    std::array<std::pair<double, Eigen::Vector2d>, 32> laser_nu_ring{};  // 0.8 s at 40 Hz
    int laser_nu_count = 0, laser_nu_head = 0;
    bool laser_streak_jumped = false;
    GatedStreak height, range;  // laser/flow heights, ranges
    bool have_range = false, range_chain = false;  // range_chain: no step since the last accepted range
    double range_z = 0.0, range_t = 0.0;           // the previous range (NED z) and its stamp
  };
  struct Interval {
    double t0, t1;
    Eigen::Vector3d accel_ned;
    Eigen::Matrix3d r_ned_frd;
    Snapshot start;
    std::vector<Measurement> meas;  // sorted by stamp, t0 < t <= t1
  };

  void initialize(double t);
  void tick(double t_tick);
  bool runInterval(Interval& iv);  // true: the floor constraint acted at its end
  bool predict(double dt, const Eigen::Vector3d& a, const Eigen::Matrix3d& r);
  void fuse(Measurement& m);
  void setDecision(Measurement& m, Decision d);
  void finishFuse(Measurement& m, UpdateStatus st, double gate);
  Eigen::Matrix3d attitudeAt(double t) const;
  Eigen::Vector3d accelNed(const ImuSample& s) const;
  void makeOutput(double t);
  bool laserActive() const { return cfg_.use_laser && cfg_.filter == FilterType::kBias; }
  double rawYawAt(double t) const;
  double rawYawFit(double t) const;
  ProcessNoise biasNoise() const;
  void enableBaroOffset();
  void calibrateClimbLeak(const FlowSample& s, bool learn);  // climb_leak_tau_s
  void applyBiasNoise();  // biasNoise() into the filter now and in the kept history
  void anchorLaser(const LaserSample& s);
  Eigen::Vector2d laserDisplacementNed(const LaserSample& s) const;
  Eigen::Matrix2d laserToNed() const;
  static Eigen::Matrix2d relativeCovariance(const LaserSample& a, const Eigen::Matrix2d& a_match, const LaserSample& b);
  Eigen::Vector2d flowDisplacementAt(double t) const;
  void scaleFromWindows();
  double publishedHeightAt(double t) const;

  EstimatorConfig cfg_;
  double period_;
  BaroReference baro_ref_;
  Snapshot now_;  // the filters (only the selected one is run) at t_last_tick_
  std::deque<Interval> history_;
  std::vector<Measurement> pending_;
  std::deque<std::pair<double, Eigen::Quaterniond>> attitudes_;
  bool initialized_ = false;
  double t_last_tick_ = 0.0, next_tick_ = 0.0, t_start_ = 0.0;  // [s]
  // Trapezoidal integral of the NED acceleration since the last tick.
  Eigen::Vector3d accel_integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_accel_ned_ = Eigen::Vector3d::Zero();
  double last_imu_t_, last_baro_t_, last_flow_t_;
  double imu_dt_ = 0.0;  // usual IMU interval (running mean of the regular ones) [s]
  ImuSample last_imu_;
  EstimatorOutput out_;
  EstimatorCounters counters_;
  double nll_ = 0.0;
  std::uint64_t nll_count_ = 0;
  // Heading offset (scalar filter) and the laser heading it is observed by.
  std::deque<std::pair<double, double>> raw_yaw_;  // (t, AHRS NED yaw)
  double heading_offset_ = 0.0, heading_var_ = 0.0, heading_t_ = 0.0;
  int heading_gated_ = 0;  // consecutive gated heading innovations
  bool have_smooth_yaw_ = false;
  double smooth_yaw_ = 0.0, smooth_yaw_t_ = 0.0;  // corrected heading (NED), smoothed
  double heading_init_sum_ = 0.0, heading_init_t0_ = 0.0;
  int heading_init_n_ = 0;  // samples in the initial heading mean; -1: done
  bool have_laser_ = false;
  LaserSample last_laser_;
  double laser_heading_ = 0.0;  // NED
  std::vector<LaserSample> laser_window_;  // samples since the window start (first = start)
  std::deque<std::pair<double, double>> heights_;  // (tick, height up) as published
  double last_range_ok_t_ = -1e9;       // stamp of the last accepted or forced range [s]
  // The climb rate's mount leak (climb_leak_tau_s): sums of u u^T dt and u r dt, u the flow's
  // body velocity, r its climb rate minus the estimate's; the leak taken off.
  Eigen::Matrix2d leak_uu_ = Eigen::Matrix2d::Zero();
  Eigen::Vector2d leak_ur_ = Eigen::Vector2d::Zero();
  double leak_t_ = -1.0;
  Eigen::Vector2d climb_leak_ = Eigen::Vector2d::Zero();
  double last_scale_height_t_ = -1e9;   // end of the last window that gave a laser/flow height [s]
  std::deque<double> laser_gated_t_;    // stamps of gated laser positions (recent)
  // Laser anchor: stamp, laser pose there, estimate there, corrected NED heading there.
  double anchor_heading_ = 0.0;
  LaserSample anchor_laser_;
  Eigen::Vector2d anchor_p_ = Eigen::Vector2d::Zero();
  bool reanchor_ = false;
  bool offset_on_ = false;  // the baro offset is estimated (a second height source has spoken)
  bool range_seen_ = false;  // a range has been fused: the offset is a random walk from then
  // Flow displacement (NED, horizontal) integrated at the flow stamps, and laser windows
  // (start, end stamp, NED laser displacement) waiting for the flow to reach their end.
  std::deque<std::pair<double, Eigen::Vector2d>> flow_path_;
  struct ScaleWindow {
    double t0, t1;
    Eigen::Vector2d d_laser;
    Eigen::Matrix2d cov_laser;  // of d_laser, NED [m^2]
  };
  std::deque<ScaleWindow> scale_windows_;
  LaserSample scale_start_;
  bool have_scale_start_ = false;
  // The own match covariance of the anchor's and the scale window start's scans, odometry frame
  // (half their increment covariances): the keyframe chain's covariance does not grow between
  // two scans matched to one keyframe, their matches' errors are still there [m^2].
  Eigen::Matrix2d anchor_match_cov_ = Eigen::Matrix2d::Zero(), scale_start_match_cov_ = Eigen::Matrix2d::Zero();
  double flow_scale_ = 1.0;
  bool at_rest_ = false;
};

}  // namespace estimator
}  // namespace uav_indoor_nav
