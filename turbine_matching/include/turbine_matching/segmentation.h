// Ground-plane rejection (RANSAC) and Euclidean clustering (stages 3 and 4). ROS-free.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace turbine_matching {

struct GroundRemovalConfig {
  double distance_threshold_m = 0.5;  ///< RANSAC inlier band around the plane
  double max_slope_deg = 25.0;        ///< planes steeper than this are not ground
  double remove_below_m = 0.6;        ///< points up to this height above the plane are removed
  int iterations = 200;               ///< RANSAC hypotheses
  int sample_size = 8000;             ///< points RANSAC scores each hypothesis on (random subset)
  int min_inliers = 200;              ///< fewer inliers: no ground found, nothing removed
  std::uint32_t seed = 42;            ///< the random subset is deterministic for a given seed
};

struct GroundPlane {
  bool found = false;
  Eigen::Vector3f normal{0.f, 0.f, 1.f};  ///< unit, pointing up (normal.z() > 0)
  float d = 0.f;                          ///< plane: normal . p + d = 0
  std::size_t inliers = 0;
  /// Signed height of p above the plane [m].
  float height(const Eigen::Vector3f& p) const { return normal.dot(p) + d; }
  double slopeDeg() const;
};

std::string validate(const GroundRemovalConfig& cfg);

/// Finds the near-horizontal plane with the most points near it (PCL's RANSAC, SACSegmentation with
/// SACMODEL_PERPENDICULAR_PLANE and its least-squares refit, on a pcl::RandomSample subset of
/// sample_size points) and returns the points more than remove_below_m above it. The seed drives
/// the subset; PCL's RANSAC itself is seeded with a constant. min_inliers counts the whole cloud.
/// Without a plane (too few inliers) every point is returned.
GroundPlane removeGround(const pcl::PointCloud<pcl::PointXYZ>& in, const GroundRemovalConfig& cfg,
                         pcl::PointCloud<pcl::PointXYZ>* above_ground,
                         pcl::PointCloud<pcl::PointXYZ>* ground = nullptr);

struct ClusteringConfig {
  double tolerance_m = 1.5;  ///< points closer than this belong to the same cluster
  int min_points = 50;       ///< smaller clusters are dropped
  int max_points = 2000000;  ///< larger clusters are dropped
};

std::string validate(const ClusteringConfig& cfg);

/// Exact Euclidean clustering (the pcl::EuclideanClusterExtraction criterion: connected components
/// of the "distance <= tolerance" graph) on a flat hash grid of cell = tolerance / sqrt(3): the
/// points of one cell are within the tolerance of each other, so cells are joined by the first
/// close pair found between them (not every pair tested). O(n) on voxelized input, no kd-tree.
/// Clusters sorted by size, largest first (ties: by their first point); each holds indices into
/// `in`, ascending.
std::vector<std::vector<int>> euclideanClusters(const pcl::PointCloud<pcl::PointXYZ>& in,
                                                const ClusteringConfig& cfg);

}  // namespace turbine_matching
