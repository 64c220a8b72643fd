// Analytic geometry: beams with known answers against the tower, hub, nacelle, blades, ground.
#include <gtest/gtest.h>

#include <limits>

#include <cmath>

#include "test_helpers.h"
#include "turbine_sim/world.h"

using turbine_sim::Surface;
using turbine_sim::World;
using turbine_sim_test::quietScenario;

namespace {
constexpr double kDeg = M_PI / 180.0;
}

TEST(Geometry, HorizontalBeamHitsTaperedTowerAtKnownRange) {
  const World w(quietScenario());
  // Tower radius at z: 2.0 + (1.25 - 2.0) * z / 43.25 (foot 4 m, top 2.5 m at 45 - 1.75 m).
  for (const double z : {0.5, 10.0, 20.0, 40.0}) {
    const double r = 2.0 + (1.25 - 2.0) * z / 43.25;
    const turbine_sim::Hit h =
        w.cast(Eigen::Vector3d(-50, 0, z), Eigen::Vector3d(1, 0, 0), 0.0, 0.1, 200);
    ASSERT_EQ(h.surface, Surface::kTower) << "z " << z;
    EXPECT_NEAR(h.range_m, 50 - r, 1e-9) << "z " << z;
    EXPECT_NEAR(h.cos_incidence, 1.0 / std::sqrt(1 + std::pow(0.75 / 43.25, 2)), 1e-9);
  }
  // From the side, off-centre by 1 m: chord geometry x = sqrt(r^2 - 1).
  const double z = 20, r = 2.0 - 0.75 * z / 43.25;
  const turbine_sim::Hit h =
      w.cast(Eigen::Vector3d(1.0, -60, z), Eigen::Vector3d(0, 1, 0), 0.0, 0.1, 200);
  ASSERT_EQ(h.surface, Surface::kTower);
  EXPECT_NEAR(h.range_m, 60 - std::sqrt(r * r - 1.0), 1e-9);
}

TEST(Geometry, BeamPassingBesideTheTowerMisses) {
  const World w(quietScenario());
  const turbine_sim::Hit h =
      w.cast(Eigen::Vector3d(-50, 2.1, 10), Eigen::Vector3d(1, 0, 0), 0.0, 0.1, 45);
  EXPECT_EQ(h.surface, Surface::kNone);
}

TEST(Geometry, HubNacelleAndMaxRange) {
  const World w(quietScenario());
  // Along the hub axis from the front: the hub sphere (centre x = 4, radius 1.5).
  turbine_sim::Hit h = w.cast(Eigen::Vector3d(50, 0, 45), Eigen::Vector3d(-1, 0, 0), 0, 0.1, 200);
  ASSERT_EQ(h.surface, Surface::kHub);
  EXPECT_NEAR(h.range_m, 50 - 5.5, 1e-9);
  // From behind: the nacelle's back face at x = 4 - 1.5 - 10 = -7.5.
  h = w.cast(Eigen::Vector3d(-30, 0, 45), Eigen::Vector3d(1, 0, 0), 0, 0.1, 200);
  ASSERT_EQ(h.surface, Surface::kNacelle);
  EXPECT_NEAR(h.range_m, 22.5, 1e-9);
  // The same beam with a max range short of it: nothing.
  h = w.cast(Eigen::Vector3d(-30, 0, 45), Eigen::Vector3d(1, 0, 0), 0, 0.1, 22.0);
  EXPECT_EQ(h.surface, Surface::kNone);
}

TEST(Geometry, BladeAngleFollowsTime) {
  turbine_sim::Scenario s = quietScenario();
  s.turbine.rpm = 12;  // 0.2 rev/s: blade 0 at 90 deg (3 o'clock, +y) at t = 1.25 s
  const World w(s);
  EXPECT_NEAR(w.bladeAngleRad(1.25), M_PI / 2, 1e-12);
  EXPECT_NEAR(w.bladeAngleRad(5.0), 2 * M_PI, 1e-12);
  const Eigen::Vector3d axis = w.R_turbine_rotor().col(0);
  const Eigen::Vector3d right = w.R_turbine_rotor().col(1);
  auto beam_at = [&](double side, double t) {
    // A beam parallel to the rotor axis aimed at 20 m from the hub on the given side.
    const Eigen::Vector3d aim = w.hub() + side * 20.0 * right;
    return w.cast(aim + 20.0 * axis, -axis, t, 0.1, 30.0);
  };
  // Clockwise seen from the front: at t = 1.25 s blade 0 is on +y, none is on -y (270 deg).
  turbine_sim::Hit h = beam_at(+1, 1.25);
  ASSERT_EQ(h.surface, Surface::kBlade);
  // The pitched flat blade crosses the aim line within chord * sin(pitch) of the disc plane.
  EXPECT_NEAR(h.range_m, 20.0, 1.7 * std::sin(15 * kDeg) + 1e-6);
  EXPECT_EQ(beam_at(-1, 1.25).surface, Surface::kNone);
  // Half-way between two blades (60 deg later = 1/6 rev = 0.8333 s) the +y beam is free, and a
  // third of a revolution later (1.6667 s) the next blade is there.
  EXPECT_EQ(beam_at(+1, 1.25 + 0.8333333).surface, Surface::kNone);
  EXPECT_EQ(beam_at(+1, 1.25 + 1.6666667).surface, Surface::kBlade);
  // Blade tip: 29.9 m hits, 30.1 m misses (rotor_radius 30).
  const Eigen::Vector3d tip_in = w.hub() + 29.9 * right, tip_out = w.hub() + 30.1 * right;
  EXPECT_EQ(w.cast(tip_in + 10 * axis, -axis, 1.25, 0.1, 20).surface, Surface::kBlade);
  EXPECT_EQ(w.cast(tip_out + 10 * axis, -axis, 1.25, 0.1, 20).surface, Surface::kNone);
  // The hit point lies on the blade surface at that time, not at another.
  const Eigen::Vector3d p = w.hub() + 20.0 * right + (20.0 - h.range_m) * axis;
  EXPECT_LT(w.distanceToBlades(p, 1.25), 1e-9);
  EXPECT_GT(w.distanceToBlades(p, 1.25 + 0.8333333), 1.0);
}

TEST(Geometry, RotorStateConventionIsTheNegatedBladeAngle) {
  // turbine_matching/RotorState (and the truth file's rotor_angular_velocity_rad_s,
  // blade_azimuth_at_start_rad): azimuth about +x of the rotor from "up", right-hand rule. The
  // simulator's blade angle grows clockwise from the front, so azimuth = -blade angle (mod 120).
  turbine_sim::Scenario s = quietScenario();
  s.turbine.rpm = 9;
  s.turbine.blade_angle_at_start_deg = 20;
  const World w(s);
  const Eigen::Vector3d axis = w.R_turbine_rotor().col(0), up = w.R_turbine_rotor().col(2);
  const Eigen::Vector3d left = axis.cross(up);  // +90 deg about +x from up
  EXPECT_NEAR(left.y(), -1.0, 1e-12);
  const double omega = -9 * 2 * M_PI / 60, az0 = -20 * kDeg;  // RotorState convention
  for (double t : {0.0, 0.7, 2.9}) {
    for (int k = 0; k < 3; ++k) {
      const double az = az0 + omega * t + k * 2 * M_PI / 3;
      const Eigen::Vector3d aim = w.hub() + 20.0 * (std::cos(az) * up + std::sin(az) * left);
      EXPECT_EQ(w.cast(aim + 20.0 * axis, -axis, t, 0.1, 30.0).surface, Surface::kBlade)
          << "t=" << t << " blade " << k;
      // 60 deg away from every blade: free
      const double off = az + M_PI / 3;
      const Eigen::Vector3d miss = w.hub() + 20.0 * (std::cos(off) * up + std::sin(off) * left);
      EXPECT_EQ(w.cast(miss + 20.0 * axis, -axis, t, 0.1, 30.0).surface, Surface::kNone);
    }
  }
}

TEST(Geometry, BladeChordTapersFromRootToTip) {
  turbine_sim::Scenario s = quietScenario();
  s.turbine.blade_pitch_deg = 0;  // chord in the disc plane: width seen along the axis = chord
  const World w(s);
  const Eigen::Vector3d axis = w.R_turbine_rotor().col(0), up = w.R_turbine_rotor().col(2);
  const Eigen::Vector3d right = w.R_turbine_rotor().col(1);
  // Blade 0 points up; its chord runs along -right..+right (tangential), 30 % ahead of the axis
  // (direction of motion at the top = +right).
  for (const double r : {5.0, 15.0, 28.0}) {
    const double chord = 3.0 + (1.0 - 3.0) * (r - 1.5) / (30 - 1.5);
    auto hits = [&](double c) {
      const Eigen::Vector3d q = w.hub() + r * up + c * right;
      return w.cast(q + 10 * axis, -axis, 0, 0.1, 20).surface == Surface::kBlade;
    };
    EXPECT_TRUE(hits(0.3 * chord - 0.01)) << r;
    EXPECT_FALSE(hits(0.3 * chord + 0.01)) << r;
    EXPECT_TRUE(hits(-0.7 * chord + 0.01)) << r;
    EXPECT_FALSE(hits(-0.7 * chord - 0.01)) << r;
  }
}

TEST(Geometry, GroundOnSlopeAtKnownRange) {
  turbine_sim::Scenario s = quietScenario();
  s.ground.slope_deg = 10;
  s.ground.slope_direction_deg = 0;  // uphill toward +x
  const World w(s);
  const double g = std::tan(10 * kDeg);
  EXPECT_NEAR(w.groundHeight(30, 5), g * 30, 1e-12);
  // Straight down.
  turbine_sim::Hit h = w.cast(Eigen::Vector3d(30, 5, 50), Eigen::Vector3d(0, 0, -1), 0, 0.1, 200);
  ASSERT_EQ(h.surface, Surface::kGround);
  EXPECT_NEAR(h.range_m, 50 - g * 30, 1e-9);
  // Oblique 45 deg down toward +x from (-50, 0, 20): 20 - u = g (-50 + u), s = u sqrt(2).
  const double u = (20 + 50 * g) / (1 + g);
  h = w.cast(Eigen::Vector3d(-50, 0, 20), Eigen::Vector3d(1, 0, -1).normalized(), 0, 0.1, 200);
  ASSERT_EQ(h.surface, Surface::kGround);
  EXPECT_NEAR(h.range_m, u * std::sqrt(2.0), 1e-9);
  // Slope direction 90 deg: uphill toward +y.
  s.ground.slope_direction_deg = 90;
  EXPECT_NEAR(World(s).groundHeight(3, 20), g * 20, 1e-12);
}

TEST(Geometry, RoughGroundHitLiesOnTheSurfaceEvenAtGrazingAngles) {
  turbine_sim::Scenario s = quietScenario();
  s.ground.roughness_m = 0.25;
  s.ground.roughness_wavelength_m = 3.0;
  s.ground.slope_deg = 5;
  s.ground.slope_direction_deg = 30;
  const World w(s);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const double el = -(0.5 + 0.5 * (i % 60)) * kDeg;  // from grazing to steep
    const double az = 0.37 * i;
    const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const double x0 = 80 + 0.01 * i, y0 = -20;
    const Eigen::Vector3d o(x0, y0, w.groundHeight(x0, y0) + 1.5);
    const turbine_sim::Hit h = w.cast(o, d, 0, 0.1, 500);
    if (h.surface != Surface::kGround) continue;
    ++hits;
    const Eigen::Vector3d p = o + h.range_m * d;
    ASSERT_LT(w.distanceToSurface(Surface::kGround, p, 0), 2e-3) << "ray " << i;
  }
  EXPECT_GT(hits, 1500);
}

TEST(Geometry, ClutterPrimitives) {
  turbine_sim::Scenario s = quietScenario();
  turbine_sim::Mast pole;
  pole.type = "pole";
  pole.x = 60;
  pole.y = 0;
  pole.height = 35;
  pole.diameter = 0.6;
  s.clutter.masts.push_back(pole);
  turbine_sim::Mast lattice;
  lattice.x = -60;
  lattice.y = 10;
  lattice.height = 40;
  s.clutter.masts.push_back(lattice);
  turbine_sim::Building b;
  b.x = 0;
  b.y = 60;
  b.length = 10;
  b.width = 6;
  b.height = 5;
  s.clutter.buildings.push_back(b);
  const World w(s);
  // Pole: 30 m before its axis, radius 0.3.
  turbine_sim::Hit h = w.cast(Eigen::Vector3d(90, 0, 20), Eigen::Vector3d(-1, 0, 0), 0, 0.1, 200);
  ASSERT_EQ(h.surface, Surface::kMast);
  EXPECT_NEAR(h.range_m, 29.7, 1e-9);
  // Pole top at 35 m: a beam at 36 m passes over it and reaches the hub/tower region.
  h = w.cast(Eigen::Vector3d(90, 0, 36), Eigen::Vector3d(-1, 0, 0), 0, 0.1, 60);
  EXPECT_NE(h.surface, Surface::kMast);
  // Building: the long face at y = 60 - 3.
  h = w.cast(Eigen::Vector3d(0, 20, 2), Eigen::Vector3d(0, 1, 0), 0, 0.1, 200);
  ASSERT_EQ(h.surface, Surface::kBuilding);
  EXPECT_NEAR(h.range_m, 37.0, 1e-9);
  // The lattice is mostly see-through: of beams swept across it, some hit members, some pass.
  int mast = 0, through = 0;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d o(-60 + 3, 10 - 1.0 + 0.005 * i, 0.5 + 0.09 * i);
    const turbine_sim::Hit m = w.cast(o, Eigen::Vector3d(-1, 0, 0), 0, 0.1, 6);
    (m.surface == Surface::kMast ? mast : through)++;
  }
  EXPECT_GT(mast, 20);
  EXPECT_GT(through, 100);
}

TEST(Geometry, NacelleYawStartCanBeMovedAtRunTime) {
  // sim_node ~nacelle_yaw_on_request: the start is "never" until ~start_nacelle_yaw says now;
  // rate and total stay the scenario's
  turbine_sim::Scenario s = quietScenario();
  s.turbine.nacelle_yaw_start_s = 10.0;
  s.turbine.nacelle_yaw_rate_deg_s = 1.0;
  s.turbine.nacelle_yaw_total_deg = 20.0;
  World w(s);
  EXPECT_NEAR(w.nacelleYawRad(15.0), 5.0 * kDeg, 1e-12);
  w.setNacelleYawStart(std::numeric_limits<double>::infinity());
  EXPECT_DOUBLE_EQ(w.nacelleYawRad(1e6), 0.0);
  w.setNacelleYawStart(64.0);
  EXPECT_DOUBLE_EQ(w.nacelleYawStart(), 64.0);
  EXPECT_DOUBLE_EQ(w.nacelleYawRad(64.0), 0.0);
  EXPECT_NEAR(w.nacelleYawRad(70.0), 6.0 * kDeg, 1e-12);
  EXPECT_NEAR(w.nacelleYawRad(200.0), 20.0 * kDeg, 1e-12);  // stops at the total
}

TEST(Geometry, NacelleYawTurnsNacelleHubAndRotorAboutTheTowerAxis) {
  turbine_sim::Scenario sc = quietScenario();
  sc.turbine.nacelle_yaw_start_s = 2.0;
  sc.turbine.nacelle_yaw_rate_deg_s = 1.5;
  sc.turbine.nacelle_yaw_total_deg = -30.0;
  const World w(sc);
  EXPECT_DOUBLE_EQ(w.nacelleYawRad(1.0), 0.0);
  EXPECT_NEAR(w.nacelleYawRad(12.0), -15.0 * kDeg, 1e-12);
  EXPECT_NEAR(w.nacelleYawRad(100.0), -30.0 * kDeg, 1e-12);  // stops at the total
  // The hub beam of HubNacelleAndMaxRange, turned with the nacelle: the hub again at 5.5 m less.
  for (const double t : {0.0, 12.0, 100.0}) {
    const double a = w.nacelleYawRad(t);
    const Eigen::Vector3d axis(std::cos(a), std::sin(a), 0);
    turbine_sim::Hit h = w.cast(50 * axis + Eigen::Vector3d(0, 0, 45), -axis, t, 0.1, 200);
    ASSERT_EQ(h.surface, Surface::kHub) << "t " << t;
    EXPECT_NEAR(h.range_m, 50 - 5.5, 1e-9);
    // From behind: the nacelle's back face.
    h = w.cast(-30 * axis + Eigen::Vector3d(0, 0, 45), axis, t, 0.1, 200);
    ASSERT_EQ(h.surface, Surface::kNacelle) << "t " << t;
    EXPECT_NEAR(h.range_m, 22.5, 1e-9);
    EXPECT_NEAR(w.distanceToSurface(Surface::kHub, 5.5 * axis + Eigen::Vector3d(0, 0, 45), t), 0,
                1e-9);
  }
  // The unturned hub beam misses the turned hub (15 deg at 50 m: ~13 m off) and hits the tower.
  const turbine_sim::Hit h =
      w.cast(Eigen::Vector3d(50, 0, 30), Eigen::Vector3d(-1, 0, 0), 100.0, 0.1, 200);
  EXPECT_EQ(h.surface, Surface::kTower);  // the tower is unchanged (symmetric)
}
