// Images held until the IMU covers their stamps, with a bounded wait, released in stamp order
// (issue 18). A camera is stamped at exposure and delivered tens of ms later; an AHRS delivers
// late and in bursts. A frame is released when
//   - covered:  the newest IMU sample is at or after its stamp (attitude interpolated), or
//   - at stamp: it arrived, and is looked at, while the clock has not yet passed its stamp, so
//               no IMU sample after it can exist yet (a lock-stepped simulator publishes the image at its stamp and
//               the IMU after it); the attitude is carried on from the newest sample by the gyro,
//               within the extrapolation limit, as before;
//   - timed out: an image stamped more than max_wait_s after it has arrived (the camera's
//               clock moved on) and the ROS clock has run max_wait_s since its arrival (so a
//               burst of images that overtook the IMU in transport does not count as time);
//               or max_wait_wall_s of wall time passed since its arrival (the streams or the
//               clock stopped); or the queue is full. The flow then uses the attitude only if
//               it lies within the extrapolation limit of the newest sample, else refuses it.
// A frame stamped at or before one already released is refused at once. ROS-free, header-only;
// T is the image (a shared pointer to the message in the nodelet, so the wait copies nothing).
#pragma once

#include <cstddef>
#include <deque>
#include <iterator>
#include <limits>
#include <string>

namespace uav_indoor_nav {
namespace flow {

enum class Release { kCovered = 0, kAtStamp, kTimedOut };
inline const char* releaseName(Release r) {
  switch (r) {
    case Release::kCovered: return "covered";
    case Release::kAtStamp: return "at stamp";
    case Release::kTimedOut: return "timed out";
  }
  return "?";
}

struct FrameQueueConfig {
  double max_wait_s{0.1};        ///< stamp time a frame may wait for the IMU [s]
  double max_wait_wall_s{0.5};   ///< wall-time safety net when no newer image arrives [s]
  double max_extrapolation_s{0.02};  ///< how far past the newest IMU sample "at stamp" may go
  std::size_t max_frames{10};    ///< frames held at most; the oldest is released when full
};

template <class T>
class FrameQueue {
 public:
  struct Frame {
    double stamp{0.0};         ///< image stamp on the IMU's clock (time offset applied) [s]
    double arrival_clock{0.0}; ///< ROS clock at arrival (sim time in a simulation) [s]
    double arrival_wall{0.0};  ///< wall clock at arrival [s]
    T data{};
  };
  enum class Push { kQueued = 0, kNotAfterReleased, kDuplicate };

  explicit FrameQueue(const FrameQueueConfig& cfg = FrameQueueConfig()) : cfg_(cfg) {}
  void setConfig(const FrameQueueConfig& cfg) { cfg_ = cfg; }
  const FrameQueueConfig& config() const { return cfg_; }

  /// Queues a frame in stamp order; refuses one not after the last released or already held.
  Push push(const Frame& f) {
    if (have_released_ && !(f.stamp > last_released_)) return Push::kNotAfterReleased;
    auto it = frames_.begin();
    while (it != frames_.end() && it->stamp < f.stamp) ++it;
    if (it != frames_.end() && it->stamp == f.stamp) return Push::kDuplicate;
    frames_.insert(it, f);
    if (f.stamp > newest_stamp_) newest_stamp_ = f.stamp;
    return Push::kQueued;
  }

  /// The oldest frame, if it may go now. imu_newest: stamp of the newest IMU sample (or
  /// -inf); clock_now: ROS clock [s]; wall_now: wall clock [s]. Frames come out in stamp
  /// order only.
  bool pop(double imu_newest, double clock_now, double wall_now, Frame* out, Release* why) {
    if (frames_.empty()) return false;
    const Frame& h = frames_.front();
    if (imu_newest >= h.stamp) {
      *why = Release::kCovered;
    } else if (h.arrival_clock <= h.stamp && clock_now <= h.stamp &&
               h.stamp - imu_newest <= cfg_.max_extrapolation_s) {
      *why = Release::kAtStamp;
    } else if ((newest_stamp_ - h.stamp > cfg_.max_wait_s &&
                clock_now - h.arrival_clock > cfg_.max_wait_s) ||
               wall_now - h.arrival_wall > cfg_.max_wait_wall_s ||
               frames_.size() > cfg_.max_frames) {
      *why = Release::kTimedOut;
    } else {
      return false;
    }
    *out = h;
    frames_.pop_front();
    have_released_ = true;
    last_released_ = out->stamp;
    return true;
  }

  bool empty() const { return frames_.empty(); }
  std::size_t size() const { return frames_.size(); }
  /// Stamp of the last frame released, if any.
  bool lastReleased(double* t) const {
    if (have_released_) *t = last_released_;
    return have_released_;
  }
  void clear() {
    frames_.clear();
    have_released_ = false;
    newest_stamp_ = -std::numeric_limits<double>::infinity();
  }

 private:
  FrameQueueConfig cfg_;
  std::deque<Frame> frames_;
  bool have_released_{false};
  double last_released_{0.0};
  double newest_stamp_{-std::numeric_limits<double>::infinity()};
};

}  // namespace flow
}  // namespace uav_indoor_nav
