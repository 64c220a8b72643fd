// One scenario put together: world, flight, odometry and LiDAR, plus the "apparent" turbine
// pose (where the turbine shows up through the drifting odometry). ROS-free; the bag writer and
// the live node are thin shells around this class.
#pragma once

#include <Eigen/Geometry>
#include <memory>

#include "turbine_sim/flight.h"
#include "turbine_sim/lidar.h"
#include "turbine_sim/scenario.h"
#include "turbine_sim/world.h"

namespace turbine_sim {

class Simulation {
 public:
  /// `odometry_span_s` < 0: the flight duration (bag mode); the live node passes a longer span.
  explicit Simulation(const Scenario& scenario, double odometry_span_s = -1);

  const Scenario& scenario() const { return sc_; }
  const World& world() const { return world_; }
  const Flight& flight() const { return flight_; }
  const Odometry& odometry() const { return odometry_; }
  const LidarModel& lidar() const { return lidar_; }

  /// The turbine frame in world with the nacelle at rest (the tower's frame, fixed).
  const Eigen::Isometry3d& T_world_turbine() const { return flight_.T_world_turbine(); }
  /// The turbine frame in world at `t_s`: turned by the nacelle yaw (+x = the rotor axis front).
  Eigen::Isometry3d T_world_turbine_at(double t_s) const;
  /// The scenario's nacelle yaw motion starts at `t_s` instead (live node, on request).
  void startNacelleYawAt(double t_s) { world_.setNacelleYawStart(t_s); }
  const Eigen::Isometry3d& T_base_sensor() const { return T_base_sensor_; }
  Eigen::Isometry3d T_world_base_true(double t_s) const { return flight_.T_world_base(t_s); }
  /// Odometry pose interpolated at t (what tf2 would return from the 50 Hz /tf stream).
  Eigen::Isometry3d T_world_base_odom(double t_s) const;
  /// Odometry pose of /tf sample k (exactly what is written).
  Eigen::Isometry3d T_world_base_odom_sample(size_t k) const;

  /// Number of complete scans within the flight duration.
  size_t numScans() const;
  /// Scan k of the scenario, starting at k * scan_period, cast from the true per-column pose.
  void scan(size_t k, Scan* out) const;
  /// A scan with an externally given base_link pose function (live mode).
  void scanWithPose(double t_start_s, const std::function<Eigen::Isometry3d(double)>& T_world_base,
                    uint64_t noise_stream, Scan* out) const;

 private:
  Scenario sc_;
  World world_;
  Flight flight_;
  Odometry odometry_;
  LidarModel lidar_;
  Eigen::Isometry3d T_base_sensor_;
};

/// Weighted average of 4-DoF poses (yaw averaged on the circle).
class PoseAverager {
 public:
  void add(const Eigen::Vector4d& pose, double weight);
  bool empty() const { return w_ <= 0; }
  Eigen::Vector4d mean() const;
  double weight() const { return w_; }

 private:
  Eigen::Vector3d sum_xyz_ = Eigen::Vector3d::Zero();
  double sum_c_ = 0, sum_s_ = 0, w_ = 0;
};

/// Where the turbine appears in world when points taken with the true pose at t are registered
/// with the odometry pose at t: T_odom(t) * T_true(t)^-1 * T_world_turbine(t) (yawed nacelle).
Eigen::Vector4d apparentTurbinePose(const Simulation& sim, double t_s);

}  // namespace turbine_sim
