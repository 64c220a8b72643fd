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

ScanStats VoxelMap::insertScan(const ScanInput& scan, const ScanFilterConfig& f) {
  DeskewedScan* const deskewed = deskewed_out_;
  if (deskewed) deskewed->clear();
  ScanStats st;
  ++scans_;
  if (scan.points == nullptr) return st;
  const auto& pts = *scan.points;
  st.input_points = pts.size();
  const bool have_time = scan.point_time_s != nullptr && scan.point_time_s->size() == pts.size();
  const float span = scan.time_end_s - scan.time_start_s;
  const bool deskew = have_time && span > 0.f;
  const float min_r2 = float(f.min_range_m * f.min_range_m);
  const float max_r2 = float(f.max_range_m * f.max_range_m);
  const Eigen::Isometry3f T_sensor_body_inv = scan.T_body_sensor;  // body <- sensor
  // De-skewing: the pose is interpolated linearly in translation and by quaternion slerp over the
  // scan; done on a small table of time bins so the per-point cost stays a table lookup.
  constexpr int kBins = 64;
  Eigen::Isometry3f poses[kBins];
  if (deskew) {
    const Eigen::Quaternionf q0(scan.T_world_sensor_start.linear());
    const Eigen::Quaternionf q1(scan.T_world_sensor_end.linear());
    for (int b = 0; b < kBins; ++b) {
      const float a = (float(b) + 0.5f) / float(kBins);
      poses[b].setIdentity();
      poses[b].linear() = q0.slerp(a, q1).toRotationMatrix();
      poses[b].translation() = (1.f - a) * scan.T_world_sensor_start.translation() +
                               a * scan.T_world_sensor_end.translation();
    }
  }
  struct Pending {
    Eigen::Vector3f pw;
    std::uint64_t key;
    float time_s;
  };
  constexpr std::size_t kBatch = 16;
  Pending batch[kBatch];
  std::size_t queued = 0;
  const auto flush = [&] {
    for (std::size_t j = 0; j < queued; ++j) {
      const Eigen::Vector3f& pw = batch[j].pw;
      const bool first = insertPoint(pw, batch[j].key);
      if (first && scan.first_in_voxel_out)
        scan.first_in_voxel_out->push_back(pcl::PointXYZ(pw.x(), pw.y(), pw.z()));
      if (scan.world_points_out)
        scan.world_points_out->push_back(pcl::PointXYZ(pw.x(), pw.y(), pw.z()));
      if (deskewed) {
        deskewed->points_world.push_back(pcl::PointXYZ(pw.x(), pw.y(), pw.z()));
        deskewed->time_s.push_back(batch[j].time_s);
      }
    }
    st.inserted += queued;
    queued = 0;
  };
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const pcl::PointXYZ& p = pts[i];
    if (!isValid(p)) {
      ++st.invalid_points;
      continue;
    }
    const Eigen::Vector3f ps(p.x, p.y, p.z);
    const float r2 = ps.squaredNorm();
    if (r2 < min_r2 || r2 > max_r2) {
      ++st.range_rejected;
      continue;
    }
    const Eigen::Vector3f pb = T_sensor_body_inv * ps;
    if ((pb.array() >= f.self_box_min_m.array()).all() &&
        (pb.array() <= f.self_box_max_m.array()).all()) {
      ++st.self_rejected;
      continue;
    }
    Eigen::Vector3f pw;
    if (have_time && !std::isfinite((*scan.point_time_s)[i])) {
      ++st.time_rejected;  // outside the scan window (convertCloud): never clamped
      continue;
    }
    if (deskew) {
      const float a = ((*scan.point_time_s)[i] - scan.time_start_s) / span;
      if (!(a >= -1e-4f && a <= 1.0001f)) {
        ++st.time_rejected;
        continue;
      }
      pw = poses[std::min(kBins - 1, std::max(0, int(a * kBins)))] * ps;
    } else {
      pw = scan.T_world_sensor_start * ps;
    }
    std::uint64_t k;
    if (!key(pw, &k)) {
      ++st.out_of_map;
      continue;
    }
    // Queued: the slots of a batch are prefetched before the batch is inserted (one DRAM miss
    // per new voxel otherwise stalls every insertion in turn); the order is kept.
    __builtin_prefetch(&slots_[home(k)], 1);
    batch[queued++] = Pending{pw, k, have_time ? (*scan.point_time_s)[i] : 0.f};
    if (queued == kBatch) flush();
  }
  flush();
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
