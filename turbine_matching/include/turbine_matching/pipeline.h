// The whole detection pipeline in one ROS-free object: used by the offline bag tool, the
// benchmark and the pipeline tests. The nodelets run the same stage functions one per nodelet.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <string>

#include "turbine_matching/matching.h"
#include "turbine_matching/segmentation.h"
#include "turbine_matching/voxel_map.h"

namespace turbine_matching {

/// The world points of the scans of the last `window_s` (scan time), thinned to one per voxel of
/// `leaf_m` at extraction: what the LiDAR sees now. The matcher takes the rotor and nacelle from
/// them (MatcherConfig::rotor_from_recent). Not thread-safe (extract() uses a scratch buffer).
class RecentPoints {
 public:
  RecentPoints(double window_s = 3.0, double leaf_m = 0.5) : window_s_(window_s), leaf_m_(leaf_m) {}
  /// Adds a scan's world points; scans older than stamp - window_s are dropped. `thinned`: the
  /// points are already the first of the scan in each leaf cell, in scan order (the map's
  /// ScanInput::first_in_voxel_out when sameCells(map)): stored as they are.
  void add(double stamp_s, pcl::PointCloud<pcl::PointXYZ>&& world_points, bool thinned = false);
  /// True when this object's leaf cells are exactly `map`'s voxels (the same leaf, the same float
  /// arithmetic): the map's first-in-voxel output is then this object's thinning of the scan.
  bool sameCells(const VoxelMap& map) const { return map.invLeaf() == invLeaf(); }
  float invLeaf() const { return float(1.0 / leaf_m_); }
  void extract(pcl::PointCloud<pcl::PointXYZ>* out) const;
  void clear() { scans_.clear(); }
  std::size_t scans() const { return scans_.size(); }
  /// Bytes held by the stored scans' points and the cell set (capacity).
  std::size_t memoryBytes() const;

 private:
  /// Open-addressing set of leaf cells, reused between calls (no allocation per point).
  struct CellSet {
    static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
    std::vector<std::uint64_t> slots;
    std::size_t mask = 0;
    void reset(std::size_t n);
    bool insert(std::uint64_t k);  ///< true when k was not in the set
  };
  double window_s_, leaf_m_;
  mutable CellSet cells_;  // scratch of add() / extract()
  std::vector<std::pair<double, pcl::PointCloud<pcl::PointXYZ>>> scans_;
};

struct PipelineConfig {
  ScanFilterConfig filter;
  VoxelMapConfig map;
  GroundRemovalConfig ground;
  ClusteringConfig clustering;
  MatcherConfig matcher;
  double evaluation_period_s = 1.0;  ///< stages 3-6 run at most this often (scan time)
  double time_jump_back_s = 1.0;  ///< a stamp this much older than the last one resets everything
  double recent_window_s = 2.0;   ///< RecentPoints window (scan time)
  double recent_leaf_m = 0.5;     ///< RecentPoints thinning
};

std::string validate(const PipelineConfig& cfg);

// ------------------------------------------------------------------ input validation
/// What the map builder does with an incoming scan, decided before any state changes.
enum class ScanVerdict : std::uint8_t {
  kAccept = 0,
  kNoClock,        ///< ROS time is zero (use_sim_time without /clock yet)
  kZeroStamp,      ///< header.stamp is zero
  kFutureStamp,    ///< stamp more than max_future_s ahead of the clock
  kPastStamp,      ///< stamp more than max_past_s behind the clock
  kBackwards,      ///< stamp more than time_jump_back_s older than the newest scan, clock did
                   ///< not go back: one stale message, dropped (the map is kept)
  kBadLayout,      ///< the PointCloud2 layout check failed (validateLayout, cloud_layout.h)
  kNoValidPoints,  ///< every point NaN / inf / (0, 0, 0)
  kNoTf,           ///< no odometry TF for the scan's stamp
  kCount
};
const char* toString(ScanVerdict v);
/// Short key for diagnostics ("zero_stamp", ...).
const char* key(ScanVerdict v);

struct ScanGuardConfig {
  double max_future_s = 0.5;      ///< a stamp ahead of the clock by more than this is refused
  double max_past_s = 10.0;       ///< a stamp behind the clock by more than this is refused
  double time_jump_back_s = 1.0;  ///< the clock going back by more than this is a time jump
};
std::string validate(const ScanGuardConfig& cfg);

/// Stamp checks and the time-jump decision of the map builder, ROS-free (docs: README "Input
/// validation"). A time jump (bag loop, sim restart) is confirmed only by the clock going back;
/// one message with an old stamp on a clock that did not go back is dropped and counted, never a
/// reset.
class ScanGuard {
 public:
  explicit ScanGuard(const ScanGuardConfig& cfg = ScanGuardConfig()) : cfg_(cfg) {}
  /// Checks the clock first: `*time_jumped` is set when the clock went back by more than
  /// time_jump_back_s since the last call (the caller resets its state; the guard already did).
  /// Then the stamp. Nothing is remembered of a refused scan except the count.
  ScanVerdict check(double stamp_s, double clock_now_s, bool* time_jumped);
  /// Counts a verdict decided elsewhere (layout, no valid points, no TF).
  void countRefusal(ScanVerdict v) {
    ++counts_[std::size_t(v)];
    last_refusal_ = v;
  }
  std::size_t count(ScanVerdict v) const { return counts_[std::size_t(v)]; }
  std::size_t refused() const;
  ScanVerdict last_refusal() const { return last_refusal_; }
  /// The accepted scan's stamp becomes the newest (call once the scan is in the map).
  void accepted(double stamp_s);
  double newest() const { return newest_; }
  std::size_t jumps() const { return jumps_; }

 private:
  ScanVerdict refuse(ScanVerdict v);
  ScanGuardConfig cfg_;
  double newest_ = -1e300, last_clock_ = -1e300;
  std::size_t counts_[std::size_t(ScanVerdict::kCount)] = {};
  std::size_t jumps_ = 0;
  ScanVerdict last_refusal_ = ScanVerdict::kAccept;
};

/// Number of points that are finite and not exactly (0, 0, 0).
std::size_t countValidPoints(const pcl::PointCloud<pcl::PointXYZ>& points);

struct PipelineResult {
  Evaluation evaluation;
  GroundPlane ground;
  pcl::PointCloud<pcl::PointXYZ> map;            ///< world frame
  pcl::PointCloud<pcl::PointXYZ> ground_free;    ///< world frame
  pcl::PointCloud<pcl::PointXYZ> ground_points;  ///< world frame, the removed ground
  std::vector<std::vector<int>> clusters;        ///< indices into ground_free
  std::size_t recent_points = 0;  ///< the recent points handed to the matcher (memory figure)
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
  const RecentPoints& recent() const { return recent_; }
  const TurbineMatcher& matcher() const { return matcher_; }
  const PipelineConfig& config() const { return cfg_; }

 private:
  PipelineConfig cfg_;
  VoxelMap map_;
  TurbineMatcher matcher_;
  double last_stamp_ = -1e300;
  double last_eval_ = -1e300;
  RecentPoints recent_;
};

}  // namespace turbine_matching
