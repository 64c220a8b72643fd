// Quality of the accumulated map where it is easiest to judge: the tower. Its points, cut in
// horizontal slices, must lie on circles of the known tower radius; a scan smeared by the UAV's
// motion (no or wrong de-skew) spreads them. ROS-free.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "turbine_matching/matching.h"
#include "turbine_matching/turbine_model.h"

namespace turbine_matching {

struct TowerFit {
  std::size_t points = 0;  ///< map points used (within the search band around the tower)
  int slices = 0;          ///< slices with enough points for a fit
  double rms_m = 0;        ///< RMS of |distance to the fitted centre| - known radius, all slices
};

/// Takes the map points (world frame) within `band_m` of the tower surface around the axis of
/// `T_world_turbine` (the pose a perfect matcher would see), from 3 m above the foot to 1 m below
/// the nacelle, in slices of `slice_m`; fits each slice's centre (the radius is the known tower
/// radius at that height: the UAV sees only one side, a free radius is ill-posed on a half arc)
/// by Gauss-Newton, and returns the RMS radial residual over all slices with >= 8 points.
TowerFit fitTowerCircles(const pcl::PointCloud<pcl::PointXYZ>& map_world,
                         const Pose4D& T_world_turbine, const TurbineDimensions& dims,
                         double band_m = 1.0, double slice_m = 2.0);

}  // namespace turbine_matching
