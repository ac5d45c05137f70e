// Example 04: choose the demonstrator's Kinect poses by the coverage of the monitored volume
// (Frese, Zube and Frey chose theirs "by a 3D simulation of the covered space").
//
// For each candidate pose pair of the two Kinects (a variant of omnirob_lwr4.urdf with the masts
// and camera mounts moved), the empty room is rendered for a set of arm configurations (the
// neutral one plus seeded random ones within the limits whose arm stays clear of the platform
// and the floor), each frame goes through the monitoring's SensorProcessor, and a
// CoverageAccumulator counts per voxel how often it was seen free, hidden by the robot, hidden
// by the room, or not seen. Prints a markdown table and writes the best candidate's coverage as
// an SVG (one slice per height) and a .bt file.
//
//   04_sensor_placement [output dir] [random configurations] [seed]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <safemanip/core.hpp>
#include <safemanip/monitoring.hpp>
#include <safemanip/sim.hpp>

#include "common/sim_monitoring.hpp"

using namespace safemanip;

namespace {

// One candidate: the left camera's optical centre and aim point in the base frame; the right
// camera mirrors it at the x-z plane. The masts stand on the deck (z = 0.71 m) under the camera.
struct Candidate {
  std::string name;
  Eigen::Vector3d camera_left;
  Eigen::Vector3d aim_left;
};

constexpr double kDeck = 0.71;     // [m]
constexpr double kMastGap = 0.05;  // mast top below the optical centre [m]
// Highest optical centre a candidate may choose [m]: with the camera bodies the robot stays
// below about 1.85 m and passes doors of 2 m. Taller candidates are reported but not chosen.
constexpr double kMaxCameraHeight = 1.80;

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  SAFEMANIP_CHECK(in.is_open(), FileError, path, "cannot open the robot description");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Replaces the first element <tag .../> after `anchor` with `element`.
void replaceAfter(std::string& xml, const std::string& anchor, const std::string& tag,
                  const std::string& element) {
  const std::size_t a = xml.find(anchor);
  SAFEMANIP_CHECK(a != std::string::npos, FileError, "omnirob_lwr4.urdf", "no '", anchor, "'");
  const std::size_t b = xml.find("<" + tag, a);
  const std::size_t e = b == std::string::npos ? b : xml.find("/>", b);
  SAFEMANIP_CHECK(e != std::string::npos, FileError, "omnirob_lwr4.urdf", "no <", tag, "/> after '",
                  anchor, "'");
  xml.replace(b, e + 2 - b, element);
}

std::string fmt(const char* f, double a, double b, double c) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// The URDF with both Kinects (masts, mounts) moved to the candidate's poses.
std::string candidateUrdf(std::string xml, const Candidate& c) {
  for (const int sign : {+1, -1}) {
    const std::string side = sign > 0 ? "left" : "right";
    const Eigen::Vector3d cam(c.camera_left.x(), sign * c.camera_left.y(), c.camera_left.z());
    const Eigen::Vector3d aim(c.aim_left.x(), sign * c.aim_left.y(), c.aim_left.z());
    const Eigen::Vector3d d = aim - cam;
    const double yaw = std::atan2(d.y(), d.x());
    const double pitch = std::atan2(-d.z(), std::hypot(d.x(), d.y()));
    const double mast = cam.z() - kMastGap - kDeck;
    SAFEMANIP_CHECK(mast > 0.05, InvalidArgumentError, "candidate '", c.name,
                    "': camera too low for a mast on the deck");
    replaceAfter(xml, "<joint name=\"kinect_mast_" + side + "_joint\"", "origin",
                 fmt("<origin xyz=\"%.4f %.4f %.4f\" rpy=\"0 0 0\"/>", cam.x(), cam.y(), kDeck));
    replaceAfter(xml, "<collision name=\"kinect_mast_" + side + "\">", "origin",
                 fmt("<origin xyz=\"%.0f %.0f %.4f\" rpy=\"0 0 0\"/>", 0.0, 0.0, mast / 2));
    replaceAfter(xml, "<collision name=\"kinect_mast_" + side + "\">", "cylinder",
                 fmt("<cylinder radius=\"%.3f\" length=\"%.4f\"/>", 0.025, mast, 0.0));
    replaceAfter(
        xml, "<joint name=\"kinect_" + side + "_mount_joint\"", "origin",
        fmt("<origin xyz=\"0 0 %.4f\" rpy=\"0 %.12f %.12f\"/>", cam.z() - kDeck, pitch, yaw));
  }
  return xml;
}

// Arm configurations: the neutral one and random ones within the limits (base at the origin)
// whose arm link origins stay above the floor and outside the platform and mast region.
std::vector<Eigen::VectorXd> armConfigurations(const RobotModel& model, int n, std::uint64_t seed) {
  std::vector<Eigen::VectorXd> out;
  Eigen::VectorXd q = model.neutralConfiguration();
  out.push_back(q);
  Rng rng(seed);
  KinematicsData data = model.makeData();
  std::vector<int> arm_links;
  for (const char* l : {"lwr_link_3", "lwr_link_4", "lwr_link_5", "lwr_link_6", "lwr_link_7",
                        "lwr_flange", "tcp"}) {
    arm_links.push_back(model.linkIndex(l));
  }
  while (static_cast<int>(out.size()) < n + 1) {
    model.sampleUniform(rng, q);
    q.head(3).setZero();  // base_x, base_y, base_yaw
    model.forwardKinematics(q, data);
    bool ok = true;
    for (const int l : arm_links) {
      const Eigen::Vector3d p = model.framePose(data, l).translation();
      const bool in_platform =
          std::abs(p.x()) < 0.56 && std::abs(p.y()) < 0.45 && p.z() < kDeck + 0.12;
      const bool at_masts = p.x() < -0.2 && p.z() > kDeck;
      if (p.z() < 0.1 || in_platform || at_masts) ok = false;
    }
    if (ok) out.push_back(q);
  }
  return out;
}

struct Result {
  CoverageFractions all, reach, front;
};

// What the choice maximizes: the mean seen fraction of the arm's reach (all around the robot,
// for the distance supervision) and of the workspace in front (where the arm works).
double score(const Result& r) { return 0.5 * (r.reach.seen() + r.front.seen()); }

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string outdir = argc > 1 ? argv[1] : ".";
    const int num_random = argc > 2 ? std::atoi(argv[2]) : 24;
    const std::uint64_t seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 7;

    sim::Scene scene = sim::loadScene(resourcePath("scenes/empty_room.yaml"));
    std::vector<sim::SensorSpec> kinects;
    for (const sim::SensorSpec& s : scene.sensors) {
      if (s.id == "kinect_left" || s.id == "kinect_right") kinects.push_back(s);
    }
    scene.sensors = kinects;
    const std::string urdf = readFile(resourcePath("robots/omnirob_lwr4.urdf"));

    // The previous URDF poses first, then alternatives: heights, tilts and
    // yaws toward the arm's workspace in front of the platform.
    const Eigen::Vector3d rear(-0.40, 0.30, 1.60);
    const std::vector<Candidate> candidates = {
        {"previous URDF: rear masts 1.60 m, aim (1.0, 0, 0.9)", rear, {1.0, 0.0, 0.9}},
        {"rear masts 1.80 m, aim (1.0, 0, 0.9)", {-0.40, 0.30, 1.80}, {1.0, 0.0, 0.9}},
        {"rear masts 2.00 m, aim (1.0, 0, 0.8)", {-0.40, 0.30, 2.00}, {1.0, 0.0, 0.8}},
        {"rear masts 1.40 m, aim (1.0, 0, 0.9)", {-0.40, 0.30, 1.40}, {1.0, 0.0, 0.9}},
        {"rear masts 1.60 m, steeper: aim (0.9, 0, 0.5)", rear, {0.9, 0.0, 0.5}},
        {"rear masts 1.60 m, flatter: aim (1.4, 0, 1.1)", rear, {1.4, 0.0, 1.1}},
        {"rear masts 1.60 m, crossed: aim (1.0, -0.5, 0.9)", rear, {1.0, -0.5, 0.9}},
        {"rear masts 1.60 m, diverging: aim (1.0, 0.6, 0.9)", rear, {1.0, 0.6, 0.9}},
        {"rear masts 1.80 m, aim (1.0, 0, 0.7)", {-0.40, 0.30, 1.80}, {1.0, 0.0, 0.7}},
        {"rear masts 1.80 m, crossed: aim (1.0, -0.5, 0.8)", {-0.40, 0.30, 1.80}, {1.0, -0.5, 0.8}},
        {"rear masts 1.80 m, diverging: aim (1.0, 0.5, 0.9)", {-0.40, 0.30, 1.80}, {1.0, 0.5, 0.9}},
        {"rear masts 1.80 m, diverging: aim (1.0, 0.5, 0.7)", {-0.40, 0.30, 1.80}, {1.0, 0.5, 0.7}},
        {"rear masts 1.80 m, diverging: aim (1.2, 0.7, 0.7)", {-0.40, 0.30, 1.80}, {1.2, 0.7, 0.7}},
    };

    WorkspaceMonitorOptions mo;  // the monitor's default volume and resolution
    const VoxelGridSpec grid =
        VoxelGridSpec::around(mo.volume_center, mo.volume_extent, mo.resolution);
    // Regions of interest: the arm's reach (1.1 m around the shoulder, the platform excluded)
    // and the workspace in front of the platform.
    const Eigen::Vector3d shoulder(0.25, 0.0, kDeck + 0.3105);
    std::vector<std::uint8_t> reach(grid.numVoxels(), 0);
    {
      const VoxelObstacleModel probe(grid);
      for (std::size_t v = 0; v < grid.numVoxels(); ++v) {
        const Eigen::Vector3d c = probe.voxelCenter(probe.voxelIndex(v));
        const bool platform = std::abs(c.x()) < 0.458 && std::abs(c.y()) < 0.35 && c.z() < kDeck;
        reach[v] = ((c - shoulder).norm() <= 1.1 && !platform) ? 1 : 0;
      }
    }
    const Eigen::AlignedBox3d front(Eigen::Vector3d(0.5, -0.75, 0.0),
                                    Eigen::Vector3d(1.5, 0.75, 1.8));

    std::printf(
        "%d random arm configurations (seed %llu) + the neutral one; grid %d x %d x %d "
        "voxels of %.2f m\n\n",
        num_random, static_cast<unsigned long long>(seed), grid.size.x(), grid.size.y(),
        grid.size.z(), grid.resolution);
    std::printf(
        "| candidate (left camera; the right one mirrored) | volume: seen / robot-occl. / "
        "never | reach: seen / robot-occl. / never / seen always | front box: seen | score |\n");
    std::printf("|---|---|---|---|---|\n");
    std::vector<Result> results;
    std::size_t best = 0;
    std::unique_ptr<CoverageAccumulator> best_acc;
    for (std::size_t ci = 0; ci < candidates.size(); ++ci) {
      const Candidate& cand = candidates[ci];
      UrdfOptions uo;
      uo.planar_base = true;
      const auto model = UrdfRobotModel::fromString(candidateUrdf(urdf, cand), uo,
                                                    "omnirob_lwr4.urdf (" + cand.name + ")");
      sim::SimWorld world(scene, model);
      const std::vector<Eigen::VectorXd> configs = armConfigurations(*model, num_random, seed);
      std::vector<std::vector<sim::LabelledFrame>> frames;
      std::vector<SensorProcessor> processors;
      std::vector<SensorVoxelSets> sets;
      for (const sim::SensorSpec& s : kinects) {
        frames.push_back(world.renderForConfigurations(s.id, configs));
        processors.emplace_back(*model, grid, testing::monitoredSensorFor(s).processing);
        sets.emplace_back(grid);
      }
      auto acc = std::make_unique<CoverageAccumulator>(grid);
      KinematicsData data = model->makeData();
      for (std::size_t k = 0; k < configs.size(); ++k) {
        if (model->forwardKinematics(configs[k], data) != Status::kSuccess) return 1;
        std::vector<const SensorVoxelSets*> in;
        for (std::size_t s = 0; s < kinects.size(); ++s) {
          const SensorFrame& f = frames[s][k].frame;
          const Status st = processors[s].process(f, data, nullptr, headerOf(f).world_T_sensor,
                                                  Eigen::Isometry3d::Identity(), sets[s]);
          if (st != Status::kSuccess) {
            std::fprintf(stderr, "processing %s failed: %s\n", kinects[s].id.c_str(), toString(st));
            return 1;
          }
          in.push_back(&sets[s]);
        }
        acc->addConfiguration(in);
      }
      Result r{acc->fractions(), acc->fractionsInMask(reach), acc->fractionsInBox(front)};
      std::printf("| %s%s | %.3f / %.3f / %.3f | %.3f / %.3f / %.3f / %.3f | %.3f | %.3f |\n",
                  cand.name.c_str(),
                  cand.camera_left.z() <= kMaxCameraHeight + 1e-9 ? "" : " (too tall)",
                  r.all.seen(), r.all.robotOccluded(), r.all.neverSeen(), r.reach.seen(),
                  r.reach.robotOccluded(), r.reach.neverSeen(), r.reach.seen_always, r.front.seen(),
                  score(r));
      std::fflush(stdout);
      results.push_back(r);
      const bool eligible = cand.camera_left.z() <= kMaxCameraHeight + 1e-9;
      if (ci == 0 || (eligible && score(r) > score(results[best]))) {
        best = ci;
        best_acc = std::move(acc);
      }
    }
    std::printf(
        "\nbest (score: mean of the seen fractions of the reach and the front box; cameras "
        "at most %.2f m high): %s\n",
        kMaxCameraHeight, candidates[best].name.c_str());
    CoverageSvgOptions so;
    so.heights = {0.3, 0.8, 1.2, 1.6};
    so.title = "Kinect coverage: " + candidates[best].name;
    best_acc->writeSvgSlices(outdir + "/coverage_slices.svg", so);
    best_acc->writeBinary(outdir + "/coverage.bt", 1.0);
    std::printf(
        "wrote %s/coverage_slices.svg and %s/coverage.bt (free: seen in every "
        "configuration, occupied: the rest)\n",
        outdir.c_str(), outdir.c_str());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
