// The benchmark's comparators (tools only, never used by the nodelets): what a PCL user writes for
// the same pipeline. All their heavy PCL templates live in baselines.cpp.
//
//  - "fair": a competent PCL engineer with the same ideas as ours: the same scan filter and
//    de-skew, the map voxelized with pcl::VoxelGrid at the evaluation rate (the previous map plus
//    the raw points since), pcl::RandomSample + pcl::SACSegmentation (SACMODEL_PERPENDICULAR_PLANE,
//    the same slope limit, threshold, iterations and subset size) for the ground, the same height
//    rule to remove it, pcl::EuclideanClusterExtraction (kd-tree), and our TurbineMatcher (the same
//    candidates, gates, thinning, guesses, coarse/fine schedule, flip, surface refinement,
//    structural checks and tracking) with its 4-DoF ICP replaced by pcl::IterativeClosestPoint
//    driven by the same closed-form 4-DoF estimator (a custom TransformationEstimation), one ICP
//    object with a target kd-tree built once, the same shrinking correspondence gate (in stages),
//    convergence epsilons set, coarse hypotheses ranked on the exact kd-tree.
//  - "naive": the textbook version the README used to compare against (labelled as such):
//    re-filters the whole accumulated cloud with VoxelGrid on every scan, SACMODEL_PLANE,
//    6-DoF ICP on whole clusters from every guess with a new ICP object (and kd-tree) each, no
//    epsilons, no gates, no tracking after acceptance.
#pragma once

#include <memory>
#include <string>

#include "turbine_matching/pipeline.h"

namespace turbine_matching {
namespace bench {

/// Thread CPU time of the calling thread [ms].
double threadCpuMs();

/// Thread CPU [ms] of the stages of one evaluation.
struct StageMs {
  double map = 0;      ///< map extraction / voxelization
  double ground = 0;   ///< ground plane + split
  double cluster = 0;  ///< Euclidean clusters
  double match = 0;    ///< candidates, ICP, checks, tracking
};

struct EvalOut {
  bool accepted = false;
  Pose4D pose;  ///< accepted pose (valid when accepted)
  double score_m2 = 0;
  std::string status;
  std::size_t map_points = 0, free_points = 0, clusters = 0;
};

/// A comparator pipeline: scans in, evaluations at the same rate as ours.
class BenchPipeline {
 public:
  virtual ~BenchPipeline() = default;
  virtual void addScan(const ScanInput& scan, double stamp_s) = 0;
  virtual void evaluate(double stamp_s, EvalOut* out, StageMs* ms) = 0;
  /// Every buffer it holds between and during evaluations [bytes] (map, pending points, clouds,
  /// kd-trees estimated as below).
  virtual std::size_t memoryBytes() const = 0;
};

/// pcl::IterativeClosestPoint with the closed-form 4-DoF estimator against a fixed model: one ICP
/// object, the target kd-tree built once, the correspondence gate shrinking from the first to the
/// last value of IcpConfig over half the iterations (3 steps), then fixed; epsilons from IcpConfig.
class PclIcp4Dof {
 public:
  PclIcp4Dof(const pcl::PointCloud<pcl::PointXYZL>& model, const IcpConfig& cfg);
  ~PclIcp4Dof();
  /// T_model_source from an initial guess (the signature of TurbineMatcher::AlignFn).
  Pose4D align(const pcl::PointCloud<pcl::PointXYZ>& source, const Pose4D& init, int iterations);
  /// Mean squared nearest distance (exact kd-tree), each capped at the first gate squared.
  double rank(const pcl::PointCloud<pcl::PointXYZ>& source, const Pose4D& T) const;
  std::size_t memoryBytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

std::unique_ptr<BenchPipeline> makeFairBaseline(const PipelineConfig& cfg);
std::unique_ptr<BenchPipeline> makeNaiveBaseline(const PipelineConfig& cfg);

/// Estimated bytes of a pcl::KdTreeFLANN / pcl::search::KdTree over n points: PCL's float copy
/// (12 n) and index map (4 n), FLANN's reordered data copy (12 n) and index (4 n), ~2n/15 nodes of
/// ~40 B (leaf size 15).
inline std::size_t kdTreeBytes(std::size_t n) {
  return n * 32 + (2 * n / 15) * 40;
}

/// Our pipeline's buffers after an evaluation: the map, the recent points (stored scans and the
/// extracted cloud), the evaluation's clouds and clusters, the model, its kd-tree and the
/// nearest-point grid. (The rotor stage's window: rotor_bag's peak_rotor_buffers_MiB.)
std::size_t oursMemoryBytes(const Pipeline& p, const PipelineResult& r);

}  // namespace bench
}  // namespace turbine_matching
