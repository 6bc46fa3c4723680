#include "uav_indoor_nav/simulator/sensors.h"
#include "uav_indoor_nav/common/yaml_file.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <mrpt/img/CImage.h>
#include <mrpt/img/TCamera.h>
#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/math/CMatrixFixed.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/opengl/CFBORender.h>
#include <mrpt/opengl/COpenGLScene.h>
#include <mrpt/opengl/CSetOfTexturedTriangles.h>
#include <mrpt/opengl/CSetOfTriangles.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/estimator/baro_height.h"

namespace uav_indoor_nav {
namespace simulator {

// ================================================================ laser
struct LaserSimulator::Impl {
  mrpt::obs::CObservation2DRangeScan scan;
};

LaserSimulator::LaserSimulator(const World& world, const LaserConfig& cfg)
    : world_(world), cfg_(cfg), rng_(cfg.seed), impl_(std::make_shared<Impl>()) {
  if (cfg_.beams < 2 || !(cfg_.fov > 0.0) || !(cfg_.range_max > cfg_.range_min))
    throw std::invalid_argument("LaserSimulator: needs beams >= 2, fov > 0, range_max > range_min");
  impl_->scan.aperture = static_cast<float>(cfg_.fov);
  impl_->scan.rightToLeft = true;
  impl_->scan.maxRange = static_cast<float>(cfg_.range_max);
  impl_->scan.sensorPose = mrpt::poses::CPose3D();
}

void LaserSimulator::scan(const Pose2D& pose, std::vector<float>& ranges) {
  auto& s = impl_->scan;
  // The MRPT grid's frame is the map shifted by the map origin (see World::gridMap()).
  const mrpt::poses::CPose2D p(pose.x - world_.originX(), pose.y - world_.originY(), pose.yaw);
  world_.gridMap().laserScanSimulator(s, p, 0.6f, static_cast<size_t>(cfg_.beams), 0.0f);
  ranges.resize(static_cast<size_t>(cfg_.beams));
  std::normal_distribution<float> noise(0.0f, static_cast<float>(cfg_.range_sigma));
  const float inf = std::numeric_limits<float>::infinity();
  for (size_t i = 0; i < ranges.size(); ++i) {
    float r = s.getScanRange(i);
    if (!s.getScanRangeValidity(i)) {
      ranges[i] = inf;
      continue;
    }
    r = static_cast<float>(refineHit(pose, angleMin() + i * angleIncrement(), r));
    if (cfg_.noise) r += noise(rng_);
    ranges[i] = r > cfg_.range_max ? inf : (r < cfg_.range_min ? -inf : r);
  }
}

double LaserSimulator::walk(double x, double y, double a, double t, double t_end, bool* x_face) const {
  const double res = world_.resolution(), dx = std::cos(a), dy = std::sin(a);
  const double gx = (x - world_.originX()) / res, gy = (y - world_.originY()) / res;
  const cv::Mat& cells = world_.cells();
  auto blocked = [&](int cx, int cy) {
    if (cx < 0 || cy < 0 || cx >= cells.cols || cy >= cells.rows) return true;
    return cells.at<unsigned char>(cells.rows - 1 - cy, cx) != static_cast<unsigned char>(Cell::Free);
  };
  const double px = gx + dx * t / res, py = gy + dy * t / res;
  int cx = static_cast<int>(std::floor(px)), cy = static_cast<int>(std::floor(py));
  const double inf = std::numeric_limits<double>::infinity();
  if (blocked(cx, cy)) return t;
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const double tdx = std::abs(dx) > 1e-12 ? res / std::abs(dx) : inf, tdy = std::abs(dy) > 1e-12 ? res / std::abs(dy) : inf;
  double tx = std::abs(dx) > 1e-12 ? t + ((sx > 0 ? (cx + 1 - px) : (px - cx)) * res) / std::abs(dx) : inf;
  double ty = std::abs(dy) > 1e-12 ? t + ((sy > 0 ? (cy + 1 - py) : (py - cy)) * res) / std::abs(dy) : inf;
  while (true) {
    bool xf;
    if (tx < ty) {
      t = tx, tx += tdx, cx += sx, xf = true;
    } else {
      t = ty, ty += tdy, cy += sy, xf = false;
    }
    if (t > t_end) return inf;
    if (blocked(cx, cy)) {
      if (x_face) *x_face = xf;
      return t;
    }
  }
}

void LaserSimulator::scan3d(const Eigen::Isometry3d& T, const LaserRealism& r, std::mt19937& rrng,
                            std::vector<float>& ranges) {
  const Eigen::Vector3d o = T.translation();
  const double yaw = frames::matrixYaw(T.linear());
  // The level scan at the projected heading gives a coarse horizontal range per azimuth.
  std::vector<float> level;
  {
    auto& s = impl_->scan;
    const mrpt::poses::CPose2D p(o.x() - world_.originX(), o.y() - world_.originY(), yaw);
    world_.gridMap().laserScanSimulator(s, p, 0.6f, static_cast<size_t>(cfg_.beams), 0.0f);
    level.resize(static_cast<size_t>(cfg_.beams));
    for (size_t i = 0; i < level.size(); ++i)
      level[i] = s.getScanRangeValidity(i) ? s.getScanRange(i) : std::numeric_limits<float>::infinity();
  }
  ranges.resize(static_cast<size_t>(cfg_.beams));
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const float inf = std::numeric_limits<float>::infinity();
  const double res = world_.resolution(), H = world_.wall_height, C = std::max(r.ceiling_height_m, H);
  const double cs = std::cos(r.grazing_start_deg * M_PI / 180.0), cf = std::cos(r.grazing_full_deg * M_PI / 180.0);
  for (size_t i = 0; i < ranges.size(); ++i) {
    const double b = angleMin() + i * angleIncrement();
    const Eigen::Vector3d d = T.linear() * Eigen::Vector3d(std::cos(b), std::sin(b), 0.0);
    const double c = std::hypot(d.x(), d.y());
    double range = std::numeric_limits<double>::infinity(), cos_inc = 1.0;
    if (c > 1e-6) {
      const double az = std::atan2(d.y(), d.x());
      const double rel = std::remainder(az - yaw - angleMin(), 2.0 * M_PI);
      const long j = std::lround((rel < 0 ? rel + 2.0 * M_PI : rel) / angleIncrement());
      const double t_max = cfg_.range_max * c;
      bool xf = false;
      double th = std::numeric_limits<double>::infinity();
      if (j >= 0 && j < cfg_.beams && std::isfinite(level[j])) th = walk(o.x(), o.y(), az, std::max(0.0, level[j] - 8 * res), level[j] + 8 * res, &xf);
      if (!std::isfinite(th)) th = walk(o.x(), o.y(), az, 0.0, t_max, &xf);
      if (std::isfinite(th)) {
        const double z = o.z() + d.z() * th / c;
        if (z >= 0.0 && z <= H) {
          range = th / c;
          cos_inc = std::abs(xf ? d.x() : d.y());
        }
      }
    }
    if (!std::isfinite(range) || o.z() + d.z() * range > C || o.z() + d.z() * range < 0.0) {
      // Above or below the walls: the floor or the ceiling.
      if (d.z() < -1e-9) range = o.z() / -d.z(), cos_inc = -d.z();
      else if (d.z() > 1e-9) range = (C - o.z()) / d.z(), cos_inc = d.z();
      else range = std::numeric_limits<double>::infinity();
    }
    // Always two draws per beam, so the sequence does not depend on the geometry.
    const double n = n01(rrng), u = u01(rrng);
    if (!std::isfinite(range) || range > cfg_.range_max) {
      ranges[i] = inf;
      continue;
    }
    const double graze = std::min(1.0, std::max(0.0, (cs - cos_inc) / std::max(cs - cf, 1e-9)));
    if (u < r.dropout_probability + (1.0 - r.dropout_probability) * graze * graze * (3.0 - 2.0 * graze)) {
      ranges[i] = inf;  // no return
      continue;
    }
    const double sigma = (cfg_.range_sigma + r.range_sigma_per_m * range) *
                         std::min(5.0, 1.0 + r.grazing_sigma_gain * (1.0 / std::max(cos_inc, 1e-3) - 1.0));
    const double v = range + (cfg_.noise ? sigma * n : 0.0);
    ranges[i] = static_cast<float>(v < cfg_.range_min ? -inf : v);
  }
}

void LaserSimulator::mirrorBeams(const Eigen::Isometry3d& T, const LaserMirror& mirror, std::mt19937& rng,
                                 std::vector<float>& ranges) const {
  std::normal_distribution<double> n01(0.0, 1.0);
  const float inf = std::numeric_limits<float>::infinity();
  for (int i = mirror.first_beam; i < mirror.first_beam + mirror.beams && i < static_cast<int>(ranges.size()); ++i) {
    const double b = angleMin() + i * angleIncrement();
    const Eigen::Vector3d p = T * mirror.mirrorPoint(b), d = T.linear() * mirror.ray(b);
    const double n = n01(rng);
    if (p.z() <= 0.0) {
      ranges[i] = -inf;  // the mirror at or below the floor: closer than anything
      continue;
    }
    if (d.z() > -1e-6) {
      ranges[i] = inf;  // tilted so far the deflected beam misses the floor
      continue;
    }
    double t = p.z() / -d.z();
    const double c = std::hypot(d.x(), d.y());
    if (c * t > 1e-3) {  // a wall before the floor
      bool xf = false;
      const double th = walk(p.x(), p.y(), std::atan2(d.y(), d.x()), 0.0, c * t, &xf);
      if (std::isfinite(th) && th < c * t) t = th / c;
    }
    const double r = mirror.mirror_distance_m + t + (cfg_.noise ? cfg_.range_sigma * n : 0.0);
    ranges[i] = static_cast<float>(r > cfg_.range_max ? inf : (r < cfg_.range_min ? -inf : r));
  }
}

double LaserSimulator::refineHit(const Pose2D& pose, double beam_angle, double coarse) const {
  // MRPT marches the ray in steps of 0.8 cell, so its range overshoots the cell boundary by up
  // to a step (~4 cm at 5 cm cells, more than the 1 cm noise). Walk the cells exactly
  // (Amanatides-Woo) from a few cells before its hit to the first non-free cell boundary.
  const double res = world_.resolution();
  const double t = walk(pose.x, pose.y, pose.yaw + beam_angle, std::max(0.0, coarse - 4.0 * res), coarse + 2.0 * res,
                        nullptr);
  return std::isinf(t) ? coarse : t;  // no cell boundary within the window: MRPT's range stands
}

// ================================================================ camera
CameraIntrinsics readCameraIntrinsics(const std::string& path) {
  auto fail = [&](const std::string& what) -> void {
    throw std::runtime_error("camera intrinsics " + path + ": " + what);
  };
  YAML::Node root = loadYamlFile(path, fail);
  CameraIntrinsics K;
  try {
    if (!root["image_width"] || !root["image_height"]) fail("missing image_width / image_height");
    K.width = root["image_width"].as<int>();
    K.height = root["image_height"].as<int>();
    const YAML::Node data = root["camera_matrix"]["data"];
    if (!data || !data.IsSequence() || data.size() != 9) fail("camera_matrix.data must be a list of 9 numbers");
    K.fx = data[0].as<double>();
    K.cx = data[2].as<double>();
    K.fy = data[4].as<double>();
    K.cy = data[5].as<double>();
    if (root["camera_name"]) K.camera_name = root["camera_name"].as<std::string>();
    if (root["distortion_coefficients"] && root["distortion_coefficients"]["data"]) {
      for (const auto& d : root["distortion_coefficients"]["data"])
        if (std::abs(d.as<double>()) > 1e-12) fail("non-zero distortion is not simulated (use a pinhole calibration)");
    }
  } catch (const YAML::Exception& e) {
    fail(std::string("a key has the wrong type (") + e.what() + ")");
  }
  if (K.width < 16 || K.height < 16 || K.width > 4096 || K.height > 4096) fail("image size out of range 16..4096");
  if (!(K.fx > 0.0 && K.fy > 0.0) || !std::isfinite(K.cx) || !std::isfinite(K.cy)) fail("fx, fy must be > 0");
  return K;
}

struct CameraSimulator::Impl {
  mrpt::opengl::COpenGLScene scene;
  std::unique_ptr<mrpt::opengl::CFBORender> fbo;
  mrpt::img::CImage rgb;
  std::vector<int16_t> noise_table;  // seeded Gaussian pixel noise, sampled at random offsets
  // Realism: the pinhole canvas the distorted image is resampled from, and per-frame buffers.
  CameraIntrinsics canvas;
  cv::Mat map1, map2;     // output (distorted) pixel -> canvas pixel (cv::remap, fixed point)
  cv::Mat vignetting;     // CV_32F gain per output pixel
  cv::Mat grey, f32, blurred, noise;
  // Fresh noise: two independent slices of a 16-frame table of N(0, sigma^2 / 2), each at its
  // own random offset, summed (N(0, sigma^2)); two frames share noise (even shifted) only if
  // both offsets repeat together. As random as per-pixel draws for the flow, 10x cheaper.
  std::vector<float> fresh_table;
};

namespace {

// Floor: one texture shared by every tile (MRPT holds at most 192 textures), tiles of
// floor_texture_size metres aligned to the map frame's origin, so the pattern is fixed in the map.
mrpt::opengl::CSetOfTexturedTriangles::Ptr makeFloor(const World& w) {
  auto floor = mrpt::opengl::CSetOfTexturedTriangles::Create();
  floor->enableLight(false);
  floor->enableTextureLinearInterpolation(true);
  cv::Mat tex = w.floor_texture;
  if (tex.empty()) tex = cv::Mat(8, 8, CV_8UC3, cv::Scalar(128, 128, 128));
  // Keep within any GL's texture size limit (Mesa llvmpipe: 16384; be conservative).
  constexpr int kMaxTexture = 4096;
  if (tex.cols > kMaxTexture || tex.rows > kMaxTexture) {
    const double f = static_cast<double>(kMaxTexture) / std::max(tex.cols, tex.rows);
    cv::resize(tex, tex, cv::Size(), f, f, cv::INTER_AREA);
  }
  floor->assignImage(mrpt::img::CImage(tex, mrpt::img::DEEP_COPY));
  const double s = w.floor_texture_size;
  const int i0 = static_cast<int>(std::floor(w.originX() / s)), i1 = static_cast<int>(std::ceil((w.originX() + w.widthM()) / s));
  const int j0 = static_cast<int>(std::floor(w.originY() / s)), j1 = static_cast<int>(std::ceil((w.originY() + w.heightM()) / s));
  using V = mrpt::opengl::TTriangle::Vertex;
  auto vtx = [](double x, double y, float u, float v) {
    V p;
    p.xyzrgba.pt = {static_cast<float>(x), static_cast<float>(y), 0.0f};
    p.xyzrgba.r = p.xyzrgba.g = p.xyzrgba.b = p.xyzrgba.a = 255;
    p.normal = {0.0f, 0.0f, 1.0f};
    p.uv = {u, v};
    return p;
  };
  for (int i = i0; i < i1; ++i)
    for (int j = j0; j < j1; ++j) {
      const double x0 = i * s, x1 = x0 + s, y0 = j * s, y1 = y0 + s;
      // Texture column along +x, texture row along -y (upright seen from above).
      const V a = vtx(x0, y0, 0.f, 1.f), b = vtx(x1, y0, 1.f, 1.f), c = vtx(x1, y1, 1.f, 0.f), d = vtx(x0, y1, 0.f, 0.f);
      mrpt::opengl::TTriangle t1, t2;
      t1.vertices = {a, b, c};
      t2.vertices = {a, c, d};
      floor->insertTriangle(t1);
      floor->insertTriangle(t2);
    }
  return floor;
}

// Walls: the vertical faces between occupied and other cells, extruded from 0 to wall_height,
// merged along runs. Grey level depends on the face direction so corners stay visible.
mrpt::opengl::CSetOfTriangles::Ptr makeWalls(const World& w) {
  auto walls = mrpt::opengl::CSetOfTriangles::Create();
  walls->enableLight(false);
  const cv::Mat& c = w.cells();
  const double res = w.resolution(), h = w.wall_height;
  auto occ = [&](int row, int col) {
    if (row < 0 || col < 0 || row >= c.rows || col >= c.cols) return false;
    return c.at<unsigned char>(row, col) == static_cast<unsigned char>(Cell::Occupied);
  };
  // Map coordinates of cell corner (col, row): x = ox + col res, y = oy + (rows - row) res.
  auto X = [&](int col) { return w.originX() + col * res; };
  auto Y = [&](int row) { return w.originY() + (c.rows - row) * res; };
  auto quad = [&](double xa, double ya, double xb, double yb, unsigned char grey) {
    const mrpt::math::TPoint3Df p0(xa, ya, 0), p1(xb, yb, 0), p2(xb, yb, h), p3(xa, ya, h);
    mrpt::opengl::TTriangle t1(p0, p1, p2), t2(p0, p2, p3);
    t1.setColor(mrpt::img::TColor(grey, grey, grey));
    t2.setColor(mrpt::img::TColor(grey, grey, grey));
    walls->insertTriangle(t1);
    walls->insertTriangle(t2);
  };
  // Horizontal faces (between rows): top side of occupied cell (row) with free (row-1) above.
  for (int dir = -1; dir <= 1; dir += 2)
    for (int row = 0; row < c.rows; ++row) {
      int start = -1;
      for (int col = 0; col <= c.cols; ++col) {
        const bool edge = col < c.cols && occ(row, col) && !occ(row + dir, col);
        if (edge && start < 0) start = col;
        if (!edge && start >= 0) {
          const double y = dir < 0 ? Y(row) : Y(row + 1);
          quad(X(start), y, X(col), y, dir < 0 ? 150 : 110);
          start = -1;
        }
      }
    }
  for (int dir = -1; dir <= 1; dir += 2)
    for (int col = 0; col < c.cols; ++col) {
      int start = -1;
      for (int row = 0; row <= c.rows; ++row) {
        const bool edge = row < c.rows && occ(row, col) && !occ(row, col + dir);
        if (edge && start < 0) start = row;
        if (!edge && start >= 0) {
          const double x = dir < 0 ? X(col) : X(col + 1);
          quad(x, Y(start), x, Y(row), dir < 0 ? 180 : 90);
          start = -1;
        }
      }
    }
  return walls;
}

}  // namespace

CameraSimulator::CameraSimulator(const World& world, const CameraIntrinsics& K, const CameraConfig& cfg,
                                 const CameraRealism* realism, unsigned realism_seed)
    : K_(K), cfg_(cfg), rng_(cfg.seed), impl_(std::make_unique<Impl>()) {
  impl_->canvas = K;
  if (realism) setupRealism(*realism, realism_seed);
  const CameraIntrinsics& C = impl_->canvas;  // the pinhole image rendered
  try {
    impl_->fbo = std::make_unique<mrpt::opengl::CFBORender>(static_cast<unsigned>(C.width), static_cast<unsigned>(C.height));
  } catch (const std::exception& e) {
    std::string m = e.what();
    const auto nl = m.find('\n');
    if (nl != std::string::npos) m = m.substr(0, nl);
    throw std::runtime_error("camera simulator: cannot create the headless EGL renderer (" + m +
                             "); needs libegl1 and libgl1-mesa-dri");
  }
  auto vp = impl_->scene.getViewport("main");
  vp->setCustomBackgroundColor(mrpt::img::TColorf(0.3f, 0.3f, 0.3f));
  vp->setViewportClipDistances(static_cast<float>(cfg.near_clip), static_cast<float>(cfg.far_clip));
  impl_->scene.insert(makeFloor(world));
  impl_->scene.insert(makeWalls(world));

  auto& cam = impl_->fbo->getCamera(impl_->scene);
  mrpt::img::TCamera tc;
  tc.ncols = static_cast<uint32_t>(C.width);
  tc.nrows = static_cast<uint32_t>(C.height);
  tc.setIntrinsicParamsFromValues(C.fx, C.fy, C.cx, C.cy);
  cam.set6DOFMode(true);
  cam.setProjectiveFromPinhole(tc);

  if (cfg_.noise && (!real_ || !realism_.fresh_noise)) {
    const size_t n = static_cast<size_t>(K.width) * K.height;
    impl_->noise_table.resize(4 * n);
    std::normal_distribution<double> g(0.0, cfg_.pixel_sigma);
    for (auto& v : impl_->noise_table) v = static_cast<int16_t>(std::lround(g(rng_)));
  }
}

CameraSimulator::~CameraSimulator() = default;

void CameraSimulator::renderPinhole(const Eigen::Isometry3d& T, mrpt::img::CImage& rgb) {
  mrpt::math::CMatrixDouble44 m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = T.matrix()(r, c);
  impl_->fbo->getCamera(impl_->scene).setPose(mrpt::poses::CPose3D(m));
  impl_->fbo->render_RGB(impl_->scene, rgb);
}

void CameraSimulator::render(const Eigen::Isometry3d& T, cv::Mat& out) {
  if (real_) throw std::logic_error("camera simulator: realism is on; call renderReal");
  renderPinhole(T, impl_->rgb);
  const cv::Mat& bgr = impl_->rgb.asCvMatRef();
  out.create(K_.height, K_.width, CV_8UC1);
  if (bgr.channels() == 3)
    cv::cvtColor(bgr, out, cv::COLOR_BGR2GRAY);
  else
    bgr.copyTo(out);
  if (cfg_.noise && !impl_->noise_table.empty()) {
    const size_t n = static_cast<size_t>(K_.width) * K_.height;
    const size_t offset = std::uniform_int_distribution<size_t>(0, impl_->noise_table.size() - n)(rng_);
    const cv::Mat noise(K_.height, K_.width, CV_16SC1, impl_->noise_table.data() + offset);
    cv::add(out, noise, out, cv::noArray(), CV_8U);  // saturating
  }
}

void CameraSimulator::setupRealism(const CameraRealism& r, unsigned seed) {
  real_ = true;
  realism_ = r;
  real_rng_.seed(seed);
  if (cfg_.noise && r.fresh_noise) {
    impl_->fresh_table.resize(16 * static_cast<size_t>(K_.width) * K_.height);
    std::normal_distribution<float> g(0.0f, static_cast<float>(cfg_.pixel_sigma / std::sqrt(2.0)));
    for (auto& v : impl_->fresh_table) v = g(real_rng_);
  }
  gain_ = GaussMarkov(r.exposure_gain_rms, r.exposure_gain_tau_s, real_rng_);
  const cv::Matx33d K(K_.fx, 0, K_.cx, 0, K_.fy, K_.cy, 0, 0, 1);
  const std::vector<double> D(r.distortion.begin(), r.distortion.end());
  // Every output pixel's undistorted normalised point: where it looks through the lens.
  std::vector<cv::Point2f> px, und;
  px.reserve(static_cast<size_t>(K_.width) * K_.height);
  for (int v = 0; v < K_.height; ++v)
    for (int u = 0; u < K_.width; ++u) px.emplace_back(static_cast<float>(u), static_cast<float>(v));
  cv::undistortPoints(px, und, K, D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-9));
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const auto& p : und) {
    x0 = std::min<double>(x0, p.x), x1 = std::max<double>(x1, p.x);
    y0 = std::min<double>(y0, p.y), y1 = std::max<double>(y1, p.y);
  }
  CameraIntrinsics& C = impl_->canvas;
  C = K_;
  C.fx = r.render_scale * K_.fx;
  C.fy = r.render_scale * K_.fy;
  // Multiples of 16 (the renderer's read-back assumes aligned rows), centred on the view.
  const double wx = (x1 - x0) * C.fx + 5.0, wy = (y1 - y0) * C.fy + 5.0;
  C.width = (static_cast<int>(std::ceil(wx)) + 15) / 16 * 16;
  C.height = (static_cast<int>(std::ceil(wy)) + 15) / 16 * 16;
  C.cx = -x0 * C.fx + 2.0 + 0.5 * (C.width - wx);
  C.cy = -y0 * C.fy + 2.0 + 0.5 * (C.height - wy);
  if (C.width > 4 * K_.width || C.height > 4 * K_.height)
    throw std::runtime_error("camera simulator: distortion too strong (the lens would see past 4x the image)");
  cv::Mat mx(K_.height, K_.width, CV_32FC1), my(K_.height, K_.width, CV_32FC1);
  for (int v = 0, i = 0; v < K_.height; ++v)
    for (int u = 0; u < K_.width; ++u, ++i) {
      mx.at<float>(v, u) = static_cast<float>(C.fx * und[i].x + C.cx);
      my.at<float>(v, u) = static_cast<float>(C.fy * und[i].y + C.cy);
    }
  cv::convertMaps(mx, my, impl_->map1, impl_->map2, CV_16SC2);
  // Vignetting: 1 - loss (r / r_corner)^4 (close to a cos^4 fall-off of a wide lens).
  impl_->vignetting.create(K_.height, K_.width, CV_32FC1);
  const double rc2 = std::pow(std::max(K_.cx, K_.width - 1 - K_.cx), 2) + std::pow(std::max(K_.cy, K_.height - 1 - K_.cy), 2);
  for (int v = 0; v < K_.height; ++v)
    for (int u = 0; u < K_.width; ++u) {
      const double q = (std::pow(u - K_.cx, 2) + std::pow(v - K_.cy, 2)) / rc2;
      impl_->vignetting.at<float>(v, u) = static_cast<float>(1.0 - r.vignetting_corner_loss * q * q);
    }
}

Eigen::Vector2d CameraSimulator::centreMotionPx(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) const {
  const Eigen::Vector3d o = a.translation(), d = a.linear().col(2);
  if (!(d.z() < -1e-6) || !(o.z() > 0.0)) return Eigen::Vector2d::Zero();
  const Eigen::Vector3d P = o + (-o.z() / d.z()) * d;  // floor point on the optical axis
  const Eigen::Vector3d pa = a.inverse() * P, pb = b.inverse() * P;
  if (!(pb.z() > 1e-6)) return Eigen::Vector2d::Zero();
  return {K_.fx * (pb.x() / pb.z() - pa.x() / pa.z()), K_.fy * (pb.y() / pb.z() - pa.y() / pa.z())};
}

void CameraSimulator::renderReal(const Eigen::Isometry3d& T_start, const Eigen::Isometry3d& T_mid,
                                 const Eigen::Isometry3d& T_end, double dt, cv::Mat& out) {
  if (!real_) throw std::logic_error("camera simulator: realism is off; call render");
  Impl& I = *impl_;
  renderPinhole(T_mid, I.rgb);
  const cv::Mat& bgr = I.rgb.asCvMatRef();
  if (bgr.channels() == 3)
    cv::cvtColor(bgr, I.grey, cv::COLOR_BGR2GRAY);
  else
    bgr.copyTo(I.grey);
  cv::Mat lens;
  cv::remap(I.grey, lens, I.map1, I.map2, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  lens.convertTo(I.f32, CV_32F);
  // Motion blur: a line kernel along the image motion of the centre over the exposure.
  if (realism_.motion_blur) {
    const Eigen::Vector2d m = centreMotionPx(T_start, T_end);
    const double L = m.norm();
    if (L >= 0.5) {
      const int h = static_cast<int>(std::ceil(0.5 * L)) + 1, n = std::max(2, static_cast<int>(std::ceil(4.0 * L)));
      cv::Mat k = cv::Mat::zeros(2 * h + 1, 2 * h + 1, CV_32F);
      for (int i = 0; i < n; ++i) {  // bilinear splats of n points spread evenly along the path
        const double s = (i + 0.5) / n - 0.5, x = h + s * m.x(), y = h + s * m.y();
        const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
        const double fx = x - x0, fy = y - y0;
        k.at<float>(y0, x0) += static_cast<float>((1 - fx) * (1 - fy));
        k.at<float>(y0, x0 + 1) += static_cast<float>(fx * (1 - fy));
        k.at<float>(y0 + 1, x0) += static_cast<float>((1 - fx) * fy);
        k.at<float>(y0 + 1, x0 + 1) += static_cast<float>(fx * fy);
      }
      k /= cv::sum(k)[0];
      cv::filter2D(I.f32, I.blurred, CV_32F, k, cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
      std::swap(I.f32, I.blurred);
    }
  }
  // Auto-exposure gain and vignetting, then fresh sensor noise.
  const double g = 1.0 + gain_.step(dt, real_rng_);
  cv::multiply(I.f32, I.vignetting, I.f32, g);
  if (cfg_.noise && realism_.fresh_noise) {
    const size_t n = static_cast<size_t>(K_.width) * K_.height;
    std::uniform_int_distribution<size_t> off(0, I.fresh_table.size() - n);
    for (int k = 0; k < 2; ++k) I.f32 += cv::Mat(K_.height, K_.width, CV_32F, I.fresh_table.data() + off(real_rng_));
  } else if (cfg_.noise && !I.noise_table.empty()) {  // the ideal twin's table, cut at random offsets
    const size_t n = static_cast<size_t>(K_.width) * K_.height;
    const size_t offset = std::uniform_int_distribution<size_t>(0, I.noise_table.size() - n)(rng_);
    cv::Mat(K_.height, K_.width, CV_16SC1, I.noise_table.data() + offset).convertTo(I.noise, CV_32F);
    I.f32 += I.noise;
  }
  out.create(K_.height, K_.width, CV_8UC1);
  I.f32.convertTo(out, CV_8U);  // rounds and saturates
}

// ================================================================ IMU / AHRS
ImuSimulator::ImuSimulator(const ImuConfig& cfg, double start_yaw_map)
    : cfg_(cfg), start_yaw_(start_yaw_map), rng_(cfg.seed) {
  if (cfg_.noise) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    accel_bias_ = cfg_.accel_bias_max * Eigen::Vector3d(u(rng_), u(rng_), u(rng_));
    roll_bias_ = cfg_.roll_pitch_bias_max * u(rng_);
    pitch_bias_ = cfg_.roll_pitch_bias_max * u(rng_);
    yaw_drift_rate_ = u(rng_) < 0.0 ? -cfg_.yaw_drift_rate : cfg_.yaw_drift_rate;
    // Its own generator, so that every other noise sequence stays what it was.
    std::mt19937 gyro_rng(cfg.seed * 2654435761u + 17u);
    gyro_bias_ = Eigen::Vector3d(cfg_.gyro_bias_max * u(gyro_rng), cfg_.gyro_bias_max * u(gyro_rng), yaw_drift_rate_);
  }
}

void ImuSimulator::enableRealism(const AhrsRealism& r, unsigned tilt_seed, unsigned vibration_seed) {
  real_ = true;
  realism_ = r;
  tilt_rng_.seed(tilt_seed);
  vib_rng_.seed(vibration_seed);
  const double sigma = r.tilt_error_rms_deg * M_PI / 180.0;
  gm_roll_ = GaussMarkov(sigma, r.tilt_error_tau_s, tilt_rng_);
  gm_pitch_ = GaussMarkov(sigma, r.tilt_error_tau_s, tilt_rng_);
  freq_wander_ = GaussMarkov(r.rotor_frequency_jitter_hz, 2.0, vib_rng_);
  std::uniform_real_distribution<double> ph(0.0, 2.0 * M_PI);
  accel_phase_ = Eigen::Vector3d(ph(vib_rng_), ph(vib_rng_), ph(vib_rng_));
  gyro_phase_ = Eigen::Vector3d(ph(vib_rng_), ph(vib_rng_), ph(vib_rng_));
  phase_ = ph(vib_rng_);
}

ImuSample ImuSimulator::sample(const model::QuadrotorModel& m, double dt, const Eigen::Vector3d& extra_accel_ned) {
  // Made in ROS conventions (the AHRS's errors are defined on them), held in the paper's frames.
  frames::Euler e = frames::eulerNedFrdToEnuFlu({m.roll(), m.pitch(), m.yaw()});
  e.yaw = frames::wrapAngle(e.yaw - start_yaw_);  // odom frame: x axis = start heading
  Eigen::Vector3d accel_flu = frames::frdToFlu(m.specificForceFrd() + m.rotationNedFrd().transpose() * extra_accel_ned);
  Eigen::Vector3d gyro_flu = frames::frdToFlu(m.angularVelocityFrd());
  if (cfg_.noise) {
    const double sdt = std::sqrt(std::max(dt, 0.0));
    accel_bias_ += cfg_.accel_bias_walk * sdt * Eigen::Vector3d(n01_(rng_), n01_(rng_), n01_(rng_));
    yaw_drift_ += yaw_drift_rate_ * dt;
    accel_flu += accel_bias_ + cfg_.accel_sigma * Eigen::Vector3d(n01_(rng_), n01_(rng_), n01_(rng_));
    gyro_flu += gyro_bias_ + cfg_.gyro_sigma * Eigen::Vector3d(n01_(rng_), n01_(rng_), n01_(rng_));
    const double n_roll = n01_(rng_), n_pitch = n01_(rng_);  // drawn either way: same sequence
    if (!real_) {
      e.roll += roll_bias_ + cfg_.roll_pitch_sigma * n_roll;
      e.pitch += pitch_bias_ + cfg_.roll_pitch_sigma * n_pitch;
    }
    e.yaw = frames::wrapAngle(e.yaw + yaw_drift_ + cfg_.yaw_sigma * n01_(rng_));
  }
  if (real_) {
    // The AHRS filter's error: slowly varying, correlated over tens of seconds.
    e.roll += gm_roll_.step(dt, tilt_rng_);
    e.pitch += gm_pitch_.step(dt, tilt_rng_);
    // Rotor vibration at the blade-pass frequency, sampled (and so aliased) at the IMU rate.
    const double f = realism_.rotor_frequency_hz + freq_wander_.step(dt, vib_rng_);
    phase_ = std::fmod(phase_ + 2.0 * M_PI * f * dt, 2.0 * M_PI);
    for (int i = 0; i < 3; ++i) {
      accel_flu[i] += realism_.accel_vibration_mps2 * std::sin(phase_ + accel_phase_[i]);
      gyro_flu[i] += realism_.gyro_vibration_radps * std::sin(phase_ + gyro_phase_[i]);
    }
  }
  ImuSample s;
  s.q_ned_frd = frames::enuFluToNedFrd(Eigen::Quaterniond(frames::eulerToMatrix(e)).normalized());
  s.specific_force_frd = frames::fluToFrd(accel_flu);
  s.angular_velocity_frd = frames::fluToFrd(gyro_flu);
  return s;
}

// ================================================================ barometer
BaroSimulator::BaroSimulator(const BaroConfig& cfg) : cfg_(cfg), rng_(cfg.seed) {}

void BaroSimulator::enableRealism(const BaroRealism& r, unsigned seed) {
  real_ = true;
  realism_ = r;
  real_rng_.seed(seed);
  ventilation_ = GaussMarkov(r.ventilation_rms_pa, r.ventilation_tau_s, real_rng_);
}

double BaroSimulator::sample(double height_up, double dt, double horizontal_speed) {
  double p = sample(height_up, dt);
  if (real_) {
    std::normal_distribution<double> n01(0.0, 1.0);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    temperature_ += realism_.temperature_drift_pa_per_s * dt;
    door_ *= std::exp(-dt / realism_.door_decay_s);
    if (u01(real_rng_) < realism_.door_events_per_min / 60.0 * dt) door_ += realism_.door_step_pa * n01(real_rng_);
    // Rotor wash over the static port: a lower reading (higher apparent height) with speed.
    real_offset_ = temperature_ + ventilation_.step(dt, real_rng_) + door_ -
                   realism_.rotor_wash_pa_per_mps2 * horizontal_speed * horizontal_speed;
    p += real_offset_;
  }
  return p;
}

double BaroSimulator::sample(double height_up, double dt) {
  double p = estimator::pressureAtHeightNed(-height_up, cfg_.p0);  // eq. 13 inverted
  if (cfg_.noise) {
    drift_ += cfg_.drift_walk * std::sqrt(std::max(dt, 0.0)) * n01_(rng_);
    p += drift_ + cfg_.sigma * n01_(rng_);
  }
  return p;
}

double downwardRange(const Eigen::Vector3d& position_enu, const Eigen::Quaterniond& q_enu_flu, const RangeConfig& c,
                     std::mt19937& rng) {
  const double c22 = q_enu_flu.toRotationMatrix()(2, 2);  // cos(tilt): the body's up axis, vertical part
  if (c22 < 0.5 || position_enu.z() <= 0.0) return std::numeric_limits<double>::infinity();
  std::normal_distribution<double> n(0.0, c.sigma_m);
  const double r = position_enu.z() / c22 + n(rng);
  return r > c.max_m ? std::numeric_limits<double>::infinity() : std::max(r, c.min_m);
}

}  // namespace simulator
}  // namespace uav_indoor_nav
