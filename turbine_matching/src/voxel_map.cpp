#include "turbine_matching/voxel_map.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace turbine_matching {
namespace {
bool isValid(const pcl::PointXYZ& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
         !(p.x == 0.f && p.y == 0.f && p.z == 0.f);
}
}  // namespace

std::string validate(const ScanFilterConfig& c) {
  std::ostringstream e;
  if (!(c.min_range_m >= 0.0)) e << "min_range_m must be >= 0 (got " << c.min_range_m << "); ";
  if (!(c.max_range_m > c.min_range_m))
    e << "max_range_m (" << c.max_range_m << ") must be > min_range_m (" << c.min_range_m << "); ";
  if (!(c.self_box_min_m.array() <= c.self_box_max_m.array()).all())
    e << "self_box_min_m must be <= self_box_max_m on every axis; ";
  return e.str();
}

std::string validate(const VoxelMapConfig& c) {
  std::ostringstream e;
  if (!(c.leaf_size_m >= 0.01 && c.leaf_size_m <= 10.0))
    e << "leaf_size_m must be in [0.01, 10] m (got " << c.leaf_size_m << "); ";
  if (!(c.max_distance_m > 0.0))
    e << "max_distance_m must be > 0 (got " << c.max_distance_m << "); ";
  if (c.max_voxels < 1000) e << "max_voxels must be >= 1000 (got " << c.max_voxels << "); ";
  if (c.max_points_per_voxel < 1)
    e << "max_points_per_voxel must be >= 1 (got " << c.max_points_per_voxel << "); ";
  if (c.prune_every_scans < 1)
    e << "prune_every_scans must be >= 1 (got " << c.prune_every_scans << "); ";
  return e.str();
}

VoxelMap::VoxelMap(const VoxelMapConfig& cfg)
    : cfg_(cfg), inv_leaf_(1.0f / float(cfg.leaf_size_m)) {
  rehash(std::size_t{1} << 16);
}

void VoxelMap::rehash(std::size_t capacity) {
  std::vector<Voxel> old;
  old.swap(slots_);
  slots_.assign(capacity, Voxel());
  shift_ = 64;
  for (std::size_t c = capacity; c > 1; c >>= 1) --shift_;
  size_ = 0;
  for (const Voxel& v : old)
    if (v.key != kEmpty) {
      findOrInsert(v.key) = v;
    }
}

VoxelMap::Voxel& VoxelMap::findOrInsert(std::uint64_t k) {
  const std::size_t mask = slots_.size() - 1;
  std::size_t i = home(k);
  while (true) {
    Voxel& v = slots_[i];
    if (v.key == k) return v;
    if (v.key == kEmpty) break;
    i = (i + 1) & mask;
  }
  if (10 * (size_ + 1) > 7 * slots_.size()) {  // keep the load <= 0.7
    rehash(2 * slots_.size());
    return findOrInsert(k);
  }
  ++size_;
  Voxel& v = slots_[i];
  v.key = k;
  return v;
}

template <typename Pred>
std::size_t VoxelMap::removeIf(Pred remove) {
  std::size_t removed = 0;
  for (Voxel& v : slots_)
    if (v.key != kEmpty && remove(v)) {
      v.key = kEmpty;  // linear probing has no tombstones: the table is rebuilt below
      ++removed;
    }
  if (removed > 0) rehash(slots_.size());
  return removed;
}

bool VoxelMap::insertPoint(const Eigen::Vector3f& p, std::uint64_t k) {
  Voxel& v = findOrInsert(k);
  const bool first = v.count == 0 || v.last_scan != std::uint32_t(scans_);
  if (v.count < cfg_.max_points_per_voxel) {
    v.sum += p;
    ++v.count;
  } else {
    // Running mean over a bounded window: old points fade, the centroid stays a point average.
    v.sum += p - v.sum / float(v.count);
  }
  v.last_scan = std::uint32_t(scans_);
  return first;
}

namespace {
/// What insertScan does with one point of the scan.
enum class PointFate : std::uint8_t {
  kKeep,
  kInvalid,     ///< NaN / inf / exact zero
  kOutOfRange,  ///< outside [min_range_m, max_range_m]
  kInSelfBox,   ///< inside the self-filter box (body frame)
  kBadTime,     ///< time NaN (outside the scan window, convertCloud) or outside the de-skew span
};

/// The scan's set-up for the per-point decision: the range bounds, the time span and the
/// de-skewing table (the pose interpolated linearly in translation and by quaternion slerp over
/// the scan, on kBins time bins, so the per-point cost stays a table lookup).
class PointPlacer {
 public:
  PointPlacer(const ScanInput& scan, const ScanFilterConfig& f)
      : scan_(scan),
        f_(f),
        have_time_(scan.point_time_s != nullptr &&
                   scan.point_time_s->size() == scan.points->size()),
        span_(scan.time_end_s - scan.time_start_s),
        deskew_(have_time_ && span_ > 0.f),
        min_r2_(float(f.min_range_m * f.min_range_m)),
        max_r2_(float(f.max_range_m * f.max_range_m)) {
    if (!deskew_) return;
    const Eigen::Quaternionf q0(scan.T_world_sensor_start.linear());
    const Eigen::Quaternionf q1(scan.T_world_sensor_end.linear());
    for (int b = 0; b < kBins; ++b) {
      const float a = (float(b) + 0.5f) / float(kBins);
      poses_[b].setIdentity();
      poses_[b].linear() = q0.slerp(a, q1).toRotationMatrix();
      poses_[b].translation() = (1.f - a) * scan.T_world_sensor_start.translation() +
                                a * scan.T_world_sensor_end.translation();
    }
  }

  /// The fate of point i; kKeep with its de-skewed world position in *pw.
  PointFate place(std::size_t i, Eigen::Vector3f* pw) const {
    const pcl::PointXYZ& p = (*scan_.points)[i];
    if (!isValid(p)) return PointFate::kInvalid;
    const Eigen::Vector3f ps(p.x, p.y, p.z);
    const float r2 = ps.squaredNorm();
    if (r2 < min_r2_ || r2 > max_r2_) return PointFate::kOutOfRange;
    const Eigen::Vector3f pb = scan_.T_body_sensor * ps;  // body <- sensor
    if ((pb.array() >= f_.self_box_min_m.array()).all() &&
        (pb.array() <= f_.self_box_max_m.array()).all())
      return PointFate::kInSelfBox;
    if (have_time_ && !std::isfinite((*scan_.point_time_s)[i]))
      return PointFate::kBadTime;  // outside the scan window (convertCloud): never clamped
    if (deskew_) {
      const float a = ((*scan_.point_time_s)[i] - scan_.time_start_s) / span_;
      if (!(a >= -1e-4f && a <= 1.0001f)) return PointFate::kBadTime;
      *pw = poses_[std::min(kBins - 1, std::max(0, int(a * kBins)))] * ps;
    } else {
      *pw = scan_.T_world_sensor_start * ps;
    }
    return PointFate::kKeep;
  }

  /// The point's own time relative to the stamp [s] (0 without per-point times).
  float time(std::size_t i) const { return have_time_ ? (*scan_.point_time_s)[i] : 0.f; }

 private:
  static constexpr int kBins = 64;
  const ScanInput& scan_;
  const ScanFilterConfig& f_;
  const bool have_time_;
  const float span_;
  const bool deskew_;
  const float min_r2_, max_r2_;
  Eigen::Isometry3f poses_[kBins];
};

void countRejection(PointFate fate, ScanStats* st) {
  switch (fate) {
    case PointFate::kInvalid:
      ++st->invalid_points;
      break;
    case PointFate::kOutOfRange:
      ++st->range_rejected;
      break;
    case PointFate::kInSelfBox:
      ++st->self_rejected;
      break;
    case PointFate::kBadTime:
      ++st->time_rejected;
      break;
    case PointFate::kKeep:
      break;
  }
}
}  // namespace

struct VoxelMap::PendingPoint {
  Eigen::Vector3f pw;
  std::uint64_t key;
  float time_s;
};

void VoxelMap::insertQueued(const PendingPoint* queued, std::size_t n, const ScanInput& scan) {
  DeskewedScan* const deskewed = deskewed_out_;
  for (std::size_t j = 0; j < n; ++j) {
    const Eigen::Vector3f& pw = queued[j].pw;
    const bool first = insertPoint(pw, queued[j].key);
    if (first && scan.first_in_voxel_out)
      scan.first_in_voxel_out->push_back(pcl::PointXYZ(pw.x(), pw.y(), pw.z()));
    if (scan.world_points_out)
      scan.world_points_out->push_back(pcl::PointXYZ(pw.x(), pw.y(), pw.z()));
    if (deskewed) {
      deskewed->points_world.push_back(pcl::PointXYZ(pw.x(), pw.y(), pw.z()));
      deskewed->time_s.push_back(queued[j].time_s);
    }
  }
}

ScanStats VoxelMap::insertScan(const ScanInput& scan, const ScanFilterConfig& f) {
  if (deskewed_out_) deskewed_out_->clear();
  ScanStats st;
  ++scans_;
  if (scan.points == nullptr) return st;
  const std::size_t n = scan.points->size();
  st.input_points = n;
  const PointPlacer placer(scan, f);
  // Queued: the slots of kBatch points are prefetched before they are inserted (one DRAM miss per
  // new voxel otherwise stalls every insertion in turn); the order is kept.
  constexpr std::size_t kBatch = 16;
  PendingPoint queue[kBatch];
  std::size_t queued = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3f pw;
    const PointFate fate = placer.place(i, &pw);
    if (fate != PointFate::kKeep) {
      countRejection(fate, &st);
      continue;
    }
    std::uint64_t k;
    if (!key(pw, &k)) {
      ++st.out_of_map;
      continue;
    }
    __builtin_prefetch(&slots_[home(k)], 1);
    queue[queued++] = PendingPoint{pw, k, placer.time(i)};
    if (queued == kBatch) {
      insertQueued(queue, queued, scan);
      st.inserted += queued;
      queued = 0;
    }
  }
  insertQueued(queue, queued, scan);
  st.inserted += queued;
  if (scans_ % std::size_t(cfg_.prune_every_scans) == 0 || size_ > cfg_.max_voxels)
    prune(scan.T_world_sensor_start.translation());
  return st;
}

void VoxelMap::insertWorldPoints(const pcl::PointCloud<pcl::PointXYZ>& pts) {
  ++scans_;
  for (const auto& p : pts) {
    std::uint64_t k;
    const Eigen::Vector3f q(p.x, p.y, p.z);
    if (isValid(p) && key(q, &k)) insertPoint(q, k);
  }
}

void VoxelMap::prune(const Eigen::Vector3f& c) {
  const float max_d2 = float(cfg_.max_distance_m * cfg_.max_distance_m);
  removeIf([&](const Voxel& v) { return (v.sum / float(v.count) - c).squaredNorm() > max_d2; });
  if (size_ > cfg_.max_voxels) {
    // Evict the least recently updated voxels (nth_element on the update stamps), down to 90 % of
    // the bound: at capacity the full pass then runs every few scans, not on every scan.
    std::vector<std::uint32_t> stamps;
    stamps.reserve(size_);
    for (const Voxel& v : slots_)
      if (v.key != kEmpty) stamps.push_back(v.last_scan);
    const std::size_t excess = size_ - cfg_.max_voxels * 9 / 10;
    std::nth_element(stamps.begin(), stamps.begin() + long(excess), stamps.end());
    const std::uint32_t cutoff = stamps[excess];
    // Everything strictly older than the cut-off, then ties until the bound holds.
    std::size_t older = 0;
    for (std::uint32_t s : stamps) older += s < cutoff;
    std::size_t ties = excess > older ? excess - older : 0;
    removeIf([&](const Voxel& v) {
      if (v.last_scan < cutoff) return true;
      if (v.last_scan == cutoff && ties > 0) {
        --ties;
        return true;
      }
      return false;
    });
  }
}

void VoxelMap::extract(pcl::PointCloud<pcl::PointXYZ>* out) const {
  out->resize(size_);
  std::size_t j = 0;
  for (const Voxel& v : slots_)
    if (v.key != kEmpty) {
      const Eigen::Vector3f c = v.sum / float(v.count);
      (*out)[j++] = pcl::PointXYZ(c.x(), c.y(), c.z());
    }
  out->width = std::uint32_t(out->size());
  out->height = 1;
  out->is_dense = true;
}

void VoxelMap::clear() {
  slots_.clear();
  rehash(std::size_t{1} << 16);
  scans_ = 0;
}

std::size_t VoxelMap::memoryBytes() const {
  return slots_.capacity() * sizeof(Voxel);
}

void removeInvalidPoints(const pcl::PointCloud<pcl::PointXYZ>& in,
                         pcl::PointCloud<pcl::PointXYZ>* out) {
  out->clear();
  out->reserve(in.size());
  for (const auto& p : in)
    if (isValid(p)) out->push_back(p);
  out->width = std::uint32_t(out->size());
  out->height = 1;
  out->is_dense = true;
  out->header = in.header;
}

}  // namespace turbine_matching
