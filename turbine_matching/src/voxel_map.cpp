#include "turbine_matching/voxel_map.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace turbine_matching {
namespace {
constexpr std::int64_t kKeyBits = 21;
constexpr std::int64_t kKeyHalf = std::int64_t{1} << (kKeyBits - 1);  // 2^20
constexpr std::uint64_t kKeyMask = (std::uint64_t{1} << kKeyBits) - 1;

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
  voxels_.reserve(std::min<std::size_t>(cfg_.max_voxels, 200000));
}

bool VoxelMap::key(const Eigen::Vector3f& p, std::uint64_t* k) const {
  std::uint64_t out = 0;
  for (int i = 0; i < 3; ++i) {
    const float f = std::floor(p[i] * inv_leaf_);
    if (!(f >= float(-kKeyHalf) && f < float(kKeyHalf))) return false;
    const std::uint64_t v = std::uint64_t(std::int64_t(f) + kKeyHalf) & kKeyMask;
    out |= v << (kKeyBits * i);
  }
  *k = out;
  return true;
}

void VoxelMap::insertPoint(const Eigen::Vector3f& p) {
  std::uint64_t k;
  if (!key(p, &k)) return;
  Voxel& v = voxels_[k];
  if (v.count < cfg_.max_points_per_voxel) {
    v.sum += p;
    ++v.count;
  } else {
    // Running mean over a bounded window: old points fade, the centroid stays a point average.
    v.sum += p - v.sum / float(v.count);
  }
  v.last_scan = std::uint32_t(scans_);
}

ScanStats VoxelMap::insertScan(const ScanInput& scan, const ScanFilterConfig& f) {
  DeskewedScan* const deskewed = deskewed_out_;
  if (deskewed) deskewed->clear();
  ScanStats st;
  ++scans_;
  if (scan.points == nullptr) return st;
  const auto& pts = *scan.points;
  st.input_points = pts.size();
  const bool deskew = scan.scan_duration_s > 0.f && scan.point_time_s != nullptr &&
                      scan.point_time_s->size() == pts.size();
  const float min_r2 = float(f.min_range_m * f.min_range_m);
  const float max_r2 = float(f.max_range_m * f.max_range_m);
  const Eigen::Isometry3f T_sensor_body_inv = scan.T_body_sensor;  // body <- sensor
  // De-skewing: the pose is interpolated linearly in translation and by quaternion slerp over the
  // scan; done on a small table of time bins so the per-point cost stays a table lookup.
  constexpr int kBins = 32;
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
    if (deskew) {
      const float a = std::clamp((*scan.point_time_s)[i] / scan.scan_duration_s, 0.f, 0.9999f);
      pw = poses[int(a * kBins)] * ps;
    } else {
      pw = scan.T_world_sensor_start * ps;
    }
    std::uint64_t k;
    if (!key(pw, &k)) {
      ++st.out_of_map;
      continue;
    }
    insertPoint(pw);
    ++st.inserted;
    if (deskewed) {
      deskewed->points_world.push_back(pcl::PointXYZ(pw.x(), pw.y(), pw.z()));
      const bool timed = scan.point_time_s && scan.point_time_s->size() == pts.size();
      deskewed->time_s.push_back(timed ? (*scan.point_time_s)[i] : 0.f);
    }
  }
  if (scans_ % std::size_t(cfg_.prune_every_scans) == 0 || voxels_.size() > cfg_.max_voxels)
    prune(scan.T_world_sensor_start.translation());
  return st;
}

void VoxelMap::insertWorldPoints(const pcl::PointCloud<pcl::PointXYZ>& pts) {
  ++scans_;
  for (const auto& p : pts)
    if (isValid(p)) insertPoint(Eigen::Vector3f(p.x, p.y, p.z));
}

void VoxelMap::prune(const Eigen::Vector3f& c) {
  const float max_d2 = float(cfg_.max_distance_m * cfg_.max_distance_m);
  for (auto it = voxels_.begin(); it != voxels_.end();) {
    const Eigen::Vector3f centroid = it->second.sum / float(it->second.count);
    if ((centroid - c).squaredNorm() > max_d2)
      it = voxels_.erase(it);
    else
      ++it;
  }
  if (voxels_.size() > cfg_.max_voxels) {
    // Evict the least recently updated voxels (nth_element on the update stamps).
    std::vector<std::uint32_t> stamps;
    stamps.reserve(voxels_.size());
    for (const auto& kv : voxels_) stamps.push_back(kv.second.last_scan);
    // Evict down to 90 % of the bound: at capacity the full pass then runs every few scans, not
    // on every scan.
    const std::size_t excess = voxels_.size() - cfg_.max_voxels * 9 / 10;
    std::nth_element(stamps.begin(), stamps.begin() + long(excess), stamps.end());
    const std::uint32_t cutoff = stamps[excess];
    std::size_t removed = 0;
    // Two passes: everything strictly older than the cut-off, then ties until the bound holds.
    for (int pass = 0; pass < 2; ++pass) {
      for (auto it = voxels_.begin(); it != voxels_.end() && removed < excess;) {
        const bool old = pass == 0 ? it->second.last_scan < cutoff : it->second.last_scan == cutoff;
        if (old) {
          it = voxels_.erase(it);
          ++removed;
        } else {
          ++it;
        }
      }
    }
  }
}

void VoxelMap::extract(pcl::PointCloud<pcl::PointXYZ>* out) const {
  out->clear();
  out->reserve(voxels_.size());
  for (const auto& kv : voxels_) {
    const Eigen::Vector3f c = kv.second.sum / float(kv.second.count);
    out->push_back(pcl::PointXYZ(c.x(), c.y(), c.z()));
  }
  out->width = std::uint32_t(out->size());
  out->height = 1;
  out->is_dense = true;
}

void VoxelMap::clear() {
  voxels_.clear();
  scans_ = 0;
}

std::size_t VoxelMap::memoryBytes() const {
  // unordered_map node: key + value + next pointer + hash, plus the bucket array.
  return voxels_.size() * (sizeof(std::uint64_t) + sizeof(Voxel) + 2 * sizeof(void*)) +
         voxels_.bucket_count() * sizeof(void*);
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
