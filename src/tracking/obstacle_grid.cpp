#include "safemanip/tracking/obstacle_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "safemanip/core/error.hpp"

namespace safemanip {

const char* toString(TrackingSensorKind kind) noexcept {
  switch (kind) {
    case TrackingSensorKind::kLaser2D: return "laser 2d";
    case TrackingSensorKind::kDepthCamera: return "depth camera";
    case TrackingSensorKind::kPointCloud3D: return "point cloud 3d";
  }
  return "unknown";
}

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
}  // namespace

struct ObstacleGrid::Impl {
  struct Layer {
    std::vector<std::uint16_t> count;
    std::vector<float> weight;  ///< Sum of range-normalised weights
    std::vector<float> sx, sy;  ///< Sums of point offsets from the cell centre [m]
    std::vector<float> hmax;    ///< Highest point above the floor (3D sensors) [m]
    std::vector<int> touched;   ///< Cells written since the last clear
    double stamp = kNaN;
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    int occupied = 0;
    bool is3d = false;
    double offset = 0.0;
    double range_exponent = 1.0;
  };

  ObstacleGridOptions opt;
  std::vector<ObstacleGridSensor> sensors;
  int nx = 0, ny = 0;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  std::vector<std::uint8_t> static_mask;
  std::vector<StaticFootprint> footprints;
  std::vector<Layer> layers;
  int open = -1;
  int link_cells = 1;

  // Scratch of extractHypotheses (const method).
  mutable std::vector<int> label;
  mutable std::vector<int> queue;
  mutable std::vector<int> outliers;

  int index(int ix, int iy) const noexcept { return iy * nx + ix; }
  bool inside(int ix, int iy) const noexcept { return ix >= 0 && iy >= 0 && ix < nx && iy < ny; }
  Eigen::Vector2d centerOf(int ix, int iy) const noexcept {
    return origin + opt.resolution * Eigen::Vector2d(ix + 0.5, iy + 0.5);
  }

  void clearLayer(Layer& l) noexcept {
    for (int c : l.touched) {
      const auto i = static_cast<std::size_t>(c);
      l.count[i] = 0;
      l.weight[i] = 0.f;
      l.sx[i] = 0.f;
      l.sy[i] = 0.f;
      l.hmax[i] = kNaNf;
    }
    l.touched.clear();
    l.occupied = 0;
    l.stamp = kNaN;
  }

  void rasterize() noexcept {
    std::fill(static_mask.begin(), static_mask.end(), std::uint8_t{0});
    const double m = opt.static_margin;
    for (const StaticFootprint& f : footprints) {
      const double hx = 0.5 * f.size.x() + m, hy = 0.5 * f.size.y() + m;
      const double c = std::cos(f.yaw), s = std::sin(f.yaw);
      const double ex = std::abs(c) * hx + std::abs(s) * hy;
      const double ey = std::abs(s) * hx + std::abs(c) * hy;
      const int x0 = std::max(0, static_cast<int>(std::floor((f.center.x() - ex - origin.x()) / opt.resolution)));
      const int x1 = std::min(nx - 1, static_cast<int>(std::floor((f.center.x() + ex - origin.x()) / opt.resolution)));
      const int y0 = std::max(0, static_cast<int>(std::floor((f.center.y() - ey - origin.y()) / opt.resolution)));
      const int y1 = std::min(ny - 1, static_cast<int>(std::floor((f.center.y() + ey - origin.y()) / opt.resolution)));
      for (int iy = y0; iy <= y1; ++iy) {
        for (int ix = x0; ix <= x1; ++ix) {
          const Eigen::Vector2d d = centerOf(ix, iy) - f.center;
          const double lx = c * d.x() + s * d.y();
          const double ly = -s * d.x() + c * d.y();
          if (std::abs(lx) <= hx && std::abs(ly) <= hy) {
            static_mask[static_cast<std::size_t>(index(ix, iy))] = 1;
          }
        }
      }
    }
  }

  bool setCenter(const Eigen::Vector2d& center) noexcept {
    if (!center.allFinite()) return false;
    const double r = opt.resolution;
    const Eigen::Vector2d snapped((center / r).array().round().matrix() * r);
    origin = snapped - 0.5 * r * Eigen::Vector2d(nx, ny);
    for (Layer& l : layers) clearLayer(l);
    open = -1;
    rasterize();
    return true;
  }
};

ObstacleGrid::ObstacleGrid(const ObstacleGridOptions& o, std::vector<ObstacleGridSensor> sensors)
    : impl_(std::make_unique<Impl>()) {
  SAFEMANIP_CHECK(std::isfinite(o.resolution) && o.resolution > 0.0, InvalidArgumentError,
                  "ObstacleGridOptions::resolution must be positive, got ", o.resolution);
  SAFEMANIP_CHECK(std::isfinite(o.size_x) && o.size_x >= o.resolution, InvalidArgumentError,
                  "ObstacleGridOptions::size_x must be at least the resolution, got ", o.size_x);
  SAFEMANIP_CHECK(std::isfinite(o.size_y) && o.size_y >= o.resolution, InvalidArgumentError,
                  "ObstacleGridOptions::size_y must be at least the resolution, got ", o.size_y);
  SAFEMANIP_CHECK(o.size_x / o.resolution * (o.size_y / o.resolution) <= 1.0e8, InvalidArgumentError,
                  "ObstacleGridOptions: more than 1e8 cells (", o.size_x, " x ", o.size_y, " m at ",
                  o.resolution, " m)");
  SAFEMANIP_CHECK(o.center.allFinite(), InvalidArgumentError,
                  "ObstacleGridOptions::center must be finite, got (", o.center.x(), ", ",
                  o.center.y(), ")");
  SAFEMANIP_CHECK(std::isfinite(o.floor_z), InvalidArgumentError,
                  "ObstacleGridOptions::floor_z must be finite, got ", o.floor_z);
  SAFEMANIP_CHECK(std::isfinite(o.min_obstacle_height) && o.min_obstacle_height >= 0.0,
                  InvalidArgumentError,
                  "ObstacleGridOptions::min_obstacle_height must be >= 0, got ", o.min_obstacle_height);
  SAFEMANIP_CHECK(std::isfinite(o.ceiling_height) && o.ceiling_height > o.min_obstacle_height,
                  InvalidArgumentError,
                  "ObstacleGridOptions::ceiling_height must exceed min_obstacle_height, got ",
                  o.ceiling_height);
  SAFEMANIP_CHECK(o.outlier_min_points >= 1, InvalidArgumentError,
                  "ObstacleGridOptions::outlier_min_points must be >= 1, got ", o.outlier_min_points);
  SAFEMANIP_CHECK(std::isfinite(o.cluster_link_distance) &&
                      o.cluster_link_distance >= o.resolution * (1.0 - 1e-9),
                  InvalidArgumentError,
                  "ObstacleGridOptions::cluster_link_distance must be >= the resolution, got ",
                  o.cluster_link_distance);
  SAFEMANIP_CHECK(o.cluster_link_distance <= 20.0 * o.resolution, InvalidArgumentError,
                  "ObstacleGridOptions::cluster_link_distance must be at most 20 cells, got ",
                  o.cluster_link_distance);
  SAFEMANIP_CHECK(o.min_hypothesis_points >= 1, InvalidArgumentError,
                  "ObstacleGridOptions::min_hypothesis_points must be >= 1, got ",
                  o.min_hypothesis_points);
  SAFEMANIP_CHECK(std::isfinite(o.fusion_window) && o.fusion_window >= 0.0, InvalidArgumentError,
                  "ObstacleGridOptions::fusion_window must be >= 0, got ", o.fusion_window);
  SAFEMANIP_CHECK(std::isfinite(o.static_margin) && o.static_margin >= 0.0, InvalidArgumentError,
                  "ObstacleGridOptions::static_margin must be >= 0, got ", o.static_margin);
  SAFEMANIP_CHECK(o.max_hypotheses >= 1, InvalidArgumentError,
                  "ObstacleGridOptions::max_hypotheses must be >= 1, got ", o.max_hypotheses);
  SAFEMANIP_CHECK(!sensors.empty(), InvalidArgumentError, "ObstacleGrid: no sensors");
  SAFEMANIP_CHECK(sensors.size() <= static_cast<std::size_t>(kMaxTrackingSensors),
                  InvalidArgumentError, "ObstacleGrid: ", sensors.size(),
                  " sensors, at most ", kMaxTrackingSensors, " supported");
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    SAFEMANIP_CHECK(!sensors[i].id.empty(), InvalidArgumentError, "ObstacleGrid: sensor ", i,
                    " has an empty id");
    SAFEMANIP_CHECK(std::isfinite(sensors[i].centroid_offset) && sensors[i].centroid_offset >= 0.0,
                    InvalidArgumentError, "ObstacleGrid: sensor '", sensors[i].id,
                    "' centroid_offset must be >= 0, got ", sensors[i].centroid_offset);
    for (std::size_t j = 0; j < i; ++j) {
      SAFEMANIP_CHECK(sensors[j].id != sensors[i].id, InvalidArgumentError,
                      "ObstacleGrid: duplicate sensor id '", sensors[i].id, "'");
    }
  }
  Impl& m = *impl_;
  m.opt = o;
  m.sensors = std::move(sensors);
  m.nx = std::max(1, static_cast<int>(std::lround(o.size_x / o.resolution)));
  m.ny = std::max(1, static_cast<int>(std::lround(o.size_y / o.resolution)));
  m.link_cells = std::max(1, static_cast<int>(std::floor(o.cluster_link_distance / o.resolution + 1e-9)));
  const auto n = static_cast<std::size_t>(m.nx) * static_cast<std::size_t>(m.ny);
  m.static_mask.assign(n, 0);
  m.label.assign(n, -1);
  m.queue.reserve(n);
  m.outliers.reserve(n);
  m.layers.resize(m.sensors.size());
  for (std::size_t s = 0; s < m.sensors.size(); ++s) {
    Impl::Layer& l = m.layers[s];
    l.count.assign(n, 0);
    l.weight.assign(n, 0.f);
    l.sx.assign(n, 0.f);
    l.sy.assign(n, 0.f);
    l.hmax.assign(n, kNaNf);
    l.touched.reserve(n);
    l.is3d = is3D(m.sensors[s].kind);
    l.offset = m.sensors[s].centroid_offset;
    l.range_exponent = l.is3d ? 2.0 : 1.0;
  }
  m.setCenter(o.center);
  m.opt.center = m.origin + 0.5 * o.resolution * Eigen::Vector2d(m.nx, m.ny);
}

ObstacleGrid::~ObstacleGrid() = default;
ObstacleGrid::ObstacleGrid(ObstacleGrid&&) noexcept = default;
ObstacleGrid& ObstacleGrid::operator=(ObstacleGrid&&) noexcept = default;

const ObstacleGridOptions& ObstacleGrid::options() const noexcept { return impl_->opt; }
const std::vector<ObstacleGridSensor>& ObstacleGrid::sensors() const noexcept {
  return impl_->sensors;
}
int ObstacleGrid::sensorIndex(const std::string& id) const noexcept {
  for (std::size_t i = 0; i < impl_->sensors.size(); ++i) {
    if (impl_->sensors[i].id == id) return static_cast<int>(i);
  }
  return -1;
}
int ObstacleGrid::cellsX() const noexcept { return impl_->nx; }
int ObstacleGrid::cellsY() const noexcept { return impl_->ny; }
Eigen::Vector2d ObstacleGrid::origin() const noexcept { return impl_->origin; }
Eigen::Vector2d ObstacleGrid::center() const noexcept { return impl_->opt.center; }

bool ObstacleGrid::cellOf(const Eigen::Vector2d& p, int& ix, int& iy) const noexcept {
  const Impl& m = *impl_;
  if (!p.allFinite()) return false;
  const double fx = (p.x() - m.origin.x()) / m.opt.resolution;
  const double fy = (p.y() - m.origin.y()) / m.opt.resolution;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < m.nx && fy < m.ny)) return false;
  ix = static_cast<int>(fx);
  iy = static_cast<int>(fy);
  return m.inside(ix, iy);
}

Eigen::Vector2d ObstacleGrid::cellCenter(int ix, int iy) const noexcept {
  return impl_->centerOf(ix, iy);
}

Status ObstacleGrid::setCenter(const Eigen::Vector2d& center) noexcept {
  Impl& m = *impl_;
  if (!m.setCenter(center)) return Status::kInvalidInput;
  m.opt.center = m.origin + 0.5 * m.opt.resolution * Eigen::Vector2d(m.nx, m.ny);
  return Status::kSuccess;
}

void ObstacleGrid::setStaticFootprints(const std::vector<StaticFootprint>& footprints) {
  for (std::size_t i = 0; i < footprints.size(); ++i) {
    const StaticFootprint& f = footprints[i];
    SAFEMANIP_CHECK(f.center.allFinite() && std::isfinite(f.yaw), InvalidArgumentError,
                    "static footprint ", i, ": non-finite centre or yaw");
    SAFEMANIP_CHECK(f.size.allFinite() && f.size.minCoeff() >= 0.0, InvalidArgumentError,
                    "static footprint ", i, ": size must be finite and >= 0, got (", f.size.x(),
                    ", ", f.size.y(), ")");
  }
  impl_->footprints = footprints;
  impl_->rasterize();
}

void ObstacleGrid::addStaticPoints(const std::vector<Eigen::Vector2d>& points_world) {
  for (const Eigen::Vector2d& p : points_world) {
    int ix = 0, iy = 0;
    if (cellOf(p, ix, iy)) impl_->static_mask[static_cast<std::size_t>(impl_->index(ix, iy))] = 1;
  }
}

bool ObstacleGrid::isStatic(int ix, int iy) const noexcept {
  return impl_->inside(ix, iy) &&
         impl_->static_mask[static_cast<std::size_t>(impl_->index(ix, iy))] != 0;
}

Status ObstacleGrid::beginFrame(int sensor, double stamp,
                                const Eigen::Vector3d& sensor_origin_world) noexcept {
  Impl& m = *impl_;
  m.open = -1;
  if (sensor < 0 || sensor >= static_cast<int>(m.layers.size()) || !std::isfinite(stamp) ||
      !sensor_origin_world.allFinite()) {
    return Status::kInvalidInput;
  }
  Impl::Layer& l = m.layers[static_cast<std::size_t>(sensor)];
  m.clearLayer(l);
  l.stamp = stamp;
  l.origin = sensor_origin_world;
  m.open = sensor;
  return Status::kSuccess;
}

bool ObstacleGrid::addPoint(const Eigen::Vector3d& p, double weight) noexcept {
  Impl& m = *impl_;
  if (m.open < 0 || !p.allFinite() || !(weight > 0.0) || !std::isfinite(weight)) return false;
  const double h = p.z() - m.opt.floor_z;
  if (!(h > m.opt.min_obstacle_height && h < m.opt.ceiling_height)) return false;
  const double fx = (p.x() - m.origin.x()) / m.opt.resolution;
  const double fy = (p.y() - m.origin.y()) / m.opt.resolution;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < m.nx && fy < m.ny)) return false;
  const int ix = std::min(m.nx - 1, static_cast<int>(fx));
  const int iy = std::min(m.ny - 1, static_cast<int>(fy));
  const int c = m.index(ix, iy);
  const auto i = static_cast<std::size_t>(c);
  if (m.static_mask[i] != 0) return false;
  Impl::Layer& l = m.layers[static_cast<std::size_t>(m.open)];
  if (l.count[i] == 0) {
    l.touched.push_back(c);  // capacity reserved for every cell: never allocates
    ++l.occupied;
  }
  if (l.count[i] == std::numeric_limits<std::uint16_t>::max()) return true;
  ++l.count[i];
  const double range = (p - l.origin).norm();
  const double rn = l.is3d ? range * range : range;
  l.weight[i] += static_cast<float>(weight * rn);
  const Eigen::Vector2d cc = m.centerOf(ix, iy);
  l.sx[i] += static_cast<float>(p.x() - cc.x());
  l.sy[i] += static_cast<float>(p.y() - cc.y());
  if (l.is3d) {
    const float hf = static_cast<float>(h);
    if (!(l.hmax[i] >= hf)) l.hmax[i] = hf;
  }
  return true;
}

Status ObstacleGrid::endFrame() noexcept {
  Impl& m = *impl_;
  if (m.open < 0) return Status::kInvalidInput;
  Impl::Layer& l = m.layers[static_cast<std::size_t>(m.open)];
  m.open = -1;
  if (m.opt.outlier_min_points <= 1) return Status::kSuccess;
  m.outliers.clear();
  for (int c : l.touched) {
    const auto i = static_cast<std::size_t>(c);
    if (l.count[i] == 0 || l.count[i] >= m.opt.outlier_min_points) continue;
    const int ix = c % m.nx, iy = c / m.nx;
    bool neighbour = false;
    for (int dy = -1; dy <= 1 && !neighbour; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !m.inside(ix + dx, iy + dy)) continue;
        if (l.count[static_cast<std::size_t>(m.index(ix + dx, iy + dy))] > 0) {
          neighbour = true;
          break;
        }
      }
    }
    if (!neighbour) m.outliers.push_back(c);
  }
  for (int c : m.outliers) {
    const auto i = static_cast<std::size_t>(c);
    l.count[i] = 0;
    l.weight[i] = 0.f;
    l.sx[i] = 0.f;
    l.sy[i] = 0.f;
    l.hmax[i] = kNaNf;
    --l.occupied;
  }
  return Status::kSuccess;
}

void ObstacleGrid::clearSensor(int sensor) noexcept {
  Impl& m = *impl_;
  if (sensor < 0 || sensor >= static_cast<int>(m.layers.size())) return;
  if (m.open == sensor) m.open = -1;
  m.clearLayer(m.layers[static_cast<std::size_t>(sensor)]);
}

void ObstacleGrid::clear() noexcept {
  for (int s = 0; s < static_cast<int>(impl_->layers.size()); ++s) clearSensor(s);
}

Status ObstacleGrid::extractHypotheses(int sensor, std::vector<Hypothesis>& out) const noexcept {
  const Impl& m = *impl_;
  if (sensor < 0 || sensor >= static_cast<int>(m.layers.size())) return Status::kInvalidInput;
  const auto max_h = static_cast<std::size_t>(m.opt.max_hypotheses);
  if (out.capacity() < max_h) {
    try {
      out.reserve(max_h);
    } catch (...) {
      return Status::kInvalidInput;
    }
  }
  out.clear();
  const Impl::Layer& l = m.layers[static_cast<std::size_t>(sensor)];
  if (!std::isfinite(l.stamp)) return Status::kSuccess;
  const double res = m.opt.resolution;
  const double half_diag = 0.5 * std::sqrt(2.0) * res;
  const int r = m.link_cells;
  const int ns = static_cast<int>(m.layers.size());
  // Layers that contribute features: recent ones (the producing layer always).
  bool fresh[kMaxTrackingSensors] = {};
  for (int s = 0; s < ns; ++s) {
    const double st = m.layers[static_cast<std::size_t>(s)].stamp;
    fresh[s] = s == sensor || (std::isfinite(st) && std::abs(st - l.stamp) <= m.opt.fusion_window);
  }
  for (int seed : l.touched) {
    const auto si = static_cast<std::size_t>(seed);
    if (l.count[si] == 0 || m.label[si] >= 0) continue;
    // Breadth-first search over cells within r cells (Chebyshev) of each other.
    m.queue.clear();
    m.queue.push_back(seed);
    m.label[si] = 1;
    std::size_t head = 0;
    long points = 0;
    double sx = 0.0, sy = 0.0;
    int x0 = m.nx, x1 = -1, y0 = m.ny, y1 = -1;
    while (head < m.queue.size()) {
      const int c = m.queue[head++];
      const auto ci = static_cast<std::size_t>(c);
      const int ix = c % m.nx, iy = c / m.nx;
      const Eigen::Vector2d cc = m.centerOf(ix, iy);
      points += l.count[ci];
      sx += cc.x() * l.count[ci] + l.sx[ci];
      sy += cc.y() * l.count[ci] + l.sy[ci];
      x0 = std::min(x0, ix);
      x1 = std::max(x1, ix);
      y0 = std::min(y0, iy);
      y1 = std::max(y1, iy);
      for (int dy = -r; dy <= r; ++dy) {
        const int jy = iy + dy;
        if (jy < 0 || jy >= m.ny) continue;
        for (int dx = -r; dx <= r; ++dx) {
          const int jx = ix + dx;
          if (jx < 0 || jx >= m.nx) continue;
          const auto j = static_cast<std::size_t>(m.index(jx, jy));
          if (l.count[j] == 0 || m.label[j] >= 0) continue;
          m.label[j] = 1;
          m.queue.push_back(static_cast<int>(j));
        }
      }
    }
    if (points < m.opt.min_hypothesis_points) continue;
    Hypothesis h;
    h.sensor = sensor;
    h.stamp = l.stamp;
    h.cells = static_cast<int>(m.queue.size());
    h.points = static_cast<int>(points);
    h.raw_centroid = Eigen::Vector2d(sx, sy) / static_cast<double>(points);
    h.centroid = h.raw_centroid;
    const Eigen::Vector2d dir = h.raw_centroid - l.origin.head<2>();
    const double dn = dir.norm();
    if (l.offset > 0.0 && dn > 1e-6) h.centroid += (l.offset / dn) * dir;
    h.min_corner = m.origin + res * Eigen::Vector2d(x0, y0);
    h.max_corner = m.origin + res * Eigen::Vector2d(x1 + 1, y1 + 1);
    double radius = 0.0, own_weight = 0.0, height = kNaN;
    for (int c : m.queue) {
      const auto ci = static_cast<std::size_t>(c);
      radius = std::max(radius, (m.centerOf(c % m.nx, c / m.nx) - h.centroid).norm());
      own_weight += l.weight[ci];
      if (l.is3d && std::isfinite(l.hmax[ci]) && !(height >= l.hmax[ci])) height = l.hmax[ci];
    }
    h.radius = radius + half_diag;
    h.features.density[static_cast<std::size_t>(sensor)] =
        static_cast<float>(own_weight / static_cast<double>(h.cells));
    // Features of the other recent layers over the component's box grown by the link distance.
    const int bx0 = std::max(0, x0 - r), bx1 = std::min(m.nx - 1, x1 + r);
    const int by0 = std::max(0, y0 - r), by1 = std::min(m.ny - 1, y1 + r);
    for (int s = 0; s < ns; ++s) {
      if (s == sensor || !fresh[s]) continue;
      const Impl::Layer& o = m.layers[static_cast<std::size_t>(s)];
      if (o.occupied == 0) continue;
      double w = 0.0;
      int cells = 0;
      for (int iy = by0; iy <= by1; ++iy) {
        for (int ix = bx0; ix <= bx1; ++ix) {
          const auto ci = static_cast<std::size_t>(m.index(ix, iy));
          if (o.count[ci] == 0) continue;
          w += o.weight[ci];
          ++cells;
          if (o.is3d && std::isfinite(o.hmax[ci]) && !(height >= o.hmax[ci])) height = o.hmax[ci];
        }
      }
      if (cells > 0) {
        h.features.density[static_cast<std::size_t>(s)] = static_cast<float>(w / cells);
      }
    }
    h.height = height;
    if (out.size() < max_h) {
      out.push_back(h);
    } else {
      auto smallest = std::min_element(out.begin(), out.end(), [](const Hypothesis& a,
                                                                   const Hypothesis& b) {
        return a.points < b.points;
      });
      if (smallest->points < h.points) *smallest = h;
    }
  }
  for (int c : l.touched) m.label[static_cast<std::size_t>(c)] = -1;
  return Status::kSuccess;
}

int ObstacleGrid::pointCount(int sensor, int ix, int iy) const noexcept {
  const Impl& m = *impl_;
  if (sensor < 0 || sensor >= static_cast<int>(m.layers.size()) || !m.inside(ix, iy)) return 0;
  return m.layers[static_cast<std::size_t>(sensor)].count[static_cast<std::size_t>(m.index(ix, iy))];
}

double ObstacleGrid::cellHeight(int sensor, int ix, int iy) const noexcept {
  const Impl& m = *impl_;
  if (sensor < 0 || sensor >= static_cast<int>(m.layers.size()) || !m.inside(ix, iy)) return kNaN;
  return m.layers[static_cast<std::size_t>(sensor)].hmax[static_cast<std::size_t>(m.index(ix, iy))];
}

double ObstacleGrid::layerStamp(int sensor) const noexcept {
  const Impl& m = *impl_;
  if (sensor < 0 || sensor >= static_cast<int>(m.layers.size())) return kNaN;
  return m.layers[static_cast<std::size_t>(sensor)].stamp;
}

int ObstacleGrid::occupiedCells(int sensor) const noexcept {
  const Impl& m = *impl_;
  if (sensor < 0 || sensor >= static_cast<int>(m.layers.size())) return 0;
  return m.layers[static_cast<std::size_t>(sensor)].occupied;
}

}  // namespace safemanip
