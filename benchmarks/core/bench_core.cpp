// Core kinematics of the 10-DoF demonstrator (KUKA OmniRob + LWR4, share/safemanip/robots/
// omnirob_lwr4.urdf): safemanip's forward kinematics and tip Jacobian beside Orocos KDL on the
// same chain (base x, y prismatic, yaw, the 7 arm joints, to the tcp).
//
// The KDL chain is built from the loaded model's description the way kdl_parser builds one from
// a URDF (RotAxis / TransAxis joints at the joint origin, the joint placement as the segment
// tip). Before timing anything the program checks that both libraries agree on every chain
// frame (to 1e-9) and on every Jacobian column (to 1e-9) for all benchmark configurations, and
// exits with a message if they do not.
//
// safemanip computes the poses of ALL links of the tree (sensor frames, gripper fingers, masts),
// KDL only those of the chain to the tcp: the counters "links" and "segments" say how many.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "common/reference_bubble_radii.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/core/urdf_model.hpp"

namespace {

using safemanip::KinematicTreeDescription;

constexpr std::size_t kNumConfigs = 1024;  // power of two: the index wraps with a mask
constexpr std::uint64_t kSeed = 20240611;
constexpr double kTolerance = 1e-9;

KDL::Frame toKdl(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0),
                                  R(2, 1), R(2, 2)),
                    KDL::Vector(T.translation().x(), T.translation().y(), T.translation().z()));
}

struct Setup {
  std::shared_ptr<const safemanip::UrdfRobotModel> model;
  KDL::Chain chain;
  std::vector<int> segment_link;     // model link index of each KDL segment
  std::vector<int> column_joint;     // model joint index of each KDL joint (Jacobian column)
  std::vector<Eigen::VectorXd> q;    // the benchmark configurations, model joint order
  std::vector<KDL::JntArray> q_kdl;  // the same configurations, KDL joint order
};

Setup makeSetup() {
  Setup s;
  safemanip::UrdfOptions options;
  options.planar_base = true;
  options.tip_link = "tcp";
  s.model = safemanip::UrdfRobotModel::fromFile(safemanip::resourcePath("robots/omnirob_lwr4.urdf"),
                                                options);
  const safemanip::UrdfRobotModel& m = *s.model;
  const KinematicTreeDescription& d = m.description();

  // Path from the tip up to the root, then root first.
  std::vector<const KinematicTreeDescription::Link*> path;
  std::string name = m.links()[static_cast<std::size_t>(m.tipLink())].name;
  while (true) {
    const auto it =
        std::find_if(d.links.begin(), d.links.end(),
                     [&](const KinematicTreeDescription::Link& l) { return l.name == name; });
    if (it == d.links.end() || it->parent.empty()) break;
    path.push_back(&*it);
    name = it->parent;
  }
  std::reverse(path.begin(), path.end());

  for (const KinematicTreeDescription::Link* l : path) {
    const KDL::Frame f_tip = toKdl(l->parent_T_joint);
    using Kind = KinematicTreeDescription::JointKind;
    if (l->joint == Kind::kFixed) {
      s.chain.addSegment(
          KDL::Segment(l->name, KDL::Joint(l->joint_name, KDL::Joint::Fixed), f_tip));
    } else {
      const Eigen::Vector3d axis = l->parent_T_joint.linear() * l->axis.normalized();
      const KDL::Joint::JointType type =
          l->joint == Kind::kPrismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis;
      s.chain.addSegment(KDL::Segment(
          l->name,
          KDL::Joint(l->joint_name, f_tip.p, KDL::Vector(axis.x(), axis.y(), axis.z()), type),
          f_tip));
      s.column_joint.push_back(m.jointIndex(l->joint_name));
    }
    s.segment_link.push_back(m.linkIndex(l->name));
  }

  safemanip::Rng rng(kSeed);
  s.q.assign(kNumConfigs, Eigen::VectorXd::Zero(m.numJoints()));
  for (Eigen::VectorXd& q : s.q) {
    m.sampleUniform(rng, q);
    KDL::JntArray qk(s.chain.getNrOfJoints());
    for (std::size_t c = 0; c < s.column_joint.size(); ++c) {
      qk(static_cast<unsigned>(c)) = q[s.column_joint[c]];
    }
    s.q_kdl.push_back(qk);
  }
  return s;
}

const Setup& setup() {
  static const Setup s = makeSetup();
  return s;
}

double frameError(const KDL::Frame& k, const Eigen::Isometry3d& T) {
  double e = 0.0;
  for (int r = 0; r < 3; ++r) {
    e = std::max(e, std::abs(k.p(r) - T.translation()(r)));
    for (int c = 0; c < 3; ++c) e = std::max(e, std::abs(k.M(r, c) - T.linear()(r, c)));
  }
  return e;
}

/// Empty if KDL and safemanip agree on every configuration, else what differs.
std::string checkAgreement(const Setup& s) {
  const safemanip::RobotModel& m = *s.model;
  std::ostringstream problem;
  if (s.column_joint.size() != static_cast<std::size_t>(m.numJoints())) {
    problem << "the KDL chain has " << s.column_joint.size() << " joints, the model "
            << m.numJoints();
    return problem.str();
  }
  KDL::ChainFkSolverPos_recursive fk(s.chain);
  KDL::ChainJntToJacSolver jac_solver(s.chain);
  std::vector<KDL::Frame> frames(s.chain.getNrOfSegments());
  KDL::Jacobian jac(s.chain.getNrOfJoints());
  safemanip::KinematicsData data = m.makeData();
  safemanip::Matrix6Xd J(6, m.numJoints());
  double worst_frame = 0.0, worst_jacobian = 0.0;
  for (std::size_t i = 0; i < s.q.size(); ++i) {
    if (m.forwardKinematics(s.q[i], data) != safemanip::Status::kSuccess ||
        m.frameJacobian(data, m.tipLink(), safemanip::ReferenceFrame::kWorldAligned, J) !=
            safemanip::Status::kSuccess) {
      problem << "safemanip failed on configuration " << i;
      return problem.str();
    }
    if (fk.JntToCart(s.q_kdl[i], frames) < 0 || jac_solver.JntToJac(s.q_kdl[i], jac) < 0) {
      problem << "KDL failed on configuration " << i;
      return problem.str();
    }
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const double e =
          frameError(frames[k], data.world_T_link[static_cast<std::size_t>(s.segment_link[k])]);
      worst_frame = std::max(worst_frame, e);
      if (!(e <= kTolerance)) {
        problem << "configuration " << i << ", segment "
                << s.chain.getSegment(static_cast<unsigned>(k)).getName() << ": poses differ by "
                << e;
        return problem.str();
      }
    }
    for (std::size_t c = 0; c < s.column_joint.size(); ++c) {
      for (int r = 0; r < 6; ++r) {
        const double e = std::abs(jac(static_cast<unsigned>(r), static_cast<unsigned>(c)) -
                                  J(r, s.column_joint[c]));
        worst_jacobian = std::max(worst_jacobian, e);
        if (!(e <= kTolerance)) {
          problem << "configuration " << i << ", Jacobian column of joint "
                  << m.joints()[static_cast<std::size_t>(s.column_joint[c])].name << ", row " << r
                  << ": differs by " << e;
          return problem.str();
        }
      }
    }
  }
  std::fprintf(stderr,
               "bench_core: KDL and safemanip agree on %zu configurations (seed %llu): largest "
               "pose difference %.2e, largest Jacobian difference %.2e\n",
               s.q.size(), static_cast<unsigned long long>(kSeed), worst_frame, worst_jacobian);
  return {};
}

void addCounters(benchmark::State& state, const Setup& s) {
  state.counters["links"] = static_cast<double>(s.model->numLinks());
  state.counters["segments"] = static_cast<double>(s.chain.getNrOfSegments());
}

// ---- safemanip --------------------------------------------------------------------------------

void BM_ForwardKinematics_OmniRobLwr4(benchmark::State& state) {
  const Setup& s = setup();
  const safemanip::RobotModel& m = *s.model;
  safemanip::KinematicsData data = m.makeData();
  std::size_t i = 0;
  for (auto _ : state) {
    const safemanip::Status st = m.forwardKinematics(s.q[i++ & (kNumConfigs - 1)], data);
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(data.world_T_link.data());
    benchmark::ClobberMemory();
  }
  addCounters(state, s);
}
BENCHMARK(BM_ForwardKinematics_OmniRobLwr4);

void BM_FkJacobian_OmniRobLwr4(benchmark::State& state) {
  const Setup& s = setup();
  const safemanip::RobotModel& m = *s.model;
  safemanip::KinematicsData data = m.makeData();
  safemanip::Matrix6Xd J(6, m.numJoints());
  const int tip = m.tipLink();
  std::size_t i = 0;
  for (auto _ : state) {
    m.forwardKinematics(s.q[i++ & (kNumConfigs - 1)], data);
    const safemanip::Status st =
        m.frameJacobian(data, tip, safemanip::ReferenceFrame::kWorldAligned, J);
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(J.data());
    benchmark::ClobberMemory();
  }
  addCounters(state, s);
}
BENCHMARK(BM_FkJacobian_OmniRobLwr4);

// ---- bubble radii: one pass over the shapes beside joint by joint ------------------------------
// The radii bound how far the robot's shapes move per joint motion; the certified motion check
// evaluates them at every configuration it visits. The baseline measures every shape again for
// every joint (the definition, tests/common/reference_bubble_radii.hpp). The 59-sphere Panda of
// the MotionBenchMaker problems is measured when the shared data is there.

std::shared_ptr<const safemanip::RobotModel> bubbleModel(int which) {
  if (which == 0) return setup().model;
  static const std::shared_ptr<const safemanip::RobotModel> panda =
      []() -> std::shared_ptr<const safemanip::RobotModel> {
    const std::string urdf =
        SAFEMANIP_SOURCE_DIR "/../shared/data/vamp/resources/panda/panda_spherized.urdf";
    if (!std::ifstream(urdf).good()) return nullptr;
    safemanip::UrdfOptions options;
    options.tip_link = "panda_hand";
    return safemanip::UrdfRobotModel::fromFile(urdf, options);
  }();
  return panda;
}

template <bool kReference>
void BM_BubbleRadii(benchmark::State& state) {
  const std::shared_ptr<const safemanip::RobotModel> m = bubbleModel(static_cast<int>(state.range(0)));
  if (!m) {
    state.SkipWithError("panda_spherized.urdf not found under ../shared/data: Panda case skipped");
    return;
  }
  // The kinematics of every configuration up front: only the radii are timed.
  safemanip::Rng rng(kSeed);
  std::vector<safemanip::KinematicsData> kin;
  Eigen::VectorXd q(m->numJoints());
  for (std::size_t k = 0; k < kNumConfigs; ++k) {
    for (int j = 0; j < m->numJoints(); ++j) {
      q[j] = rng.uniform(std::max(m->lowerLimits()[j], -3.0), std::min(m->upperLimits()[j], 3.0));
    }
    kin.push_back(m->makeData());
    m->forwardKinematics(q, kin.back());
  }
  Eigen::VectorXd r(m->numJoints());
  std::size_t i = 0;
  for (auto _ : state) {
    const safemanip::KinematicsData& data = kin[i++ & (kNumConfigs - 1)];
    if constexpr (kReference) {
      safemanip::test::referenceBubbleRadii(*m, data, nullptr, r);
    } else {
      m->bubbleRadii(data, nullptr, r);
    }
    benchmark::DoNotOptimize(r.data());
    benchmark::ClobberMemory();
  }
  std::size_t shapes = 0;
  for (const safemanip::LinkInfo& l : m->links()) shapes += l.collision.size();
  state.counters["shapes"] = static_cast<double>(shapes);
  state.SetLabel(state.range(0) == 0 ? "omnirob_lwr4" : "panda_spherized");
}
BENCHMARK_TEMPLATE(BM_BubbleRadii, false)->Arg(0)->Arg(1)->Name("BM_BubbleRadii");
BENCHMARK_TEMPLATE(BM_BubbleRadii, true)->Arg(0)->Arg(1)->Name("BM_BubbleRadiiJointByJoint");

// ---- KDL baseline -----------------------------------------------------------------------------

void BM_KdlForwardKinematics_OmniRobLwr4(benchmark::State& state) {
  const Setup& s = setup();
  KDL::ChainFkSolverPos_recursive fk(s.chain);
  std::vector<KDL::Frame> frames(s.chain.getNrOfSegments());
  std::size_t i = 0;
  for (auto _ : state) {
    const int rc = fk.JntToCart(s.q_kdl[i++ & (kNumConfigs - 1)], frames);
    benchmark::DoNotOptimize(rc);
    benchmark::DoNotOptimize(frames.data());
    benchmark::ClobberMemory();
  }
  addCounters(state, s);
}
BENCHMARK(BM_KdlForwardKinematics_OmniRobLwr4);

void BM_KdlFkJacobian_OmniRobLwr4(benchmark::State& state) {
  const Setup& s = setup();
  KDL::ChainFkSolverPos_recursive fk(s.chain);
  KDL::ChainJntToJacSolver jac_solver(s.chain);
  std::vector<KDL::Frame> frames(s.chain.getNrOfSegments());
  KDL::Jacobian jac(s.chain.getNrOfJoints());
  std::size_t i = 0;
  for (auto _ : state) {
    const KDL::JntArray& q = s.q_kdl[i++ & (kNumConfigs - 1)];
    fk.JntToCart(q, frames);
    const int rc = jac_solver.JntToJac(q, jac);
    benchmark::DoNotOptimize(rc);
    benchmark::DoNotOptimize(jac.data.data());
    benchmark::ClobberMemory();
  }
  addCounters(state, s);
}
BENCHMARK(BM_KdlFkJacobian_OmniRobLwr4);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  try {
    const std::string problem = checkAgreement(setup());
    if (!problem.empty()) {
      std::fprintf(stderr, "bench_core: KDL and safemanip disagree, not timing: %s\n",
                   problem.c_str());
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_core: setup failed: %s\n", e.what());
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
