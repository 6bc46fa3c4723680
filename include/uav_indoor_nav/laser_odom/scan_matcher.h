// Laser scan-matching odometry: each 2D scan is matched against a recent keyframe by a
// point-to-line ICP (Gauss-Newton on Eigen), giving the relative pose (x, y, yaw) with a
// covariance from the match Hessian, so a featureless corridor reports its weak axis as weak.
// ROS-free; frames are the laser's own (x forward, y left, yaw CCW, REP-103), levelled with
// the AHRS roll/pitch and de-skewed with the gyro rate over the sweep.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace uav_indoor_nav {
namespace laser_odom {

/// A 2D rigid motion (x, y [m], yaw [rad]).
struct Pose2 {
  double x = 0.0, y = 0.0, yaw = 0.0;
  Eigen::Vector2d t() const { return {x, y}; }
  Eigen::Matrix2d R() const;
  Pose2 operator*(const Pose2& b) const;  // composition: this then b (b in this frame)
  Pose2 inverse() const;
  Eigen::Vector2d apply(const Eigen::Vector2d& p) const { return R() * p + t(); }
};
/// Angle wrapped to (-pi, pi].
double wrapAngle(double a);

/// One scan as the laser gives it: ranges [m] (non-finite or outside [range_min, range_max]
/// = no return), beam i at angle_min + i * angle_increment [rad], measured at
/// stamp + i * time_increment [s].
struct Scan {
  double stamp = 0.0;
  double angle_min = 0.0, angle_increment = 0.0, time_increment = 0.0;
  double range_min = 0.1, range_max = 30.0;
  std::vector<float> ranges;
  // Motion during the sweep, for de-skewing: yaw rate [rad/s] from the IMU, velocity [m/s] of
  // the laser in its own frame (e.g. from the previous matches); roll/pitch [rad] of the laser
  // at the stamp, to level the points.
  double yaw_rate = 0.0;
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
  double roll = 0.0, pitch = 0.0;
  // Height of the laser above the floor [m] (e.g. the estimate's), NaN if unknown: a scanner
  // pitched or rolled in flight sees the floor ahead of it, a line that moves with the tilt, not
  // with the vehicle; its points are dropped (MatcherConfig::floor_margin_m).
  double floor_below_m = std::numeric_limits<double>::quiet_NaN();
  // The vehicle's horizontal velocity in the laser frame from elsewhere (the state estimate) [m/s],
  // NaN if none: where the previous match was degenerate, the match's guess along that weak axis
  // (the match keeps its guess there, so without it a chain that stalled along a wall stays
  // stalled, and the far wall that would end the degeneracy is never associated again).
  Eigen::Vector2d prior_velocity = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  // The laser's origin in the body (base_link) frame, in the laser's own axes [m]: the odometry
  // reports the body's motion, the laser's with this lever arm, tilted by roll/pitch, taken out
  // (a laser 0.1 m above the body pitching +-8 deg moves +-14 mm more than the body; in a 0.3 m
  // shuttle that made the laser's displacement 5 % short).
  Eigen::Vector3d lever_arm = Eigen::Vector3d::Zero();
  // The laser's axes in the body's (R_base_laser, from TF): the points are turned by it before
  // the levelling, so that matches, poses and velocities are in the body's levelled axes (a laser
  // mounted upside down, yawed or tilted on its bracket). Identity: a level, yaw-aligned mount
  // (the points stay in the laser's own axes).
  Eigen::Matrix3d mount_rotation = Eigen::Matrix3d::Identity();
};

/// Where the body lies from the laser, horizontally in the levelled laser frame: -[R_tilt l]_xy.
Eigen::Vector2d bodyFromLaser(const Eigen::Vector3d& lever_arm, double roll, double pitch);

struct MatcherConfig {
  double range_sigma_m = 0.01;         // laser range noise, the floor of the residual sigma [m]
  int min_points = 80;                 // fewer valid points (or matched points): no match
  double max_match_distance_m = 0.3;   // association gate at the first iteration [m]
  double min_match_distance_m = 0.05;  // ... shrinking to this [m]
  int max_iterations = 20;
  double convergence_m = 1e-5;         // stop when the step is below this [m] (and rad)
  int search_half_width = 6;           // angular bins searched either side of the projected bin
  double normal_max_gap_m = 0.15;      // neighbours further than this (plus 2% of range) break a line
  double normal_min_planarity = 0.9;   // 1 - (small eigenvalue / large): line-like neighbourhood
  double huber_k = 2.0;                // Huber threshold in residual sigmas
  // A scan point with a line normal is associated only with reference points whose normal is
  // within this angle of its own [rad] (pi: any). A wall's end where the field of view cuts it
  // moves with the vehicle; slid onto the wall round a corner it held a chain still.
  double max_normal_angle_rad = M_PI / 4.0;
  // Levelled points lower than this above the floor (Scan::floor_below_m) are floor hits [m].
  double floor_margin_m = 0.25;
  // A translation axis whose standard deviation exceeds this is degenerate (e.g. along a corridor).
  double degenerate_sigma_m = 0.05;
  double max_sigma_m = 10.0;           // covariance cap of a degenerate axis [m]
  // The Hessian sees the associations of the optimum only. Along each principal translation
  // axis the scan is also shifted by +-this and re-associated: where the cost rises less than
  // the Hessian says (bumps of a wall, chair legs, a door jamb that the points slide off), the
  // information along that axis is the measured rise [m] (0: Hessian only, the default: the
  // flights were not better with it, docs/laser_odometry.md).
  double profile_step_m = 0.0;
  double max_sigma_rad = 1.0;          // [rad]
};

struct KeyframeConfig {
  // Every switch adds one match's error to the chain: few switches, as far as the overlap allows.
  double max_distance_m = 2.0;    // new keyframe after this translation from it [m]
  double max_angle_rad = 0.52;    // ... or this rotation (30 deg) [rad]
  // ... or when fewer than this fraction of points matched (0.6 switched on nearly every scan
  // in the office's clutter, whose dots and edges have no line normal to match)
  double min_overlap = 0.4;
  double max_age_s = 20.0;        // ... or after this long [s]
  // The switch's relative pose as the mean of the match both ways (the new scan against the
  // keyframe and the keyframe against the new scan): a scan's noise enters the chain as query
  // and as reference alike, and the two nearly cancel along the chain.
  bool symmetric = true;
};

/// Points ready for matching: levelled, de-skewed, with line normals (zero when a point has no
/// line-like neighbourhood) and a bearing lookup table.
class PreparedScan {
 public:
  PreparedScan() = default;
  /// line_index: also build the bearing bins (needed of a reference only).
  PreparedScan(const Scan& scan, const MatcherConfig& cfg, bool line_index = true);
  void buildLineIndex(const MatcherConfig& cfg);
  bool indexed() const { return indexed_; }
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  const std::vector<Eigen::Vector2d>& normals() const { return normals_; }
  std::size_t size() const { return points_.size(); }
  /// Index of the point nearest to p among those with a normal whose bearing lies within
  /// half_width bins of p's, or -1; *d2 is the squared distance. With a non-zero normal (unit),
  /// only points whose normal has a dot product of at least min_cos with it.
  int nearest(const Eigen::Vector2d& p, int half_width, double* d2, const Eigen::Vector2d& normal = Eigen::Vector2d::Zero(),
              double min_cos = -1.0) const;
  double stamp() const { return stamp_; }
  /// Returns dropped as floor hits (Scan::floor_below_m).
  std::size_t floorPoints() const { return floor_points_; }
  /// Why the scan could not be used (empty when fine).
  const std::string& problem() const { return problem_; }

 private:
  void fitNormals(const MatcherConfig& cfg);
  std::vector<Eigen::Vector2d> points_, normals_;
  std::vector<std::vector<int>> bins_;  // bearing bins -> points with normals
  std::vector<int> beam_;               // beam index of each point
  double angle_increment_ = 0.0;
  bool indexed_ = false;
  double bin_width_ = 0.0;
  double stamp_ = 0.0;
  std::size_t floor_points_ = 0;
  std::string problem_;
};

enum class MatchStatus { kOk, kDegenerate, kTooFewPoints, kNotConverged, kBadInput };
std::string toString(MatchStatus s);

struct MatchResult {
  MatchStatus status = MatchStatus::kBadInput;
  Pose2 pose;                                           // scan in the reference frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // of (x, y, yaw)
  int matched = 0;           // inlier associations at the last iteration
  int iterations = 0;
  double residual_m = 0.0;   // RMS point-to-line residual of the inliers [m]
  double overlap = 0.0;      // matched / usable points of the scan
  double weakest_sigma_m = 0.0;  // largest translation standard deviation [m]
  Eigen::Vector2d weakest_axis = Eigen::Vector2d::UnitX();  // ... along this axis (reference frame, unit)
  // Cost profile / Hessian along the weaker translation axis (1: as the Hessian says; small:
  // the associations slide, the covariance was widened by its inverse).
  double profile_ratio = 1.0;
  bool usable() const { return status == MatchStatus::kOk || status == MatchStatus::kDegenerate; }
};

/// Point-to-line ICP of `scan` against `reference` from the initial guess (scan in the
/// reference frame). Degenerate axes keep the guess (the Hessian is regularised) and get a
/// large, capped variance.
MatchResult matchScans(const PreparedScan& reference, const PreparedScan& scan, const Pose2& guess,
                       const MatcherConfig& cfg);

/// What one scan gave the odometry.
struct OdometryStep {
  MatchStatus status = MatchStatus::kBadInput;
  double stamp = 0.0;
  // The body in the odometry frame (the first scan's levelled laser frame; Scan::lever_arm).
  Pose2 pose;
  Eigen::Matrix3d pose_covariance = Eigen::Matrix3d::Zero();
  bool has_increment = false; // increment is the motion since the previous scan (which was matched)
  Pose2 increment;            // the body at this scan in its frame at the previous scan
  Eigen::Matrix3d increment_covariance = Eigen::Matrix3d::Zero();
  double dt = 0.0;            // stamp - previous scan's stamp [s]
  bool new_keyframe = false;  // this scan became the keyframe
  int keyframes = 0;          // keyframes so far
  MatchResult match;
  std::size_t floor_points = 0;  // returns dropped as floor hits (Scan::floor_below_m)
  std::string message;        // empty when fine, else why no increment
};

/// Keyframe odometry: matches every scan against the current keyframe (guess: the previous
/// relative pose advanced by the last increment, along a weak axis of the previous match by
/// Scan::prior_velocity when given), switches keyframe on distance, angle, overlap
/// or age. After a failed scan the next usable one starts a new keyframe and the odometry pose
/// is carried on with the last velocity, its covariance grown (no increment reported). Matches
/// and keyframes are the laser's; the reported pose and increment are the body's (the lever arm
/// adds |l| times the attitude error, ~1 mm at 0.1 m, to their covariance, left out).
class LaserOdometry {
 public:
  explicit LaserOdometry(const MatcherConfig& m = {}, const KeyframeConfig& k = {});
  OdometryStep addScan(const Scan& scan);
  void reset();
  const MatcherConfig& matcherConfig() const { return mcfg_; }
  const KeyframeConfig& keyframeConfig() const { return kcfg_; }
  /// Laser velocity in its own frame from the last increment [m/s] (zero if none).
  Eigen::Vector2d velocity() const { return velocity_; }

 private:
  MatcherConfig mcfg_;
  KeyframeConfig kcfg_;
  bool has_keyframe_ = false;
  PreparedScan keyframe_;
  Pose2 keyframe_pose_;                 // keyframe in the odometry frame
  Eigen::Matrix3d keyframe_cov_ = Eigen::Matrix3d::Zero();
  Pose2 last_rel_;                      // previous scan in the keyframe frame
  Eigen::Matrix3d last_rel_cov_ = Eigen::Matrix3d::Zero();
  Pose2 last_increment_;
  bool last_matched_ = false;           // the previous scan was matched (or is the keyframe)
  double last_stamp_ = 0.0;
  Pose2 last_pose_;
  Eigen::Matrix3d last_pose_cov_ = Eigen::Matrix3d::Zero();
  Eigen::Vector2d velocity_ = Eigen::Vector2d::Zero();
  bool last_weak_ = false;              // the previous match was degenerate along...
  Eigen::Vector2d weak_axis_ = Eigen::Vector2d::UnitX();  // ...this axis (unit, the previous scan's frame)
  double yaw_rate_ = 0.0;
  int keyframes_ = 0;
  bool started_ = false;
  // The previous scan (matched, not the keyframe): the keyframe a failed match falls back to.
  bool has_previous_ = false;
  PreparedScan previous_;
  OdometryStep addLaserScan(const Scan& scan);  // the step of the laser itself
  Eigen::Vector2d last_body_offset_ = Eigen::Vector2d::Zero();  // bodyFromLaser at the previous scan
  Pose2 last_body_pose_;
  /// scan (its line index built here) becomes the keyframe at pose, cov.
  void makeKeyframe(PreparedScan&& scan, const Pose2& pose, const Eigen::Matrix3d& cov);
};

/// Covariance of a * b given independent covariances of a and b (first-order).
Eigen::Matrix3d composeCovariance(const Pose2& a, const Eigen::Matrix3d& ca, const Pose2& b,
                                  const Eigen::Matrix3d& cb);

}  // namespace laser_odom
}  // namespace uav_indoor_nav
