#pragma once
// The bubble radii joint by joint, the way their definition reads: for each rotational joint, the
// largest distance from its axis of any shape it moves (Shape::maxDistanceFromAxis) plus the
// shape's padding; 1 for prismatic and planar-base joints. The reference for
// RobotModel::bubbleRadii in tests and the baseline of its benchmark.

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "safemanip/core/robot_model.hpp"

namespace safemanip::test {

inline void referenceBubbleRadii(const RobotModel& model, const KinematicsData& data,
                                 const AttachedObjects* attached, Eigen::VectorXd& r) {
  r.resize(model.numJoints());
  for (std::size_t j = 0; j < model.joints().size(); ++j) {
    const Eigen::Index jj = static_cast<Eigen::Index>(j);
    if (!model.joints()[j].isRotational()) {
      r[jj] = 1.0;
      continue;
    }
    const Eigen::Vector3d& o = data.joint_origin[j];
    const Eigen::Vector3d& a = data.joint_axis[j];
    double radius = 0.0;
    for (std::size_t l = 0; l < model.links().size(); ++l) {
      const std::vector<int>& s = model.linkSupport(static_cast<int>(l));
      if (std::find(s.begin(), s.end(), static_cast<int>(j)) == s.end()) continue;
      const LinkInfo& link = model.links()[l];
      for (const CollisionGeometry& g : link.collision) {
        radius = std::max(radius, g.shape.maxDistanceFromAxis(
                                      data.world_T_link[l] * g.link_T_shape, o, a) +
                                      link.padding);
      }
      if (attached == nullptr) continue;
      for (const AttachedObject& obj : attached->objects()) {
        if (obj.link != static_cast<int>(l)) continue;
        radius = std::max(radius, obj.shape.maxDistanceFromAxis(
                                      data.world_T_link[l] * obj.link_T_object, o, a) +
                                      obj.padding);
      }
    }
    r[jj] = radius;
  }
}

}  // namespace safemanip::test
