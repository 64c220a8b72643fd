#include "turbine_matching/tower_fit.h"

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace turbine_matching {

TowerFit fitTowerCircles(const pcl::PointCloud<pcl::PointXYZ>& map, const Pose4D& T_wt,
                         const TurbineDimensions& d, double band_m, double slice_m) {
  TowerFit out;
  const double z_lo = 3.0, z_hi = d.hub_height - d.nacelle_height / 2 - 1.0;
  if (!(z_hi > z_lo) || !(slice_m > 0)) return out;
  const double top_z = d.hub_height - d.nacelle_height / 2;
  auto radius = [&](double z) {
    const double a = std::min(1.0, std::max(0.0, z / top_z));
    return 0.5 * ((1 - a) * d.tower_diameter_foot + a * d.tower_diameter_top);
  };
  const Eigen::Isometry3d T_tw = T_wt.isometry().inverse();
  const int n_slices = int(std::ceil((z_hi - z_lo) / slice_m));
  std::vector<std::vector<Eigen::Vector3d>> slices(static_cast<std::size_t>(n_slices));
  for (const auto& p : map) {
    const Eigen::Vector3d q = T_tw * Eigen::Vector3d(p.x, p.y, p.z);
    if (!(q.z() >= z_lo && q.z() < z_hi)) continue;
    if (std::abs(std::hypot(q.x(), q.y()) - radius(q.z())) > band_m) continue;
    slices[std::size_t((q.z() - z_lo) / slice_m)].push_back(q);
  }
  double sum2 = 0;
  std::size_t used = 0;
  for (const auto& s : slices) {
    if (s.size() < 8) continue;
    Eigen::Vector2d c(0, 0);  // centre (turbine frame), from the axis
    for (int it = 0; it < 10; ++it) {
      Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
      Eigen::Vector2d Jtr = Eigen::Vector2d::Zero();
      for (const auto& q : s) {
        const Eigen::Vector2d v = q.head<2>() - c;
        const double dist = v.norm();
        if (dist < 1e-6) continue;
        const double res = dist - radius(q.z());
        const Eigen::Vector2d J = -v / dist;  // d res / d c
        JtJ += J * J.transpose();
        Jtr += J * res;
      }
      const Eigen::Vector2d step = JtJ.ldlt().solve(-Jtr);
      if (!step.allFinite()) break;
      c += step;
      if (step.norm() < 1e-5) break;
    }
    for (const auto& q : s) {
      const double res = (q.head<2>() - c).norm() - radius(q.z());
      sum2 += res * res;
    }
    used += s.size();
    ++out.slices;
  }
  out.points = used;
  out.rms_m = used ? std::sqrt(sum2 / double(used)) : 0.0;
  return out;
}

}  // namespace turbine_matching
