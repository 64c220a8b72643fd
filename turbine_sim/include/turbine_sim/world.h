// The simulated world in the turbine frame (docs/CONTRACTS.md section 1) and its analytic ray
// caster. ROS-free (Eigen only).
//
// Moving blades: a ray fired at time t is transformed into the rotor frame rotated by the blade
// angle at t, where the three blades are static; so every ray sees the blades exactly where they
// are at its own firing time, however the columns of a scan are spread over time.
//
// Blade angle convention: blade 0 at angle 0 points straight up (along the disc's "up" axis,
// perpendicular to the tilted rotor axis); angles grow clockwise as seen from the front (+x
// looking toward -x), which is the usual turning sense of an upwind rotor. Blade k sits at
// angle(t) + k * 120 deg, angle(t) = blade_angle_at_start + 360 deg * rpm / 60 * t.
#pragma once

#include <Eigen/Geometry>
#include <atomic>
#include <cstdint>
#include <vector>

#include "turbine_sim/scenario.h"

namespace turbine_sim {

/// What a ray hit (per point label, used by the tests and the renderer).
enum class Surface : uint8_t {
  kNone = 0,
  kGround,
  kTower,
  kNacelle,
  kHub,
  kBlade,
  kTree,
  kBush,
  kBuilding,
  kMast,
};
const char* surfaceName(Surface s);
inline bool isTurbine(Surface s) {
  return s == Surface::kTower || s == Surface::kNacelle || s == Surface::kHub ||
         s == Surface::kBlade;
}

struct Hit {
  double range_m = 0;  ///< distance along the (unit) ray
  Surface surface = Surface::kNone;
  double cos_incidence = 0;  ///< |cos| of the angle between the ray and the surface normal
  double reflectivity = 0;   ///< 0..1, per material
};

/// A finite cylinder between two points (clutter members).
struct Cylinder {
  Cylinder() = default;
  Cylinder(const Eigen::Vector3d& a_in, const Eigen::Vector3d& b_in, double r)
      : a(a_in),
        b(b_in),
        radius(r),
        length((b_in - a_in).norm()),
        axis((b_in - a_in).normalized()) {}
  Eigen::Vector3d a, b;  ///< axis end points
  double radius = 0;
  double length = 0;     ///< |b - a|
  Eigen::Vector3d axis;  ///< (b - a) / length
};

class World {
 public:
  explicit World(const Scenario& scenario);

  /// Casts a ray (origin and unit direction in the turbine frame) at time `t_s` (s since the
  /// scenario start) and returns the nearest hit within (min_range_m, max_range_m].
  Hit cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_s,
           double min_range_m, double max_range_m) const;

  /// Ground height z at (x, y) in the turbine frame (slope plane + roughness).
  double groundHeight(double x, double y) const;
  /// The same without roughness (the plane only).
  double groundPlaneHeight(double x, double y) const;

  /// Blade-0 angle at `t_s` [rad], see the file comment.
  double bladeAngleRad(double t_s) const;
  /// Nacelle yaw about the tower axis at `t_s` [rad], relative to the turbine frame (0 before
  /// nacelle_yaw_start_s). Nacelle, hub and blades are cast in the frame turned by it; the tower,
  /// the ground and the clutter are not.
  double nacelleYawRad(double t_s) const;
  /// Moves the start of the scenario's nacelle yaw motion to `t_s` (the live node's
  /// ~start_nacelle_yaw: "now"); rate and total stay the scenario's. Thread-safe against the
  /// casts (an atomic).
  void setNacelleYawStart(double t_s) { nacelle_yaw_start_s_.store(t_s); }
  double nacelleYawStart() const { return nacelle_yaw_start_s_.load(); }
  /// A point / direction of the turbine frame in the nacelle frame at `t_s` (rotation about z).
  Eigen::Vector3d toNacelle(const Eigen::Vector3d& v, double t_s) const;
  /// Tower radius at height z [m].
  double towerRadius(double z) const;
  double towerTopZ() const { return tower_top_z_; }

  /// Rotor frame: hub centre and the orthonormal basis (axis, right, up) in the turbine frame;
  /// "right" is +y, "up" is perpendicular to the tilted axis.
  const Eigen::Vector3d& hub() const { return hub_; }
  const Eigen::Matrix3d& R_turbine_rotor() const { return R_turbine_rotor_; }

  /// Signed distance-like residual of a point (turbine frame) to the blade surfaces at `t_s`:
  /// the distance to the nearest blade plate [m] (infinity if far off every blade).
  double distanceToBlades(const Eigen::Vector3d& p, double t_s) const;
  /// Distance of a point to the named turbine / ground surface [m] (used by the tests).
  double distanceToSurface(Surface s, const Eigen::Vector3d& p, double t_s) const;

  const Scenario& scenario() const { return sc_; }
  const std::vector<Cylinder>& mastMembers() const { return mast_members_; }

 private:
  // Construction, in this order (the clutter stands on the ground).
  void initTurbine();  ///< tower, nacelle, hub, rotor frame and motion
  void initGround();   ///< slope and roughness
  void addTreesAndBushes();
  void addBuildings();
  void addMast(const Mast& m);

  bool castGround(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tmax, Hit* hit) const;
  bool castTower(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tmin, double tmax,
                 Hit* hit) const;
  bool castRotor(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_s, double tmin,
                 double tmax, Hit* hit) const;
  bool castClutter(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tmin, double tmax,
                   Hit* hit) const;
  double chordAt(double r) const;

  Scenario sc_;
  std::atomic<double> nacelle_yaw_start_s_{0.0};  ///< s, turbine.nacelle_yaw_start_s unless moved
  double tower_top_z_ = 0, tower_bottom_z_ = 0;
  double r_foot_ = 0, taper_ = 0;  ///< radius(z) = r_foot_ + taper_ * z
  Eigen::Vector3d nacelle_min_, nacelle_max_;
  Eigen::Vector3d hub_;
  double hub_radius_ = 0;
  Eigen::Matrix3d R_turbine_rotor_;  ///< columns: axis, right(+y), up
  double blade_root_r_ = 0;
  double omega_rad_s_ = 0, angle0_rad_ = 0;
  double sin_pitch_ = 0, cos_pitch_ = 0;
  // ground
  double slope_gx_ = 0, slope_gy_ = 0;  ///< dz/dx, dz/dy of the plane
  double rough_amp_[3] = {0, 0, 0}, rough_kx_[3] = {0, 0, 0}, rough_ky_[3] = {0, 0, 0},
         rough_phase_[3] = {0, 0, 0};
  // clutter
  struct Sphere {
    Eigen::Vector3d c;
    double r;
    Surface s;
  };
  struct Obb {
    Eigen::Vector3d c, half;
    Eigen::Matrix3d R;  ///< box axes in the turbine frame
  };
  std::vector<Sphere> spheres_;
  std::vector<Cylinder> trunks_;     ///< tree trunks (Surface::kTree)
  std::vector<Sphere> tree_bounds_;  ///< bounding sphere of each trunk (culling)
  std::vector<Obb> buildings_;
  std::vector<Cylinder> mast_members_;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> mast_boxes_;  ///< AABB per mast
  std::vector<std::pair<size_t, size_t>> mast_ranges_;                   ///< members per mast
};

/// Ray vs finite cylinder: smallest s in (tmin, tmax) or a negative value. Sets the outward normal.
double intersectCylinder(const Cylinder& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                         double tmin, double tmax, Eigen::Vector3d* normal);
/// Ray vs sphere: smallest s in (tmin, tmax) or a negative value.
double intersectSphere(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& o,
                       const Eigen::Vector3d& d, double tmin, double tmax);
/// Ray vs axis-aligned box: entry s in (tmin, tmax) or negative; `axis` receives the face axis.
double intersectAabb(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& o,
                     const Eigen::Vector3d& d, double tmin, double tmax, int* axis);

}  // namespace turbine_sim
