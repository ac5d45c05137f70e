#pragma once
/// @file
/// The 2.5D multi-sensor obstacle grid of the tracker (Frese, Zube and Frey, Sec. "Obstacle
/// tracking and prediction"): 2D scans, 3D scans and depth images are all mapped into one grid
/// on the floor plane; each cell keeps, per sensor, the obstacle points' range-normalised density
/// and, for 3D sensors, the height above the floor of the highest point.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "safemanip/core/status.hpp"
#include "safemanip/tracking/hypotheses.hpp"

namespace safemanip {

/// An oriented rectangle on the floor (world x-y) occupied by a known static object (workbench,
/// shelf): its cells belong to the static map and never form hypotheses.
struct StaticFootprint {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< [m, world x-y]
  Eigen::Vector2d size = Eigen::Vector2d::Zero();    ///< Full edge lengths along the box axes [m]
  double yaw = 0.0;  ///< Rotation of the box axes about world z [rad]
};

/// Parameters of the grid.
struct ObstacleGridOptions {
  /// Centre of the grid [m, world x-y]; snapped to a multiple of the resolution.
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double size_x = 10.0;      ///< Edge along world x [m], > 0
  double size_y = 10.0;      ///< Edge along world y [m], > 0
  double resolution = 0.05;  ///< Cell edge [m], > 0
  /// World z of the floor [m].
  double floor_z = 0.0;
  /// Points at most this high above the floor are floor returns, not obstacles [m], >= 0.
  double min_obstacle_height = 0.05;
  /// Points at least this high above the floor are ceiling (or above it) [m], > min.
  double ceiling_height = 2.5;
  /// Outlier removal: a cell with fewer than this many points of the frame's sensor and no
  /// occupied 8-neighbour (of the same sensor) is dropped, >= 1 (1 keeps every cell).
  int outlier_min_points = 2;
  /// Clustering: two obstacle cells belong to the same component when their centres are at most
  /// this far apart along both axes (Chebyshev distance) [m]. One cell (the resolution) is plain
  /// 8-connectivity; the default 0.15 m is a dilation by two cells at 5 cm, so that a person's
  /// two legs in a laser scan (a gap of up to about 0.15 m between them) form one blob, while
  /// two people side by side with a 0.2 m gap stay apart. >= resolution.
  double cluster_link_distance = 0.15;
  /// Components with fewer points of the producing sensor are dropped (noise), >= 1.
  int min_hypothesis_points = 3;
  /// Layers of other sensors whose newest frame is at most this much older or newer than the
  /// producing frame add their features (densities, heights) to its hypotheses [s], >= 0.
  double fusion_window = 0.1;
  /// Margin added around every static footprint when it is rasterised [m], >= 0.
  double static_margin = 0.05;
  /// At most this many hypotheses per frame (the largest by point count are kept), >= 1.
  int max_hypotheses = 256;
};

/// One sensor layer of the grid.
struct ObstacleGridSensor {
  std::string id;
  TrackingSensorKind kind = TrackingSensorKind::kLaser2D;
  /// A sensor sees the near side of an object only, so the mean of its points lies nearer to
  /// the sensor than the object's axis: for the visible half of a cylinder of radius r, 2 r / pi
  /// nearer. Hypothesis centroids are moved this far away from the sensor (along the floor
  /// direction sensor -> centroid) [m], >= 0; 0 for no correction.
  double centroid_offset = 0.0;
};

/// A 2.5D grid in the world frame with one layer per sensor.
///
/// Per frame: beginFrame(sensor, ...) clears that sensor's layer, addPoint() inserts its
/// obstacle points (world frame, robot points already filtered out), endFrame() removes
/// outliers, and extractHypotheses() clusters the layer's cells into hypotheses. Every
/// per-frame call is noexcept and allocation-free: the layers are allocated at construction and
/// cleared through a list of touched cells. Not thread-safe.
class ObstacleGrid {
 public:
  /// @throws InvalidArgumentError naming the option and value for invalid options, more than
  /// kMaxTrackingSensors sensors, an empty or duplicate sensor id.
  ObstacleGrid(const ObstacleGridOptions& options, std::vector<ObstacleGridSensor> sensors);
  ~ObstacleGrid();
  ObstacleGrid(ObstacleGrid&&) noexcept;
  ObstacleGrid& operator=(ObstacleGrid&&) noexcept;
  ObstacleGrid(const ObstacleGrid&) = delete;
  ObstacleGrid& operator=(const ObstacleGrid&) = delete;

  const ObstacleGridOptions& options() const noexcept;
  const std::vector<ObstacleGridSensor>& sensors() const noexcept;
  /// Index of a sensor by id, or -1.
  int sensorIndex(const std::string& id) const noexcept;

  int cellsX() const noexcept;
  int cellsY() const noexcept;
  /// World x-y of the grid's lower corner (the outer corner of cell (0, 0)) [m].
  Eigen::Vector2d origin() const noexcept;
  /// Centre of the grid [m].
  Eigen::Vector2d center() const noexcept;
  /// Cell (ix, iy) containing the world point, or false if outside the grid.
  bool cellOf(const Eigen::Vector2d& p_world, int& ix, int& iy) const noexcept;
  /// World centre of cell (ix, iy) [m].
  Eigen::Vector2d cellCenter(int ix, int iy) const noexcept;

  /// Moves the grid (e.g. to follow the robot); `center` is snapped to the resolution. Clears
  /// every layer and re-rasterises the static footprints. noexcept and allocation-free;
  /// kInvalidInput (nothing changed) for a non-finite centre.
  Status setCenter(const Eigen::Vector2d& center) noexcept;

  /// Replaces the static footprints (not real time). @throws InvalidArgumentError naming the
  /// index and value for a non-finite or negative size.
  void setStaticFootprints(const std::vector<StaticFootprint>& footprints);
  /// Marks single cells static in addition to the footprints (by world point; points outside
  /// the grid are ignored). Not real time. Cleared by setStaticFootprints and setCenter.
  void addStaticPoints(const std::vector<Eigen::Vector2d>& points_world);
  /// True if cell (ix, iy) belongs to the static map.
  bool isStatic(int ix, int iy) const noexcept;

  /// Starts a frame of `sensor`: clears its layer and remembers its capture time [s] and the
  /// sensor's origin (world) for the range normalisation. kInvalidInput for a bad index or
  /// non-finite values (no frame is open then).
  Status beginFrame(int sensor, double stamp, const Eigen::Vector3d& sensor_origin_world) noexcept;
  /// Inserts one obstacle-candidate point (world frame [m]) into the open frame. The point is
  /// kept if it is finite, inside the grid, between floor + min_obstacle_height and the ceiling,
  /// and not on a static cell. `weight` multiplies its density contribution (e.g. a depth image's
  /// decimation stride squared).
  /// @return true if it was inserted.
  bool addPoint(const Eigen::Vector3d& p_world, double weight = 1.0) noexcept;
  /// Closes the frame: outlier removal. kInvalidInput if no frame is open.
  Status endFrame() noexcept;
  /// Clears a sensor's layer (a sensor that stops contributes nothing).
  void clearSensor(int sensor) noexcept;
  /// Clears every layer.
  void clear() noexcept;

  /// Clusters the cells of `sensor`'s layer (after endFrame) into hypotheses, `out` reused
  /// (no allocation once its capacity reached max_hypotheses, which the constructor of the
  /// Tracker reserves). kInvalidInput for a bad index.
  Status extractHypotheses(int sensor, std::vector<Hypothesis>& out) const noexcept;

  // ---- per-cell read access (pictures, tests) ----------------------------------------------
  /// Points of `sensor` in cell (ix, iy) after outlier removal (0 outside or for a bad index).
  int pointCount(int sensor, int ix, int iy) const noexcept;
  /// Height above the floor of the highest point of a 3D `sensor` in the cell [m]; NaN if none.
  double cellHeight(int sensor, int ix, int iy) const noexcept;
  /// Capture time of the sensor's current layer [s]; NaN if it never had a frame or was cleared.
  double layerStamp(int sensor) const noexcept;
  /// Number of occupied cells in the sensor's layer.
  int occupiedCells(int sensor) const noexcept;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace safemanip
