// Rotor speed and blade azimuth from the LiDAR alone (issue 15). ROS-free: Eigen + PCL point types.
//
// Input per scan: the map builder's de-skewed points in the world frame with their absolute times,
// the accepted T_world_turbine and the turbine dimensions. Points in the rotor slab (|axial| within
// the disc width along the tilted axis, radius between the hub and the tip) give a blade azimuth
// phi about +x of the rotor, measured from the rotor plane's "up" (the projection of turbine +z),
// right-hand rule (docs: turbine_matching/msg/RotorState.msg). The three blades are identical and
// 120 deg apart, so everything is done on psi = 3 phi (mod 2 pi), where all blades coincide.
//
// Method (README "Rotor state"): points close in time and radius are summed as unit phasors
// exp(i psi) into blade sightings; over a sliding window a phase periodogram
//   P(Omega) = | sum_g w_g exp(i (psi_g - Omega t_g)) |,  Omega = 3 omega, |omega| <= max_rpm
// finds speed and phase without unwrapping (robust to gaps, outliers and the tower hiding the lower
// disc); an iteratively re-weighted least-squares fit of psi_g = P + Omega tau + A tau^2 / 2 on the
// wrapped residuals (tangential distance gate in metres) refines it. The estimate refers to the
// newest data in the window; azimuthAt() propagates it.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "turbine_matching/turbine_model.h"

namespace turbine_matching {

struct RotorEstimatorConfig {
  // --- rotor slab (in the rotor frame: hub centre, axis tilted up by rotor_tilt_deg)
  double axial_margin_m = 0.25;  ///< |axial| <= rotor_width / 2 + this
  double min_radius_m = 3.0;     ///< ignore the hub / nacelle front: radius >= this
  double radial_margin_m = 1.0;  ///< radius <= rotor_radius + this
  // --- sightings
  double group_time_s = 0.01;   ///< points of one scan closer in time than this ...
  double group_radial_m = 3.0;  ///< ... and in the same radial bin of this width form one sighting
  int min_group_points = 2;     ///< smaller groups are dropped
  // --- fit
  double window_s = 20.0;                 ///< sliding window (data time)
  double max_rpm = 30.0;                  ///< search range |rpm| <= this
  double periodogram_oversampling = 6.0;  ///< frequency grid step = 2 pi / (span * this)
  double gate_m = 1.5;                    ///< tangential residual beyond this is an outlier ...
  double gate_sigmas = 3.0;       ///< ... or beyond this many robust sigmas (whichever is smaller)
  double accel_min_span_s = 3.0;  ///< fit an angular acceleration once the window spans this
  double pose_rebuild_m = 0.05;  ///< the pose moved more than this (or pose_rebuild_deg): re-derive
  double pose_rebuild_deg = 0.1;           ///< ... the sightings from the stored slab points
  std::size_t max_window_points = 600000;  ///< memory bound on the stored slab points
  // --- validity (all must hold)
  double min_span_s = 3.0;                        ///< data span of the window
  int min_observations = 40;                      ///< inlier sightings
  double min_inlier_fraction = 0.5;               ///< of the sightings' weight
  double max_angular_velocity_std_rad_s = 0.005;  ///< 1-sigma (0.05 rpm)
  double max_azimuth_std_rad = 0.0175;            ///< 1-sigma (1 deg)
  double max_peak_ratio = 0.8;  ///< best other periodogram peak / main peak (alias ambiguity)
};

/// Empty when valid, otherwise the reason naming the parameter and the value.
std::string validate(const RotorEstimatorConfig& cfg);

struct RotorEstimate {
  bool have = false;   ///< a fit exists (enough data for the periodogram)
  bool valid = false;  ///< the validity rule holds (RotorEstimatorConfig)
  std::string why;     ///< why not valid ("" when valid)
  double stamp_s = 0;  ///< the instant the azimuth refers to (newest point of the window)
  double angular_velocity_rad_s = 0;  ///< about +x of the rotor, right-hand rule
  double angular_acceleration_rad_s2 = 0;
  double rpm = 0;                ///< |angular_velocity| in rev/min
  double blade_azimuth_rad = 0;  ///< in [0, 2 pi / 3)
  double angular_velocity_std_rad_s = 0;
  double blade_azimuth_std_rad = 0;
  std::uint32_t blade_observations = 0;  ///< inlier sightings
  std::uint32_t sightings = 0;           ///< all sightings in the window
  std::uint32_t scans = 0;               ///< scans in the window
  double span_s = 0;                     ///< data span of the window
  double inlier_fraction = 0;            ///< of the sightings' weight
  double peak_ratio = 0;                 ///< second periodogram peak / main peak
  double residual_rms_m = 0;             ///< tangential rms of the inliers

  /// Blade azimuth (mod 2 pi / 3) at `t_s`, propagated at constant angular velocity.
  double azimuthAt(double t_s) const;
};

/// The next blade pass at an aim point, predicted from a rotor state at constant angular velocity
/// (what a predictive trigger needs: fire at `time_s - shutter_lag`).
struct BladePass {
  bool ok = false;      ///< false for a (nearly) stopped rotor: no pass to predict
  double time_s = 0;    ///< first instant >= the query time when a blade is at the aim azimuth
  double period_s = 0;  ///< between passes (a third of a revolution)
  double std_s = 0;     ///< 1-sigma of time_s from the state's azimuth and angular-velocity std
};
/// `aim_azimuth_rad`: azimuth of the aim point in the rotor plane (RotorState convention: about
/// +x of the rotor from "up"); `t_s` the query time; the state as RotorState carries it.
BladePass nextBladePass(double stamp_s, double blade_azimuth_rad, double angular_velocity_rad_s,
                        double blade_azimuth_std_rad, double angular_velocity_std_rad_s,
                        double aim_azimuth_rad, double t_s, double min_rpm = 0.5);

/// Wraps an angle into [0, 2 pi / 3).
double wrapBladeAzimuth(double a);
/// Smallest difference of two blade azimuths modulo 120 deg, in [0, pi / 3].
double bladeAzimuthDiff(double a, double b);

/// Blade azimuth (message convention) of a point given in the turbine frame, and its radius and
/// axial coordinate in the rotor frame.
struct RotorCoordinates {
  double azimuth_rad = 0;  ///< about +x of the rotor from "up", right-hand rule, in (-pi, pi]
  double radius_m = 0;
  double axial_m = 0;
};
RotorCoordinates rotorCoordinates(const TurbineDimensions& dims, const Eigen::Vector3d& p_turbine);

class RotorEstimator {
 public:
  RotorEstimator(const RotorEstimatorConfig& cfg, const TurbineDimensions& dims);

  /// The accepted turbine pose. A move beyond pose_rebuild_* re-derives all sightings.
  void setTurbinePose(const Eigen::Isometry3d& T_world_turbine);
  bool havePose() const { return have_pose_; }

  /// One scan: de-skewed world points and their absolute times [s] (same size). Points outside the
  /// rotor slab are ignored. Data older than window_s before the newest time is dropped. Returns
  /// the number of slab points kept. A scan older than the newest one by more than window_s resets.
  std::size_t addScan(const pcl::PointCloud<pcl::PointXYZ>& points_world,
                      const std::vector<double>& times_s);

  /// Fits the window. Cheap enough to call at a few Hz (a few ms for a full window).
  RotorEstimate estimate();

  void reset();
  const RotorEstimatorConfig& config() const { return cfg_; }
  std::size_t storedPoints() const;
  /// Bytes held by the window (slab points and sightings, capacity).
  std::size_t memoryBytes() const;

 private:
  struct Point {
    Eigen::Vector3f p_world;
    double t;
  };
  struct Scan {
    std::vector<Point> points;  ///< slab points (with the rebuild margin) in world
    double t_min = 0, t_max = 0;
  };
  struct Sighting {
    double t = 0;       ///< mean time
    double psi = 0;     ///< arg of the phasor sum of 3 phi
    double r = 0;       ///< mean radius
    double weight = 0;  ///< |phasor sum| (coherent points)
    int scan = 0;       ///< index of the scan
  };
  void sightingsOf(const Scan& s, int scan_index, std::vector<Sighting>* out) const;
  void rebuild();
  void trim();

  // The steps of estimate() (README "Rotor state"); x = (P, Omega, A) of psi = P + Omega tau +
  // A tau^2 / 2, tau = t - t_ref.
  /// The window's sightings, each with its scan's position in the window; their time range.
  std::vector<Sighting> windowSightings(double* t_first, double* t_newest) const;
  /// 1. the phase periodogram's highest peak: x = (P, Omega, 0); *peak_ratio = best other / main.
  Eigen::Vector3d periodogramStart(const std::vector<Sighting>& g, double t_ref, double span,
                                   double* peak_ratio) const;
  /// 2. iteratively re-weighted least squares on the wrapped residuals from *x, with the
  /// tangential gate *gate_m it ends with. False when the normal equations are singular.
  bool refineFit(const std::vector<Sighting>& g, double t_ref, bool fit_accel, Eigen::Vector3d* x,
                 double* gate_m) const;
  /// 3. the estimate of x: final residuals, covariance (sandwich, clustered by scan), inliers.
  void fillEstimate(const std::vector<Sighting>& g, double t_ref, bool fit_accel,
                    const Eigen::Vector3d& x, double gate_m, RotorEstimate* est) const;
  /// The validity rule (RotorEstimatorConfig): "" when every condition holds, else each failure.
  std::string invalidBecause(const RotorEstimate& est) const;

  RotorEstimatorConfig cfg_;
  TurbineDimensions dims_;
  bool have_pose_ = false;
  Eigen::Isometry3d T_world_turbine_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_rotor_world_ = Eigen::Isometry3d::Identity();  ///< world -> rotor frame
  std::deque<Scan> scans_;
  std::deque<std::vector<Sighting>> sightings_;  ///< per scan
  double newest_t_ = -1e300;
};

}  // namespace turbine_matching

namespace turbine_matching {

/// The `rotor` section's estimator keys (config/matching.yaml), for any source providing
/// get(key, T*) (the strict ROS loader, the offline tools' YAML reader). Ranges: validate().
template <typename Src>
void loadRotorEstimator(Src& p, RotorEstimatorConfig* c) {
  p.get("slab/axial_margin_m", &c->axial_margin_m);
  p.get("slab/min_radius_m", &c->min_radius_m);
  p.get("slab/radial_margin_m", &c->radial_margin_m);
  p.get("sightings/group_time_s", &c->group_time_s);
  p.get("sightings/group_radial_m", &c->group_radial_m);
  p.get("sightings/min_group_points", &c->min_group_points);
  p.get("fit/window_s", &c->window_s);
  p.get("fit/max_rpm", &c->max_rpm);
  p.get("fit/periodogram_oversampling", &c->periodogram_oversampling);
  p.get("fit/gate_m", &c->gate_m);
  p.get("fit/gate_sigmas", &c->gate_sigmas);
  p.get("fit/accel_min_span_s", &c->accel_min_span_s);
  p.get("fit/pose_rebuild_m", &c->pose_rebuild_m);
  p.get("fit/pose_rebuild_deg", &c->pose_rebuild_deg);
  p.get("fit/max_window_points", &c->max_window_points);
  p.get("valid/min_span_s", &c->min_span_s);
  p.get("valid/min_observations", &c->min_observations);
  p.get("valid/min_inlier_fraction", &c->min_inlier_fraction);
  p.get("valid/max_angular_velocity_std_rad_s", &c->max_angular_velocity_std_rad_s);
  p.get("valid/max_azimuth_std_rad", &c->max_azimuth_std_rad);
  p.get("valid/max_peak_ratio", &c->max_peak_ratio);
}

}  // namespace turbine_matching
