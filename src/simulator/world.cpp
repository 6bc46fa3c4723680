#include "uav_indoor_nav/simulator/world.h"
#include "uav_indoor_nav/common/yaml_file.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <mrpt/maps/COccupancyGridMap2D.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

namespace uav_indoor_nav {
namespace simulator {

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& problem) {
  throw WorldError("world file " + file + ": " + problem);
}

std::string dirOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

std::string resolve(const std::string& base_dir, const std::string& p) {
  if (p.empty() || p[0] == '/') return p;
  return base_dir + "/" + p;
}

bool fileReadable(const std::string& p) {
  std::ifstream f(p);
  return f.good();
}

template <typename T>
T scalar(const YAML::Node& root, const std::string& key, const std::string& file) {
  const YAML::Node n = root[key];
  if (!n) fail(file, "missing key '" + key + "'");
  if (!n.IsScalar()) fail(file, "key '" + key + "' must be a scalar");
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    fail(file, "key '" + key + "' has the wrong type (value '" + n.Scalar() + "')");
  }
}

std::vector<double> triple(const YAML::Node& root, const std::string& key, const std::string& file) {
  const YAML::Node n = root[key];
  if (!n) fail(file, "missing key '" + key + "'");
  if (!n.IsSequence() || n.size() != 3) fail(file, "key '" + key + "' must be a list of 3 numbers [x, y, yaw]");
  std::vector<double> v;
  for (const auto& e : n) {
    try {
      v.push_back(e.as<double>());
    } catch (const YAML::Exception&) {
      fail(file, "key '" + key + "' must be a list of 3 numbers [x, y, yaw]");
    }
    if (!std::isfinite(v.back())) fail(file, "key '" + key + "' has a non-finite value");
  }
  return v;
}

double finitePositive(const YAML::Node& root, const std::string& key, const std::string& file) {
  const double v = scalar<double>(root, key, file);
  if (!std::isfinite(v) || v <= 0.0) fail(file, "key '" + key + "' must be a finite number > 0");
  return v;
}

}  // namespace

cv::Mat classifyCells(const cv::Mat& img, const std::string& mode, bool negate, double occ_th, double free_th) {
  // As map_server: the colour channels averaged (alpha, if any, apart), negate applied, then
  //   trinary / scale: p = (255 - v) / 255; occupied if p > occ_th, free if p < free_th, else
  //     unknown (scale: also a transparent pixel; its in-between probabilities are unknown
  //     here: the simulator's cells are obstacle or not);
  //   raw: v is the occupancy in percent: >= 100 occ_th occupied, <= 100 free_th free, above
  //     100 (255 = -1) or between unknown.
  const int ch = img.channels();
  const int colour = (ch == 2 || ch == 4) ? ch - 1 : ch;
  const bool alpha = ch == 2 || ch == 4;
  cv::Mat cells(img.size(), CV_8U);
  for (int r = 0; r < img.rows; ++r) {
    const unsigned char* row = img.ptr<unsigned char>(r);
    unsigned char* out = cells.ptr<unsigned char>(r);
    for (int c = 0; c < img.cols; ++c) {
      const unsigned char* px = row + c * ch;
      int sum = 0;
      for (int k = 0; k < colour; ++k) sum += px[k];
      double v = static_cast<double>(sum) / colour;
      if (negate) v = 255.0 - v;
      Cell cell;
      if (mode == "raw") {
        cell = v > 100.0 ? Cell::Unknown
                         : (v >= 100.0 * occ_th ? Cell::Occupied : (v <= 100.0 * free_th ? Cell::Free : Cell::Unknown));
      } else {
        const double p = (255.0 - v) / 255.0;
        cell = p > occ_th ? Cell::Occupied : (p < free_th ? Cell::Free : Cell::Unknown);
        if (mode == "scale" && alpha && px[ch - 1] < 255) cell = Cell::Unknown;
      }
      out[c] = static_cast<unsigned char>(cell);
    }
  }
  return cells;
}

World World::load(const std::string& yaml_path, const std::string& floor_texture_override) {
  const std::string& f = yaml_path;
  YAML::Node root = loadYamlFile(f, [&](const std::string& w) { fail(f, w); });
  if (!root.IsMap()) fail(f, "is not a YAML map of keys");

  const std::string image_rel = scalar<std::string>(root, "image", f);
  const double resolution = finitePositive(root, "resolution", f);
  if (resolution < kMinResolution || resolution > kMaxResolution)
    fail(f, "resolution " + std::to_string(resolution) + " m is outside the supported 0.01-0.5 m per cell");
  const std::vector<double> origin = triple(root, "origin", f);
  if (std::abs(origin[2]) > 1e-9)
    fail(f, "a rotated map (origin yaw " + std::to_string(origin[2]) +
                " rad) is not supported: rotate the image and give origin yaw 0");
  const int negate = scalar<int>(root, "negate", f);
  if (negate != 0 && negate != 1) fail(f, "key 'negate' must be 0 or 1");
  const double occ_th = scalar<double>(root, "occupied_thresh", f);
  const double free_th = scalar<double>(root, "free_thresh", f);
  if (!(occ_th >= 0.0 && occ_th <= 1.0)) fail(f, "key 'occupied_thresh' must be in [0, 1]");
  if (!(free_th >= 0.0 && free_th <= 1.0)) fail(f, "key 'free_thresh' must be in [0, 1]");
  if (!(free_th < occ_th)) fail(f, "key 'free_thresh' must be smaller than 'occupied_thresh'");
  std::string mode = "trinary";
  if (root["mode"]) mode = scalar<std::string>(root, "mode", f);
  if (mode != "trinary" && mode != "scale" && mode != "raw")
    fail(f, "key 'mode' must be trinary, scale or raw (got '" + mode + "')");

  const std::string dir = dirOf(f);
  const std::string image_path = resolve(dir, image_rel);
  if (!fileReadable(image_path)) fail(f, "map image '" + image_path + "' cannot be opened");
  const cv::Mat raw_img = cv::imread(image_path, cv::IMREAD_UNCHANGED);
  if (raw_img.empty()) fail(f, "map image '" + image_path + "' is not a readable PGM/PNG image");
  if (raw_img.cols < 2 || raw_img.rows < 2) fail(f, "map image '" + image_path + "' is empty (needs at least 2x2 pixels)");
  if (raw_img.depth() != CV_8U) fail(f, "map image '" + image_path + "' must have 8-bit channels");
  const cv::Mat cells = classifyCells(raw_img, mode, negate != 0, occ_th, free_th);

  World w(cells, resolution, origin[0], origin[1]);
  w.yaml_path = f;
  if (root["start_pose"]) {
    const std::vector<double> s = triple(root, "start_pose", f);
    w.start_pose = {s[0], s[1], s[2]};
  } else {
    w.start_pose = {origin[0] + 0.5 * w.widthM(), origin[1] + 0.5 * w.heightM(), 0.0};
  }
  if (w.cellAt(w.start_pose.x, w.start_pose.y) != Cell::Free)
    fail(f, "start_pose (" + std::to_string(w.start_pose.x) + ", " + std::to_string(w.start_pose.y) +
                ") is not in a free cell of the map");
  if (root["floor_texture_size"]) w.floor_texture_size = finitePositive(root, "floor_texture_size", f);
  if (root["wall_height"]) w.wall_height = finitePositive(root, "wall_height", f);

  std::string tex_path;
  std::string tex_owner = f;
  if (!floor_texture_override.empty()) {
    tex_path = floor_texture_override;
    tex_owner = floor_texture_override;
  } else if (root["floor_texture"]) {
    tex_path = resolve(dir, scalar<std::string>(root, "floor_texture", f));
  }
  if (!tex_path.empty()) {
    if (!fileReadable(tex_path)) fail(tex_owner, "floor texture '" + tex_path + "' cannot be opened");
    w.floor_texture = cv::imread(tex_path, cv::IMREAD_COLOR);
    if (w.floor_texture.empty()) fail(tex_owner, "floor texture '" + tex_path + "' is not a readable image");
    if (w.floor_texture.cols < 8 || w.floor_texture.rows < 8)
      fail(tex_owner, "floor texture '" + tex_path + "' is too small (needs at least 8x8 pixels)");
    w.floor_texture_path = tex_path;
  }
  return w;
}

World::World(const cv::Mat& cells, double resolution, double origin_x, double origin_y)
    : cells_(cells.clone()), resolution_(resolution), origin_x_(origin_x), origin_y_(origin_y) {
  if (cells_.type() != CV_8U || cells_.empty()) throw WorldError("world: cell image must be non-empty CV_8U");
  if (!(resolution > 0.0)) throw WorldError("world: resolution must be > 0");
  build();
}

World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;
World::~World() = default;

void World::build() {
  // MRPT grid: x right, y up; cell (cx, cy) = image (col cx, row rows-1-cy).
  grid_ = std::make_unique<mrpt::maps::COccupancyGridMap2D>();
  const float res = static_cast<float>(resolution_);
  // The grid's own frame has its lower-left corner at (0, 0) (MRPT rounds limits to whole cells).
  grid_->setSize(0.0f, static_cast<float>(cells_.cols * resolution_), 0.0f,
                 static_cast<float>(cells_.rows * resolution_), res, 0.5f);
  const unsigned sx = grid_->getSizeX(), sy = grid_->getSizeY();
  for (unsigned cy = 0; cy < sy; ++cy)
    for (unsigned cx = 0; cx < sx; ++cx) {
      const int row = cells_.rows - 1 - static_cast<int>(cy), col = static_cast<int>(cx);
      float v = 0.0f;  // cells MRPT padded beyond the image count as occupied
      if (row >= 0 && col < cells_.cols) {
        const Cell c = static_cast<Cell>(cells_.at<unsigned char>(row, col));
        v = c == Cell::Free ? 1.0f : (c == Cell::Occupied ? 0.0f : 0.5f);
      }
      grid_->setCell(cx, cy, v);
    }

  // Labelled distance transform: zero pixels = occupied cells.
  cv::Mat src(cells_.size(), CV_8U);
  for (int r = 0; r < cells_.rows; ++r)
    for (int c = 0; c < cells_.cols; ++c)
      src.at<unsigned char>(r, c) = cells_.at<unsigned char>(r, c) == static_cast<unsigned char>(Cell::Occupied) ? 0 : 255;
  label_cell_.clear();
  if (static_cast<size_t>(cv::countNonZero(src)) == src.total()) {
    nearest_label_.release();
    return;
  }
  cv::Mat dist;
  cv::distanceTransform(src, dist, nearest_label_, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  // Labels of zero pixels are 1, 2, ... in raster order.
  label_cell_.resize(1);
  for (int r = 0; r < src.rows; ++r)
    for (int c = 0; c < src.cols; ++c)
      if (src.at<unsigned char>(r, c) == 0) label_cell_.emplace_back(c, r);
}

Cell World::cellAt(double x, double y) const {
  const int col = static_cast<int>(std::floor((x - origin_x_) / resolution_));
  const int row = cells_.rows - 1 - static_cast<int>(std::floor((y - origin_y_) / resolution_));
  if (col < 0 || row < 0 || col >= cells_.cols || row >= cells_.rows) return Cell::Unknown;
  return static_cast<Cell>(cells_.at<unsigned char>(row, col));
}

double World::clearance(double x, double y) const {
  if (label_cell_.empty()) return std::numeric_limits<double>::infinity();
  const int col = static_cast<int>(std::floor((x - origin_x_) / resolution_));
  const int row = cells_.rows - 1 - static_cast<int>(std::floor((y - origin_y_) / resolution_));
  if (col < 0 || row < 0 || col >= cells_.cols || row >= cells_.rows) return 0.0;
  // The nearest occupied cell of this cell's centre, and its 8 neighbours' (the true nearest
  // cell to a point off-centre can be the neighbour's): exact point-to-square distances.
  double best = std::numeric_limits<double>::infinity();
  for (int dr = -1; dr <= 1; ++dr)
    for (int dc = -1; dc <= 1; ++dc) {
      const int r = row + dr, c = col + dc;
      if (r < 0 || c < 0 || r >= cells_.rows || c >= cells_.cols) continue;
      const int label = nearest_label_.at<int>(r, c);
      if (label <= 0 || label >= static_cast<int>(label_cell_.size())) continue;
      const cv::Point& oc = label_cell_[label];
      const double x0 = origin_x_ + oc.x * resolution_, x1 = x0 + resolution_;
      const double y0 = origin_y_ + (cells_.rows - 1 - oc.y) * resolution_, y1 = y0 + resolution_;
      const double dx = std::max({x0 - x, 0.0, x - x1}), dy = std::max({y0 - y, 0.0, y - y1});
      best = std::min(best, std::hypot(dx, dy));
    }
  return best;
}

}  // namespace simulator
}  // namespace uav_indoor_nav
