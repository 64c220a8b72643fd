// The whole detection pipeline in one ROS-free object: used by the offline bag tool, the
// benchmark and the pipeline tests. The nodelets run the same stage functions one per nodelet.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <string>

#include "turbine_matching/matching.h"
#include "turbine_matching/segmentation.h"
#include "turbine_matching/voxel_map.h"

namespace turbine_matching {

struct PipelineConfig {
  ScanFilterConfig filter;
  VoxelMapConfig map;
  GroundRemovalConfig ground;
  ClusteringConfig clustering;
  MatcherConfig matcher;
  double evaluation_period_s = 1.0;  ///< stages 3-6 run at most this often (scan time)
  double time_jump_back_s = 1.0;  ///< a stamp this much older than the last one resets everything
};

std::string validate(const PipelineConfig& cfg);

struct PipelineResult {
  Evaluation evaluation;
  GroundPlane ground;
  pcl::PointCloud<pcl::PointXYZ> map;            ///< world frame
  pcl::PointCloud<pcl::PointXYZ> ground_free;    ///< world frame
  pcl::PointCloud<pcl::PointXYZ> ground_points;  ///< world frame, the removed ground
  std::vector<std::vector<int>> clusters;        ///< indices into ground_free
  double ms_extract = 0, ms_ground = 0, ms_cluster = 0, ms_match = 0;  ///< thread CPU time [ms]
};

class Pipeline {
 public:
  explicit Pipeline(const PipelineConfig& cfg,
                    pcl::PointCloud<pcl::PointXYZL>::ConstPtr model = nullptr);
  /// Registers a scan. Returns false (and resets) if time jumped backwards.
  bool addScan(const ScanInput& scan, double stamp_s, ScanStats* stats = nullptr);
  /// True when the last evaluation is at least evaluation_period_s old (scan time).
  bool evaluationDue(double stamp_s) const;
  /// Stages 3-6 on the current map.
  void evaluate(double stamp_s, PipelineResult* out);
  void reset();
  const VoxelMap& map() const { return map_; }
  const TurbineMatcher& matcher() const { return matcher_; }
  const PipelineConfig& config() const { return cfg_; }

 private:
  PipelineConfig cfg_;
  VoxelMap map_;
  TurbineMatcher matcher_;
  double last_stamp_ = -1e300;
  double last_eval_ = -1e300;
};

}  // namespace turbine_matching
