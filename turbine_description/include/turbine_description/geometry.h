// Geometry derived from the turbine dimensions, in the turbine frame of docs/CONTRACTS.md section 1
// (origin on the tower axis at the foot, z up, +x along the rotor axis out of the front face).
// Header-only, Eigen only. The Python twin is turbine_description.geometry; both are tested on the
// same cases (test/cases.yaml).
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "turbine_description/dimensions.h"

namespace turbine_description {

/// Hub centre (rotor_overhang, 0, hub_height), m.
inline Eigen::Vector3d hubCentre(const TurbineDimensions& d) {
  return Eigen::Vector3d(d.rotor_overhang, 0.0, d.hub_height);
}

/// Unit rotor axis (cos tilt, 0, sin tilt): the disc normal, out of the front face.
inline Eigen::Vector3d rotorAxis(const TurbineDimensions& d) {
  const double t = d.rotor_tilt_deg * M_PI / 180.0;
  return Eigen::Vector3d(std::cos(t), 0.0, std::sin(t));
}

/// Unit "up" in the disc plane (-sin tilt, 0, cos tilt): blade angle 0.
inline Eigen::Vector3d discUp(const TurbineDimensions& d) {
  const double t = d.rotor_tilt_deg * M_PI / 180.0;
  return Eigen::Vector3d(-std::sin(t), 0.0, std::cos(t));
}

/// Unit "side" in the disc plane (+y = discUp x rotorAxis): blade angle +pi/2.
inline Eigen::Vector3d discSide(const TurbineDimensions&) {
  return Eigen::Vector3d::UnitY();
}

/// Height of the tower top = bottom of the nacelle, m.
inline double towerTop_m(const TurbineDimensions& d) {
  return d.hub_height - 0.5 * d.nacelle_height;
}

/// An axis-aligned box in the turbine frame, m.
struct Box {
  Eigen::Vector3d min;
  Eigen::Vector3d max;
};

/// The nacelle box: x in [overhang - gap - length, overhang - gap], y centred, z from the tower
/// top to hub_height + nacelle_height/2.
inline Box nacelleBox(const TurbineDimensions& d) {
  const double x1 = d.rotor_overhang - kNacelleGap_m;
  return {Eigen::Vector3d(x1 - d.nacelle_length, -0.5 * d.nacelle_width, towerTop_m(d)),
          Eigen::Vector3d(x1, 0.5 * d.nacelle_width, d.hub_height + 0.5 * d.nacelle_height)};
}

/// Radius of the blade end at the hub (the blades span [bladeRoot_m, rotor_radius]), m.
inline double bladeRoot_m(const TurbineDimensions& d) {
  return 0.5 * d.hub_diameter;
}

/// Blade chord at distance r from the hub centre: linear from blade_chord_root at the hub surface
/// to blade_chord_tip at the tip (clamped outside), m.
inline double bladeChord_m(const TurbineDimensions& d, double r) {
  const double r0 = bladeRoot_m(d);
  const double f = std::min(1.0, std::max(0.0, (r - r0) / (d.rotor_radius - r0)));
  return d.blade_chord_root + (d.blade_chord_tip - d.blade_chord_root) * f;
}

/// Where a ray meets the swept disc (its mid-plane).
struct DiscHit {
  bool hits = false;        ///< the ray meets the blade region of the disc in front of its origin
  std::string reason;       ///< why not, when !hits
  double distance_m = 0.0;  ///< along the ray to the disc's mid-plane, m
  double radial_m = 0.0;    ///< distance of that point from the hub centre, m
  double blade_angle_rad = 0;  ///< angle of that point in the disc plane, 0 = up, + toward +y
  double slab_length_m = 0.0;  ///< length of the ray inside the disc slab, m
  double incidence_cos = 0.0;  ///< |cos| of the angle between the ray and the rotor axis
  bool front_side = true;      ///< the origin is on the +x (front, hub-facing) side of the disc
  Eigen::Vector3d point_turbine = Eigen::Vector3d::Zero();  ///< hit point, turbine frame, m
};

/// Intersects a ray given in the turbine frame with the disc. The direction need not be unit
/// length but must not be zero. Reasons: "invalid ray", "ray parallel to the disc", "disc behind
/// the sensor", "ray passes outside the rotor", "ray hits the hub" (distance, radial position and
/// angle are filled in for the last two).
inline DiscHit intersectDisc(const TurbineDimensions& dims, const Eigen::Vector3d& origin_turbine,
                             const Eigen::Vector3d& direction_turbine) {
  DiscHit hit;
  const double dn = direction_turbine.norm();
  if (!(dn > 1e-12) || !std::isfinite(dn) || !origin_turbine.allFinite()) {
    hit.reason = "invalid ray";
    return hit;
  }
  const Eigen::Vector3d& o = origin_turbine;
  const Eigen::Vector3d d = direction_turbine / dn;
  const Eigen::Vector3d c = hubCentre(dims);
  const Eigen::Vector3d a = rotorAxis(dims);
  const double axial_origin = (o - c).dot(a);  // > 0: in front of the disc
  hit.front_side = axial_origin >= 0.0;
  const double cos_inc = d.dot(a);
  if (std::fabs(cos_inc) < 1e-9) {
    hit.reason = "ray parallel to the disc";
    return hit;
  }
  const double s = -axial_origin / cos_inc;
  if (s <= 0.0) {
    hit.reason = "disc behind the sensor";
    return hit;
  }
  const Eigen::Vector3d p = o + s * d;
  const Eigen::Vector3d rel = p - c;
  const Eigen::Vector3d in_plane = rel - rel.dot(a) * a;
  hit.distance_m = s;
  hit.radial_m = in_plane.norm();
  hit.slab_length_m = dims.rotor_width / std::fabs(cos_inc);
  hit.point_turbine = p;
  hit.blade_angle_rad = std::atan2(in_plane.dot(discSide(dims)), in_plane.dot(discUp(dims)));
  hit.incidence_cos = std::fabs(cos_inc);
  if (hit.radial_m > dims.rotor_radius) {
    hit.reason = "ray passes outside the rotor";
    return hit;
  }
  if (hit.radial_m < bladeRoot_m(dims)) {
    hit.reason = "ray hits the hub";
    return hit;
  }
  hit.hits = true;
  return hit;
}

/// The same for a ray given in `world`, the turbine placed at T_world_turbine.
inline DiscHit intersectDisc(const TurbineDimensions& dims,
                             const Eigen::Isometry3d& T_world_turbine,
                             const Eigen::Vector3d& origin_world,
                             const Eigen::Vector3d& direction_world) {
  if (!origin_world.allFinite() || !direction_world.allFinite()) {
    DiscHit hit;
    hit.reason = "invalid ray";
    return hit;
  }
  const Eigen::Isometry3d T_turbine_world = T_world_turbine.inverse();
  return intersectDisc(dims, T_turbine_world * origin_world,
                       T_turbine_world.linear() * direction_world);
}

}  // namespace turbine_description
