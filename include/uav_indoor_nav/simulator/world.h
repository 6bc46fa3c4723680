// A simulated world: a ROS map_server map (YAML + PGM/PNG) plus the simulator's optional keys
// (start_pose, floor_texture, floor_texture_size, wall_height). ROS-free.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace mrpt {
namespace maps {
class COccupancyGridMap2D;
}
}  // namespace mrpt

namespace uav_indoor_nav {
namespace simulator {

/// Thrown for any bad world file; what() is one line naming the file and the problem.
class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Planar pose in the map frame (ENU): x, y [m], yaw [rad] counter-clockwise from +x.
struct Pose2D {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

/// Cell classes of a map_server map.
enum class Cell : unsigned char { Free = 0, Unknown = 1, Occupied = 2 };

/// Supported map resolutions [m per cell] (World::load refuses others with one line).
constexpr double kMinResolution = 0.01, kMaxResolution = 0.5;

/// Cell classes (CV_8U of Cell) of a map image (8-bit grey, grey+alpha, BGR or BGRA) as
/// map_server reads it: mode "trinary" | "scale" | "raw", negate, thresholds in [0, 1].
cv::Mat classifyCells(const cv::Mat& img, const std::string& mode, bool negate, double occ_th, double free_th);

class World {
 public:
  /// Loads a map_server YAML and its image. floor_texture_override (if not empty, a path
  /// relative to the working directory or absolute) replaces the YAML's floor_texture.
  /// Throws WorldError with one line naming the file and the problem.
  static World load(const std::string& yaml_path, const std::string& floor_texture_override = "");

  /// Builds a world from a cell-class image (row 0 = top = largest y, as map_server images),
  /// CV_8U with values Cell::*; origin = map position of the lower-left corner of the image.
  World(const cv::Mat& cells, double resolution, double origin_x, double origin_y);

  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  ~World();

  double resolution() const { return resolution_; }   // [m/cell]
  double originX() const { return origin_x_; }        // [m], lower-left corner of the map
  double originY() const { return origin_y_; }
  int widthCells() const { return cells_.cols; }
  int heightCells() const { return cells_.rows; }
  double widthM() const { return cells_.cols * resolution_; }
  double heightM() const { return cells_.rows * resolution_; }
  /// Cell classes, row 0 = top of the image (largest y).
  const cv::Mat& cells() const { return cells_; }

  Pose2D start_pose;                 // map frame
  cv::Mat floor_texture;             // BGR, 8-bit (empty: none given)
  std::string floor_texture_path;    // resolved path ("" if none)
  double floor_texture_size = 2.0;   // [m] covered by one texture tile
  double wall_height = 3.0;          // [m]
  std::string yaml_path;             // "" if not loaded from a file

  /// The class of the cell containing (x, y); outside the map: Unknown.
  Cell cellAt(double x, double y) const;
  bool isOccupied(double x, double y) const { return cellAt(x, y) == Cell::Occupied; }
  /// Distance [m] from (x, y) to the nearest occupied cell (as a square of side resolution);
  /// 0 inside an occupied cell or outside the map; +inf if the map has no occupied cell.
  double clearance(double x, double y) const;

  /// MRPT grid (cell value = probability of being free: 1 free, 0 occupied, 0.5 unknown), in
  /// the grid frame: map coordinates minus (originX, originY), so its lower-left corner is (0, 0).
  const mrpt::maps::COccupancyGridMap2D& gridMap() const { return *grid_; }

 private:
  void build();

  cv::Mat cells_;
  double resolution_ = 0.05, origin_x_ = 0.0, origin_y_ = 0.0;
  std::unique_ptr<mrpt::maps::COccupancyGridMap2D> grid_;
  // Nearest occupied cell (column, row) of every cell, from a labelled distance transform.
  cv::Mat nearest_label_;              // CV_32S, label of the nearest occupied cell
  std::vector<cv::Point> label_cell_;  // label -> occupied cell (col, row)
};

}  // namespace simulator
}  // namespace uav_indoor_nav
