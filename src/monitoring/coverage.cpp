#include "safemanip/monitoring/coverage.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "safemanip/core/error.hpp"

namespace safemanip {

const char* toString(CoverageClass c) noexcept {
  switch (c) {
    case CoverageClass::kSeen:
      return "seen";
    case CoverageClass::kRobotOccluded:
      return "robot_occluded";
    case CoverageClass::kObstacleOccluded:
      return "obstacle_occluded";
    case CoverageClass::kNeverSeen:
      return "never_seen";
  }
  return "invalid";
}

CoverageAccumulator::CoverageAccumulator(const VoxelGridSpec& grid) : grid_(grid) {
  grid_.validate();
  for (auto& c : counts_) c.assign(grid_.numVoxels(), 0U);
}

Status CoverageAccumulator::addConfiguration(
    const std::vector<const SensorVoxelSets*>& sensors) noexcept {
  const std::size_t n = grid_.numVoxels();
  for (const SensorVoxelSets* s : sensors) {
    if (s == nullptr) continue;
    const VoxelGridSpec& g = s->grid();
    if (s->numVoxels() != n || g.size != grid_.size || g.resolution != grid_.resolution ||
        g.origin != grid_.origin) {
      return Status::kInvalidInput;
    }
  }
  // Voxel by voxel over all sensors: no scratch, and each sensor's bytes are read in order.
  std::uint32_t* seen = counts_[0].data();
  std::uint32_t* robot = counts_[1].data();
  std::uint32_t* obstacle = counts_[2].data();
  std::uint32_t* never = counts_[3].data();
  for (std::size_t v = 0; v < n; ++v) {
    std::uint8_t any = 0;
    for (const SensorVoxelSets* s : sensors) {
      if (s == nullptr) continue;
      std::uint8_t b = s->bits()[v];
      if (!s->contributes_free_space) b = static_cast<std::uint8_t>(b & ~kSetF);
      any = static_cast<std::uint8_t>(any | b);
    }
    if ((any & kSetF) != 0) {
      ++seen[v];
    } else if ((any & kSetR) != 0) {
      ++robot[v];
    } else if ((any & (kSetO | kSetP)) != 0) {
      ++obstacle[v];
    } else {
      ++never[v];
    }
  }
  ++num_configurations_;
  return Status::kSuccess;
}

void CoverageAccumulator::clear() noexcept {
  for (auto& c : counts_) std::fill(c.begin(), c.end(), 0U);
  num_configurations_ = 0;
}

std::uint32_t CoverageAccumulator::count(CoverageClass c, std::size_t linear) const noexcept {
  const auto& v = counts_[static_cast<std::size_t>(c)];
  return linear < v.size() ? v[linear] : 0U;
}

namespace {

template <typename InRegion>
CoverageFractions computeFractions(const VoxelGridSpec& grid, std::size_t num_configurations,
                                   const std::vector<std::uint32_t> (&counts)[kNumCoverageClasses],
                                   InRegion in_region) noexcept {
  CoverageFractions f;
  f.num_configurations = num_configurations;
  double sums[kNumCoverageClasses] = {0.0, 0.0, 0.0, 0.0};
  std::size_t always = 0, never = 0;
  const std::size_t n = grid.numVoxels();
  const auto nc = static_cast<std::uint32_t>(num_configurations);
  for (std::size_t v = 0; v < n; ++v) {
    if (!in_region(v)) continue;
    ++f.num_voxels;
    for (std::size_t c = 0; c < kNumCoverageClasses; ++c) sums[c] += counts[c][v];
    if (num_configurations > 0 && counts[0][v] == nc) ++always;
    if (counts[0][v] == 0) ++never;
  }
  if (f.num_voxels == 0 || num_configurations == 0) return f;
  const double total = static_cast<double>(f.num_voxels) * static_cast<double>(num_configurations);
  for (std::size_t c = 0; c < kNumCoverageClasses; ++c) f.mean[c] = sums[c] / total;
  f.seen_always = static_cast<double>(always) / static_cast<double>(f.num_voxels);
  f.seen_never = static_cast<double>(never) / static_cast<double>(f.num_voxels);
  return f;
}

// Centre of voxel `linear` of `grid` (grid frame).
Eigen::Vector3d centerOf(const VoxelGridSpec& grid, std::size_t linear) noexcept {
  const auto sx = static_cast<std::size_t>(grid.size.x());
  const auto sy = static_cast<std::size_t>(grid.size.y());
  const std::size_t i = linear % sx;
  const std::size_t j = (linear / sx) % sy;
  const std::size_t k = linear / (sx * sy);
  return grid.origin + grid.resolution * Eigen::Vector3d(static_cast<double>(i) + 0.5,
                                                         static_cast<double>(j) + 0.5,
                                                         static_cast<double>(k) + 0.5);
}

std::string escapeXml(const std::string& s) {
  std::string out;
  for (const char ch : s) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

constexpr const char* kClassColour[kNumCoverageClasses] = {"#2ca02c", "#ff8fb1", "#ff9a2e",
                                                           "#404040"};

}  // namespace

CoverageFractions CoverageAccumulator::fractions() const noexcept {
  return computeFractions(grid_, num_configurations_, counts_, [](std::size_t) { return true; });
}

CoverageFractions CoverageAccumulator::fractionsInBox(
    const Eigen::AlignedBox3d& box) const noexcept {
  return computeFractions(grid_, num_configurations_, counts_,
                          [&](std::size_t v) { return box.contains(centerOf(grid_, v)); });
}

CoverageFractions CoverageAccumulator::fractionsInSphere(const Eigen::Vector3d& center,
                                                         double radius) const noexcept {
  const double r2 = radius * radius;
  return computeFractions(grid_, num_configurations_, counts_, [&](std::size_t v) {
    return (centerOf(grid_, v) - center).squaredNorm() <= r2;
  });
}

CoverageFractions CoverageAccumulator::fractionsInMask(
    const std::vector<std::uint8_t>& mask) const noexcept {
  if (mask.size() != grid_.numVoxels()) {
    CoverageFractions f;
    f.num_configurations = num_configurations_;
    return f;
  }
  return computeFractions(grid_, num_configurations_, counts_,
                          [&](std::size_t v) { return mask[v] != 0; });
}

CoverageClass CoverageAccumulator::dominantClass(std::size_t linear) const noexcept {
  if (linear >= grid_.numVoxels() || num_configurations_ == 0) return CoverageClass::kNeverSeen;
  // Scanning from the least covered class keeps ties on the less covered side.
  std::size_t best = kNumCoverageClasses - 1;
  for (std::size_t c = kNumCoverageClasses - 1; c-- > 0;) {
    if (counts_[c][linear] > counts_[best][linear]) best = c;
  }
  return static_cast<CoverageClass>(best);
}

void CoverageAccumulator::writeSvgSlices(const std::string& path,
                                         const CoverageSvgOptions& options) const {
  SAFEMANIP_CHECK(!options.heights.empty(), InvalidArgumentError,
                  "CoverageAccumulator::writeSvgSlices(", path, "): no slice heights given");
  SAFEMANIP_CHECK(std::isfinite(options.cell_pixels) && options.cell_pixels > 0.0,
                  InvalidArgumentError, "CoverageAccumulator::writeSvgSlices(", path,
                  "): cell_pixels must be positive, got ", options.cell_pixels);
  const double z_lo = grid_.origin.z();
  const double z_hi = grid_.maxCorner().z();
  std::vector<int> layers;
  for (const double h : options.heights) {
    SAFEMANIP_CHECK(std::isfinite(h) && h >= z_lo && h < z_hi, InvalidArgumentError,
                    "CoverageAccumulator::writeSvgSlices(", path, "): height ", h,
                    " m is outside the grid's z range [", z_lo, ", ", z_hi, ") m");
    const int k =
        std::min(grid_.size.z() - 1, static_cast<int>(std::floor((h - z_lo) / grid_.resolution)));
    layers.push_back(k);
  }

  std::ofstream out(path, std::ios_base::out | std::ios_base::trunc);
  SAFEMANIP_CHECK(out.is_open(), FileError, path,
                  "cannot open the file to write the coverage slices (.svg)");

  const double px = options.cell_pixels;
  const int nx = grid_.size.x(), ny = grid_.size.y();
  const double panel_w = px * nx, panel_h = px * ny;
  const double margin = 20.0, label_h = 18.0, title_h = options.title.empty() ? 0.0 : 24.0;
  const double legend_h = 22.0;
  const auto cols =
      static_cast<std::size_t>(std::max<std::size_t>(1, std::min<std::size_t>(layers.size(), 4)));
  const std::size_t rows = (layers.size() + cols - 1) / cols;
  const double width = margin + static_cast<double>(cols) * (panel_w + margin);
  const double height =
      title_h + legend_h + margin + static_cast<double>(rows) * (panel_h + label_h + margin);
  const std::size_t nc = std::max<std::size_t>(1, num_configurations_);

  char buf[256];
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  std::snprintf(buf, sizeof buf,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
                "viewBox=\"0 0 %.0f %.0f\" font-family=\"sans-serif\" font-size=\"12\">\n",
                width, height, width, height);
  out << buf;
  out << "<rect x=\"0\" y=\"0\" width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  double y0 = 0.0;
  if (!options.title.empty()) {
    std::snprintf(buf, sizeof buf, "<text x=\"%.1f\" y=\"17\" font-size=\"15\">", margin);
    out << buf << escapeXml(options.title) << "</text>\n";
    y0 += title_h;
  }
  // Legend.
  {
    double x = margin;
    for (std::size_t c = 0; c < kNumCoverageClasses; ++c) {
      std::snprintf(buf, sizeof buf,
                    "<rect class=\"legend\" x=\"%.1f\" y=\"%.1f\" width=\"12\" height=\"12\" "
                    "fill=\"%s\"/><text x=\"%.1f\" y=\"%.1f\">%s</text>\n",
                    x, y0 + 4.0, kClassColour[c], x + 16.0, y0 + 14.5,
                    toString(static_cast<CoverageClass>(c)));
      out << buf;
      x += 140.0;
    }
    std::snprintf(buf, sizeof buf, "<text x=\"%.1f\" y=\"%.1f\">(%zu configurations)</text>\n", x,
                  y0 + 14.5, num_configurations_);
    out << buf;
    y0 += legend_h;
  }
  for (std::size_t p = 0; p < layers.size(); ++p) {
    const int k = layers[p];
    const double left = margin + static_cast<double>(p % cols) * (panel_w + margin);
    const double top = y0 + margin + static_cast<double>(p / cols) * (panel_h + label_h + margin);
    const double z_mid = z_lo + (k + 0.5) * grid_.resolution;
    std::snprintf(buf, sizeof buf,
                  "<g class=\"slice\" data-layer=\"%d\"><text x=\"%.1f\" y=\"%.1f\">z = %.3f m "
                  "(layer %d)</text>\n",
                  k, left, top + 13.0, z_mid, k);
    out << buf;
    const double cell_top = top + label_h;
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const std::size_t v = static_cast<std::size_t>(i) +
                              static_cast<std::size_t>(nx) *
                                  (static_cast<std::size_t>(j) +
                                   static_cast<std::size_t>(ny) * static_cast<std::size_t>(k));
        const CoverageClass c = dominantClass(v);
        const auto ci = static_cast<std::size_t>(c);
        const double share = num_configurations_ == 0
                                 ? 1.0
                                 : static_cast<double>(counts_[ci][v]) / static_cast<double>(nc);
        // y up: row j = 0 at the bottom of the panel.
        std::snprintf(buf, sizeof buf,
                      "<rect class=\"cell\" x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" "
                      "fill=\"%s\" fill-opacity=\"%.3f\"/>\n",
                      left + px * i, cell_top + px * (ny - 1 - j), px, px, kClassColour[ci],
                      0.25 + 0.75 * share);
        out << buf;
      }
    }
    std::snprintf(buf, sizeof buf,
                  "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"none\" "
                  "stroke=\"black\"/></g>\n",
                  left, cell_top, panel_w, panel_h);
    out << buf;
  }
  out << "</svg>\n";
  out.close();
  SAFEMANIP_CHECK(!out.fail(), FileError, path, "cannot write the coverage slices (.svg)");
}

std::unique_ptr<octomap::OcTree> CoverageAccumulator::toOcTree(double min_seen_fraction) const {
  SAFEMANIP_CHECK(min_seen_fraction >= 0.0 && min_seen_fraction <= 1.0, InvalidArgumentError,
                  "CoverageAccumulator::toOcTree: min_seen_fraction must be in [0, 1], got ",
                  min_seen_fraction);
  auto tree = std::make_unique<octomap::OcTree>(grid_.resolution);
  const float occupied_log = tree->getClampingThresMaxLog();
  const float free_log = tree->getClampingThresMinLog();
  const double needed = min_seen_fraction * static_cast<double>(num_configurations_);
  const std::size_t n = grid_.numVoxels();
  for (std::size_t v = 0; v < n; ++v) {
    // With no configuration nothing was seen: every voxel is uncovered.
    const bool covered = num_configurations_ > 0 && static_cast<double>(counts_[0][v]) >= needed &&
                         counts_[0][v] > 0;
    const Eigen::Vector3d c = centerOf(grid_, v);
    tree->setNodeValue(octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                        static_cast<float>(c.z())),
                       covered ? free_log : occupied_log, true);
  }
  tree->updateInnerOccupancy();
  return tree;
}

void CoverageAccumulator::writeBinary(const std::string& path, double min_seen_fraction) const {
  std::unique_ptr<octomap::OcTree> tree = toOcTree(min_seen_fraction);
  // The stream is opened here (not by OctoMap, which would print its own error message).
  std::ofstream out(path, std::ios_base::out | std::ios_base::binary | std::ios_base::trunc);
  SAFEMANIP_CHECK(out.is_open(), FileError, path,
                  "cannot open the file to write the coverage map (.bt)");
  const bool written = tree->writeBinary(out);
  out.close();
  SAFEMANIP_CHECK(written && !out.fail(), FileError, path,
                  "cannot write the coverage map as an OctoMap binary file");
}

}  // namespace safemanip
