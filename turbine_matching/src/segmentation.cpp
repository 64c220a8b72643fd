#include "turbine_matching/segmentation.h"
#include "turbine_matching/union_find.h"
#include "turbine_matching/voxel_map.h"

#include <pcl/filters/random_sample.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <numeric>
#include <sstream>

namespace turbine_matching {

double GroundPlane::slopeDeg() const {
  return std::acos(std::clamp(double(normal.z()), -1.0, 1.0)) * 180.0 / M_PI;
}

std::string validate(const GroundRemovalConfig& c) {
  std::ostringstream e;
  if (!(c.distance_threshold_m > 0.0 && c.distance_threshold_m < 10.0))
    e << "distance_threshold_m must be in (0, 10) m (got " << c.distance_threshold_m << "); ";
  if (!(c.max_slope_deg >= 0.0 && c.max_slope_deg < 60.0))
    e << "max_slope_deg must be in [0, 60) deg (got " << c.max_slope_deg << "); ";
  if (!(c.remove_below_m >= 0.0 && c.remove_below_m < 10.0))
    e << "remove_below_m must be in [0, 10) m (got " << c.remove_below_m << "); ";
  if (c.iterations < 1) e << "iterations must be >= 1 (got " << c.iterations << "); ";
  if (c.sample_size < 3) e << "sample_size must be >= 3 (got " << c.sample_size << "); ";
  if (c.min_inliers < 3) e << "min_inliers must be >= 3 (got " << c.min_inliers << "); ";
  return e.str();
}

std::string validate(const ClusteringConfig& c) {
  std::ostringstream e;
  if (!(c.tolerance_m > 0.0 && c.tolerance_m <= 20.0))
    e << "tolerance_m must be in (0, 20] m (got " << c.tolerance_m << "); ";
  if (c.min_points < 1) e << "min_points must be >= 1 (got " << c.min_points << "); ";
  if (c.max_points < c.min_points)
    e << "max_points (" << c.max_points << ") must be >= min_points (" << c.min_points << "); ";
  return e.str();
}

GroundPlane removeGround(const pcl::PointCloud<pcl::PointXYZ>& in, const GroundRemovalConfig& cfg,
                         pcl::PointCloud<pcl::PointXYZ>* above,
                         pcl::PointCloud<pcl::PointXYZ>* ground) {
  // PCL's RANSAC (SACSegmentation, perpendicular-plane model: only planes within max_slope_deg of
  // horizontal) with its least-squares refit, on a fixed-size random subset so the cost does not
  // grow with the map; measured against the hand-written loop it replaced in tools/bench_stages.
  GroundPlane best;
  above->clear();
  if (ground) ground->clear();
  const std::size_t n = in.size();
  const float cos_max = float(std::cos(cfg.max_slope_deg * M_PI / 180.0));
  const float thr = float(cfg.distance_threshold_m);
  if (n >= 3) {
    auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    if (n > std::size_t(cfg.sample_size)) {
      // A non-owning pointer to the caller's cloud: PCL filters take shared pointers.
      const pcl::PointCloud<pcl::PointXYZ>::ConstPtr whole(
          &in, [](const pcl::PointCloud<pcl::PointXYZ>*) {});
      pcl::RandomSample<pcl::PointXYZ> rs;
      rs.setInputCloud(whole);
      rs.setSample(unsigned(cfg.sample_size));
      rs.setSeed(cfg.seed);
      rs.filter(*cloud);
    } else {
      *cloud = in;
    }
    pcl::SACSegmentation<pcl::PointXYZ> seg;  // deterministic: PCL seeds its RNG with 12345
    seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setAxis(Eigen::Vector3f::UnitZ());
    seg.setEpsAngle(cfg.max_slope_deg * M_PI / 180.0);
    seg.setDistanceThreshold(cfg.distance_threshold_m);
    seg.setMaxIterations(cfg.iterations);
    seg.setOptimizeCoefficients(true);
    seg.setInputCloud(cloud);
    pcl::PointIndices inl;
    pcl::ModelCoefficients coeff;
    seg.segment(inl, coeff);
    if (coeff.values.size() == 4 && !inl.indices.empty()) {
      Eigen::Vector3f nn(coeff.values[0], coeff.values[1], coeff.values[2]);
      float d = coeff.values[3];
      const float len = nn.norm();
      nn /= len;
      d /= len;
      if (nn.z() < 0) {
        nn = -nn;
        d = -d;
      }
      std::size_t inliers = 0;  // of the whole cloud
      for (const auto& p : in)
        inliers += std::abs(nn.x() * p.x + nn.y() * p.y + nn.z() * p.z + d) <= thr;
      if (inliers >= std::size_t(cfg.min_inliers) && nn.z() >= cos_max) {
        best.found = true;
        best.normal = nn;
        best.d = d;
        best.inliers = inliers;
      }
    }
  }
  const float cut = float(cfg.remove_below_m);
  if (!best.found) {
    *above = in;
  } else {
    above->reserve(n - std::min(n, best.inliers));
    if (ground) ground->reserve(best.inliers + best.inliers / 4);
    const Eigen::Vector3f nn = best.normal;
    const float dd = best.d;
    for (const auto& p : in) {
      if (nn.x() * p.x + nn.y() * p.y + nn.z() * p.z + dd <= cut) {
        if (ground) ground->push_back(p);
      } else {
        above->push_back(p);
      }
    }
  }
  above->width = std::uint32_t(above->size());
  above->height = 1;
  above->header = in.header;
  if (ground) {
    ground->width = std::uint32_t(ground->size());
    ground->height = 1;
    ground->header = in.header;
  }
  return best;
}

namespace {
/// The clustering grid: cells of edge tol / sqrt(3) (a hair less), so any two points of one cell
/// are within tol: a cell is connected by itself and two cells are joined by the FIRST pair within
/// tol found between them (no all-pairs test); a neighbour within tol is at most 2 cells away per
/// axis. A flat open-addressing table key -> cell id (no node allocation per cell); each cell's
/// points in index order (counting sort).
class CellGrid {
 public:
  CellGrid(const pcl::PointCloud<pcl::PointXYZ>& in, float tol)
      : in_(in), edge_(tol / std::sqrt(3.0f) * 0.999f), cell_of_(in.size(), -1) {
    std::size_t cap = 64;
    while (cap < 2 * in.size()) cap <<= 1;
    mask_ = cap - 1;
    keys_.assign(cap, kEmpty);
    ids_.assign(cap, -1);
    assignCells();
    groupByCell();
  }

  std::size_t cells() const { return coord_.size(); }
  float edge() const { return edge_; }
  /// Cell id of point i; -1 for a non-finite point or one beyond +-2^20 cells (no cluster).
  int cellOf(std::size_t i) const { return cell_of_[i]; }
  std::size_t points() const { return cell_of_.size(); }
  /// Id of the cell at offset (dx, dy, dz) from cell a; -1 when that cell holds no point.
  int neighbour(std::size_t a, int dx, int dy, int dz) const {
    const auto& c = coord_[a];
    std::uint64_t k;
    if (!voxelKey(c[0] + dx, c[1] + dy, c[2] + dz, &k)) return -1;
    const std::size_t s = slotOf(k);
    return keys_[s] == kEmpty ? -1 : ids_[s];
  }
  /// True when some point of cell a is within sqrt(tol2) of some point of cell b.
  bool touch(std::size_t a, std::size_t b, float tol2) const {
    for (int ia = start_[a]; ia < start_[a + 1]; ++ia) {
      const auto& pa = in_[std::size_t(members_[std::size_t(ia)])];
      for (int ib = start_[b]; ib < start_[b + 1]; ++ib) {
        const auto& pb = in_[std::size_t(members_[std::size_t(ib)])];
        const float ex = pa.x - pb.x, ey = pa.y - pb.y, ez = pa.z - pb.z;
        if (ex * ex + ey * ey + ez * ez <= tol2) return true;
      }
    }
    return false;
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  std::size_t slotOf(std::uint64_t k) const {
    std::uint64_t h = k;
    h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
    h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
    h ^= h >> 31;
    std::size_t i = std::size_t(h) & mask_;
    while (keys_[i] != kEmpty && keys_[i] != k) i = (i + 1) & mask_;
    return i;
  }
  void assignCells() {
    const float inv = 1.0f / edge_;
    for (std::size_t i = 0; i < in_.size(); ++i) {
      const auto& p = in_[i];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      const std::array<std::int64_t, 3> c = {std::int64_t(std::floor(p.x * inv)),
                                             std::int64_t(std::floor(p.y * inv)),
                                             std::int64_t(std::floor(p.z * inv))};
      std::uint64_t k;
      if (!voxelKey(c[0], c[1], c[2], &k)) continue;  // beyond +-2^20 cells: no key, no cluster
      const std::size_t s = slotOf(k);
      if (keys_[s] == kEmpty) {
        keys_[s] = k;
        ids_[s] = int(coord_.size());
        coord_.push_back(c);
      }
      cell_of_[i] = ids_[s];
    }
  }
  void groupByCell() {
    const std::size_t n = in_.size();
    start_.assign(cells() + 1, 0);
    members_.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      if (cell_of_[i] >= 0) ++start_[std::size_t(cell_of_[i]) + 1];
    for (std::size_t c = 0; c < cells(); ++c) start_[c + 1] += start_[c];
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      if (cell_of_[i] >= 0) members_[std::size_t(fill[std::size_t(cell_of_[i])]++)] = int(i);
  }

  const pcl::PointCloud<pcl::PointXYZ>& in_;
  const float edge_;
  std::size_t mask_ = 0;
  std::vector<std::uint64_t> keys_;
  std::vector<int> ids_;
  std::vector<int> cell_of_;
  std::vector<std::array<std::int64_t, 3>> coord_;  // per cell
  std::vector<int> start_, members_;
};

/// Whether a cell at offset (dx, dy, dz) can hold a point within tol of the cell at the origin
/// (the closest two points of the two cells are gap cells apart per axis).
bool mayTouch(int dx, int dy, int dz, float edge, float tol2) {
  const auto gap = [edge](int d) { return float(std::max(0, std::abs(d) - 1)) * edge; };
  const float gx = gap(dx), gy = gap(dy), gz = gap(dz);
  return gx * gx + gy * gy + gz * gz <= tol2;
}

/// Union-find over the cells: every two touching cells end in one set.
UnionFind joinTouchingCells(const CellGrid& grid, float tol2) {
  UnionFind uf(grid.cells());
  for (std::size_t a = 0; a < grid.cells(); ++a)
    for (int dx = -2; dx <= 2; ++dx)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dz = -2; dz <= 2; ++dz) {
          // each unordered pair of cells once: the lexicographically positive offsets
          if (dx < 0 || (dx == 0 && (dy < 0 || (dy == 0 && dz <= 0)))) continue;
          if (!mayTouch(dx, dy, dz, grid.edge(), tol2)) continue;
          const int b = grid.neighbour(a, dx, dy, dz);
          if (b < 0) continue;
          if (uf.find(int(a)) == uf.find(b)) continue;  // already one cluster
          if (grid.touch(a, std::size_t(b), tol2)) uf.unite(int(a), b);
        }
  return uf;
}

/// The points of each set, cluster ids in the order of their first point; then those outside
/// [min_points, max_points] dropped and the rest sorted by size (stable).
std::vector<std::vector<int>> collectClusters(const CellGrid& grid, UnionFind& uf,
                                              const ClusteringConfig& cfg) {
  std::vector<std::vector<int>> clusters;
  std::vector<int> cluster_of_root(grid.cells(), -1);
  const std::size_t n = grid.points();
  for (std::size_t i = 0; i < n; ++i) {
    if (grid.cellOf(i) < 0) continue;
    const int r = uf.find(grid.cellOf(i));
    if (cluster_of_root[std::size_t(r)] < 0) {
      cluster_of_root[std::size_t(r)] = int(clusters.size());
      clusters.emplace_back();
    }
    clusters[std::size_t(cluster_of_root[std::size_t(r)])].push_back(int(i));
  }
  clusters.erase(std::remove_if(clusters.begin(), clusters.end(),
                                [&](const std::vector<int>& c) {
                                  return int(c.size()) < cfg.min_points ||
                                         int(c.size()) > cfg.max_points;
                                }),
                 clusters.end());
  std::stable_sort(
      clusters.begin(), clusters.end(),
      [](const std::vector<int>& a, const std::vector<int>& b) { return a.size() > b.size(); });
  return clusters;
}
}  // namespace

std::vector<std::vector<int>> euclideanClusters(const pcl::PointCloud<pcl::PointXYZ>& in,
                                                const ClusteringConfig& cfg) {
  if (in.empty()) return {};
  const float tol = float(cfg.tolerance_m);
  const CellGrid grid(in, tol);
  UnionFind uf = joinTouchingCells(grid, tol * tol);
  return collectClusters(grid, uf, cfg);
}

}  // namespace turbine_matching
