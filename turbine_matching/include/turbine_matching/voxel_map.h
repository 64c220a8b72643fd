// Scan registration and the bounded world-frame voxel map (stages 1 and 2 of the pipeline).
// ROS-free: Eigen + PCL point types only.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace turbine_matching {

/// Which raw points of a scan are kept (stage 1).
struct ScanFilterConfig {
  double min_range_m = 1.0;    ///< closer returns are dropped (UAV frame, props, gimbal)
  double max_range_m = 120.0;  ///< farther returns are dropped (beyond the sensor's reliable range)
  /// Box around the UAV in the body (base) frame whose points are dropped (the UAV itself).
  Eigen::Vector3f self_box_min_m{-0.6f, -0.6f, -0.5f};
  Eigen::Vector3f self_box_max_m{0.6f, 0.6f, 0.4f};
};

/// The voxel map (stage 2): VoxelGrid semantics (one centroid per occupied voxel), built
/// incrementally in O(points of the new scan), bounded in memory.
struct VoxelMapConfig {
  double leaf_size_m = 0.5;         ///< voxel edge length
  double max_distance_m = 150.0;    ///< voxels farther than this from the sensor are evicted
  std::size_t max_voxels = 400000;  ///< hard bound: oldest voxels are evicted beyond it
  int max_points_per_voxel =
      20;                      ///< centroid averaging window (later points update a running mean)
  int prune_every_scans = 10;  ///< distance-based eviction runs every N scans
};

/// Empty string when valid, otherwise the reason (names the parameter and value).
std::string validate(const ScanFilterConfig& cfg);
std::string validate(const VoxelMapConfig& cfg);

/// Statistics of one registered scan.
struct ScanStats {
  std::size_t input_points = 0;
  std::size_t invalid_points = 0;  ///< NaN / inf / exact zero (Ouster no-return)
  std::size_t range_rejected = 0;  ///< outside [min_range_m, max_range_m]
  std::size_t self_rejected = 0;   ///< inside the self box
  std::size_t out_of_map = 0;      ///< outside the map's representable key range
  std::size_t time_rejected =
      0;                     ///< time NaN (outside the scan window) or outside the de-skew span
  std::size_t inserted = 0;  ///< points added to the map
};

/// A raw scan ready for registration: points in the sensor frame, with an optional per-point
/// time in seconds relative to the header stamp, of either sign (convertCloud: Velodyne's default
/// driver gives [-period, 0], Ouster [0, period], Livox absolute ns converted). A NaN time (outside
/// the scan window) drops the point, counted in ScanStats::time_rejected; nothing is clamped.
struct ScanInput {
  const pcl::PointCloud<pcl::PointXYZ>* points = nullptr;
  const std::vector<float>* point_time_s = nullptr;  ///< same size as points or null
  /// Sensor pose at stamp + time_start_s and at stamp + time_end_s.
  Eigen::Isometry3f T_world_sensor_start = Eigen::Isometry3f::Identity();
  Eigen::Isometry3f T_world_sensor_end = Eigen::Isometry3f::Identity();
  Eigen::Isometry3f T_body_sensor = Eigen::Isometry3f::Identity();  ///< for the self box
  /// De-skew span relative to the stamp [s]; time_end_s <= time_start_s: no de-skewing (the start
  /// pose for every point). A point time outside the span is dropped and counted, not clamped.
  float time_start_s = 0.0f, time_end_s = 0.0f;
  /// Optional: receives the inserted points in world (filtered, de-skewed), e.g. for RecentPoints.
  pcl::PointCloud<pcl::PointXYZ>* world_points_out = nullptr;
  /// Optional: receives, in scan order, only the first inserted point of this scan in each voxel
  /// (world): the scan thinned to one point per map voxel, found for free while inserting (the
  /// voxel's last_scan stamp). Equals RecentPoints' own thinning when its cells are the map's
  /// voxels (RecentPoints::sameCells), without its per-point hash lookups.
  pcl::PointCloud<pcl::PointXYZ>* first_in_voxel_out = nullptr;
};

/// The de-skewed world points of one scan that passed the filters (exactly what the map received),
/// each with its own time relative to the scan stamp [s] (0 without per-point times). Fed to the
/// rotor estimator (rotor_estimator.h).
struct DeskewedScan {
  pcl::PointCloud<pcl::PointXYZ> points_world;
  std::vector<float> time_s;
  void clear() {
    points_world.clear();
    time_s.clear();
  }
};

// ---- the voxel key: the one of the package (the map, the recent points, the matcher's rotor
// cells, the clustering grid). 21 bits per axis, each cell index offset by 2^20, 63 bits in all (so
// never all ones: an empty slot). An index outside [-2^20, 2^20) has no key (it would wrap).
constexpr int kVoxelKeyBits = 21;
constexpr std::int64_t kVoxelKeyHalf = std::int64_t{1} << (kVoxelKeyBits - 1);

/// Key of the integer cell (ix, iy, iz); false when an index is out of range.
inline bool voxelKey(std::int64_t ix, std::int64_t iy, std::int64_t iz, std::uint64_t* k) {
  constexpr std::uint64_t kMask = (std::uint64_t{1} << kVoxelKeyBits) - 1;
  const std::int64_t idx[3] = {ix, iy, iz};
  std::uint64_t out = 0;
  for (int i = 0; i < 3; ++i) {
    if (!(idx[i] >= -kVoxelKeyHalf && idx[i] < kVoxelKeyHalf)) return false;
    out |= (std::uint64_t(idx[i] + kVoxelKeyHalf) & kMask) << (kVoxelKeyBits * i);
  }
  *k = out;
  return true;
}

/// Key of the cell of edge 1 / inv_cell holding p (index floor(p * inv_cell)); false when out of
/// range (NaN included).
inline bool voxelKey(const Eigen::Vector3f& p, float inv_cell, std::uint64_t* k) {
  std::int64_t idx[3];
  for (int i = 0; i < 3; ++i) {
    const float f = std::floor(p[i] * inv_cell);
    if (!(f >= float(-kVoxelKeyHalf) && f < float(kVoxelKeyHalf))) return false;
    idx[i] = std::int64_t(f);
  }
  return voxelKey(idx[0], idx[1], idx[2], k);
}

/// Bounded, incrementally updated voxel map in the world frame.
///
/// Keys pack 21 bits per axis into a uint64 (range +-2^20 voxels per axis, e.g. +-524 km at 0.5 m),
/// so the map cannot overflow the way pcl::VoxelGrid's int32 index does (PCL silently returns the
/// unfiltered cloud then); points outside the key range are counted in ScanStats::out_of_map.
/// Storage: one flat open-addressing table (linear probing, load <= 0.7, 32-byte slots holding the
/// key and the voxel): one cache miss per inserted point, where std::unordered_map's node chains
/// cost 3.5 ms per OS1-64 scan (measured, tools/bench_stages).
class VoxelMap {
 public:
  explicit VoxelMap(const VoxelMapConfig& cfg = VoxelMapConfig());

  /// Filters (ScanFilterConfig), de-skews (linear interpolation of the sensor pose over the scan
  /// using each point's time), transforms into world and inserts. O(scan points).
  ScanStats insertScan(const ScanInput& scan, const ScanFilterConfig& filter);

  /// From now on every insertScan() replaces *out with the points it inserted (world frame) and
  /// their times (nullptr: off). `out` must outlive the map or be reset.
  void setDeskewedOutput(DeskewedScan* out) { deskewed_out_ = out; }

  /// Inserts points already in the world frame (no filtering).
  void insertWorldPoints(const pcl::PointCloud<pcl::PointXYZ>& points_world);

  /// Removes voxels farther than max_distance_m from `center_world` and enforces max_voxels.
  void prune(const Eigen::Vector3f& center_world);

  /// One point (the centroid) per voxel.
  void extract(pcl::PointCloud<pcl::PointXYZ>* out) const;

  void clear();
  std::size_t size() const { return size_; }
  std::size_t scans() const { return scans_; }
  /// Approximate memory held by the map [bytes].
  std::size_t memoryBytes() const;
  const VoxelMapConfig& config() const { return cfg_; }

  /// Key of a world point (voxelKey); false when outside the representable range.
  bool key(const Eigen::Vector3f& p, std::uint64_t* k) const { return voxelKey(p, inv_leaf_, k); }
  /// 1 / leaf_size_m as the keys use it (cell = floor(coordinate * invLeaf())).
  float invLeaf() const { return inv_leaf_; }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  ///< never a key (63 bits used)
  struct Voxel {
    std::uint64_t key = kEmpty;
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    std::int32_t count = 0;
    std::uint32_t last_scan = 0;
  };
  /// A filtered, de-skewed world point of insertScan waiting (its slot prefetched) to be inserted.
  struct PendingPoint;
  /// Inserts the queued points in order and hands them to the scan's outputs.
  void insertQueued(const PendingPoint* queued, std::size_t n, const ScanInput& scan);
  /// True when this is the scan's first point in the voxel.
  bool insertPoint(const Eigen::Vector3f& p, std::uint64_t k);
  Voxel& findOrInsert(std::uint64_t k);
  /// The key's first probe slot.
  std::size_t home(std::uint64_t k) const {
    return std::size_t((k * 0x9E3779B97F4A7C15ull) >> shift_);
  }
  void rehash(std::size_t capacity);
  /// Removes every voxel for which remove(v) is true (one pass, then the table is rebuilt).
  template <typename Pred>
  std::size_t removeIf(Pred remove);

  VoxelMapConfig cfg_;
  float inv_leaf_;
  std::vector<Voxel> slots_;  ///< capacity a power of two
  std::size_t size_ = 0;
  int shift_ = 64;  ///< slot = (key * golden) >> shift_
  std::size_t scans_ = 0;
  DeskewedScan* deskewed_out_ = nullptr;
};

/// Drops invalid points (NaN/inf/zero) only: a helper for clouds coming from outside.
void removeInvalidPoints(const pcl::PointCloud<pcl::PointXYZ>& in,
                         pcl::PointCloud<pcl::PointXYZ>* out);

}  // namespace turbine_matching
