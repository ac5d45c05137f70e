// Example 03: monitor the paper's use-case scene for a few seconds with the paper's four sensors
// (two SICK S300, two Kinects), fuse their frames into the occlusion-aware voxel obstacle model
// at 15 Hz, print the timing, the unknown space, the robot-obstacle distance and the sensor
// health of every update, and write the last model as OctoMap files and an isometric picture
// (occupied red, occluded rose, the robot blue-grey, the nearest points joined in yellow, as in
// the paper's figures).
//
//   03_workspace_monitoring [output dir] [seconds]
//
// Files: obstacle_model.bt (occupied and occluded voxels both as occupied leaves, free voxels
// free; VoxelObstacleModel::writeBinary), obstacle_occupied.bt and obstacle_occluded.bt (only
// the occupied, only the occluded voxels as occupied leaves, so that octovis shows them apart),
// obstacle_model.svg.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <safemanip/core.hpp>
#include <safemanip/monitoring.hpp>
#include <safemanip/sim.hpp>

#include "common/sim_monitoring.hpp"

using namespace safemanip;

namespace {

// The model with only the voxels of `keep` (occupied or occluded) as obstacles: the other
// obstacle label becomes unknown (left out of the .bt file).
VoxelObstacleModel onlyLabel(const VoxelObstacleModel& m, VoxelLabel keep) {
  VoxelObstacleModel out = m;
  for (std::size_t v = 0; v < out.numVoxels(); ++v) {
    const VoxelLabel l = out.label(v);
    if ((l == VoxelLabel::kOccupied || l == VoxelLabel::kOccluded) && l != keep) {
      out.setLabel(v, VoxelLabel::kUnknown);
    }
  }
  return out;
}

// Isometric picture of the obstacle voxels, the robot voxels and the nearest points, seen from
// (+x, -y, +z) of the base frame. Only faces between a drawn voxel and an undrawn one are drawn,
// back to front (painter's order x - y + z). The floor layer (the lowest voxel layer, where the
// floor's returns fall) is left out so that it does not hide everything else.
void writeIsometricSvg(const std::string& path, const VoxelObstacleModel& m,
                       const LinkDistance& nearest, const std::string& caption) {
  const VoxelGridSpec& g = m.grid();
  enum Kind : std::uint8_t { kNone = 0, kOccupiedVoxel, kOccludedVoxel, kRobotVoxel };
  std::vector<std::uint8_t> kind(m.numVoxels(), kNone);
  for (std::size_t v = 0; v < m.numVoxels(); ++v) {
    const Eigen::Vector3i idx = m.voxelIndex(v);
    if (m.isRobot(idx)) {
      kind[v] = kRobotVoxel;
    } else if (idx.z() > 0 && m.label(v) == VoxelLabel::kOccupied) {
      kind[v] = kOccupiedVoxel;
    } else if (idx.z() > 0 && m.label(v) == VoxelLabel::kOccluded) {
      kind[v] = kOccludedVoxel;
    }
  }
  const auto solid = [&](int i, int j, int k) {
    const Eigen::Vector3i idx(i, j, k);
    return m.contains(idx) && kind[m.linearIndex(idx)] != kNone;
  };
  const Eigen::Vector3d right = Eigen::Vector3d(1, 1, 0).normalized();
  const Eigen::Vector3d up = Eigen::Vector3d(-1, 1, 2).normalized();
  const double scale = 110.0;  // [px/m]
  const Eigen::Vector3d lo = g.origin, hi = g.maxCorner();
  double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d p((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(),
                            (c & 4) ? hi.z() : lo.z());
    umin = std::min(umin, p.dot(right));
    umax = std::max(umax, p.dot(right));
    vmin = std::min(vmin, p.dot(up));
    vmax = std::max(vmax, p.dot(up));
  }
  const double margin = 20.0, top = 40.0;
  const double width = (umax - umin) * scale + 2 * margin;
  const double height = (vmax - vmin) * scale + 2 * margin + top;
  const auto sx = [&](const Eigen::Vector3d& p) { return margin + (p.dot(right) - umin) * scale; };
  const auto sy = [&](const Eigen::Vector3d& p) {
    return top + margin + (vmax - p.dot(up)) * scale;
  };

  std::FILE* f = std::fopen(path.c_str(), "w");
  SAFEMANIP_CHECK(f != nullptr, FileError, path, "cannot open the picture for writing");
  std::fprintf(f,
               "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/"
               "svg\" width=\"%.0f\" height=\"%.0f\" font-family=\"sans-serif\" "
               "font-size=\"13\">\n<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
               "<text x=\"%.0f\" y=\"20\">%s</text>\n"
               "<text x=\"%.0f\" y=\"36\" font-size=\"11\">occupied: red, occluded: rose, robot: "
               "blue-grey, nearest points: yellow; base frame, seen from (+x, -y, +z)</text>\n",
               width, height, margin, caption.c_str(), margin);
  // The grid's floor outline.
  {
    const Eigen::Vector3d c[4] = {{lo.x(), lo.y(), lo.z()},
                                  {hi.x(), lo.y(), lo.z()},
                                  {hi.x(), hi.y(), lo.z()},
                                  {lo.x(), hi.y(), lo.z()}};
    std::fprintf(f, "<polygon points=\"");
    for (const auto& p : c) std::fprintf(f, "%.1f,%.1f ", sx(p), sy(p));
    std::fprintf(f, "\" fill=\"#f4f4f4\" stroke=\"#999\"/>\n");
  }
  // Face colours per kind: top, +x side, -y side (shaded).
  const char* colours[4][3] = {{"", "", ""},
                               {"#e02020", "#b01818", "#c81c1c"},
                               {"#ffc0cb", "#e0a0ab", "#f0b0bb"},
                               {"#8fa3c8", "#6b7fa6", "#7d91b7"}};
  const int nx = g.size.x(), ny = g.size.y(), nz = g.size.z();
  const double r = g.resolution;
  // Back to front: increasing s = i - j + k.
  for (int s = -(ny - 1); s <= nx - 1 + nz - 1; ++s) {
    for (int k = 0; k < nz; ++k) {
      for (int i = 0; i < nx; ++i) {
        const int j = i + k - s;
        if (j < 0 || j >= ny || !solid(i, j, k)) continue;
        const std::uint8_t kd = kind[m.linearIndex(Eigen::Vector3i(i, j, k))];
        const Eigen::Vector3d o = g.origin + r * Eigen::Vector3d(i, j, k);
        const auto face = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              const Eigen::Vector3d& c, const Eigen::Vector3d& d, const char* col) {
          std::fprintf(
              f, "<polygon points=\"%.1f,%.1f %.1f,%.1f %.1f,%.1f %.1f,%.1f\" fill=\"%s\"/>\n",
              sx(a), sy(a), sx(b), sy(b), sx(c), sy(c), sx(d), sy(d), col);
        };
        if (!solid(i, j, k + 1)) {
          face(o + Eigen::Vector3d(0, 0, r), o + Eigen::Vector3d(r, 0, r),
               o + Eigen::Vector3d(r, r, r), o + Eigen::Vector3d(0, r, r), colours[kd][0]);
        }
        if (!solid(i + 1, j, k)) {
          face(o + Eigen::Vector3d(r, 0, 0), o + Eigen::Vector3d(r, r, 0),
               o + Eigen::Vector3d(r, r, r), o + Eigen::Vector3d(r, 0, r), colours[kd][1]);
        }
        if (!solid(i, j - 1, k)) {
          face(o, o + Eigen::Vector3d(r, 0, 0), o + Eigen::Vector3d(r, 0, r),
               o + Eigen::Vector3d(0, 0, r), colours[kd][2]);
        }
      }
    }
  }
  if (std::isfinite(nearest.distance)) {
    const Eigen::Vector3d& a = nearest.point_on_robot;
    const Eigen::Vector3d& b = nearest.point_on_obstacle;
    std::fprintf(f,
                 "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ffd700\" "
                 "stroke-width=\"4\"/>\n<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4\" fill=\"#ffd700\"/>"
                 "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4\" fill=\"#ffd700\"/>\n"
                 "<text x=\"%.1f\" y=\"%.1f\" fill=\"#806c00\">%.2f m</text>\n",
                 sx(a), sy(a), sx(b), sy(b), sx(a), sy(a), sx(b), sy(b), 0.5 * (sx(a) + sx(b)) + 6,
                 0.5 * (sy(a) + sy(b)) - 6, nearest.distance);
  }
  std::fprintf(f, "</svg>\n");
  const bool ok = std::fclose(f) == 0;
  SAFEMANIP_CHECK(ok, FileError, path, "cannot write the picture");
}

std::string health(const MonitorSnapshot& s) {
  std::string out;
  for (const SensorHealth& h : s.sensors) {
    out += " " + h.id + ":" + (h.corrupt ? "corrupt" : h.stale ? "stale" : h.used ? "ok" : "-");
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string outdir = argc > 1 ? argv[1] : ".";
    const double seconds = argc > 2 ? std::atof(argv[2]) : 3.0;
    const sim::Scene scene = sim::loadScene(resourcePath("scenes/use_case.yaml"));
    UrdfOptions uo;
    uo.planar_base = scene.robot.planar_base;
    const std::shared_ptr<const RobotModel> model =
        UrdfRobotModel::fromFile(resourcePath("robots/omnirob_lwr4.urdf"), uo);
    sim::SimWorld world(scene, model);

    const std::vector<MonitoredSensor> sensors = testing::monitoredSensorsFor(
        scene, {"laser_front", "laser_rear", "kinect_left", "kinect_right"});
    WorkspaceMonitorOptions options;  // 4 m x 4 m x 2.5 m around the base, 5 cm voxels
    WorkspaceMonitor monitor(model, sensors, options);
    std::printf("monitoring '%s' with %zu sensors, %d x %d x %d voxels of %.2f m\n",
                scene.name.c_str(), sensors.size(), monitor.grid().size.x(),
                monitor.grid().size.y(), monitor.grid().size.z(), monitor.grid().resolution);

    // The arm turns slowly about its first joint (0.15 rad/s) while the people walk by.
    const double dt = 1.0 / 150.0;    // divides the 25 Hz laser and 30 Hz camera periods
    const int steps_per_update = 10;  // 15 Hz updates
    Eigen::VectorXd command = Eigen::VectorXd::Zero(model->numJoints());
    command[model->jointIndex("lwr_joint_1")] = 0.15;
    const int updates = static_cast<int>(std::lround(seconds / (dt * steps_per_update)));

    MonitorSnapshot snap, last;
    MonitorDistance dist;
    std::vector<double> update_ms;
    std::printf(
        "   t [s]  update [ms]  distance [ms]  unknown  robot shadow  d_arm [m]  "
        "d_arm_incl_unknown [m]  true d_people [m]  sensors\n");
    for (int u = 0; u < updates; ++u) {
      testing::feed(world, monitor, dt, steps_per_update, command);
      const auto t0 = std::chrono::steady_clock::now();
      const Status st = monitor.update(snap);
      const auto t1 = std::chrono::steady_clock::now();
      if (st != Status::kSuccess) {
        std::printf("%8.3f  update: %s\n", world.time(), toString(st));
        continue;
      }
      const Status sd = monitor.distance(snap, dist);
      const auto t2 = std::chrono::steady_clock::now();
      const double ms_update = std::chrono::duration<double, std::milli>(t1 - t0).count();
      const double ms_dist = std::chrono::duration<double, std::milli>(t2 - t1).count();
      update_ms.push_back(ms_update);
      double true_people = INFINITY;
      for (const sim::BodyTruth& b : world.truth().bodies) {
        if (b.is_person) true_people = std::min(true_people, b.robot_distance);
      }
      // The arm's (manipulator links') distances: the platform stands on the floor, whose
      // voxels are obstacles, so its own distance is 0.
      std::printf(
          "%8.3f  %11.2f  %13.2f  %7.3f  %12.3f  %9.3f  %22.3f  %17.3f %s\n", snap.stamp, ms_update,
          ms_dist, snap.unknown_fraction, snap.robot_shadow_fraction,
          sd == Status::kSuccess ? dist.obstacles.manipulator_minimum.distance : NAN,
          sd == Status::kSuccess ? dist.including_unknown.manipulator_minimum.distance : NAN,
          true_people, health(snap).c_str());
      last = snap;
    }
    if (!last.model) {
      std::fprintf(stderr, "no snapshot was produced\n");
      return 1;
    }
    std::sort(update_ms.begin(), update_ms.end());
    std::printf("%zu updates: median %.2f ms, max %.2f ms\n", update_ms.size(),
                update_ms[update_ms.size() / 2], update_ms.back());

    const VoxelObstacleModel& m = *last.model;
    std::printf(
        "last model (t = %.3f s): %zu occupied, %zu occluded, %zu free, %zu unknown, %zu "
        "robot voxels\n",
        last.stamp, m.count(VoxelLabel::kOccupied), m.count(VoxelLabel::kOccluded),
        m.count(VoxelLabel::kFree), m.count(VoxelLabel::kUnknown), m.countRobot());
    m.writeBinary(outdir + "/obstacle_model.bt");
    onlyLabel(m, VoxelLabel::kOccupied).writeBinary(outdir + "/obstacle_occupied.bt");
    onlyLabel(m, VoxelLabel::kOccluded).writeBinary(outdir + "/obstacle_occluded.bt");
    if (monitor.distance(last, dist) != Status::kSuccess) {
      dist.obstacles.manipulator_minimum = LinkDistance{};
    }
    const LinkDistance& nearest = dist.obstacles.manipulator_minimum;
    char caption[200];
    std::snprintf(
        caption, sizeof caption, "use case, t = %.2f s: arm-obstacle distance %.3f m (%s)",
        last.stamp, nearest.distance,
        nearest.link >= 0 ? model->links()[static_cast<std::size_t>(nearest.link)].name.c_str()
                          : "-");
    writeIsometricSvg(outdir + "/obstacle_model.svg", m, nearest, caption);
    std::printf(
        "wrote %s/obstacle_model.bt, obstacle_occupied.bt, obstacle_occluded.bt and "
        "obstacle_model.svg\n",
        outdir.c_str());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
