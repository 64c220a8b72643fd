#include "turbine_matching/pipeline.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <sstream>
#include <unordered_set>

namespace turbine_matching {

const char* toString(ScanVerdict v) {
  switch (v) {
    case ScanVerdict::kAccept:
      return "accepted";
    case ScanVerdict::kNoClock:
      return "ROS time is zero (use_sim_time without /clock?)";
    case ScanVerdict::kZeroStamp:
      return "zero stamp";
    case ScanVerdict::kFutureStamp:
      return "stamp in the future (ahead of the clock by > max_future_s)";
    case ScanVerdict::kPastStamp:
      return "stamp too old (behind the clock by > max_past_s)";
    case ScanVerdict::kBackwards:
      return "stamp older than the newest scan by > time_jump_back_s while the clock did not go "
             "back";
    case ScanVerdict::kBadLayout:
      return "malformed PointCloud2";
    case ScanVerdict::kNoValidPoints:
      return "no valid point (all NaN / inf / zero)";
    case ScanVerdict::kNoTf:
      return "no odometry TF at the scan's stamp";
    case ScanVerdict::kCount:
      break;
  }
  return "?";
}

const char* key(ScanVerdict v) {
  switch (v) {
    case ScanVerdict::kAccept:
      return "accepted";
    case ScanVerdict::kNoClock:
      return "no_clock";
    case ScanVerdict::kZeroStamp:
      return "zero_stamp";
    case ScanVerdict::kFutureStamp:
      return "future_stamp";
    case ScanVerdict::kPastStamp:
      return "past_stamp";
    case ScanVerdict::kBackwards:
      return "backwards_stamp";
    case ScanVerdict::kBadLayout:
      return "bad_layout";
    case ScanVerdict::kNoValidPoints:
      return "no_valid_points";
    case ScanVerdict::kNoTf:
      return "no_tf";
    case ScanVerdict::kCount:
      break;
  }
  return "?";
}

std::string validate(const ScanGuardConfig& c) {
  std::ostringstream e;
  if (!(c.max_future_s > 0 && c.max_future_s <= 60))
    e << "max_future_s must be in (0, 60] s (got " << c.max_future_s << "); ";
  if (!(c.max_past_s > 0 && c.max_past_s <= 3600))
    e << "max_past_s must be in (0, 3600] s (got " << c.max_past_s << "); ";
  if (!(c.time_jump_back_s > 0 && c.time_jump_back_s <= 3600))
    e << "time_jump_back_s must be in (0, 3600] s (got " << c.time_jump_back_s << "); ";
  return e.str();
}

ScanVerdict ScanGuard::refuse(ScanVerdict v) {
  ++counts_[std::size_t(v)];
  last_refusal_ = v;
  return v;
}

std::size_t ScanGuard::refused() const {
  std::size_t n = 0;
  for (std::size_t i = 1; i < std::size_t(ScanVerdict::kCount); ++i) n += counts_[i];
  return n;
}

ScanVerdict ScanGuard::check(double stamp_s, double now_s, bool* time_jumped) {
  *time_jumped = false;
  if (!(now_s > 0)) return refuse(ScanVerdict::kNoClock);
  if (clock_.wentBack(now_s)) {  // the clock itself went back: a real jump
    *time_jumped = true;
    ++jumps_;
    newest_ = -1e300;
  }
  if (!(stamp_s > 0) || !std::isfinite(stamp_s)) return refuse(ScanVerdict::kZeroStamp);
  if (stamp_s > now_s + cfg_.max_future_s) return refuse(ScanVerdict::kFutureStamp);
  if (stamp_s < now_s - cfg_.max_past_s) return refuse(ScanVerdict::kPastStamp);
  if (stamp_s < newest_ - cfg_.time_jump_back_s) return refuse(ScanVerdict::kBackwards);
  return ScanVerdict::kAccept;
}

void ScanGuard::accepted(double stamp_s) {
  ++counts_[std::size_t(ScanVerdict::kAccept)];
  newest_ = std::max(newest_, stamp_s);
}

std::size_t countValidPoints(const pcl::PointCloud<pcl::PointXYZ>& points) {
  std::size_t n = 0;
  for (const auto& p : points)
    n += std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
         !(p.x == 0.f && p.y == 0.f && p.z == 0.f);
  return n;
}

std::size_t RecentPoints::CellSet::home(std::uint64_t k) const {
  // splitmix64's finalizer (every key bit reaches the slot bits: a tower's cells differ only in
  // z, the top bits of the key)
  std::uint64_t h = k;
  h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
  h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
  h ^= h >> 31;
  return std::size_t(h) & mask;
}

bool RecentPoints::CellSet::insert(std::uint64_t k) {
  for (std::size_t i = home(k);; i = (i + 1) & mask) {  // linear probing
    if (slots[i] == kEmpty) {
      slots[i] = k;
      return true;
    }
    if (slots[i] == k) return false;
  }
}

void RecentPoints::CellSet::reset(std::size_t n) {
  std::size_t cap = 64;
  while (cap < 2 * n) cap <<= 1;  // load <= 1/2
  if (slots.size() != cap)
    slots.assign(cap, kEmpty);
  else
    std::fill(slots.begin(), slots.end(), kEmpty);
  mask = cap - 1;
}

void RecentPoints::add(double stamp_s, pcl::PointCloud<pcl::PointXYZ>&& all, bool thinned) {
  // Thinned on the way in: the first point of each leaf cell, in scan order, is the only one
  // extract() could ever return of this scan (the same output, a fraction of the work and memory).
  pcl::PointCloud<pcl::PointXYZ> pts;
  if (thinned) {  // the map handed out the first point of each of its voxels: the same cells
    pts.swap(all);
  } else {
    const float inv = invLeaf();
    cells_.reset(all.size());
    pts.reserve(all.size() / 4);
    std::uint64_t k;  // voxelKey (voxel_map.h): never all ones, the empty slot
    for (const auto& p : all)
      if (voxelKey(p.getVector3fMap(), inv, &k) && cells_.insert(k)) pts.push_back(p);
  }
  // held for the whole window: no slack from the vector's growth
  if (pts.points.capacity() > pts.size() + pts.size() / 4) pts.points.shrink_to_fit();
  pts.width = std::uint32_t(pts.size());
  pts.height = 1;
  scans_.emplace_back(stamp_s, std::move(pts));
  double newest = stamp_s;
  for (const auto& s : scans_) newest = std::max(newest, s.first);
  scans_.erase(std::remove_if(scans_.begin(), scans_.end(),
                              [&](const auto& s) { return s.first < newest - window_s_; }),
               scans_.end());
}

std::size_t RecentPoints::memoryBytes() const {
  std::size_t b = scans_.capacity() * sizeof(scans_[0]) + cells_.slots.capacity() * 8;
  for (const auto& s : scans_) b += s.second.points.capacity() * sizeof(pcl::PointXYZ);
  return b;
}

void RecentPoints::extract(pcl::PointCloud<pcl::PointXYZ>* out) const {
  out->clear();
  const float inv = invLeaf();
  std::size_t n = 0;
  for (const auto& s : scans_) n += s.second.size();
  cells_.reset(n);
  out->reserve(n);
  // Queued like VoxelMap::insertScan: the home slots of kBatch points are prefetched before they
  // are inserted in order (the 4 MiB set misses the caches; one miss per point stalled each
  // insertion in turn). The order, and so the output, is the unqueued one's.
  constexpr std::size_t kBatch = 16;
  std::uint64_t keys[kBatch];
  const pcl::PointXYZ* queued[kBatch];
  std::size_t nq = 0;
  const auto insertQueued = [&] {
    for (std::size_t j = 0; j < nq; ++j)
      if (cells_.insert(keys[j])) out->push_back(*queued[j]);
    nq = 0;
  };
  for (auto it = scans_.rbegin(); it != scans_.rend(); ++it)  // newest first: they win
    for (const auto& p : it->second) {
      if (!voxelKey(p.getVector3fMap(), inv, &keys[nq])) continue;
      __builtin_prefetch(&cells_.slots[cells_.home(keys[nq])], 1);
      queued[nq++] = &p;
      if (nq == kBatch) insertQueued();
    }
  insertQueued();
  out->width = std::uint32_t(out->size());
  out->height = 1;
  out->is_dense = true;
}

Pipeline::Pipeline(const PipelineConfig& cfg, pcl::PointCloud<pcl::PointXYZL>::ConstPtr model)
    : cfg_(cfg), registrar_(cfg.registration), matcher_(cfg.matcher, std::move(model)) {}

void Pipeline::reset() {
  registrar_.reset();
  matcher_.reset();
}

ScanResult Pipeline::addScan(const RawCloud& cloud, double clock_now_s, const TfLookup& lookup) {
  const ScanResult r = registrar_.addScan(cloud, clock_now_s, lookup);
  if (r.time_jumped) matcher_.reset();  // the registrar cleared its own state
  return r;
}

bool Pipeline::addScan(const ScanInput& scan, double stamp_s, ScanStats* stats) {
  const ScanResult r = registrar_.addConverted(scan, stamp_s, stamp_s);
  if (r.time_jumped) matcher_.reset();
  if (stats) *stats = r.stats;
  return !r.time_jumped;
}

void Pipeline::evaluate(double stamp_s, PipelineResult* out) {
  // Thread CPU time, not wall time (the machine may be loaded by other processes).
  auto now = [] {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
  };
  auto ms = [](double a, double b) { return b - a; };
  const auto t0 = now();
  registrar_.map().extract(&out->map);
  const auto t1 = now();
  out->ground = removeGround(out->map, cfg_.ground, &out->ground_free, &out->ground_points);
  const auto t2 = now();
  out->clusters = euclideanClusters(out->ground_free, cfg_.clustering);
  const auto t3 = now();
  pcl::PointCloud<pcl::PointXYZ> recent;
  registrar_.recent().extract(&recent);
  out->recent_points = recent.size();
  out->evaluation =
      matcher_.evaluate(out->ground_free, out->clusters, &out->ground_points, stamp_s, &recent);
  const auto t4 = now();
  out->ms_extract = ms(t0, t1);
  out->ms_ground = ms(t1, t2);
  out->ms_cluster = ms(t2, t3);
  out->ms_match = ms(t3, t4);
}

}  // namespace turbine_matching
