#include "turbine_sim/simulation.h"

#include <cmath>

namespace turbine_sim {
namespace {
constexpr double kDeg = M_PI / 180.0;
}

Simulation::Simulation(const Scenario& scenario, double odometry_span_s)
    : sc_(scenario),
      world_(sc_),
      flight_(sc_, world_),
      odometry_(sc_.odometry, sc_.seed,
                odometry_span_s > 0 ? odometry_span_s : flight_.duration() + 1.0),
      lidar_(makeLidarModel(sc_.lidar.model)) {
  T_base_sensor_ = Eigen::Isometry3d::Identity();
  T_base_sensor_.translation() =
      Eigen::Vector3d(sc_.lidar.mount_x, sc_.lidar.mount_y, sc_.lidar.mount_z);
  T_base_sensor_.linear() =
      Eigen::AngleAxisd(sc_.lidar.mount_pitch_deg * kDeg, Eigen::Vector3d::UnitY())
          .toRotationMatrix();
}

Eigen::Isometry3d Simulation::T_world_turbine_at(double t_s) const {
  Eigen::Isometry3d T = T_world_turbine();
  T.rotate(Eigen::AngleAxisd(world_.nacelleYawRad(t_s), Eigen::Vector3d::UnitZ()));
  return T;
}

Eigen::Isometry3d Simulation::T_world_base_odom(double t_s) const {
  return odometry_.errorAt(t_s).apply(T_world_base_true(t_s));
}

Eigen::Isometry3d Simulation::T_world_base_odom_sample(size_t k) const {
  return odometry_.sample(k).apply(T_world_base_true(odometry_.sampleTime(k)));
}

size_t Simulation::numScans() const {
  return static_cast<size_t>(std::floor(flight_.duration() / lidar_.scan_period_s + 1e-9));
}

void Simulation::scan(size_t k, Scan* out) const {
  scanWithPose(
      k * lidar_.scan_period_s, [this](double t) { return T_world_base_true(t); }, k, out);
}

void Simulation::scanWithPose(double t_start_s,
                              const std::function<Eigen::Isometry3d(double)>& T_world_base,
                              uint64_t noise_stream, Scan* out) const {
  const Eigen::Isometry3d T_turbine_world = T_world_turbine().inverse();
  const SensorPoseFn pose = [&](double t) {
    return T_turbine_world * T_world_base(t) * T_base_sensor_;
  };
  ScanNoise noise;
  noise.range_noise_m = sc_.lidar.range_noise_m;
  noise.dropout_prob = sc_.lidar.dropout_prob;
  generateScan(world_, lidar_, noise, pose, t_start_s, mixSeed(sc_.seed, 1000 + noise_stream), out);
}

void PoseAverager::add(const Eigen::Vector4d& p, double w) {
  if (!(w > 0)) return;
  sum_xyz_ += w * p.head<3>();
  sum_c_ += w * std::cos(p[3]);
  sum_s_ += w * std::sin(p[3]);
  w_ += w;
}

Eigen::Vector4d PoseAverager::mean() const {
  if (w_ <= 0) return Eigen::Vector4d::Constant(std::nan(""));
  const Eigen::Vector3d m = sum_xyz_ / w_;
  return Eigen::Vector4d(m.x(), m.y(), m.z(), std::atan2(sum_s_, sum_c_));
}

Eigen::Vector4d apparentTurbinePose(const Simulation& sim, double t_s) {
  const Eigen::Isometry3d E = sim.T_world_base_odom(t_s) * sim.T_world_base_true(t_s).inverse();
  return toPose4(E * sim.T_world_turbine_at(t_s));
}

}  // namespace turbine_sim
