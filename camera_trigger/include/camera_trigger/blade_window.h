// Expected range-finder distance to the blades: the gimbal ray against the turbine's tilted swept
// disc (docs/CONTRACTS.md sections 1 and 2). ROS-free (Eigen only).
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "turbine_description/geometry.h"

namespace camera_trigger {

/// The turbine: the stack's one definition (turbine_description, docs/CONTRACTS.md section 2);
/// the bridge reads the dimensions the window needs, the others keep the contract defaults.
using TurbineDimensions = turbine_description::TurbineDimensions;
/// "" if consistent, otherwise every problem (turbine_description's checks and messages).
using turbine_description::validate;

struct WindowConfig {
  double margin_m = 2.0;       ///< added on both sides of the blade slab along the ray, m
  double sensor_min_m = 0.3;   ///< range finder's minimum range, m
  double sensor_max_m = 40.0;  ///< range finder's maximum range, m
  double min_incidence_cos =
      0.26;  ///< |cos| of the ray to the rotor axis below this: no hit (~75 deg)
};

std::string validate(const WindowConfig& c);

/// Where the gimbal ray meets the disc, and the intersection itself (the ray in world, the turbine
/// at T_world_turbine): turbine_description's, shared with the Python tagger.
using turbine_description::DiscHit;
using turbine_description::intersectDisc;

struct DistanceWindow {
  bool valid = false;  ///< false when the ray misses or the window falls outside the sensor range
  double expected_m = 0.0;
  double min_m = 0.0;
  double max_m = 0.0;
};

/// Window = [distance - slab/2 - margin, distance + slab/2 + margin], clamped to the sensor range;
/// invalid when the ray misses, grazes (incidence below min_incidence_cos) or is out of range.
DistanceWindow computeWindow(const DiscHit& hit, const WindowConfig& config);

/// Hub centre and rotor axis (unit) in the turbine frame (turbine_description's hubCentre and
/// rotorAxis under the names this package's callers use).
inline Eigen::Vector3d hubCentreTurbine(const TurbineDimensions& d) {
  return turbine_description::hubCentre(d);
}
inline Eigen::Vector3d rotorAxisTurbine(const TurbineDimensions& d) {
  return turbine_description::rotorAxis(d);
}

}  // namespace camera_trigger
