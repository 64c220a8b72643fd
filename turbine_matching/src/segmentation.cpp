#include "turbine_matching/segmentation.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>
#include <unordered_map>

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

namespace {
/// Least-squares plane through the points of `in` within `thr` of the plane (n, d): the smallest
/// eigenvector of their covariance, accumulated in one streaming pass (double, centred on a point
/// of the current plane), so the inliers are never copied. Returns the number of inliers.
std::size_t refitPlane(const pcl::PointCloud<pcl::PointXYZ>& in, float thr, Eigen::Vector3f* n,
                       float* d) {
  const Eigen::Vector3f n0 = *n;
  const float d0 = *d;
  const Eigen::Vector3d ref = (-double(d0) * n0.cast<double>());  // on the plane
  Eigen::Vector3d s1 = Eigen::Vector3d::Zero();
  double sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
  std::size_t count = 0;
  for (const auto& p : in) {
    if (!(std::abs(n0.x() * p.x + n0.y() * p.y + n0.z() * p.z + d0) <= thr)) continue;
    const double x = p.x - ref.x(), y = p.y - ref.y(), z = p.z - ref.z();
    s1 += Eigen::Vector3d(x, y, z);
    sxx += x * x;
    sxy += x * y;
    sxz += x * z;
    syy += y * y;
    syz += y * z;
    szz += z * z;
    ++count;
  }
  if (count < 3) return count;
  const double k = double(count);
  const Eigen::Vector3d mean = s1 / k;
  Eigen::Matrix3d cov;
  cov << sxx - k * mean.x() * mean.x(), sxy - k * mean.x() * mean.y(),
      sxz - k * mean.x() * mean.z(), 0, syy - k * mean.y() * mean.y(),
      syz - k * mean.y() * mean.z(), 0, 0, szz - k * mean.z() * mean.z();
  cov(1, 0) = cov(0, 1);
  cov(2, 0) = cov(0, 2);
  cov(2, 1) = cov(1, 2);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d normal = es.eigenvectors().col(0);
  if (normal.z() < 0) normal = -normal;
  *n = normal.cast<float>();
  *d = float(-normal.dot(mean + ref));
  return count;
}
}  // namespace

GroundPlane removeGround(const pcl::PointCloud<pcl::PointXYZ>& in, const GroundRemovalConfig& cfg,
                         pcl::PointCloud<pcl::PointXYZ>* above,
                         pcl::PointCloud<pcl::PointXYZ>* ground) {
  GroundPlane best;
  above->clear();
  if (ground) ground->clear();
  const std::size_t n = in.size();
  if (n >= 3) {
    std::mt19937 rng(cfg.seed);
    // Score hypotheses on a fixed random subset: RANSAC cost independent of the map size.
    std::vector<Eigen::Vector3f> sub;
    const std::size_t m = std::min<std::size_t>(n, std::size_t(cfg.sample_size));
    sub.reserve(m);
    if (m == n) {
      for (const auto& p : in) sub.emplace_back(p.x, p.y, p.z);
    } else {
      std::uniform_int_distribution<std::size_t> pick(0, n - 1);
      for (std::size_t i = 0; i < m; ++i) {
        const auto& p = in[pick(rng)];
        sub.emplace_back(p.x, p.y, p.z);
      }
    }
    const float cos_max = float(std::cos(cfg.max_slope_deg * M_PI / 180.0));
    const float thr = float(cfg.distance_threshold_m);
    std::uniform_int_distribution<std::size_t> pick_sub(0, sub.size() - 1);
    std::size_t best_count = 0;
    Eigen::Vector3f best_n(0, 0, 1);
    float best_d = 0;
    for (int it = 0; it < cfg.iterations; ++it) {
      const Eigen::Vector3f& a = sub[pick_sub(rng)];
      const Eigen::Vector3f& b = sub[pick_sub(rng)];
      const Eigen::Vector3f& c = sub[pick_sub(rng)];
      Eigen::Vector3f nn = (b - a).cross(c - a);
      const float len = nn.norm();
      if (len < 1e-6f) continue;
      nn /= len;
      if (nn.z() < 0) nn = -nn;
      if (nn.z() < cos_max) continue;  // not roughly horizontal: a wall, a blade, the tower
      const float d = -nn.dot(a);
      std::size_t count = 0;
      for (const auto& p : sub) count += std::abs(nn.dot(p) + d) <= thr;
      // Prefer more inliers; among equals the lower plane (ground is below everything).
      if (count > best_count) {
        best_count = count;
        best_n = nn;
        best_d = d;
      }
    }
    // Refit on the inliers of the full cloud (twice: the refit tightens the band).
    std::size_t inliers = 0;
    for (int refit = 0; refit < 2 && best_count > 0; ++refit) {
      Eigen::Vector3f nn = best_n;
      float d = best_d;
      inliers = refitPlane(in, thr, &nn, &d);
      if (inliers < 3 || nn.z() < cos_max) break;
      best_n = nn;
      best_d = d;
    }
    if (inliers >= std::size_t(cfg.min_inliers)) {
      best.found = true;
      best.normal = best_n;
      best.d = best_d;
      best.inliers = inliers;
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
struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

inline std::uint64_t cellKey(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t h = std::int64_t{1} << 20;
  return (std::uint64_t(x + h) & 0x1FFFFF) | ((std::uint64_t(y + h) & 0x1FFFFF) << 21) |
         ((std::uint64_t(z + h) & 0x1FFFFF) << 42);
}
}  // namespace

std::vector<std::vector<int>> euclideanClusters(const pcl::PointCloud<pcl::PointXYZ>& in,
                                                const ClusteringConfig& cfg) {
  const std::size_t n = in.size();
  std::vector<std::vector<int>> clusters;
  if (n == 0) return clusters;
  const float tol = float(cfg.tolerance_m);
  const float tol2 = tol * tol;
  const float inv = 1.0f / tol;
  // Bucket points by cell (cell edge = tolerance: neighbours within tol are in the 27-cell block).
  std::unordered_map<std::uint64_t, std::vector<int>> grid;
  grid.reserve(n / 4 + 16);
  std::vector<std::array<std::int64_t, 3>> cell(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = in[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      cell[i] = {INT64_MIN, 0, 0};
      continue;
    }
    cell[i] = {std::int64_t(std::floor(p.x * inv)), std::int64_t(std::floor(p.y * inv)),
               std::int64_t(std::floor(p.z * inv))};
    grid[cellKey(cell[i][0], cell[i][1], cell[i][2])].push_back(int(i));
  }
  UnionFind uf(n);
  for (const auto& kv : grid) {
    const std::vector<int>& here = kv.second;
    const auto& c = cell[here[0]];
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const std::uint64_t nk = cellKey(c[0] + dx, c[1] + dy, c[2] + dz);
          if (nk < kv.first) continue;  // each unordered pair of cells once
          auto it = grid.find(nk);
          if (it == grid.end()) continue;
          const std::vector<int>& there = it->second;
          const bool same = nk == kv.first;
          for (std::size_t a = 0; a < here.size(); ++a) {
            const auto& pa = in[here[a]];
            for (std::size_t b = same ? a + 1 : 0; b < there.size(); ++b) {
              const auto& pb = in[there[b]];
              const float dxv = pa.x - pb.x, dyv = pa.y - pb.y, dzv = pa.z - pb.z;
              if (dxv * dxv + dyv * dyv + dzv * dzv <= tol2) uf.unite(here[a], there[b]);
            }
          }
        }
  }
  std::unordered_map<int, int> root_to_cluster;
  for (std::size_t i = 0; i < n; ++i) {
    if (cell[i][0] == INT64_MIN) continue;
    const int r = uf.find(int(i));
    auto it = root_to_cluster.find(r);
    if (it == root_to_cluster.end()) {
      it = root_to_cluster.emplace(r, int(clusters.size())).first;
      clusters.emplace_back();
    }
    clusters[it->second].push_back(int(i));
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

}  // namespace turbine_matching
