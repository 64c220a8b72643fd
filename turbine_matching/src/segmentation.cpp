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

namespace {}  // namespace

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
    std::uint64_t k;
    if (!voxelKey(cell[i][0], cell[i][1], cell[i][2], &k)) {  // beyond +-2^20 cells: no key
      cell[i] = {INT64_MIN, 0, 0};
      continue;
    }
    grid[k].push_back(int(i));
  }
  UnionFind uf(n);
  for (const auto& kv : grid) {
    const std::vector<int>& here = kv.second;
    const auto& c = cell[here[0]];
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          std::uint64_t nk;
          if (!voxelKey(c[0] + dx, c[1] + dy, c[2] + dz, &nk)) continue;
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
