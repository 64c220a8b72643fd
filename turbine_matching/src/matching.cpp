#include "turbine_matching/matching.h"
#include "turbine_matching/union_find.h"
#include "turbine_matching/voxel_map.h"

#include <turbine_description/geometry.h>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <sstream>
#include <unordered_set>

namespace turbine_matching {

namespace {
// The matcher's fixed geometry rules (not parameters: they follow from what a LiDAR sees of a
// turbine, not from the site).
/// The rotor disc's sightings are counted in this many equal sectors around the hub
/// (acceptance/min_disc_sectors of them must hold kMinSightingsPerSector inliers).
constexpr int kDiscSectors = 12;
constexpr int kMinSightingsPerSector = 3;
/// The tower band (points that can only be tower) ends this far below the lowest blade tip...
constexpr double kTipClearanceM = 1.0;
/// ...and is at least this tall (a rotor reaching lower leaves too little tower to see).
constexpr double kMinTowerBandM = 3.0;
/// The tower band starts this far above the ground (ground residue, grass, the foundation).
constexpr double kTowerBandBottomM = 0.5;
/// Without a ground estimate, the tower foot is taken this far below a cluster's lowest point.
constexpr float kFootBelowLowestPointM = 0.5f;
/// The rotor's principal direction is taken from the rotor-height points this far off the tower
/// axis (the nacelle and hub around the axis have no direction).
constexpr double kAxisClearanceM = 3.0;
/// A cluster of fewer points has no shape to fit (rejected before any ICP).
constexpr std::size_t kMinClusterPoints = 10;
/// A cluster whose top is lower than this fraction of the hub height is not a turbine.
constexpr double kMinHeightFractionOfHub = 0.4;

/// Height above the tower foot where the rotor band begins: the lowest blade tip minus
/// kTipClearanceM, but at least kMinTowerBandM (initialGuesses, withRecentRotor).
double rotorBandBottom_m(const TurbineDimensions& d) {
  return std::max(kMinTowerBandM, d.hub_height - d.rotor_radius - kTipClearanceM);
}
}  // namespace

// ---------------------------------------------------------------- Pose4D
Eigen::Isometry3d Pose4D::isometry() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

Pose4D Pose4D::fromIsometry(const Eigen::Isometry3d& T) {
  Pose4D p;
  p.x = T.translation().x();
  p.y = T.translation().y();
  p.z = T.translation().z();
  p.yaw = std::atan2(T.linear()(1, 0), T.linear()(0, 0));
  return p;
}

Pose4D Pose4D::inverse() const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Pose4D r;
  r.yaw = -yaw;
  r.x = -(c * x + s * y);
  r.y = -(-s * x + c * y);
  r.z = -z;
  return r;
}

Pose4D Pose4D::compose(const Pose4D& o) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Pose4D r;
  r.x = x + c * o.x - s * o.y;
  r.y = y + s * o.x + c * o.y;
  r.z = z + o.z;
  r.yaw = std::remainder(yaw + o.yaw, 2 * M_PI);
  return r;
}

double angleDiff(double a, double b) {
  return std::abs(std::remainder(a - b, 2 * M_PI));
}

// ---------------------------------------------------------------- closed-form 4-DoF estimator
bool estimateRigid4Dof(const std::vector<Eigen::Vector3d>& src,
                       const std::vector<Eigen::Vector3d>& dst, Pose4D* T) {
  const std::size_t n = src.size();
  if (n < 2 || dst.size() != n) return false;
  Eigen::Vector3d ms = Eigen::Vector3d::Zero(), md = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    ms += src[i];
    md += dst[i];
  }
  ms /= double(n);
  md /= double(n);
  double sxx = 0, sxy = 0;  // sum of (p'.q') and (p' x q')_z over centred pairs
  for (std::size_t i = 0; i < n; ++i) {
    const double px = src[i].x() - ms.x(), py = src[i].y() - ms.y();
    const double qx = dst[i].x() - md.x(), qy = dst[i].y() - md.y();
    sxx += px * qx + py * qy;
    sxy += px * qy - py * qx;
  }
  if (std::hypot(sxx, sxy) < 1e-12) return false;  // no horizontal spread: yaw unobservable
  const double yaw = std::atan2(sxy, sxx);
  const double c = std::cos(yaw), s = std::sin(yaw);
  T->yaw = yaw;
  T->x = md.x() - (c * ms.x() - s * ms.y());
  T->y = md.y() - (s * ms.x() + c * ms.y());
  T->z = md.z() - ms.z();
  return true;
}

// ---------------------------------------------------------------- nearest-point grid
NearestGrid::NearestGrid(const pcl::PointCloud<pcl::PointXYZL>& cloud, double margin,
                         std::size_t max_cells) {
  Eigen::Vector3f mn(1e9f, 1e9f, 1e9f), mx(-1e9f, -1e9f, -1e9f);
  for (const auto& p : cloud) {
    mn = mn.cwiseMin(p.getVector3fMap());
    mx = mx.cwiseMax(p.getVector3fMap());
  }
  if (cloud.empty()) mn = mx = Eigen::Vector3f::Zero();
  mn.array() -= float(margin);
  mx.array() += float(margin);
  const Eigen::Vector3f ext = mx - mn;
  // 0.25 m cells, coarser only when the volume would exceed max_cells.
  float res = std::max(0.25f, std::cbrt(ext.x() * ext.y() * ext.z() / float(max_cells)));
  origin_ = mn;
  inv_res_ = 1.0f / res;
  nx_ = std::max(1, int(std::ceil(ext.x() * inv_res_)));
  ny_ = std::max(1, int(std::ceil(ext.y() * inv_res_)));
  nz_ = std::max(1, int(std::ceil(ext.z() * inv_res_)));
  site_.assign(std::size_t(nx_) * ny_ * nz_, -1);
  auto centre = [&](int x, int y, int z) {
    return Eigen::Vector3f(origin_.x() + (x + 0.5f) * res, origin_.y() + (y + 0.5f) * res,
                           origin_.z() + (z + 0.5f) * res);
  };
  auto at = [&](int x, int y, int z) -> int& {
    return site_[(std::size_t(z) * ny_ + std::size_t(y)) * std::size_t(nx_) + std::size_t(x)];
  };
  for (std::size_t i = 0; i < cloud.size(); ++i) {  // seeds: the point nearest to each cell centre
    const Eigen::Vector3f f = (cloud[i].getVector3fMap() - origin_) * inv_res_;
    const int x = int(f.x()), y = int(f.y()), z = int(f.z());
    int& s = at(x, y, z);
    const Eigen::Vector3f c = centre(x, y, z);
    if (s < 0 || (cloud[i].getVector3fMap() - c).squaredNorm() <
                     (cloud[s].getVector3fMap() - c).squaredNorm())
      s = int(i);
  }
  // Two raster passes (forward, backward), each looking at the 13 already visited neighbours.
  for (int pass = 0; pass < 2; ++pass) {
    const int step = pass == 0 ? 1 : -1;
    const int z0 = pass == 0 ? 0 : nz_ - 1, y0 = pass == 0 ? 0 : ny_ - 1,
              x0 = pass == 0 ? 0 : nx_ - 1;
    for (int z = z0; z >= 0 && z < nz_; z += step)
      for (int y = y0; y >= 0 && y < ny_; y += step)
        for (int x = x0; x >= 0 && x < nx_; x += step) {
          const Eigen::Vector3f c = centre(x, y, z);
          int best = at(x, y, z);
          float best_d = best >= 0 ? (cloud[best].getVector3fMap() - c).squaredNorm() : 1e30f;
          for (int dz = -1; dz <= 0; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0))) continue;  // only visited ones
                const int xx = x + step * dx, yy = y + step * dy, zz = z + step * dz;
                if (xx < 0 || yy < 0 || zz < 0 || xx >= nx_ || yy >= ny_ || zz >= nz_) continue;
                const int s = at(xx, yy, zz);
                if (s < 0) continue;
                const float d = (cloud[s].getVector3fMap() - c).squaredNorm();
                if (d < best_d) {
                  best_d = d;
                  best = s;
                }
              }
          at(x, y, z) = best;
        }
  }
}

// ---------------------------------------------------------------- exact nearest
ExactNearest::ExactNearest(const pcl::PointCloud<pcl::PointXYZL>& cloud, const NearestGrid& grid,
                           float bucket_m, float max_radius_m)
    : grid_(&grid), cloud_(&cloud), inv_bucket_(1.0f / bucket_m), max_radius_(max_radius_m) {
  Eigen::Vector3f mn(1e9f, 1e9f, 1e9f), mx(-1e9f, -1e9f, -1e9f);
  for (const auto& p : cloud) {
    mn = mn.cwiseMin(p.getVector3fMap());
    mx = mx.cwiseMax(p.getVector3fMap());
  }
  if (cloud.empty()) mn = mx = Eigen::Vector3f::Zero();
  if (cloud.size() >= (std::size_t{1} << 24))
    max_radius_ = -1;  // indices exact as floats only below
  origin_ = mn;
  const Eigen::Vector3f ext = (mx - mn) * inv_bucket_;
  nx_ = int(ext.x()) + 1;
  ny_ = int(ext.y()) + 1;
  nz_ = int(ext.z()) + 1;
  const auto bucket = [&](const Eigen::Vector3f& p) {
    const Eigen::Vector3f f = (p - origin_) * inv_bucket_;
    const int x = std::min(nx_ - 1, std::max(0, int(f.x())));
    const int y = std::min(ny_ - 1, std::max(0, int(f.y())));
    const int z = std::min(nz_ - 1, std::max(0, int(f.z())));
    return (std::size_t(z) * std::size_t(ny_) + std::size_t(y)) * std::size_t(nx_) + std::size_t(x);
  };
  start_.assign(std::size_t(nx_) * std::size_t(ny_) * std::size_t(nz_) + 1, 0);
  for (const auto& p : cloud) ++start_[bucket(p.getVector3fMap()) + 1];
  for (std::size_t b = 1; b < start_.size(); ++b) start_[b] += start_[b - 1];
  pts_.resize(cloud.size());
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < cloud.size(); ++i) {  // each bucket's points in index order
    const auto& p = cloud[i];
    pts_[std::size_t(fill[bucket(p.getVector3fMap())]++)] =
        Eigen::Vector4f(p.x, p.y, p.z, float(i));  // exact as a float up to 2^24 points
  }
}

bool ExactNearest::nearest(const Eigen::Vector3f& q, int* index, float* sq_dist) const {
  const int a = grid_->nearest(q);
  if (a < 0) return false;
  // FLANN's L2_Simple: float, summed x, y, z in this order.
  const auto dist2 = [&q](float x, float y, float z) {
    const float dx = q.x() - x, dy = q.y() - y, dz = q.z() - z;
    float r = 0;
    r += dx * dx;
    r += dy * dy;
    r += dz * dz;
    return r;
  };
  const auto& pa = (*cloud_)[std::size_t(a)];
  float best = dist2(pa.x, pa.y, pa.z);
  int best_i = a;
  // every strictly closer point is within r (the margin covers the float rounding of the bounds)
  const float r = std::sqrt(best) * 1.0001f + 1e-3f;
  if (r > max_radius_) return false;
  const Eigen::Vector3f lo =
      (q - origin_) * inv_bucket_ - Eigen::Vector3f::Constant(r * inv_bucket_);
  const Eigen::Vector3f hi =
      (q - origin_) * inv_bucket_ + Eigen::Vector3f::Constant(r * inv_bucket_);
  const int x0 = std::max(0, int(std::floor(lo.x()))),
            x1 = std::min(nx_ - 1, int(std::floor(hi.x())));
  const int y0 = std::max(0, int(std::floor(lo.y()))),
            y1 = std::min(ny_ - 1, int(std::floor(hi.y())));
  const int z0 = std::max(0, int(std::floor(lo.z()))),
            z1 = std::min(nz_ - 1, int(std::floor(hi.z())));
  for (int z = z0; z <= z1; ++z)
    for (int y = y0; y <= y1; ++y) {
      const std::size_t row =
          (std::size_t(z) * std::size_t(ny_) + std::size_t(y)) * std::size_t(nx_);
      const int b = start_[row + std::size_t(x0)], e = start_[row + std::size_t(x1) + 1];
      for (int k = b; k < e; ++k) {  // the buckets x0..x1 of a row are contiguous
        const Eigen::Vector4f& p = pts_[std::size_t(k)];
        const float d = dist2(p.x(), p.y(), p.z());
        if (d < best) {
          best = d;
          best_i = int(p.w());
        }
      }
    }
  *index = best_i;
  *sq_dist = best;
  return true;
}

// ---------------------------------------------------------------- ICP
Icp4Dof::Icp4Dof(pcl::PointCloud<pcl::PointXYZL>::ConstPtr target, const IcpConfig& cfg)
    : target_(std::move(target)), cfg_(cfg) {
  tree_.setInputCloud(target_);
  grid_ = std::make_unique<NearestGrid>(*target_, cfg_.max_correspondence_start_m + 1.0);
  exact_ = std::make_unique<ExactNearest>(*target_, *grid_);
}

double Icp4Dof::fitnessApprox(const pcl::PointCloud<pcl::PointXYZ>& source, const Pose4D& T) const {
  if (source.empty()) return 1e9;
  const double c = std::cos(T.yaw), s = std::sin(T.yaw);
  const float far2 = float(cfg_.max_correspondence_start_m * cfg_.max_correspondence_start_m);
  double sum = 0;
  for (const auto& p : source) {
    const Eigen::Vector3f q(float(c * p.x - s * p.y + T.x), float(s * p.x + c * p.y + T.y),
                            float(p.z + T.z));
    const int i = grid_->nearest(q);
    sum += i < 0 ? far2 : std::min(far2, ((*target_)[i].getVector3fMap() - q).squaredNorm());
  }
  return sum / double(source.size());
}

Pose4D Icp4Dof::align(const pcl::PointCloud<pcl::PointXYZ>& source, const Pose4D& init,
                      int* iterations, int max_iterations) const {
  Pose4D T_target_source = init;  // maps source points into the target (model) frame
  std::vector<Eigen::Vector3d> src, dst;
  src.reserve(source.size());
  dst.reserve(source.size());
  const int n_iter = std::max(1, max_iterations > 0 ? max_iterations : cfg_.max_iterations);
  const int shrink_iters = std::max(1, n_iter / 2);
  int it = 0;
  for (; it < n_iter; ++it) {
    const double a = std::min(1.0, double(it) / double(shrink_iters));
    const double gate =
        cfg_.max_correspondence_start_m *
        std::pow(cfg_.max_correspondence_end_m / cfg_.max_correspondence_start_m, a);
    const double gate2 = gate * gate;
    const double c = std::cos(T_target_source.yaw), s = std::sin(T_target_source.yaw);
    src.clear();
    dst.clear();
    for (const auto& p : source) {
      const Eigen::Vector3f q(float(c * p.x - s * p.y + T_target_source.x),
                              float(s * p.x + c * p.y + T_target_source.y),
                              float(p.z + T_target_source.z));
      const int i = grid_->nearest(q);
      if (i < 0) continue;
      const auto& t = (*target_)[i];
      if ((t.getVector3fMap() - q).squaredNorm() > gate2) continue;
      src.emplace_back(p.x, p.y, p.z);
      dst.emplace_back(t.x, t.y, t.z);
    }
    Pose4D next;
    if (src.size() < 3 || !estimateRigid4Dof(src, dst, &next)) break;
    const double dt = std::sqrt((next.x - T_target_source.x) * (next.x - T_target_source.x) +
                                (next.y - T_target_source.y) * (next.y - T_target_source.y) +
                                (next.z - T_target_source.z) * (next.z - T_target_source.z));
    const double dyaw = angleDiff(next.yaw, T_target_source.yaw);
    T_target_source = next;
    if (a >= 1.0 && dt < cfg_.translation_epsilon_m && dyaw < cfg_.yaw_epsilon_rad) {
      ++it;
      break;
    }
  }
  if (iterations) *iterations = it;
  return T_target_source;
}

double Icp4Dof::fitness(const pcl::PointCloud<pcl::PointXYZ>& source, const Pose4D& T,
                        double inlier_distance_m, double* inlier_fraction,
                        std::vector<int>* nearest, std::vector<float>* sq_dist) const {
  if (source.empty()) {
    if (inlier_fraction) *inlier_fraction = 0;
    return 1e9;
  }
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  const double c = std::cos(T.yaw), s = std::sin(T.yaw);
  const double inl2 = inlier_distance_m * inlier_distance_m;
  double sum = 0;
  std::size_t inliers = 0;
  if (nearest) nearest->assign(source.size(), -1);
  if (sq_dist) sq_dist->assign(source.size(), 0.f);
  for (std::size_t i = 0; i < source.size(); ++i) {
    const auto& p = source[i];
    pcl::PointXYZL q;
    q.x = float(c * p.x - s * p.y + T.x);
    q.y = float(s * p.x + c * p.y + T.y);
    q.z = float(p.z + T.z);
    // the exact nearest: from the buckets near the target, else from the kd-tree
    if (!exact_->nearest(q.getVector3fMap(), &idx[0], &d2[0]) &&
        tree_.nearestKSearch(q, 1, idx, d2) < 1)
      continue;
    sum += d2[0];
    inliers += d2[0] <= inl2;
    if (nearest) (*nearest)[i] = idx[0];
    if (sq_dist) (*sq_dist)[i] = d2[0];
  }
  if (inlier_fraction) *inlier_fraction = double(inliers) / double(source.size());
  return sum / double(source.size());
}

// ---------------------------------------------------------------- helpers
void thinCloud(const pcl::PointCloud<pcl::PointXYZ>& in, double voxel_m, int max_points,
               pcl::PointCloud<pcl::PointXYZ>* out) {
  out->clear();
  pcl::PointCloud<pcl::PointXYZ> tmp;
  if (voxel_m > 0) {
    std::unordered_set<std::uint64_t> seen;
    seen.reserve(in.size());
    const double inv = 1.0 / voxel_m;
    constexpr std::int64_t h = std::int64_t{1} << 20;
    for (const auto& p : in) {
      const std::uint64_t k =
          (std::uint64_t(std::int64_t(std::floor(p.x * inv)) + h) & 0x1FFFFF) |
          ((std::uint64_t(std::int64_t(std::floor(p.y * inv)) + h) & 0x1FFFFF) << 21) |
          ((std::uint64_t(std::int64_t(std::floor(p.z * inv)) + h) & 0x1FFFFF) << 42);
      if (seen.insert(k).second) tmp.push_back(p);
    }
  } else {
    tmp = in;
  }
  if (max_points > 0 && int(tmp.size()) > max_points) {
    const double stride = double(tmp.size()) / double(max_points);
    for (int i = 0; i < max_points; ++i) out->push_back(tmp[std::size_t(i * stride)]);
  } else {
    out->swap(tmp);
  }
  out->width = std::uint32_t(out->size());
  out->height = 1;
}

std::string validate(const MatcherConfig& c) {
  std::ostringstream e;
  const std::string dims = validateDimensions(c.turbine);
  if (!dims.empty()) e << dims << "; ";
  if (!(c.model_spacing_m >= 0.1 && c.model_spacing_m <= 5.0))
    e << "model_spacing_m must be in [0.1, 5] m (got " << c.model_spacing_m << "); ";
  if (!(c.icp_voxel_m >= 0.0 && c.icp_voxel_m <= 10.0))
    e << "icp_voxel_m must be in [0, 10] m (got " << c.icp_voxel_m << "); ";
  if (c.coarse_max_points < 20) e << "coarse_max_points must be >= 20; ";
  if (c.fine_max_points < c.coarse_max_points)
    e << "fine_max_points must be >= coarse_max_points; ";
  if (c.yaw_hypotheses < 0 || c.yaw_hypotheses > 72) e << "yaw_hypotheses must be in [0, 72]; ";
  if (c.icp.max_iterations < 1) e << "icp.max_iterations must be >= 1; ";
  if (!(c.icp.max_correspondence_end_m > 0 &&
        c.icp.max_correspondence_start_m >= c.icp.max_correspondence_end_m))
    e << "icp: need 0 < max_correspondence_end_m <= max_correspondence_start_m; ";
  if (!(c.max_score_m2 > 0)) e << "max_score_m2 must be > 0 (got " << c.max_score_m2 << "); ";
  if (!(c.inlier_distance_m > 0)) e << "inlier_distance_m must be > 0; ";
  if (!(c.min_inlier_fraction >= 0 && c.min_inlier_fraction <= 1))
    e << "min_inlier_fraction must be in [0, 1]; ";
  if (!(c.min_disc_radius_fraction >= 0 && c.min_disc_radius_fraction <= 1))
    e << "min_disc_radius_fraction must be in [0, 1]; ";
  if (c.min_disc_sectors < 0 || c.min_disc_sectors > kDiscSectors)
    e << "min_disc_sectors must be in [0, " << kDiscSectors << "]; ";
  if (c.min_tower_points < 0) e << "min_tower_points must be >= 0; ";
  if (!(c.ground_ring_max_m > c.ground_ring_min_m && c.ground_ring_min_m >= 0))
    e << "need 0 <= ground_ring_min_m < ground_ring_max_m; ";
  if (!(c.merge_gap_m >= 0 && c.merge_gap_m <= 50)) e << "merge_gap_m must be in [0, 50] m; ";
  if (!(c.ground_max_correction_m >= 0)) e << "ground_max_correction_m must be >= 0; ";
  if (c.stable_evaluations < 1) e << "stable_evaluations must be >= 1; ";
  if (!(c.stable_translation_m > 0 && c.stable_yaw_deg > 0))
    e << "stable_translation_m and stable_yaw_deg must be > 0; ";
  if (!(c.track_gate_m > 0)) e << "track_gate_m must be > 0; ";
  if (!(c.track_gate_yaw_deg > 0 && c.track_gate_yaw_deg < 180))
    e << "track_gate_yaw_deg must be in (0, 180) deg (got " << c.track_gate_yaw_deg << "); ";
  if (!(c.max_scan_gap_s > 0 && c.max_scan_gap_s <= 60))
    e << "max_scan_gap_s must be in (0, 60] s (got " << c.max_scan_gap_s << "); ";
  if (!(c.stale_after_s > 0 && c.stale_after_s <= 600))
    e << "stale_after_s must be in (0, 600] s (got " << c.stale_after_s << "); ";
  if (c.lost_after_evaluations < 1) e << "lost_after_evaluations must be >= 1; ";
  if (c.recheck_every_evaluations < 0) e << "recheck_every_evaluations must be >= 0; ";
  if (!(c.better_elsewhere_margin_m2 >= 0)) e << "better_elsewhere_margin_m2 must be >= 0 m^2; ";
  if (c.prior_enabled && !(std::isfinite(c.prior_x_m) && std::isfinite(c.prior_y_m) &&
                           c.prior_radius_m > 0 && c.prior_radius_m <= 10000))
    e << "prior: x_m and y_m must be finite and radius_m in (0, 10000] m (got " << c.prior_x_m
      << ", " << c.prior_y_m << ", " << c.prior_radius_m << "); ";
  if (!(c.current_min_height_m >= 0 && c.current_min_height_m < c.turbine.hub_height))
    e << "current_frame min_height_m must be in [0, hub_height) m (got " << c.current_min_height_m
      << "); ";
  if (c.current_min_tower_points < 0) e << "current_frame min_tower_points must be >= 0; ";
  if (!(c.current_max_shift_m > 0 && c.current_max_shift_m <= 20))
    e << "current_frame max_shift_m must be in (0, 20] m (got " << c.current_max_shift_m << "); ";
  if (!(c.current_max_shift_deg > 0 && c.current_max_shift_deg <= 30))
    e << "current_frame max_shift_deg must be in (0, 30] deg (got " << c.current_max_shift_deg
      << "); ";
  return e.str();
}

const char* toString(MatchState s) {
  switch (s) {
    case MatchState::kSearching:
      return "SEARCHING";
    case MatchState::kCandidate:
      return "CANDIDATE";
    case MatchState::kTracking:
      return "TRACKING";
    case MatchState::kStale:
      return "STALE";
    case MatchState::kLost:
      return "LOST";
  }
  return "?";
}

const char* toString(Rejection r) {
  switch (r) {
    case Rejection::kNone:
      return "none";
    case Rejection::kTooFewPoints:
      return "cluster too small";
    case Rejection::kTallerThanTurbine:
      return "taller than the turbine";
    case Rejection::kTooLow:
      return "too low";
    case Rejection::kWiderThanTurbine:
      return "wider than the turbine";
    case Rejection::kStructure:
      return "structure (tower below the rotor / disc extent)";
    case Rejection::kScore:
      return "score above max_score_m2";
    case Rejection::kInliers:
      return "inlier fraction below min_inlier_fraction";
    case Rejection::kFrontBackAmbiguous:
      return "front/back ambiguous";
    case Rejection::kFarFromPrior:
      return "farther than prior_radius_m from the farm position";
  }
  return "?";
}

const char* toString(LostReason r) {
  switch (r) {
    case LostReason::kNone:
      return "none";
    case LostReason::kScanGap:
      return "no scan reached the map for max_scan_gap_s";
    case LostReason::kVerification:
      return "re-verification failed lost_after_evaluations times";
    case LostReason::kJump:
      return "the pose jumped past the tracking gate";
    case LostReason::kBetterElsewhere:
      return "a clearly better match elsewhere, lost_after_evaluations times";
  }
  return "?";
}

// ---------------------------------------------------------------- matcher
TurbineMatcher::TurbineMatcher(const MatcherConfig& cfg,
                               pcl::PointCloud<pcl::PointXYZL>::ConstPtr model)
    : cfg_(cfg) {
  model_ = model ? model : buildMatchingModel(cfg_.turbine, cfg_.model_spacing_m);
  icp_ = std::make_unique<Icp4Dof>(model_, cfg_.icp);
}

void TurbineMatcher::reset() {
  have_candidate_ = false;
  stable_count_ = 0;
  accepted_ = false;
  state_ = MatchState::kSearching;
  lost_reason_ = LostReason::kNone;
  evidence_s_ = 0;
  newest_scan_s_ = -1e300;
  failed_verifications_ = 0;
  better_elsewhere_ = 0;
  evaluations_since_recheck_ = 0;
}

void TurbineMatcher::drop(LostReason why) {
  accepted_ = false;
  have_candidate_ = false;
  stable_count_ = 0;
  failed_verifications_ = 0;
  better_elsewhere_ = 0;
  state_ = MatchState::kLost;
  lost_reason_ = why;
}

void TurbineMatcher::noteScan(double stamp_s) {
  if (stamp_s > newest_scan_s_) newest_scan_s_ = stamp_s;
}

double TurbineMatcher::evidenceAge() const {
  return accepted_ ? std::max(0.0, newest_scan_s_ - evidence_s_) : 0.0;
}

bool TurbineMatcher::checkClock(double now_s) {
  const MatchState before = state_;
  const bool active = accepted_ || have_candidate_;
  if (active && newest_scan_s_ > -1e299 && now_s - newest_scan_s_ > cfg_.max_scan_gap_s) {
    if (accepted_) {
      drop(LostReason::kScanGap);
    } else {  // a candidate without scans: start over
      have_candidate_ = false;
      stable_count_ = 0;
      state_ = MatchState::kSearching;
    }
  } else if (accepted_) {
    state_ = evidenceAge() > cfg_.stale_after_s ? MatchState::kStale : MatchState::kTracking;
  }
  return state_ != before;
}

void TurbineMatcher::countStructure(const pcl::PointCloud<pcl::PointXYZ>& pts,
                                    const Pose4D& T_world_turbine, double tower_z_min,
                                    double tower_z_max, int* tower_points, int* sectors,
                                    const std::vector<int>* nearest_at_pose,
                                    const std::vector<float>* sq_at_pose) const {
  const TurbineDimensions& d = cfg_.turbine;
  const Pose4D T_turbine_world = T_world_turbine.inverse();
  std::vector<int> nearest_own;
  std::vector<float> sq_own;
  if (!nearest_at_pose || !sq_at_pose || nearest_at_pose->size() != pts.size() ||
      sq_at_pose->size() != pts.size()) {
    icp_->fitness(pts, T_turbine_world, cfg_.inlier_distance_m, nullptr, &nearest_own, &sq_own);
    nearest_at_pose = &nearest_own;
    sq_at_pose = &sq_own;
  }
  const std::vector<int>& nearest = *nearest_at_pose;
  const std::vector<float>& sq = *sq_at_pose;
  const Eigen::Vector3d axis = turbine_description::rotorAxis(d);
  const Eigen::Vector3d hub = turbine_description::hubCentre(d);
  const Eigen::Vector3d up_in_disc = (Eigen::Vector3d::UnitZ() - axis * axis.z()).normalized();
  const Eigen::Vector3d side_in_disc = up_in_disc.cross(axis);
  const float inl2 = float(cfg_.inlier_distance_m * cfg_.inlier_distance_m);
  int towers = 0;
  int sector_count[kDiscSectors] = {0};
  const Eigen::Isometry3d T = T_turbine_world.isometry();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (nearest[i] < 0 || sq[i] > inl2) continue;
    const auto label = ModelPart((*model_)[nearest[i]].label);
    const Eigen::Vector3d p = T * Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z);
    if (label == ModelPart::kTower && p.z() < tower_z_max && p.z() > tower_z_min) ++towers;
    if (label == ModelPart::kDisc) {
      const Eigen::Vector3d v = p - hub;
      const double u = v.dot(up_in_disc), s = v.dot(side_in_disc);
      if (std::hypot(u, s) >= cfg_.min_disc_radius_fraction * d.rotor_radius) {
        const double ang = std::atan2(u, s) + M_PI;  // [0, 2pi]
        ++sector_count[std::min(kDiscSectors - 1, int(ang / (2 * M_PI) * kDiscSectors))];
      }
    }
  }
  int n = 0;
  for (int c : sector_count) n += c >= kMinSightingsPerSector;
  *tower_points = towers;
  *sectors = n;
}

bool TurbineMatcher::structureCheck(const pcl::PointCloud<pcl::PointXYZ>& pts,
                                    const Pose4D& T_world_turbine, std::string* reason,
                                    const std::vector<int>* nearest_at_pose,
                                    const std::vector<float>* sq_at_pose) const {
  const TurbineDimensions& d = cfg_.turbine;
  // The tower below the rotor; a rotor reaching that low: the tower below the nacelle.
  const double lowest_tip = d.hub_height - d.rotor_radius - kTipClearanceM;
  const double tower_band_top = lowest_tip > kMinTowerBandM
                                    ? lowest_tip
                                    : d.hub_height - d.nacelle_height / 2 - kTipClearanceM;
  int tower_points = 0, sectors = 0;
  countStructure(pts, T_world_turbine, kTowerBandBottomM, tower_band_top, &tower_points, &sectors,
                 nearest_at_pose, sq_at_pose);
  std::ostringstream r;
  bool ok = true;
  if (tower_points < cfg_.min_tower_points) {
    r << "too little tower below the rotor (" << tower_points << " < " << cfg_.min_tower_points
      << " points); ";
    ok = false;
  }
  if (sectors < cfg_.min_disc_sectors) {
    r << "rotor disc not seen out to " << cfg_.min_disc_radius_fraction << " R (" << sectors
      << " < " << cfg_.min_disc_sectors << " sectors); ";
    ok = false;
  }
  if (reason) *reason = r.str();
  return ok;
}

double groundHeightNear(const pcl::PointCloud<pcl::PointXYZ>& ground, double x, double y,
                        double r_min, double r_max, int min_points) {
  std::vector<float> zs;
  const double r_min2 = r_min * r_min, r_max2 = r_max * r_max;
  for (const auto& p : ground) {
    const double d2 = (p.x - x) * (p.x - x) + (p.y - y) * (p.y - y);
    if (d2 >= r_min2 && d2 <= r_max2) zs.push_back(p.z);
  }
  if (int(zs.size()) < std::max(1, min_points)) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(zs.begin(), zs.begin() + long(zs.size() / 2), zs.end());
  return zs[zs.size() / 2];
}

namespace {
/// The surfaces the final refinements fit to (refineOnSurfaces, alignToSurfaces), in the turbine
/// frame: the rotor disc's mid-plane, the tower's cone, and elsewhere (nacelle, the tower above its
/// top) the nearest model point. Which one a point is matched to is the part of its nearest model
/// point within the final correspondence gate.
class SurfaceTargets {
 public:
  enum class Kind { kDiscPlane, kTowerCone, kModelPoint };
  struct Target {
    Kind kind = Kind::kModelPoint;
    Eigen::Vector3d point;   ///< the surface point q is pulled to
    Eigen::Vector3d normal;  ///< plane and cone: the unit normal there (model point: unused)
    double residual = 0;     ///< plane and cone: normal . (q - point)
  };
  SurfaceTargets(const TurbineDimensions& d, const pcl::PointCloud<pcl::PointXYZL>& model,
                 const NearestGrid& grid, double gate_m)
      : model_(model),
        grid_(grid),
        axis_(turbine_description::rotorAxis(d)),
        hub_(turbine_description::hubCentre(d)),
        z_top_(turbine_description::towerTop_m(d)),
        r_foot_(d.tower_diameter_foot / 2),
        r_top_(d.tower_diameter_top / 2),
        gate2_(gate_m * gate_m) {}

  /// The target of the turbine-frame point q_turbine; false when no model point is within the
  /// gate or q lies on the tower's axis.
  bool at(const Eigen::Vector3d& q_turbine, Target* t) const {
    const Eigen::Vector3d& q = q_turbine;
    const int ni = grid_.nearest(q.cast<float>());
    if (ni < 0 || (model_[ni].getVector3fMap() - q.cast<float>()).squaredNorm() > gate2_)
      return false;
    const auto part = ModelPart(model_[ni].label);
    if (part == ModelPart::kDisc) {
      t->kind = Kind::kDiscPlane;
      t->normal = axis_;
      t->residual = (q - hub_).dot(axis_);
      t->point = q - t->residual * axis_;
    } else if (part == ModelPart::kTower && q.z() > 0 && q.z() < z_top_) {
      const double r = r_foot_ + (r_top_ - r_foot_) * q.z() / z_top_;
      const double h = std::hypot(q.x(), q.y());
      if (h < 1e-6) return false;
      t->kind = Kind::kTowerCone;
      t->normal = Eigen::Vector3d(q.x() / h, q.y() / h, 0);
      t->residual = h - r;
      t->point = Eigen::Vector3d(q.x() * r / h, q.y() * r / h, q.z());
    } else {
      t->kind = Kind::kModelPoint;
      t->point = model_[ni].getVector3fMap().cast<double>();
    }
    return true;
  }

 private:
  const pcl::PointCloud<pcl::PointXYZL>& model_;
  const NearestGrid& grid_;
  const Eigen::Vector3d axis_, hub_;
  const double z_top_, r_foot_, r_top_, gate2_;
};
}  // namespace

Pose4D TurbineMatcher::refineOnSurfaces(const pcl::PointCloud<pcl::PointXYZ>& source,
                                        const Pose4D& T_model_source0, int iterations,
                                        bool hold_z) const {
  const SurfaceTargets surfaces(cfg_.turbine, *model_, icp_->grid(),
                                cfg_.icp.max_correspondence_end_m);
  Pose4D T_model_source = T_model_source0;
  std::vector<Eigen::Vector3d> src, dst;
  SurfaceTargets::Target target;
  for (int it = 0; it < iterations; ++it) {
    src.clear();
    dst.clear();
    const Eigen::Isometry3d T = T_model_source.isometry();
    for (const auto& p : source) {
      const Eigen::Vector3d ps(p.x, p.y, p.z);
      if (!surfaces.at(T * ps, &target)) continue;
      src.push_back(ps);
      dst.push_back(target.point);
    }
    Pose4D next;
    if (src.size() < 3 || !estimateRigid4Dof(src, dst, &next)) break;
    // The rotation is about z only, so z separates: holding it leaves the optimal x, y, yaw.
    if (hold_z) next.z = T_model_source0.z;
    const Pose4D& cur = T_model_source;
    const bool converged = std::hypot(next.x - cur.x, next.y - cur.y) < 1e-4 &&
                           std::abs(next.z - cur.z) < 1e-4 && angleDiff(next.yaw, cur.yaw) < 1e-6;
    T_model_source = next;
    if (converged) break;
  }
  return T_model_source;
}

Pose4D TurbineMatcher::alignToSurfaces(const pcl::PointCloud<pcl::PointXYZ>& source,
                                       const Pose4D& T_model_source0, int iterations,
                                       bool hold_z) const {
  const SurfaceTargets surfaces(cfg_.turbine, *model_, icp_->grid(),
                                cfg_.icp.max_correspondence_end_m);
  constexpr double kHuber = 0.5;           // m
  constexpr int kMinCorrespondences = 10;  // fewer: the 4-DoF normal equations are not trusted
  Pose4D T_model_source = T_model_source0;
  SurfaceTargets::Target target;
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
    Eigen::Vector4d b = Eigen::Vector4d::Zero();
    int used = 0;
    const Eigen::Isometry3d T = T_model_source.isometry();
    for (const auto& p : source) {
      const Eigen::Vector3d q = T * Eigen::Vector3d(p.x, p.y, p.z);
      if (!surfaces.at(q, &target)) continue;
      // One row per residual r = n . (q - target): d r / d(x, y, z, yaw) for q' = Rz(dyaw) q + dt.
      const auto row = [&](const Eigen::Vector3d& n, double r) {
        const Eigen::Vector4d j(n.x(), n.y(), n.z(), -q.y() * n.x() + q.x() * n.y());
        const double w = std::abs(r) <= kHuber ? 1.0 : kHuber / std::abs(r);
        A += w * j * j.transpose();
        b += w * r * j;
      };
      if (target.kind == SurfaceTargets::Kind::kModelPoint) {
        const Eigen::Vector3d r = q - target.point;
        row(Eigen::Vector3d::UnitX(), r.x());
        row(Eigen::Vector3d::UnitY(), r.y());
        row(Eigen::Vector3d::UnitZ(), r.z());
      } else {
        row(target.normal, target.residual);
      }
      ++used;
    }
    if (used < kMinCorrespondences) break;
    if (hold_z) {
      A.row(2).setZero();
      A.col(2).setZero();
      A(2, 2) = 1;
      b(2) = 0;
    }
    const Eigen::Vector4d delta = A.ldlt().solve(-b);
    if (!delta.allFinite()) break;
    Pose4D inc;
    inc.x = delta(0);
    inc.y = delta(1);
    inc.z = hold_z ? 0.0 : delta(2);
    inc.yaw = delta(3);
    T_model_source = inc.compose(T_model_source);
    if (delta.head<3>().norm() < 1e-4 && std::abs(delta(3)) < 1e-6) break;
  }
  return T_model_source;
}

TurbineMatcher::CurrentRefinement TurbineMatcher::refineOnCurrent(
    const pcl::PointCloud<pcl::PointXYZ>& recent, const Pose4D& P) const {
  CurrentRefinement r;
  r.pose = P;
  // The recent points near the model at P (the surface refinement's own gate), above the ground.
  const Eigen::Isometry3f T_turbine_world = P.inverse().isometry().cast<float>();
  const float gate2 = float(cfg_.icp.max_correspondence_end_m * cfg_.icp.max_correspondence_end_m);
  pcl::PointCloud<pcl::PointXYZ> near, thin;
  for (const auto& q : recent) {
    const Eigen::Vector3f t = T_turbine_world * q.getVector3fMap();
    if (!(t.z() > float(cfg_.current_min_height_m))) continue;
    const int ni = icp_->grid().nearest(t);
    if (ni < 0 || ((*model_)[ni].getVector3fMap() - t).squaredNorm() > gate2) continue;
    near.push_back(q);
  }
  thinCloud(near, cfg_.icp_voxel_m, cfg_.fine_max_points, &thin);
  r.points = int(thin.size());
  std::ostringstream why;
  if (thin.size() < 20) {
    why << "too few recent points at the turbine (" << thin.size() << ")";
    r.reason = why.str();
    return r;
  }
  const Pose4D refined = alignToSurfaces(thin, P.inverse(), 20, true).inverse();
  countStructure(thin, refined, cfg_.current_min_height_m, 1e9, &r.tower_points, &r.disc_sectors);
  r.shift_m = std::hypot(refined.x - P.x, refined.y - P.y);
  r.shift_deg = angleDiff(refined.yaw, P.yaw) * 180 / M_PI;
  if (r.tower_points < cfg_.current_min_tower_points)
    why << "too little tower in the recent points (" << r.tower_points << " < "
        << cfg_.current_min_tower_points << "); ";
  if (r.disc_sectors < cfg_.min_disc_sectors)
    why << "too little disc in the recent points (" << r.disc_sectors << " < "
        << cfg_.min_disc_sectors << " sectors); ";
  if (r.shift_m > cfg_.current_max_shift_m || r.shift_deg > cfg_.current_max_shift_deg)
    why << "correction " << r.shift_m << " m / " << r.shift_deg << " deg beyond "
        << cfg_.current_max_shift_m << " m / " << cfg_.current_max_shift_deg << " deg; ";
  r.reason = why.str();
  if (r.reason.empty()) {
    r.used = true;
    r.pose = refined;
  }
  return r;
}

void TurbineMatcher::setAcceptedPose(const Pose4D& p, const pcl::PointCloud<pcl::PointXYZ>* recent,
                                     Evaluation* ev) {
  accepted_pose_ = p;
  if (!cfg_.track_current_frame || !recent) return;
  const CurrentRefinement c = refineOnCurrent(*recent, p);
  ev->current_tried = true;
  ev->current_used = c.used;
  ev->current_shift_m = c.shift_m;
  ev->current_shift_deg = c.shift_deg;
  ev->current_reason = c.reason;
  if (c.used) accepted_pose_ = c.pose;
}

std::vector<Pose4D> TurbineMatcher::initialGuesses(const pcl::PointCloud<pcl::PointXYZ>& cluster,
                                                   const pcl::PointCloud<pcl::PointXYZ>* ground,
                                                   float ground_z) const {
  const TurbineDimensions& d = cfg_.turbine;
  if (cluster.empty()) return {};
  if (!std::isfinite(ground_z)) {
    ground_z = cluster[0].z;
    for (const auto& p : cluster) ground_z = std::min(ground_z, p.z);
    ground_z -= kFootBelowLowestPointM;
  }
  // Initial guesses: the tower axis from the points below the rotor, the rotor axis from the
  // principal horizontal direction of the points at rotor height (the disc is a vertical plane).
  std::vector<Pose4D> guesses;  // T_world_turbine hypotheses
  {
    const double band_top = rotorBandBottom_m(d);
    std::vector<float> xs, ys;
    for (const auto& p : cluster) {
      const double h = p.z - ground_z;
      if (h > kTowerBandBottomM && h < band_top) {
        xs.push_back(p.x);
        ys.push_back(p.y);
      }
    }
    if (xs.size() < 5) {  // no clear tower band: use the lowest tenth of the cluster
      std::vector<std::pair<float, int>> zs;
      for (std::size_t i = 0; i < cluster.size(); ++i) zs.emplace_back(cluster[i].z, int(i));
      std::sort(zs.begin(), zs.end());
      xs.clear();
      ys.clear();
      for (std::size_t i = 0; i < std::max<std::size_t>(1, zs.size() / 10); ++i) {
        xs.push_back(cluster[zs[i].second].x);
        ys.push_back(cluster[zs[i].second].y);
      }
    }
    auto median = [](std::vector<float> v) {
      std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
      return double(v[v.size() / 2]);
    };
    const double cx = median(xs), cy = median(ys);
    if (ground && !ground->empty()) {
      const double gz =
          groundHeightNear(*ground, cx, cy, d.tower_diameter_foot / 2 + cfg_.ground_ring_min_m,
                           cfg_.ground_ring_max_m, cfg_.ground_min_points);
      if (std::isfinite(gz)) ground_z = float(gz);
    }
    // PCA of the rotor-height points, away from the tower axis.
    Eigen::Vector2d mean(0, 0);
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    int nd = 0;
    for (const auto& p : cluster) {
      const double h = p.z - ground_z;
      if (h < d.hub_height - d.rotor_radius || std::hypot(p.x - cx, p.y - cy) < kAxisClearanceM)
        continue;
      mean += Eigen::Vector2d(p.x, p.y);
      ++nd;
    }
    std::vector<double> yaws;
    if (nd >= 20) {
      mean /= nd;
      for (const auto& p : cluster) {
        const double h = p.z - ground_z;
        if (h < d.hub_height - d.rotor_radius || std::hypot(p.x - cx, p.y - cy) < kAxisClearanceM)
          continue;
        const Eigen::Vector2d q = Eigen::Vector2d(p.x, p.y) - mean;
        cov += q * q.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
      const Eigen::Vector2d u = es.eigenvectors().col(1);  // in-plane horizontal axis of the disc
      const double yaw_axis = std::atan2(u.y(), u.x()) + M_PI / 2;
      // The disc sits in front of the tower (+overhang): the side of the disc line the tower is
      // not on is the front. Try that first, but always also its flip.
      const Eigen::Vector2d n(std::cos(yaw_axis), std::sin(yaw_axis));
      const double side = n.dot(mean - Eigen::Vector2d(cx, cy));
      const double front = side >= 0 ? yaw_axis : yaw_axis + M_PI;
      yaws.push_back(front);
      yaws.push_back(front + M_PI);
    }
    for (int k = 0; k < cfg_.yaw_hypotheses; ++k)
      yaws.push_back(2 * M_PI * k / cfg_.yaw_hypotheses);
    for (double yaw : yaws) {
      Pose4D g;
      g.yaw = std::remainder(yaw, 2 * M_PI);
      g.x = cx;
      g.y = cy;
      g.z = ground_z;
      guesses.push_back(g);
    }
  }

  return guesses;
}

namespace {
/// The lowest z of a (non-empty) cloud.
float lowestPoint(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  float z = 1e9f;
  for (const auto& p : cloud) z = std::min(z, p.z);
  return z;
}

/// The extent checks of a cluster standing on ground_z: taller, lower or wider than the turbine
/// is a rejection (the first of taller / too low, then wider), with the numbers in m->reason.
bool passesExtentChecks(const MatcherConfig& cfg, const pcl::PointCloud<pcl::PointXYZ>& cluster,
                        float ground_z, ClusterMatch* m) {
  const TurbineDimensions& d = cfg.turbine;
  Eigen::Vector3f mn(1e9f, 1e9f, 1e9f), mx(-1e9f, -1e9f, -1e9f);
  for (const auto& p : cluster) {
    mn = mn.cwiseMin(p.getVector3fMap());
    mx = mx.cwiseMax(p.getVector3fMap());
  }
  const double top = mx.z() - ground_z;
  const double model_top = d.hub_height + d.rotor_radius;
  const double horiz = std::hypot(mx.x() - mn.x(), mx.y() - mn.y());
  const double model_horiz =
      std::hypot(2 * d.rotor_radius, d.nacelle_length + d.rotor_width + d.rotor_overhang);
  std::ostringstream why;
  if (top > model_top + cfg.extent_margin_m) {
    why << "taller than the turbine (" << top << " m); ";
    m->rejection = Rejection::kTallerThanTurbine;
  } else if (top < kMinHeightFractionOfHub * d.hub_height) {
    why << "too low (" << top << " m above ground); ";
    m->rejection = Rejection::kTooLow;
  }
  if (horiz > model_horiz + cfg.extent_margin_m) {
    why << "wider than the turbine (" << horiz << " m); ";
    if (m->rejection == Rejection::kNone) m->rejection = Rejection::kWiderThanTurbine;
  }
  m->reason = why.str();
  return m->reason.empty();
}
}  // namespace

ClusterMatch TurbineMatcher::matchCluster(const pcl::PointCloud<pcl::PointXYZ>& cluster,
                                          const Pose4D* hint,
                                          const pcl::PointCloud<pcl::PointXYZ>* ground) const {
  const TurbineDimensions& d = cfg_.turbine;
  ClusterMatch m;
  m.cluster_size = cluster.size();
  if (cluster.size() < kMinClusterPoints) {
    m.rejection = Rejection::kTooFewPoints;
    m.reason = "cluster too small";
    return m;
  }
  // Cheap extent checks first (no ICP for bushes, trees, buildings, ground remnants).
  const float ground_z = lowestPoint(cluster) - kFootBelowLowestPointM;  // the tower foot
  if (!passesExtentChecks(cfg_, cluster, ground_z, &m)) return m;
  pcl::PointCloud<pcl::PointXYZ> coarse, fine;
  thinCloud(cluster, cfg_.icp_voxel_m, cfg_.coarse_max_points, &coarse);
  thinCloud(cluster, cfg_.icp_voxel_m, cfg_.fine_max_points, &fine);

  const std::vector<Pose4D> guesses =
      hint ? std::vector<Pose4D>{*hint} : initialGuesses(cluster, ground, ground_z);
  // Coarse stage: every hypothesis on a few hundred points; keep the best.
  Pose4D best_T_model_cluster;
  double best_coarse = 1e18;
  for (const Pose4D& g : guesses) {
    const Pose4D T_model_cluster =
        align_ ? align_(coarse, g.inverse(), cfg_.coarse_iterations)
               : icp_->align(coarse, g.inverse(), nullptr, cfg_.coarse_iterations);
    const double f =
        rank_ ? rank_(coarse, T_model_cluster) : icp_->fitnessApprox(coarse, T_model_cluster);
    if (f < best_coarse) {
      best_coarse = f;
      best_T_model_cluster = T_model_cluster;
    }
  }
  // Fine stage from the best, and from its flip (yaw + pi about the tower axis).
  const int fine_iterations = cfg_.icp.max_iterations;
  const Pose4D T_model_cluster_fine = align_ ? align_(fine, best_T_model_cluster, fine_iterations)
                                             : icp_->align(fine, best_T_model_cluster);
  double inl = 0;
  const double score = icp_->fitness(fine, T_model_cluster_fine, cfg_.inlier_distance_m, &inl);
  Pose4D T_cluster_model_flipped = T_model_cluster_fine.inverse();
  T_cluster_model_flipped.yaw = std::remainder(T_cluster_model_flipped.yaw + M_PI, 2 * M_PI);
  const Pose4D T_model_cluster_flipped =
      align_ ? align_(fine, T_cluster_model_flipped.inverse(), fine_iterations)
             : icp_->align(fine, T_cluster_model_flipped.inverse());
  double flip_inl = 0;
  const double flip_score =
      icp_->fitness(fine, T_model_cluster_flipped, cfg_.inlier_distance_m, &flip_inl);
  const bool flipped = flip_score < score;
  m.flipped_score_m2 = flipped ? score : flip_score;
  // Centre the swept slab on the disc plane and the points on the tower cone.
  Pose4D T_model_cluster =
      refineOnSurfaces(fine, flipped ? T_model_cluster_flipped : T_model_cluster_fine);
  m.T_world_turbine = T_model_cluster.inverse();
  // Height: the frame's origin is the tower foot, on the ground; the disc constrains z only
  // through its rim, the ground around the tower fixes it.
  if (ground && !ground->empty()) {
    const double z = groundHeightNear(*ground, m.T_world_turbine.x, m.T_world_turbine.y,
                                      d.tower_diameter_foot / 2 + cfg_.ground_ring_min_m,
                                      cfg_.ground_ring_max_m, cfg_.ground_min_points);
    if (std::isfinite(z) && std::abs(z - m.T_world_turbine.z) < cfg_.ground_max_correction_m) {
      m.T_world_turbine.z = z;
      m.z_from_ground = true;
      T_model_cluster = m.T_world_turbine.inverse();
    }
  }
  // One exact kd-tree pass at the final pose serves the score and the structural check.
  std::vector<int> nearest;
  std::vector<float> sq;
  m.score_m2 = icp_->fitness(fine, T_model_cluster, cfg_.inlier_distance_m, &m.inlier_fraction,
                             &nearest, &sq);
  m.flipped_score_m2 = std::max(m.flipped_score_m2, m.score_m2);
  std::string reason;
  m.plausible = structureCheck(fine, m.T_world_turbine, &reason, &nearest, &sq);
  if (!m.plausible) m.rejection = Rejection::kStructure;
  m.reason = reason;
  return m;
}

namespace {
/// Each cluster's horizontal footprint: xmin, ymin, xmax, ymax.
std::vector<Eigen::Vector4f> footprints(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                        const std::vector<std::vector<int>>& clusters) {
  std::vector<Eigen::Vector4f> box(clusters.size());
  for (std::size_t ci = 0; ci < clusters.size(); ++ci) {
    box[ci] = Eigen::Vector4f(1e9f, 1e9f, -1e9f, -1e9f);
    for (int i : clusters[ci]) {
      const auto& p = cloud[i];
      box[ci] = Eigen::Vector4f(std::min(box[ci][0], p.x), std::min(box[ci][1], p.y),
                                std::max(box[ci][2], p.x), std::max(box[ci][3], p.y));
    }
  }
  return box;
}

/// The candidates (lists of cluster indices): every cluster, then every group of clusters whose
/// footprints come within gap_m of each other (a sparse scan can split the tower from the rotor).
std::vector<std::vector<int>> candidateGroups(const std::vector<Eigen::Vector4f>& box,
                                              double gap_m) {
  UnionFind group(box.size());
  const float gap = float(gap_m);
  for (std::size_t a = 0; a < box.size(); ++a)
    for (std::size_t b = a + 1; b < box.size(); ++b)
      if (box[a][0] - gap <= box[b][2] && box[b][0] - gap <= box[a][2] &&
          box[a][1] - gap <= box[b][3] && box[b][1] - gap <= box[a][3])
        group.unite(int(a), int(b));
  std::vector<std::vector<int>> candidates;
  for (std::size_t ci = 0; ci < box.size(); ++ci) candidates.push_back({int(ci)});
  std::map<int, std::vector<int>> groups;  // by root: the group's smallest cluster index
  for (std::size_t ci = 0; ci < box.size(); ++ci) groups[group.find(int(ci))].push_back(int(ci));
  for (auto& g : groups)
    if (g.second.size() > 1) candidates.push_back(g.second);
  return candidates;
}

/// A candidate's footprint: the union [x0, y0, x1, y1] of its clusters' boxes.
std::array<float, 4> candidateFootprint(const std::vector<int>& cand,
                                        const std::vector<Eigen::Vector4f>& box) {
  std::array<float, 4> f{1e9f, 1e9f, -1e9f, -1e9f};
  for (int ci : cand) {
    f[0] = std::min(f[0], box[std::size_t(ci)][0]);
    f[1] = std::min(f[1], box[std::size_t(ci)][1]);
    f[2] = std::max(f[2], box[std::size_t(ci)][2]);
    f[3] = std::max(f[3], box[std::size_t(ci)][3]);
  }
  return f;
}

/// Horizontal distance from (x, y) to a candidate's footprint (0 inside it).
double footprintDistance(const std::vector<int>& cand, const std::vector<Eigen::Vector4f>& box,
                         double x, double y) {
  const std::array<float, 4> f = candidateFootprint(cand, box);
  const float x0 = f[0], y0 = f[1], x1 = f[2], y1 = f[3];
  const double dx = std::max({double(x0) - x, 0.0, x - double(x1)});
  const double dy = std::max({double(y0) - y, 0.0, y - double(y1)});
  return std::hypot(dx, dy);
}

/// The acceptance gates on a plausible match (score, inliers, front/back margin): the first one
/// failed becomes its rejection, with the numbers in its reason.
void applyAcceptanceGates(const MatcherConfig& cfg, ClusterMatch* m) {
  std::ostringstream r;
  if (m->score_m2 > cfg.max_score_m2) {
    r << "score " << m->score_m2 << " > " << cfg.max_score_m2 << "; ";
    m->rejection = Rejection::kScore;
  } else if (m->inlier_fraction < cfg.min_inlier_fraction) {
    r << "inliers " << m->inlier_fraction << " < " << cfg.min_inlier_fraction << "; ";
    m->rejection = Rejection::kInliers;
  } else if (m->flipped_score_m2 - m->score_m2 < cfg.min_front_back_margin_m2) {
    r << "front/back ambiguous (margin " << m->flipped_score_m2 - m->score_m2 << " m^2); ";
    m->rejection = Rejection::kFrontBackAmbiguous;
  }
  m->reason = r.str();
  m->plausible = m->rejection == Rejection::kNone;
}
}  // namespace

void TurbineMatcher::search(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                            const std::vector<std::vector<int>>& clusters,
                            const pcl::PointCloud<pcl::PointXYZ>* ground,
                            const pcl::PointCloud<pcl::PointXYZ>* recent, const Pose4D* hint,
                            Evaluation* ev, bool* have_plausible) const {
  *have_plausible = false;
  const std::vector<Eigen::Vector4f> box = footprints(cloud, clusters);
  std::vector<std::vector<int>> candidates = candidateGroups(box, cfg_.merge_gap_m);
  const auto footprint = [&](const std::vector<int>& cand) {
    return candidateFootprint(cand, box);
  };
  const auto prior_distance = [&](const std::vector<int>& cand) {
    return footprintDistance(cand, box, cfg_.prior_x_m, cfg_.prior_y_m);
  };
  if (cfg_.prior_enabled)  // near the farm position first
    std::stable_sort(candidates.begin(), candidates.end(),
                     [&](const std::vector<int>& a, const std::vector<int>& b) {
                       return prior_distance(a) < prior_distance(b);
                     });
  pcl::PointCloud<pcl::PointXYZ> pts;
  for (const auto& cand : candidates) {
    if (cfg_.prior_enabled && prior_distance(cand) > cfg_.prior_radius_m) {
      ClusterMatch far;
      far.cluster_indices = cand;
      for (int ci : cand) far.cluster_size += clusters[std::size_t(ci)].size();
      far.rejection = Rejection::kFarFromPrior;
      std::ostringstream r;
      const std::array<float, 4> f = footprint(cand);
      r << "candidate at (" << 0.5 * (double(f[0]) + f[2]) << ", " << 0.5 * (double(f[1]) + f[3])
        << "): its footprint is " << prior_distance(cand) << " m from the farm position ("
        << cfg_.prior_x_m << ", " << cfg_.prior_y_m << ") > prior_radius_m " << cfg_.prior_radius_m
        << "; ";
      far.reason = r.str();
      if (!ev->have_match) {
        ev->best = far;
        ev->have_match = true;
      }
      continue;
    }
    pts.clear();
    for (int ci : cand)
      for (int i : clusters[std::size_t(ci)]) pts.push_back(cloud[i]);
    if (hint) {  // tracking: only the candidates at the track are refined
      bool near = false;
      for (const auto& p : pts)
        if (std::hypot(p.x - hint->x, p.y - hint->y) < cfg_.track_gate_m) {
          near = true;
          break;
        }
      if (!near) continue;
    }
    if (recent) {
      pcl::PointCloud<pcl::PointXYZ> composed;
      withRecentRotor(pts, *recent, &composed);
      pts.swap(composed);
    }
    ClusterMatch m = matchCluster(pts, hint, ground);
    m.cluster_indices = cand;
    if (cfg_.prior_enabled && m.plausible) {
      const double dp =
          std::hypot(m.T_world_turbine.x - cfg_.prior_x_m, m.T_world_turbine.y - cfg_.prior_y_m);
      if (dp > cfg_.prior_radius_m) {
        std::ostringstream r;
        r << "tower axis at (" << m.T_world_turbine.x << ", " << m.T_world_turbine.y << ") is "
          << dp << " m from the farm position (" << cfg_.prior_x_m << ", " << cfg_.prior_y_m
          << ") > prior_radius_m " << cfg_.prior_radius_m << "; ";
        m.plausible = false;
        m.rejection = Rejection::kFarFromPrior;
        m.reason = r.str();
      }
    }
    if (!rejectedBeforeIcp(m.rejection)) ++ev->candidates_evaluated;
    if (m.plausible) applyAcceptanceGates(cfg_, &m);
    const bool better = !ev->have_match || (m.plausible && !*have_plausible) ||
                        (m.plausible == *have_plausible && m.score_m2 < ev->best.score_m2);
    if (better) {
      ev->best = m;
      ev->have_match = true;
      *have_plausible = m.plausible;
    }
  }
}

void TurbineMatcher::withRecentRotor(const pcl::PointCloud<pcl::PointXYZ>& cand,
                                     const pcl::PointCloud<pcl::PointXYZ>& recent,
                                     pcl::PointCloud<pcl::PointXYZ>* out) const {
  const TurbineDimensions& d = cfg_.turbine;
  out->clear();
  if (cand.empty()) return;
  float zmin = cand[0].z;
  Eigen::Vector3f mn(1e9f, 1e9f, 1e9f), mx(-1e9f, -1e9f, -1e9f);
  for (const auto& p : cand) {
    zmin = std::min(zmin, p.z);
    mn = mn.cwiseMin(p.getVector3fMap());
    mx = mx.cwiseMax(p.getVector3fMap());
  }
  const float split = zmin + float(rotorBandBottom_m(d));
  const float cell = float(cfg_.recent_neighbourhood_m), inv_cell = 1.0f / cell;
  std::unordered_set<std::uint64_t> occupied;  // voxelKey cells of the candidate's rotor part
  std::size_t below = 0;
  std::uint64_t k;
  for (const auto& p : cand) {
    if (p.z < split) {
      out->push_back(p);
      ++below;
    } else if (voxelKey(p.getVector3fMap(), inv_cell, &k)) {
      occupied.insert(k);
    }
  }
  if (below == 0) {  // no tower below the rotor: nothing to anchor the recent points to
    *out = cand;
    return;
  }
  const float margin = 2 * cell;
  for (const auto& q : recent) {
    if (q.z < split || q.x < mn.x() - margin || q.x > mx.x() + margin || q.y < mn.y() - margin ||
        q.y > mx.y() + margin || q.z > mx.z() + margin)
      continue;
    bool near = false;
    for (int dx = -1; dx <= 1 && !near; ++dx)
      for (int dy = -1; dy <= 1 && !near; ++dy)
        for (int dz = -1; dz <= 1 && !near; ++dz)
          near = voxelKey(Eigen::Vector3f(q.x + dx * cell, q.y + dy * cell, q.z + dz * cell),
                          inv_cell, &k) &&
                 occupied.count(k) > 0;
    if (near) out->push_back(q);
  }
  out->width = std::uint32_t(out->size());
  out->height = 1;
}

/// The map's candidates, the inputs of every search (TurbineMatcher::search).
struct TurbineMatcher::MapView {
  const pcl::PointCloud<pcl::PointXYZ>& cloud;
  const std::vector<std::vector<int>>& clusters;
  const pcl::PointCloud<pcl::PointXYZ>* ground;
  const pcl::PointCloud<pcl::PointXYZ>* recent;  ///< for the rotor (rotor_from_recent), or null
};

Evaluation TurbineMatcher::evaluate(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                    const std::vector<std::vector<int>>& clusters,
                                    const pcl::PointCloud<pcl::PointXYZ>* ground,
                                    double map_stamp_s,
                                    const pcl::PointCloud<pcl::PointXYZ>* recent_points) {
  // The rotor from the recent points (rotor_from_recent); the accepted pose refined on them
  // (track_current_frame, setAcceptedPose).
  const MapView map{cloud, clusters, ground, cfg_.rotor_from_recent ? recent_points : nullptr};
  Evaluation ev;
  ev.clusters_total = int(clusters.size());
  noteScan(map_stamp_s);
  std::ostringstream st;
  if (accepted_)
    verifyTrack(map, recent_points, map_stamp_s, &ev, &st);
  else
    acquire(map, recent_points, map_stamp_s, &ev);
  if (accepted_)
    state_ = evidenceAge() > cfg_.stale_after_s ? MatchState::kStale : MatchState::kTracking;
  ev.accepted = accepted_;
  ev.T_world_turbine = accepted_pose_;
  ev.accepted_score_m2 = accepted_score_;
  ev.stable_count = stable_count_;
  ev.state = state_;
  ev.lost_reason = lost_reason_;
  ev.evidence_stamp_s = evidence_s_;
  ev.status = st.str().empty() ? statusOf(ev) : st.str();
  return ev;
}

void TurbineMatcher::verifyTrack(const MapView& map,
                                 const pcl::PointCloud<pcl::PointXYZ>* recent_points,
                                 double map_stamp_s, Evaluation* ev, std::ostringstream* st) {
  // Re-verification at the track (ICP seeded with the accepted pose), and every
  // recheck_every_evaluations a search of the whole map for a clearly better match elsewhere.
  const Pose4D track = accepted_pose_;
  bool track_ok = false;
  search(map.cloud, map.clusters, map.ground, map.recent, &track, ev, &track_ok);
  const Pose4D& p = ev->best.T_world_turbine;
  const bool jumped =
      track_ok && (std::hypot(p.x - track.x, p.y - track.y) > cfg_.track_gate_m ||
                   angleDiff(p.yaw, track.yaw) > cfg_.track_gate_yaw_deg * M_PI / 180.0);
  if (jumped) {
    drop(LostReason::kJump);
    *st << "LOST: pose jumped " << std::hypot(p.x - track.x, p.y - track.y) << " m, "
        << angleDiff(p.yaw, track.yaw) * 180 / M_PI << " deg past the tracking gate";
  } else if (track_ok) {
    failed_verifications_ = 0;
    setAcceptedPose(p, recent_points, ev);
    accepted_score_ = ev->best.score_m2;
    evidence_s_ = std::max(evidence_s_, map_stamp_s);
    ev->new_evidence = true;
    if (cfg_.recheck_every_evaluations > 0 &&
        ++evaluations_since_recheck_ >= cfg_.recheck_every_evaluations) {
      evaluations_since_recheck_ = 0;
      recheckElsewhere(map, ev, st);
    }
  } else if (++failed_verifications_ >= cfg_.lost_after_evaluations) {
    drop(LostReason::kVerification);
    *st << "LOST: re-verification failed " << cfg_.lost_after_evaluations
        << " times, last: " << (ev->have_match ? ev->best.reason : std::string("no cluster"));
  }
}

void TurbineMatcher::recheckElsewhere(const MapView& map, Evaluation* ev, std::ostringstream* st) {
  Evaluation global;
  bool global_ok = false;
  search(map.cloud, map.clusters, map.ground, map.recent, nullptr, &global, &global_ok);
  ev->searched_globally = true;
  const Pose4D& p = ev->best.T_world_turbine;
  const Pose4D& g = global.best.T_world_turbine;
  const bool elsewhere = std::hypot(g.x - p.x, g.y - p.y) > cfg_.stable_translation_m ||
                         angleDiff(g.yaw, p.yaw) > cfg_.stable_yaw_deg * M_PI / 180.0;
  if (global_ok && elsewhere &&
      global.best.score_m2 + cfg_.better_elsewhere_margin_m2 < ev->best.score_m2)
    ++better_elsewhere_;
  else
    better_elsewhere_ = 0;
  if (better_elsewhere_ >= cfg_.lost_after_evaluations) {
    drop(LostReason::kBetterElsewhere);
    ev->new_evidence = false;
    *st << "LOST: a better match (score " << global.best.score_m2 << " < " << ev->best.score_m2
        << " m^2) at x=" << g.x << " y=" << g.y;
    ev->best = global.best;
  }
}

void TurbineMatcher::acquire(const MapView& map,
                             const pcl::PointCloud<pcl::PointXYZ>* recent_points,
                             double map_stamp_s, Evaluation* ev) {
  bool have_plausible = false;
  search(map.cloud, map.clusters, map.ground, map.recent, nullptr, ev, &have_plausible);
  ev->searched_globally = true;
  if (!have_plausible) {
    stable_count_ = 0;
    have_candidate_ = false;
    if (state_ != MatchState::kLost) state_ = MatchState::kSearching;  // LOST until a candidate
    return;
  }
  const Pose4D& p = ev->best.T_world_turbine;
  const bool consistent =
      have_candidate_ &&
      std::hypot(p.x - candidate_pose_.x, p.y - candidate_pose_.y) < cfg_.stable_translation_m &&
      std::abs(p.z - candidate_pose_.z) < cfg_.stable_translation_m &&
      angleDiff(p.yaw, candidate_pose_.yaw) < cfg_.stable_yaw_deg * M_PI / 180.0;
  stable_count_ = consistent ? stable_count_ + 1 : 1;
  candidate_pose_ = p;
  have_candidate_ = true;
  state_ = MatchState::kCandidate;
  lost_reason_ = LostReason::kNone;
  if (stable_count_ >= cfg_.stable_evaluations) {
    accepted_ = true;
    setAcceptedPose(p, recent_points, ev);  // the newest evaluation uses the most data
    accepted_score_ = ev->best.score_m2;
    evidence_s_ = map_stamp_s;
    ev->new_evidence = true;
    failed_verifications_ = 0;
    better_elsewhere_ = 0;
    evaluations_since_recheck_ = 0;
  }
}

std::string TurbineMatcher::statusOf(const Evaluation& ev) const {
  std::ostringstream st;
  if (accepted_ && ev.new_evidence) {
    st << "accepted";
    if (ev.current_used)
      st << " (current frame: corrected " << ev.current_shift_m << " m, " << ev.current_shift_deg
         << " deg)";
    else if (ev.current_tried)
      st << " (map frame: " << ev.current_reason << ")";
  } else if (accepted_) {
    st << "accepted, re-verification failed " << failed_verifications_ << "/"
       << cfg_.lost_after_evaluations << ": "
       << (ev.have_match ? ev.best.reason : std::string("no cluster at the track"));
  } else if (!ev.have_match) {
    st << "no candidate cluster";
  } else if (ev.best.plausible) {
    st << "candidate stable " << stable_count_ << "/" << cfg_.stable_evaluations;
  } else {
    st << "best cluster rejected (" << toString(ev.best.rejection) << "): " << ev.best.reason;
  }
  return st.str();
}

}  // namespace turbine_matching
