// The matching glue, ROS-free (docs/CONTRACTS.md 8.6): scan registration (ScanRegistrar: stamp
// checks, conversion, TF through a callback, the voxel map and the recent points), the time-jump
// policy (TimeJump, ScanGuard) and the evaluation schedule (EvaluationSchedule), used by the
// map-builder nodelet and by Pipeline; Pipeline adds stages 3-6 for the offline tools, the
// benchmark and the pipeline tests. The nodelets run the same stage functions one per nodelet.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <set>
#include <string>

#include "turbine_matching/cloud_layout.h"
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
    /// The key's first probe slot (splitmix64's finalizer of k, masked).
    std::size_t home(std::uint64_t k) const;
    bool insert(std::uint64_t k);  ///< true when k was not in the set
  };
  double window_s_, leaf_m_;
  mutable CellSet cells_;  // scratch of add() / extract()
  std::vector<std::pair<double, pcl::PointCloud<pcl::PointXYZ>>> scans_;
};

/// The time-jump policy: a time (a clock, or the stamps of a stream) that goes back by more than
/// `threshold_s` since the previous call is a jump.
class TimeJump {
 public:
  explicit TimeJump(double threshold_s = 1.0) : threshold_s_(threshold_s) {}
  /// True when t is more than threshold_s before the previous call's t; t becomes the previous.
  bool wentBack(double t) {
    const bool jumped = t < last_ - threshold_s_;
    last_ = t;
    return jumped;
  }
  void reset() { last_ = -1e300; }
  double threshold_s() const { return threshold_s_; }

 private:
  double threshold_s_;
  double last_ = -1e300;
};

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
  explicit ScanGuard(const ScanGuardConfig& cfg = ScanGuardConfig())
      : cfg_(cfg), clock_(cfg.time_jump_back_s) {}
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
  TimeJump clock_;  ///< the clock going back: a confirmed time jump
  double newest_ = -1e300;
  std::size_t counts_[std::size_t(ScanVerdict::kCount)] = {};
  std::size_t jumps_ = 0;
  ScanVerdict last_refusal_ = ScanVerdict::kAccept;
};

/// Number of points that are finite and not exactly (0, 0, 0).
std::size_t countValidPoints(const pcl::PointCloud<pcl::PointXYZ>& points);

// ------------------------------------------------------------------ scan registration
/// Everything of the map builder's section (`map_builder/*`, loadRegistration in config_keys.h)
/// the core uses.
struct RegistrationConfig {
  std::string world_frame = "world";  ///< the map's frame (odometry frame)
  std::string body_frame;             ///< the UAV body, for the self box ("" = the sensor frame)
  ScanFilterConfig filter;
  VoxelMapConfig map;
  ScanGuardConfig guard;              ///< also the time-jump threshold (time_jump_back_s)
  std::string lidar_driver = "auto";  ///< point-time profile (parseLidarDriver)
  double scan_duration_s = 0.1;       ///< one revolution / frame: the scan window of point times
  double point_time_margin_s = 0.02;  ///< tolerance of that window
  bool deskew = true;                 ///< false: every point at the pose of the stamp
  double tf_timeout_s = 0.05;         ///< wait at most this for the odometry TF of a scan
  double evaluation_period_s = 1.0;   ///< stages 3-6 run at most this often (scan time)
  double recent_window_s = 2.0;       ///< RecentPoints window (scan time)
  double recent_leaf_m = 0.5;         ///< RecentPoints thinning
  /// The conversion options these fields say (lidar_driver must parse: validate()).
  ConvertOptions convertOptions() const;
};
std::string validate(const RegistrationConfig& cfg);

/// When stages 3-6 run (scan time): at a stamp at least period_s after the last evaluation.
class EvaluationSchedule {
 public:
  explicit EvaluationSchedule(double period_s = 1.0) : period_s_(period_s) {}
  bool due(double stamp_s) const { return stamp_s - last_s_ >= period_s_; }
  /// due(), and then stamp_s is the last evaluation.
  bool take(double stamp_s) {
    if (!due(stamp_s)) return false;
    last_s_ = stamp_s;
    return true;
  }
  void reset() { last_s_ = -1e300; }
  double last_s() const { return last_s_; }
  double period_s() const { return period_s_; }

 private:
  double period_s_;
  double last_s_ = -1e300;
};

/// The transform T_target_source (maps source-frame points into the target frame) at the scan's
/// stamp + offset_s (`latest`: the newest available, offset ignored), waiting at most timeout_s.
/// False, with the reason in *error, when there is none. The shell implements it on its TF buffer
/// (the stamp arithmetic stays in the message's own time type).
using TfLookup = std::function<bool(
    const std::string& target_frame, const std::string& source_frame, double offset_s, bool latest,
    double timeout_s, Eigen::Isometry3f* T_target_source, std::string* error)>;

/// What happened to one scan (ScanRegistrar::addScan).
struct ScanResult {
  ScanVerdict verdict = ScanVerdict::kAccept;
  std::string detail;            ///< refused: the reason with the values, for one log line
  bool time_jumped = false;      ///< the clock went back: the registrar cleared its state first
  bool evaluation_due = false;   ///< accepted and the schedule says evaluate (or publish) now
  ScanStats stats;               ///< accepted: the map insert's figures
  ConvertResult conversion;      ///< the conversion (its errors and point times)
  std::string new_profile_note;  ///< a profile inconsistency not reported before (log it once)
  bool deskewed = false;         ///< de-skewed between the first and the last point time
  bool body_tf_missing = false;  ///< no body <- sensor TF: self box in the sensor frame
  bool accepted() const { return verdict == ScanVerdict::kAccept; }
};

/// Scan registration (stages 1-2) with its stamp checks, the time-jump policy and the evaluation
/// schedule: the map builder's whole job, for the nodelet and the offline tools alike. Every check
/// runs before any state changes (README "Input validation"): the clock and the stamp, the layout,
/// the points, the TF; only then the map. Not thread-safe.
class ScanRegistrar {
 public:
  explicit ScanRegistrar(const RegistrationConfig& cfg);
  /// Registers one cloud (`clock_now_s`: the ROS clock; offline, the bag's record time).
  ScanResult addScan(const RawCloud& cloud, double clock_now_s, const TfLookup& lookup);
  /// The checks and lookups of addScan without the insert: on acceptance `*in` is the scan ready
  /// for a map (its buffers are the registrar's, valid until the next call). Then commit().
  ScanResult prepare(const RawCloud& cloud, double clock_now_s, const TfLookup& lookup,
                     ScanInput* in);
  /// A scan already converted and posed (tests, synthetic input): the stamp checks, then commit.
  ScanResult addConverted(const ScanInput& in, double stamp_s, double clock_now_s);
  /// Inserts an accepted scan (`into_map` false: another map took it, e.g. a benchmark baseline;
  /// only the guard and the schedule advance) and sets r->evaluation_due.
  void commit(const ScanInput& in, double stamp_s, ScanResult* r, bool into_map = true);
  /// The map, the recent points and the schedule cleared (a time jump does it itself).
  void reset();
  /// Receives the de-skewed points of every inserted scan (the rotor stage's input).
  void setDeskewedOutput(DeskewedScan* out) { map_.setDeskewedOutput(out); }

  const RegistrationConfig& config() const { return cfg_; }
  const VoxelMap& map() const { return map_; }
  const RecentPoints& recent() const { return recent_; }
  const ScanGuard& guard() const { return guard_; }
  const EvaluationSchedule& schedule() const { return schedule_; }
  std::size_t scans() const { return scans_; }  ///< accepted scans
  std::size_t timesOutOfScan() const { return time_out_of_scan_; }
  std::size_t scansNotDeskewed() const { return scans_not_deskewed_; }
  const std::string& lastRefusal() const { return last_refusal_detail_; }
  /// "field (unit)" of the newest converted scan's point times, or "none".
  const std::string& pointTimeField() const { return time_field_; }
  const std::set<std::string>& profileNotes() const { return profile_notes_; }

 private:
  ScanResult refuse(ScanResult r, ScanVerdict v, const std::string& detail, bool counted);
  RegistrationConfig cfg_;
  ConvertOptions convert_;
  ScanGuard guard_;
  VoxelMap map_;
  RecentPoints recent_;
  EvaluationSchedule schedule_;
  pcl::PointCloud<pcl::PointXYZ> points_;
  std::vector<float> times_;
  std::size_t scans_ = 0, time_out_of_scan_ = 0, scans_not_deskewed_ = 0;
  std::string last_refusal_detail_, time_field_ = "none";
  std::set<std::string> profile_notes_;
};

// ------------------------------------------------------------------ the whole pipeline
struct PipelineConfig {
  RegistrationConfig registration;  ///< stages 1-2, the stamp checks and the schedule
  GroundRemovalConfig ground;
  ClusteringConfig clustering;
  MatcherConfig matcher;
};

std::string validate(const PipelineConfig& cfg);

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
  /// Registers a cloud (ScanRegistrar::addScan); a confirmed time jump also resets the matcher.
  /// Evaluate when the result's evaluation_due says so.
  ScanResult addScan(const RawCloud& cloud, double clock_now_s, const TfLookup& lookup);
  /// A scan already converted and posed, on a clock that is its stamp (tests, synthetic input).
  /// Returns false (and resets) when time jumped backwards.
  bool addScan(const ScanInput& scan, double stamp_s, ScanStats* stats = nullptr);
  /// Stages 3-6 on the current map.
  void evaluate(double stamp_s, PipelineResult* out);
  void reset();
  ScanRegistrar& registrar() { return registrar_; }
  const ScanRegistrar& registrar() const { return registrar_; }
  const VoxelMap& map() const { return registrar_.map(); }
  const RecentPoints& recent() const { return registrar_.recent(); }
  const TurbineMatcher& matcher() const { return matcher_; }
  const PipelineConfig& config() const { return cfg_; }

 private:
  PipelineConfig cfg_;
  ScanRegistrar registrar_;
  TurbineMatcher matcher_;
};

}  // namespace turbine_matching
