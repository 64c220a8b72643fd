#include "turbine_sim/world.h"

#include <turbine_description/geometry.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace turbine_sim {
namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Leading edge at +kLeadingFraction * chord from the pitch axis, trailing edge at -(1 - it).
constexpr double kLeadingFraction = 0.3;

double reflectivityOf(Surface s) {
  switch (s) {
    case Surface::kGround:
      return 0.25;
    case Surface::kTower:
      return 0.8;
    case Surface::kNacelle:
      return 0.8;
    case Surface::kHub:
      return 0.8;
    case Surface::kBlade:
      return 0.7;
    case Surface::kTree:
      return 0.35;
    case Surface::kBush:
      return 0.3;
    case Surface::kBuilding:
      return 0.5;
    case Surface::kMast:
      return 0.4;
    default:
      return 0.0;
  }
}

/// sin(x) by range reduction and an odd Taylor polynomial to x^11 on [-pi/2, pi/2] (error
/// < 1e-7): the roughness needs a dozen sines per ground ray and libm's are the bottleneck.
inline double fastSin(double x) {
  x -= 2 * M_PI * std::nearbyint(x * (0.5 / M_PI));
  if (x > M_PI / 2) x = M_PI - x;
  if (x < -M_PI / 2) x = -M_PI - x;
  const double x2 = x * x;
  return x * (1 + x2 * (-1.0 / 6 +
                        x2 * (1.0 / 120 +
                              x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800))))));
}

/// Rotates (y, z) of a rotor-frame vector by -angle about the rotor axis (x).
inline Eigen::Vector3d unrotate(const Eigen::Vector3d& q, double c, double s) {
  return Eigen::Vector3d(q.x(), q.y() * c - q.z() * s, q.z() * c + q.y() * s);
}
}  // namespace

const char* surfaceName(Surface s) {
  switch (s) {
    case Surface::kNone:
      return "none";
    case Surface::kGround:
      return "ground";
    case Surface::kTower:
      return "tower";
    case Surface::kNacelle:
      return "nacelle";
    case Surface::kHub:
      return "hub";
    case Surface::kBlade:
      return "blade";
    case Surface::kTree:
      return "tree";
    case Surface::kBush:
      return "bush";
    case Surface::kBuilding:
      return "building";
    case Surface::kMast:
      return "mast";
  }
  return "?";
}

double intersectSphere(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& o,
                       const Eigen::Vector3d& d, double tmin, double tmax) {
  const Eigen::Vector3d oc = o - c;
  const double b = oc.dot(d);
  const double cc = oc.squaredNorm() - r * r;
  const double disc = b * b - cc;
  if (disc < 0) return -1;
  const double sq = std::sqrt(disc);
  double s = -b - sq;
  if (s <= tmin) s = -b + sq;
  return (s > tmin && s <= tmax) ? s : -1;
}

double intersectAabb(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& o,
                     const Eigen::Vector3d& d, double tmin, double tmax, int* axis) {
  double t0 = -kInf, t1 = kInf;
  int entry_axis = -1;
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(d[i]) < 1e-12) {
      if (o[i] < lo[i] || o[i] > hi[i]) return -1;
      continue;
    }
    const double inv = 1.0 / d[i];
    double a = (lo[i] - o[i]) * inv, b = (hi[i] - o[i]) * inv;
    if (a > b) std::swap(a, b);
    if (a > t0) {
      t0 = a;
      entry_axis = i;
    }
    t1 = std::min(t1, b);
    if (t0 > t1) return -1;
  }
  if (t0 > tmin && t0 <= tmax) {
    if (axis) *axis = entry_axis;
    return t0;
  }
  return -1;  // origin inside the box or out of range: no entry hit
}

double intersectCylinder(const Cylinder& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                         double tmin, double tmax, Eigen::Vector3d* normal) {
  const double len = c.length;
  const Eigen::Vector3d& w = c.axis;
  const Eigen::Vector3d oc = o - c.a;
  const double dw = d.dot(w), ow = oc.dot(w);
  const Eigen::Vector3d dp = d - dw * w, op = oc - ow * w;
  const double a = dp.squaredNorm();
  if (a < 1e-14) return -1;  // parallel to the axis: caps are not modelled
  const double b = dp.dot(op);
  const double cc = op.squaredNorm() - c.radius * c.radius;
  const double disc = b * b - a * cc;
  if (disc < 0) return -1;
  const double sq = std::sqrt(disc);
  for (const double s : {(-b - sq) / a, (-b + sq) / a}) {
    if (s <= tmin || s > tmax) continue;
    const double h = ow + s * dw;
    if (h < 0 || h > len) continue;
    if (normal) *normal = (op + s * dp) / c.radius;
    return s;
  }
  return -1;
}

World::World(const Scenario& scenario)
    : sc_(scenario), nacelle_yaw_start_s_(scenario.turbine.nacelle_yaw_start_s) {
  initTurbine();
  initGround();
  addTreesAndBushes();
  addBuildings();
  for (const Mast& m : sc_.clutter.masts) addMast(m);
}

void World::initTurbine() {
  const TurbineParams& t = sc_.turbine;
  tower_top_z_ = turbine_description::towerTop_m(t);
  r_foot_ = t.tower_diameter_foot / 2;
  taper_ = (t.tower_diameter_top / 2 - r_foot_) / tower_top_z_;
  const turbine_description::Box nacelle = turbine_description::nacelleBox(t);
  nacelle_min_ = nacelle.min;
  nacelle_max_ = nacelle.max;
  hub_ = turbine_description::hubCentre(t);
  hub_radius_ = t.hub_diameter / 2;
  const double ct = std::cos(t.rotor_tilt_deg * kDeg), st = std::sin(t.rotor_tilt_deg * kDeg);
  R_turbine_rotor_.col(0) = Eigen::Vector3d(ct, 0, st);   // rotor axis (front)
  R_turbine_rotor_.col(1) = Eigen::Vector3d(0, 1, 0);     // right, seen from the front
  R_turbine_rotor_.col(2) = Eigen::Vector3d(-st, 0, ct);  // up in the disc
  blade_root_r_ = hub_radius_;
  omega_rad_s_ = t.rpm / 60.0 * 2 * M_PI;
  angle0_rad_ = t.blade_angle_at_start_deg * kDeg;
  sin_pitch_ = std::sin(t.blade_pitch_deg * kDeg);
  cos_pitch_ = std::cos(t.blade_pitch_deg * kDeg);
}

void World::initGround() {
  const double slope = std::tan(sc_.ground.slope_deg * kDeg);
  slope_gx_ = slope * std::cos(sc_.ground.slope_direction_deg * kDeg);
  slope_gy_ = slope * std::sin(sc_.ground.slope_direction_deg * kDeg);
  // The tower is sunk below the lowest ground around its foot so no gap ever shows.
  tower_bottom_z_ = -(slope * r_foot_ + sc_.ground.roughness_m + 1.0);
  // Deterministic roughness: three plane waves of decreasing wavelength (fixed, seed-independent:
  // the world is the same for every seed, only the sensor noise changes).
  const double lambda = sc_.ground.roughness_wavelength_m;
  const double weights[3] = {0.6, 0.3, 0.1};
  const double scales[3] = {1.0, 1.0 / 2.3, 1.0 / 5.1};
  const double dirs[3] = {0.4, 1.9, 3.1};
  const double phases[3] = {0.3, 2.1, 4.4};
  for (int i = 0; i < 3; ++i) {
    const double k = 2 * M_PI / (lambda * scales[i]);
    rough_amp_[i] = weights[i] * sc_.ground.roughness_m;
    rough_kx_[i] = k * std::cos(dirs[i]);
    rough_ky_[i] = k * std::sin(dirs[i]);
    rough_phase_[i] = phases[i];
  }
}

void World::addTreesAndBushes() {
  for (const Tree& tr : sc_.clutter.trees) {
    const double zg = groundHeight(tr.x, tr.y);
    const double zc = zg + tr.height - tr.crown_radius;
    spheres_.push_back({Eigen::Vector3d(tr.x, tr.y, zc), tr.crown_radius, Surface::kTree});
    trunks_.emplace_back(Eigen::Vector3d(tr.x, tr.y, zg - 0.5), Eigen::Vector3d(tr.x, tr.y, zc),
                         tr.trunk_radius);
    const double half = (zc - zg + 0.5) / 2;
    tree_bounds_.push_back({Eigen::Vector3d(tr.x, tr.y, zg - 0.5 + half),
                            std::hypot(half, tr.trunk_radius) + 0.01, Surface::kTree});
  }
  for (const Bush& b : sc_.clutter.bushes) {
    spheres_.push_back({Eigen::Vector3d(b.x, b.y, groundHeight(b.x, b.y) + 0.2 * b.radius),
                        b.radius, Surface::kBush});
  }
}

void World::addBuildings() {
  for (const Building& b : sc_.clutter.buildings) {
    Obb box;
    box.R = Eigen::AngleAxisd(b.yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    double zlow = kInf;
    for (int sx : {-1, 1}) {
      for (int sy : {-1, 1}) {
        const Eigen::Vector3d corner =
            Eigen::Vector3d(b.x, b.y, 0) +
            box.R * Eigen::Vector3d(sx * b.length / 2, sy * b.width / 2, 0);
        zlow = std::min(zlow, groundHeight(corner.x(), corner.y()));
      }
    }
    const double zbottom = zlow - 0.5, ztop = groundHeight(b.x, b.y) + b.height;
    box.c = Eigen::Vector3d(b.x, b.y, (zbottom + ztop) / 2);
    box.half = Eigen::Vector3d(b.length / 2, b.width / 2, (ztop - zbottom) / 2);
    buildings_.push_back(box);
  }
}

void World::addMast(const Mast& m) {
  const double zg = groundHeight(m.x, m.y) - 0.5;
  const double ztop = zg + 0.5 + m.height;
  const size_t first = mast_members_.size();
  double reach = m.diameter / 2;
  if (m.type == "pole") {
    mast_members_.emplace_back(Eigen::Vector3d(m.x, m.y, zg), Eigen::Vector3d(m.x, m.y, ztop),
                               m.diameter / 2);
  } else {
    // Triangular lattice: three legs, a horizontal and a diagonal brace per face and bay.
    const double rc = m.face_width / std::sqrt(3.0);
    reach = rc + 0.1;
    Eigen::Vector3d leg[3];
    for (int i = 0; i < 3; ++i) {
      leg[i] = Eigen::Vector3d(m.x + rc * std::cos(i * 2 * M_PI / 3 + 0.5),
                               m.y + rc * std::sin(i * 2 * M_PI / 3 + 0.5), 0);
      mast_members_.push_back(
          {leg[i] + Eigen::Vector3d(0, 0, zg), leg[i] + Eigen::Vector3d(0, 0, ztop), 0.08});
    }
    const double bay = 1.2 * m.face_width;
    const int bays = std::max(1, static_cast<int>(std::floor((ztop - zg - 0.5) / bay)));
    for (int j = 0; j < bays; ++j) {
      const double z0 = zg + 0.5 + j * bay, z1 = z0 + bay;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d& p = leg[i];
        const Eigen::Vector3d& q = leg[(i + 1) % 3];
        mast_members_.push_back(
            {p + Eigen::Vector3d(0, 0, z1), q + Eigen::Vector3d(0, 0, z1), 0.04});
        mast_members_.push_back(
            {p + Eigen::Vector3d(0, 0, z0), q + Eigen::Vector3d(0, 0, z1), 0.04});
      }
    }
  }
  mast_ranges_.emplace_back(first, mast_members_.size());
  mast_boxes_.emplace_back(Eigen::Vector3d(m.x - reach, m.y - reach, zg),
                           Eigen::Vector3d(m.x + reach, m.y + reach, ztop + 0.1));
}

double World::groundPlaneHeight(double x, double y) const {
  return slope_gx_ * x + slope_gy_ * y;
}

double World::groundHeight(double x, double y) const {
  double z = groundPlaneHeight(x, y);
  for (int i = 0; i < 3; ++i) {
    z += rough_amp_[i] * fastSin(rough_kx_[i] * x + rough_ky_[i] * y + rough_phase_[i]);
  }
  return z;
}

double World::bladeAngleRad(double t_s) const {
  return angle0_rad_ + omega_rad_s_ * t_s;
}

double World::towerRadius(double z) const {
  return r_foot_ + taper_ * std::max(0.0, z);
}

double World::chordAt(double r) const {
  const TurbineParams& t = sc_.turbine;
  const double f = (r - blade_root_r_) / (t.rotor_radius - blade_root_r_);
  return t.blade_chord_root + (t.blade_chord_tip - t.blade_chord_root) * f;
}

bool World::castGround(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tmax,
                       Hit* hit) const {
  const double den = d.z() - (slope_gx_ * d.x() + slope_gy_ * d.y());
  if (den > -1e-6) return false;  // not descending relative to the plane
  const double h0 = o.z() - groundPlaneHeight(o.x(), o.y());
  if (h0 - sc_.ground.roughness_m > -den * tmax) return false;  // cannot reach within range
  double s = h0 / -den;
  const double amp = sc_.ground.roughness_m;
  if (amp > 0) {
    // The rough surface lies within +-amp of the plane: the ray crosses it between the hits of
    // the two offset planes. Illinois (modified regula falsi) on f(s) = z_ray(s) - ground(s),
    // robust at grazing angles where a fixed-point iteration would diverge.
    auto f = [&](double t) {
      return o.z() + t * d.z() - groundHeight(o.x() + t * d.x(), o.y() + t * d.y());
    };
    double a = std::max(0.0, (h0 - amp) / -den), b = (h0 + amp) / -den;
    if (a > tmax) return false;
    double fa = f(a), fb = f(b);
    if (fa <= 0) {
      s = a;  // already under the surface at the bracket start (origin close to the ground)
    } else {
      int side = 0;
      s = b;
      for (int it = 0; it < 40; ++it) {
        s = (a * fb - b * fa) / (fb - fa);
        const double fs = f(s);
        if (std::fabs(fs) < 2e-4) break;
        if (fs > 0) {
          a = s;
          fa = fs;
          if (side == 1) fb *= 0.5;
          side = 1;
        } else {
          b = s;
          fb = fs;
          if (side == -1) fa *= 0.5;
          side = -1;
        }
      }
    }
  }
  if (s <= 0 || s > tmax) return false;
  const Eigen::Vector3d n = Eigen::Vector3d(-slope_gx_, -slope_gy_, 1).normalized();
  hit->range_m = s;
  hit->surface = Surface::kGround;
  hit->cos_incidence = std::fabs(n.dot(d));
  return true;
}

bool World::castTower(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tmin, double tmax,
                      Hit* hit) const {
  const double rmax = r_foot_;
  const double dxy2 = d.x() * d.x() + d.y() * d.y();
  if (dxy2 > 1e-12) {
    const double cross = o.x() * d.y() - o.y() * d.x();
    if (cross * cross > rmax * rmax * dxy2) return false;  // passes outside the foot radius
  } else if (o.x() * o.x() + o.y() * o.y() > rmax * rmax) {
    return false;
  }
  // x^2 + y^2 = (r_foot + k z)^2 (the cone; below z = 0 the radius is extrapolated a little).
  const double k = taper_;
  const double rz = r_foot_ + k * o.z();
  const double a = dxy2 - k * k * d.z() * d.z();
  const double b = 2 * (o.x() * d.x() + o.y() * d.y() - k * d.z() * rz);
  const double c = o.x() * o.x() + o.y() * o.y() - rz * rz;
  double roots[2];
  int n = 0;
  if (std::fabs(a) < 1e-12) {
    if (std::fabs(b) > 1e-12) roots[n++] = -c / b;
  } else {
    const double disc = b * b - 4 * a * c;
    if (disc < 0) return false;
    const double sq = std::sqrt(disc);
    roots[0] = (-b - sq) / (2 * a);
    roots[1] = (-b + sq) / (2 * a);
    if (roots[0] > roots[1]) std::swap(roots[0], roots[1]);
    n = 2;
  }
  for (int i = 0; i < n; ++i) {
    const double s = roots[i];
    if (s <= tmin || s > tmax) continue;
    const double z = o.z() + s * d.z();
    if (z < tower_bottom_z_ || z > tower_top_z_ || r_foot_ + k * z <= 0) continue;
    const Eigen::Vector3d p = o + s * d;
    // Outward normal of the cone: radial, tilted by the taper.
    Eigen::Vector3d nrm(p.x(), p.y(), 0);
    const double rr = nrm.norm();
    if (rr < 1e-9) continue;
    nrm /= rr;
    nrm.z() = -k;
    nrm.normalize();
    hit->range_m = s;
    hit->surface = Surface::kTower;
    hit->cos_incidence = std::fabs(nrm.dot(d));
    return true;
  }
  return false;
}

bool World::castRotor(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_s, double tmin,
                      double tmax, Hit* hit) const {
  const double R = sc_.turbine.rotor_radius;
  // Cull with the sphere that holds the whole rotor.
  {
    const Eigen::Vector3d oc = o - hub_;
    const double b = oc.dot(d);
    const double c = oc.squaredNorm() - (R + 0.5) * (R + 0.5);
    if (c > 0 && (b > 0 || b * b < c)) return false;
  }
  bool found = false;
  double best = tmax;
  const double sh = intersectSphere(hub_, hub_radius_, o, d, tmin, best);
  if (sh > 0) {
    best = sh;
    const Eigen::Vector3d n = (o + sh * d - hub_).normalized();
    hit->range_m = sh;
    hit->surface = Surface::kHub;
    hit->cos_incidence = std::fabs(n.dot(d));
    found = true;
  }
  // Into the rotating rotor frame at this ray's time: the blades are static there.
  const double ang = bladeAngleRad(t_s);
  const double ca = std::cos(ang), sa = std::sin(ang);
  const Eigen::Vector3d qo = unrotate(R_turbine_rotor_.transpose() * (o - hub_), ca, sa);
  const Eigen::Vector3d qd = unrotate(R_turbine_rotor_.transpose() * d, ca, sa);
  for (int k = 0; k < 3; ++k) {
    const double psi = k * 2 * M_PI / 3;
    const Eigen::Vector3d u(0, std::sin(psi), std::cos(psi));    // radial
    const Eigen::Vector3d tg(0, std::cos(psi), -std::sin(psi));  // direction of motion
    const Eigen::Vector3d ch = cos_pitch_ * tg + sin_pitch_ * Eigen::Vector3d::UnitX();
    const Eigen::Vector3d n = u.cross(ch);
    const double dn = qd.dot(n);
    if (std::fabs(dn) < 1e-9) continue;
    const double s = -qo.dot(n) / dn;
    if (s <= tmin || s > best) continue;
    const Eigen::Vector3d q = qo + s * qd;
    const double r = q.dot(u);
    if (r < blade_root_r_ || r > R) continue;
    const double c = q.dot(ch);
    const double chord = chordAt(r);
    if (c > kLeadingFraction * chord || c < -(1 - kLeadingFraction) * chord) continue;
    best = s;
    hit->range_m = s;
    hit->surface = Surface::kBlade;
    hit->cos_incidence = std::fabs(dn);
    found = true;
  }
  return found;
}

bool World::castClutter(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tmin,
                        double tmax, Hit* hit) const {
  bool found = false;
  double best = tmax;
  for (const Sphere& sp : spheres_) {
    const double s = intersectSphere(sp.c, sp.r, o, d, tmin, best);
    if (s > 0) {
      best = s;
      hit->range_m = s;
      hit->surface = sp.s;
      hit->cos_incidence = std::fabs((o + s * d - sp.c).normalized().dot(d));
      found = true;
    }
  }
  Eigen::Vector3d n;
  for (size_t i = 0; i < trunks_.size(); ++i) {
    const Sphere& bound = tree_bounds_[i];
    const Eigen::Vector3d oc = o - bound.c;
    const double bb = oc.dot(d), cc = oc.squaredNorm() - bound.r * bound.r;
    if (cc > 0 && (bb > 0 || bb * bb < cc)) continue;  // misses the bounding sphere
    const double s = intersectCylinder(trunks_[i], o, d, tmin, best, &n);
    if (s > 0) {
      best = s;
      hit->range_m = s;
      hit->surface = Surface::kTree;
      hit->cos_incidence = std::fabs(n.dot(d));
      found = true;
    }
  }
  for (const Obb& b : buildings_) {
    const Eigen::Vector3d lo = o - b.c;
    const Eigen::Vector3d ol = b.R.transpose() * lo, dl = b.R.transpose() * d;
    int axis = 0;
    const double s = intersectAabb(-b.half, b.half, ol, dl, tmin, best, &axis);
    if (s > 0) {
      best = s;
      hit->range_m = s;
      hit->surface = Surface::kBuilding;
      hit->cos_incidence = std::fabs(dl[axis]);
      found = true;
    }
  }
  for (size_t m = 0; m < mast_boxes_.size(); ++m) {
    const auto& box = mast_boxes_[m];
    // Entry test that also accepts an origin inside the box.
    double t0 = tmin, t1 = best;
    bool inside = true;
    for (int i = 0; i < 3 && inside; ++i) {
      if (std::fabs(d[i]) < 1e-12) {
        inside = o[i] >= box.first[i] && o[i] <= box.second[i];
        continue;
      }
      double a = (box.first[i] - o[i]) / d[i], bb = (box.second[i] - o[i]) / d[i];
      if (a > bb) std::swap(a, bb);
      t0 = std::max(t0, a);
      t1 = std::min(t1, bb);
      inside = t0 <= t1;
    }
    if (!inside) continue;
    for (size_t i = mast_ranges_[m].first; i < mast_ranges_[m].second; ++i) {
      const double s = intersectCylinder(mast_members_[i], o, d, tmin, best, &n);
      if (s > 0) {
        best = s;
        hit->range_m = s;
        hit->surface = Surface::kMast;
        hit->cos_incidence = std::fabs(n.dot(d));
        found = true;
      }
    }
  }
  return found;
}

double World::nacelleYawRad(double t_s) const {
  const TurbineParams& t = sc_.turbine;
  const double start = nacelle_yaw_start_s_.load();
  if (t.nacelle_yaw_total_deg == 0 || t_s <= start) return 0.0;
  const double turned =
      std::min(t.nacelle_yaw_rate_deg_s * (t_s - start), std::fabs(t.nacelle_yaw_total_deg));
  return std::copysign(turned, t.nacelle_yaw_total_deg) * M_PI / 180.0;
}

Eigen::Vector3d World::toNacelle(const Eigen::Vector3d& v, double t_s) const {
  const double a = nacelleYawRad(t_s);
  if (a == 0) return v;
  const double c = std::cos(a), s = std::sin(a);
  return Eigen::Vector3d(c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z());
}

Hit World::cast(const Eigen::Vector3d& origin_turbine, const Eigen::Vector3d& dir_turbine,
                double t_s, double min_range_m, double max_range_m) const {
  Hit best;
  double tmax = max_range_m;
  Hit h;
  // Nacelle, hub and rotor in the yawed nacelle frame (ranges and incidence are rotation
  // invariant); the tower is symmetric about the axis; ground and clutter stay in the turbine
  // frame.
  const Eigen::Vector3d origin = toNacelle(origin_turbine, t_s);
  const Eigen::Vector3d dir = toNacelle(dir_turbine, t_s);
  if (castRotor(origin, dir, t_s, min_range_m, tmax, &h)) {
    best = h;
    tmax = h.range_m;
  }
  if (castTower(origin, dir, min_range_m, tmax, &h)) {
    best = h;
    tmax = h.range_m;
  }
  int axis = 0;
  const double sn =
      intersectAabb(nacelle_min_, nacelle_max_, origin, dir, min_range_m, tmax, &axis);
  if (sn > 0) {
    best.range_m = sn;
    best.surface = Surface::kNacelle;
    best.cos_incidence = std::fabs(dir[axis]);
    tmax = sn;
  }
  if (castClutter(origin_turbine, dir_turbine, min_range_m, tmax, &h)) {
    best = h;
    tmax = h.range_m;
  }
  if (castGround(origin_turbine, dir_turbine, tmax, &h) && h.range_m > min_range_m) {
    best = h;
  }
  best.reflectivity = reflectivityOf(best.surface);
  return best;
}

double World::distanceToBlades(const Eigen::Vector3d& p_turbine, double t_s) const {
  const double ang = bladeAngleRad(t_s);
  const Eigen::Vector3d p = toNacelle(p_turbine, t_s);
  const Eigen::Vector3d q =
      unrotate(R_turbine_rotor_.transpose() * (p - hub_), std::cos(ang), std::sin(ang));
  double best = kInf;
  for (int k = 0; k < 3; ++k) {
    const double psi = k * 2 * M_PI / 3;
    const Eigen::Vector3d u(0, std::sin(psi), std::cos(psi));
    const Eigen::Vector3d tg(0, std::cos(psi), -std::sin(psi));
    const Eigen::Vector3d ch = cos_pitch_ * tg + sin_pitch_ * Eigen::Vector3d::UnitX();
    const Eigen::Vector3d n = u.cross(ch);
    const double r = q.dot(u), c = q.dot(ch), h = q.dot(n);
    const double rc = std::clamp(r, blade_root_r_, sc_.turbine.rotor_radius);
    const double chord = chordAt(rc);
    const double cc = std::clamp(c, -(1 - kLeadingFraction) * chord, kLeadingFraction * chord);
    best = std::min(best, std::sqrt(h * h + (r - rc) * (r - rc) + (c - cc) * (c - cc)));
  }
  return best;
}

double World::distanceToSurface(Surface s, const Eigen::Vector3d& p_turbine, double t_s) const {
  const Eigen::Vector3d& p = p_turbine;
  switch (s) {
    case Surface::kGround:
      return std::fabs(p.z() - groundHeight(p.x(), p.y()));
    case Surface::kTower: {
      // Distance to the cone measured horizontally, scaled to the normal direction.
      const double radial = std::hypot(p.x(), p.y()) - (r_foot_ + taper_ * p.z());
      return std::fabs(radial) / std::sqrt(1 + taper_ * taper_);
    }
    case Surface::kNacelle: {
      // Distance to the box surface (points are outside or on it), in the nacelle frame.
      const Eigen::Vector3d p = toNacelle(p_turbine, t_s);
      Eigen::Vector3d q;
      double inside = kInf;
      for (int i = 0; i < 3; ++i) {
        q[i] = std::max({nacelle_min_[i] - p[i], 0.0, p[i] - nacelle_max_[i]});
        inside = std::min({inside, p[i] - nacelle_min_[i], nacelle_max_[i] - p[i]});
      }
      return q.norm() > 0 ? q.norm() : std::max(0.0, inside);
    }
    case Surface::kHub:
      return std::fabs((toNacelle(p_turbine, t_s) - hub_).norm() - hub_radius_);
    case Surface::kBlade:
      return distanceToBlades(p_turbine, t_s);
    default:
      return kInf;
  }
}

}  // namespace turbine_sim
