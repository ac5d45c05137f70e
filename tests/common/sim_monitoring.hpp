#pragma once
// Glue between the simulator and the workspace monitor for tests, benchmarks and examples:
// monitor sensor configurations that match a simulated scene's sensors, and a loop that feeds a
// simulated world's joint states and frames to a monitor.

#include <algorithm>
#include <string>
#include <vector>

#include "safemanip/monitoring/workspace_monitor.hpp"
#include "safemanip/sim/scene.hpp"
#include "safemanip/sim/sensor_noise.hpp"
#include "safemanip/sim/sim_world.hpp"

namespace safemanip::testing {

/// The monitor's configuration of one simulated sensor: its error bound from the simulator and
/// a staleness limit of 2.5 frame periods.
inline MonitoredSensor monitoredSensorFor(const sim::SensorSpec& spec) {
  MonitoredSensor m;
  m.id = spec.id;
  const auto c = sim::rangeErrorBoundPolynomial(spec);
  m.processing.noise = RangeNoiseBound{c[0], c[1], c[2]};
  m.staleness_limit = 2.5 / spec.rate;
  return m;
}

/// Monitor configurations for the scene's sensors, optionally only those listed in `ids`.
inline std::vector<MonitoredSensor> monitoredSensorsFor(const sim::Scene& scene,
                                                        const std::vector<std::string>& ids = {}) {
  std::vector<MonitoredSensor> out;
  for (const sim::SensorSpec& s : scene.sensors) {
    if (ids.empty() || std::find(ids.begin(), ids.end(), s.id) != ids.end()) {
      out.push_back(monitoredSensorFor(s));
    }
  }
  return out;
}

/// Steps `world` by `steps` steps of `dt` with joint-velocity command `command`, pushing the
/// robot's joint state after every step and every frame of a sensor the monitor knows.
/// @return the number of frames the monitor accepted.
inline int feed(sim::SimWorld& world, WorkspaceMonitor& monitor, double dt, int steps,
                const Eigen::VectorXd& command) {
  int accepted = 0;
  // The state now (rejected as stale if it was pushed already: harmless).
  monitor.pushJointState(world.time(), world.robot().position());
  for (int i = 0; i < steps; ++i) {
    world.step(dt, command);
    monitor.pushJointState(world.time(), world.robot().position());
    for (const sim::LabelledFrame& f : world.pollSensors()) {
      if (monitor.addFrame(f.frame) == Status::kSuccess) ++accepted;
    }
  }
  return accepted;
}

}  // namespace safemanip::testing
