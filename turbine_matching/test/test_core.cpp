// gtests of the ROS-free core: synthetic clouds with known transforms, fixed seeds (printed).
#include <gtest/gtest.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include "turbine_matching/pipeline.h"

using namespace turbine_matching;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

/// What a LiDAR in front of the turbine accumulates: the front half of the tower, the swept slab
/// of the rotor (filled by the turning blades), the nacelle's front/top, in the turbine frame.
Cloud syntheticTurbine(const TurbineDimensions& d, std::mt19937& rng, double noise = 0.05,
                       double spacing = 0.5) {
  Cloud c;
  std::normal_distribution<double> n(0, noise);
  std::uniform_real_distribution<double> u(0, 1);
  const double tilt = d.rotor_tilt_deg * M_PI / 180;
  const Eigen::Vector3d axis(std::cos(tilt), 0, std::sin(tilt)), e1(0, 1, 0), e2 = axis.cross(e1);
  const Eigen::Vector3d hub(d.rotor_overhang, 0, d.hub_height);
  const double ztop = d.hub_height - d.nacelle_height / 2;
  for (double z = 0.2; z < ztop; z += spacing)  // tower, front half (facing +x)
    for (double a = -M_PI / 2; a <= M_PI / 2; a += spacing / 1.5) {
      const double r =
          (d.tower_diameter_foot + (d.tower_diameter_top - d.tower_diameter_foot) * z / ztop) / 2;
      c.push_back(pcl::PointXYZ(r * std::cos(a) + n(rng), r * std::sin(a) + n(rng), z + n(rng)));
    }
  // nacelle: front face, bottom and top (the LiDAR below and in front sees these)
  const double nx1 = d.rotor_overhang - 1.5, nx0 = nx1 - d.nacelle_length;
  for (double x = nx0; d.with_nacelle && x <= nx1; x += spacing)
    for (double y = -d.nacelle_width / 2; y <= d.nacelle_width / 2; y += spacing) {
      c.push_back(pcl::PointXYZ(x + n(rng), y + n(rng), ztop + n(rng)));
      c.push_back(pcl::PointXYZ(x + n(rng), y + n(rng), ztop + d.nacelle_height + n(rng)));
    }
  for (double y = -d.nacelle_width / 2; d.with_nacelle && y <= d.nacelle_width / 2; y += spacing)
    for (double z = ztop; z <= ztop + d.nacelle_height; z += spacing)
      c.push_back(pcl::PointXYZ(nx1 + n(rng), y + n(rng), z + n(rng)));
  const int disc_pts = int(M_PI * d.rotor_radius * d.rotor_radius / (spacing * spacing));
  for (int i = 0; i < disc_pts; ++i) {  // swept slab: blade surfaces within +-0.3 m of the plane
    const double r = d.rotor_radius * std::sqrt(u(rng)), phi = 2 * M_PI * u(rng);
    const Eigen::Vector3d p =
        hub + r * (std::cos(phi) * e1 + std::sin(phi) * e2) + (u(rng) - 0.5) * 0.6 * axis;
    c.push_back(pcl::PointXYZ(p.x() + n(rng), p.y() + n(rng), p.z() + n(rng)));
  }
  return c;
}

Cloud transformed(const Cloud& in, const Pose4D& T) {
  Cloud out;
  const Eigen::Isometry3f M = T.isometry().cast<float>();
  for (const auto& p : in) {
    const Eigen::Vector3f q = M * p.getVector3fMap();
    out.push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  return out;
}

void addGround(Cloud* c, double cx, double cy, double z0, double slope_deg, double roughness,
               double half, std::mt19937& rng, double spacing = 0.5) {
  std::normal_distribution<double> n(0, roughness);
  const double g = std::tan(slope_deg * M_PI / 180);
  for (double x = -half; x <= half; x += spacing)
    for (double y = -half; y <= half; y += spacing)
      c->push_back(pcl::PointXYZ(cx + x, cy + y, z0 + g * x + n(rng)));
}

void addMast(Cloud* c, double x, double y, double z0, double height, std::mt19937& rng) {
  std::normal_distribution<double> n(0, 0.05);
  for (double z = 0.3; z < height; z += 0.3)
    for (int k = 0; k < 8; ++k) {
      const double a = k * M_PI / 4;
      c->push_back(
          pcl::PointXYZ(x + 0.8 * std::cos(a) + n(rng), y + 0.8 * std::sin(a) + n(rng), z0 + z));
    }
}

MatcherConfig matcherConfig() {
  MatcherConfig c;
  return c;
}

}  // namespace

// ------------------------------------------------------------------ 4-DoF estimator
TEST(Estimator4Dof, RecoversKnownTransformsExactly) {
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-50, 50), yaw(-M_PI, M_PI);
    Pose4D T{u(rng), u(rng), u(rng) / 5, yaw(rng)};
    std::vector<Eigen::Vector3d> src, dst;
    for (int i = 0; i < 100; ++i) {
      src.emplace_back(u(rng), u(rng), u(rng));
      dst.push_back(T.isometry() * src.back());
    }
    Pose4D est;
    ASSERT_TRUE(estimateRigid4Dof(src, dst, &est));
    EXPECT_NEAR(est.x, T.x, 1e-9);
    EXPECT_NEAR(est.y, T.y, 1e-9);
    EXPECT_NEAR(est.z, T.z, 1e-9);
    EXPECT_NEAR(angleDiff(est.yaw, T.yaw), 0, 1e-12);
  }
}

TEST(Estimator4Dof, NeverIntroducesRollOrPitch) {
  // Target rolled by 10 deg: the best 4-DoF fit keeps the z axis exactly vertical.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-20, 20);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(0.17, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  std::vector<Eigen::Vector3d> src, dst;
  for (int i = 0; i < 200; ++i) {
    src.emplace_back(u(rng), u(rng), u(rng));
    dst.push_back(T * src.back());
  }
  Pose4D est;
  ASSERT_TRUE(estimateRigid4Dof(src, dst, &est));
  const Eigen::Matrix3d R = est.isometry().linear();
  EXPECT_NEAR((R * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-15);
  EXPECT_NEAR(angleDiff(est.yaw, 0.7), 0, 0.05);  // the yaw is still found
}

TEST(Estimator4Dof, RejectsDegenerateInput) {
  Pose4D est;
  EXPECT_FALSE(estimateRigid4Dof({}, {}, &est));
  EXPECT_FALSE(estimateRigid4Dof({{0, 0, 0}}, {{1, 1, 1}}, &est));
  // all points on a vertical line: yaw unobservable
  EXPECT_FALSE(estimateRigid4Dof({{1, 1, 0}, {1, 1, 5}}, {{2, 2, 0}, {2, 2, 5}}, &est));
}

TEST(Pose4D, ComposeInverseRoundTrip) {
  const Pose4D a{3, -2, 1, 0.8}, b{-1, 5, 2, -2.5};
  const Pose4D c = a.compose(b).compose(b.inverse());
  EXPECT_NEAR(c.x, a.x, 1e-12);
  EXPECT_NEAR(c.y, a.y, 1e-12);
  EXPECT_NEAR(c.z, a.z, 1e-12);
  EXPECT_NEAR(angleDiff(c.yaw, a.yaw), 0, 1e-12);
  const Eigen::Isometry3d M = a.isometry() * b.isometry();
  const Pose4D m = Pose4D::fromIsometry(M);
  EXPECT_NEAR(m.x, a.compose(b).x, 1e-12);
  EXPECT_NEAR(angleDiff(m.yaw, a.compose(b).yaw), 0, 1e-12);
}

// ------------------------------------------------------------------ exact nearest
TEST(ExactNearest, GivesTheKdTreesDistanceNearTheModelAndDefersFarQueries) {
  // The matcher's scores use ExactNearest where it answers: it must give the kd-tree's squared
  // distance bit for bit (and its point, or an equidistant one), and refuse what it cannot bound.
  TurbineMatcher matcher{MatcherConfig()};
  Icp4Dof icp(matcher.model(), IcpConfig());
  const auto& model = *matcher.model();
  const std::uint32_t seed = 31;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, model.size() - 1);
  std::normal_distribution<float> n(0.f, 0.4f);
  std::uniform_real_distribution<float> u(-60.f, 90.f);
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  int answered = 0, deferred = 0, other_point = 0;
  for (int k = 0; k < 20000; ++k) {
    Eigen::Vector3f q;
    if (k % 4 == 3) {
      q = Eigen::Vector3f(u(rng), u(rng), u(rng));  // anywhere, mostly far from the model
    } else {
      q = model[pick(rng)].getVector3fMap() + Eigen::Vector3f(n(rng), n(rng), n(rng));
    }
    int i = -1;
    float sq = -1;
    pcl::PointXYZL p;
    p.x = q.x();
    p.y = q.y();
    p.z = q.z();
    ASSERT_EQ(icp.tree().nearestKSearch(p, 1, idx, d2), 1);
    if (!icp.exact().nearest(q, &i, &sq)) {
      ++deferred;
      EXPECT_GT(d2[0], 0.f);
      continue;
    }
    ++answered;
    ASSERT_EQ(sq, d2[0]) << "query " << k << " (" << q.transpose() << "): " << sq
                         << " vs the kd-tree's " << d2[0];
    if (i != idx[0]) ++other_point;
  }
  EXPECT_GT(answered, 14000) << answered << " answered, " << deferred << " deferred";
  EXPECT_GT(deferred, 500) << "no far query was deferred to the kd-tree";
  EXPECT_LT(other_point, 200) << other_point << " equidistant points chosen instead";
}

// ------------------------------------------------------------------ ICP
TEST(Icp4Dof, ConvergesFromOffsetGuessAndSurfaceRefinementCentresTheSlab) {
  // Volumetric ICP alone captures the pose but leaves the thin swept slab free to tilt inside the
  // 2 m model disc (yaw slack ~1 deg) and z free along the rim; the surface refinement removes the
  // yaw slack; z is fixed by the ground in the matcher (tested below).
  TurbineDimensions d;
  TurbineMatcher matcher{MatcherConfig()};
  Icp4Dof icp(matcher.model(), IcpConfig());
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    Cloud scene = syntheticTurbine(d, rng);
    const Pose4D T_world_turbine{120.0 * seed, -40.0, 3.0, 0.4 * seed};
    Cloud world = transformed(scene, T_world_turbine), thin;
    thinCloud(world, 1.0, 3000, &thin);
    Pose4D guess = T_world_turbine;
    guess.x += 3;
    guess.y -= 2;
    guess.z += 1;
    guess.yaw += 25 * M_PI / 180;
    const Pose4D T_model_world = icp.align(thin, guess.inverse());
    const Pose4D T = T_model_world.inverse();
    EXPECT_NEAR(T.x, T_world_turbine.x, 0.3);
    EXPECT_NEAR(T.y, T_world_turbine.y, 0.3);
    EXPECT_NEAR(T.z, T_world_turbine.z, 1.0);
    EXPECT_LT(angleDiff(T.yaw, T_world_turbine.yaw) * 180 / M_PI, 2.5);
    EXPECT_LT(icp.fitness(thin, T_model_world, 1.0), 0.1);
    const Pose4D R = matcher.refineOnSurfaces(thin, T_model_world, 20).inverse();
    EXPECT_NEAR(R.x, T_world_turbine.x, 0.15);
    EXPECT_NEAR(R.y, T_world_turbine.y, 0.15);
    EXPECT_LT(angleDiff(R.yaw, T_world_turbine.yaw) * 180 / M_PI, 0.3);
  }
}

// ------------------------------------------------------------------ voxel map
TEST(VoxelMap, MatchesVoxelGridSemantics) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-20, 20);
  Cloud c;
  for (int i = 0; i < 20000; ++i) c.push_back(pcl::PointXYZ(u(rng), u(rng), u(rng) / 4));
  VoxelMapConfig cfg;
  cfg.leaf_size_m = 1.0;
  cfg.max_points_per_voxel = 1000000;
  VoxelMap map(cfg);
  map.insertWorldPoints(c);
  Cloud ours, theirs;
  map.extract(&ours);
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(c.makeShared());
  vg.setLeafSize(1.0f, 1.0f, 1.0f);
  vg.filter(theirs);
  ASSERT_EQ(ours.size(), theirs.size());
  // same centroids (as sets, rounded to 1 mm)
  auto key = [](const pcl::PointXYZ& p) {
    return std::make_tuple(std::lround(p.x * 1000), std::lround(p.y * 1000),
                           std::lround(p.z * 1000));
  };
  std::set<std::tuple<long, long, long>> a, b;
  for (const auto& p : ours) a.insert(key(p));
  for (const auto& p : theirs) b.insert(key(p));
  std::size_t common = 0;
  for (const auto& k : a) common += b.count(k);
  EXPECT_GT(double(common) / double(a.size()), 0.99);
}

TEST(VoxelMap, NoOverflowWherePclVoxelGridPassesThrough) {
  // 4 km x 4 km x 100 m at 1 cm: ~1.6e15 voxels, far beyond int32. PCL's VoxelGrid then warns and
  // returns the input unfiltered; the hash map has no such limit.
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0, 4000);
  Cloud c;
  for (int i = 0; i < 5000; ++i) {
    // voxel centres, so the 4 points of a voxel stay inside it
    auto centre = [](float v) { return (std::floor(v * 100.f) + 0.5f) / 100.f; };
    const float x = centre(u(rng)), y = centre(u(rng)), z = centre(u(rng) / 40);
    for (int k = 0; k < 4; ++k)
      c.push_back(pcl::PointXYZ(x + 0.001f * float(k - 2), y, z));  // 4 per voxel
  }
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(c.makeShared());
  vg.setLeafSize(0.01f, 0.01f, 0.01f);
  Cloud theirs;
  vg.filter(theirs);
  EXPECT_EQ(theirs.size(), c.size())
      << "PCL behaviour changed: VoxelGrid now filters overflowing grids";
  VoxelMapConfig cfg;
  cfg.leaf_size_m = 0.01;
  cfg.max_distance_m = 1e6;
  VoxelMap map(cfg);
  map.insertWorldPoints(c);
  EXPECT_LE(map.size(), 5000u + 50u);
  EXPECT_GE(map.size(), 5000u - 50u);
}

TEST(VoxelMap, PointsOutsideKeyRangeAreCountedNotWrapped) {
  VoxelMapConfig cfg;
  cfg.leaf_size_m = 0.01;  // key range +-2^20 cm = +-10.5 km
  VoxelMap map(cfg);
  Cloud c;
  c.push_back(pcl::PointXYZ(5, 5, 5));
  c.push_back(pcl::PointXYZ(20000, 5, 5));
  ScanInput in;
  in.points = &c;
  const ScanStats st = map.insertScan(in, ScanFilterConfig{0.0, 1e9});
  EXPECT_EQ(st.inserted, 1u);
  EXPECT_EQ(st.out_of_map, 1u);
  EXPECT_EQ(map.size(), 1u);
}

TEST(VoxelMap, StaysBoundedOverALongFlight) {
  // 10 minutes at 10 Hz: the UAV flies a 200 m loop; every scan sees 1000 new random points.
  VoxelMapConfig cfg;
  cfg.max_voxels = 30000;
  cfg.max_distance_m = 80;
  VoxelMap map(cfg);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-60, 60);
  std::size_t size_at_half = 0;
  for (int s = 0; s < 6000; ++s) {
    const float a = float(s) / 6000.f * 6.283f * 3;
    const Eigen::Vector3f pos(200 * std::cos(a), 200 * std::sin(a), 30);
    Cloud scan;
    for (int i = 0; i < 1000; ++i) scan.push_back(pcl::PointXYZ(u(rng), u(rng), u(rng) / 3));
    ScanInput in;
    in.points = &scan;
    in.T_world_sensor_start.translation() = pos;
    map.insertScan(in, ScanFilterConfig());
    ASSERT_LE(map.size(), cfg.max_voxels) << "scan " << s;
    if (s == 3000) size_at_half = map.size();
  }
  EXPECT_LE(map.size(), size_at_half * 11 / 10 + 100);
  EXPECT_LT(map.memoryBytes(), 10u << 20);
}

TEST(VoxelMap, DropsInvalidZeroOutOfRangeAndSelfPoints) {
  Cloud c;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  c.push_back(pcl::PointXYZ(nan, 1, 1));
  c.push_back(pcl::PointXYZ(0, 0, 0));       // Ouster no-return
  c.push_back(pcl::PointXYZ(0.5, 0, 0));     // closer than min range
  c.push_back(pcl::PointXYZ(500, 0, 0));     // beyond max range
  c.push_back(pcl::PointXYZ(1.1, 0, -0.6));  // inside the self box once in the body frame
  c.push_back(pcl::PointXYZ(10, 0, 0));
  VoxelMap map;
  ScanInput in;
  in.points = &c;
  in.T_body_sensor.translation() = Eigen::Vector3f(-0.8f, 0, 0.5f);
  ScanFilterConfig f;
  const ScanStats st = map.insertScan(in, f);
  EXPECT_EQ(st.invalid_points, 2u);
  EXPECT_EQ(st.range_rejected, 2u);
  EXPECT_EQ(st.self_rejected, 1u);
  EXPECT_EQ(st.inserted, 1u);
  // an empty scan and a null scan do nothing
  Cloud empty;
  in.points = &empty;
  EXPECT_EQ(map.insertScan(in, f).inserted, 0u);
  in.points = nullptr;
  EXPECT_EQ(map.insertScan(in, f).inserted, 0u);
}

TEST(VoxelMap, DeskewUsesPerPointTime) {
  // The sensor moves 1 m along x during the scan; a point at the same sensor coordinates fired
  // at the end of the scan lands 1 m further in world.
  Cloud c;
  c.push_back(pcl::PointXYZ(10, 0, 0));
  c.push_back(pcl::PointXYZ(10, 0, 0));
  std::vector<float> t{0.0f, 0.0999f};
  VoxelMapConfig cfg;
  cfg.leaf_size_m = 0.1;
  VoxelMap map(cfg);
  ScanInput in;
  in.points = &c;
  in.point_time_s = &t;
  in.T_world_sensor_end.translation() = Eigen::Vector3f(1, 0, 0);
  in.time_start_s = 0.0f;
  in.time_end_s = 0.1f;
  map.insertScan(in, ScanFilterConfig());
  Cloud out;
  map.extract(&out);
  ASSERT_EQ(out.size(), 2u);
  const float xa = std::min(out[0].x, out[1].x), xb = std::max(out[0].x, out[1].x);
  EXPECT_NEAR(xa, 10.0, 0.05);
  EXPECT_NEAR(xb, 11.0, 0.05);
}

// ------------------------------------------------------------------ ground
TEST(Ground, RemovesSlopedRoughGroundKeepsTower) {
  for (double slope : {0.0, 8.0, 15.0}) {
    SCOPED_TRACE("slope " + std::to_string(slope) + " deg, seed 21");
    std::mt19937 rng(21);
    Cloud c;
    addGround(&c, 0, 0, 2.0, slope, 0.08, 60, rng);
    const std::size_t n_ground = c.size();
    const double g = std::tan(slope * M_PI / 180);
    for (double z = 0.0; z < 40; z += 0.5)  // a pole standing on the slope at x = 10
      for (int k = 0; k < 6; ++k)
        c.push_back(pcl::PointXYZ(10 + std::cos(k), std::sin(k), 2.0 + g * 10 + z));
    Cloud above, ground;
    const GroundPlane p = removeGround(c, GroundRemovalConfig(), &above, &ground);
    ASSERT_TRUE(p.found);
    EXPECT_NEAR(p.slopeDeg(), slope, 1.0);
    EXPECT_GT(double(ground.size()), 0.99 * double(n_ground));
    // everything of the pole above 1 m stays
    std::size_t pole_kept = 0;
    for (const auto& q : above) pole_kept += q.x > 8;
    EXPECT_GE(pole_kept, std::size_t(6 * (40 - 1.0) / 0.5));
  }
}

TEST(Ground, AWallIsNeverTheGround) {
  std::mt19937 rng(4);
  Cloud c;
  addGround(&c, 0, 0, 0, 0, 0.05, 20, rng, 1.0);  // 1681 ground points
  for (double y = -40; y <= 40; y += 0.5)         // a bigger vertical wall
    for (double z = 0; z < 30; z += 0.5) c.push_back(pcl::PointXYZ(30, y, z));
  Cloud above;
  const GroundPlane p = removeGround(c, GroundRemovalConfig(), &above);
  ASSERT_TRUE(p.found);
  EXPECT_LT(p.slopeDeg(), 2.0);
}

TEST(Ground, NoPlaneRemovesNothing) {
  Cloud c, above;
  const GroundPlane p = removeGround(c, GroundRemovalConfig(), &above);
  EXPECT_FALSE(p.found);
  EXPECT_TRUE(above.empty());
  for (int i = 0; i < 50; ++i) c.push_back(pcl::PointXYZ(0, 0, float(i)));  // a vertical line only
  removeGround(c, GroundRemovalConfig(), &above);
  EXPECT_EQ(above.size(), c.size());
}

// ------------------------------------------------------------------ clustering
TEST(Clustering, SamePartitionAsPclEuclideanClusterExtraction) {
  std::mt19937 rng(9);
  std::normal_distribution<float> n(0, 1.2f);
  std::uniform_real_distribution<float> u(-80, 80);
  Cloud c;
  for (int b = 0; b < 25; ++b) {
    const float cx = u(rng), cy = u(rng), cz = u(rng) / 4;
    const int k = 30 + b * 20;
    for (int i = 0; i < k; ++i) c.push_back(pcl::PointXYZ(cx + n(rng), cy + n(rng), cz + n(rng)));
  }
  ClusteringConfig cfg;
  cfg.tolerance_m = 1.0;
  cfg.min_points = 10;
  const auto ours = euclideanClusters(c, cfg);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  ec.setClusterTolerance(1.0);
  ec.setMinClusterSize(10);
  ec.setMaxClusterSize(1000000);
  ec.setSearchMethod(tree);
  ec.setInputCloud(c.makeShared());
  std::vector<pcl::PointIndices> theirs;
  ec.extract(theirs);
  ASSERT_EQ(ours.size(), theirs.size());
  std::set<std::set<int>> a, b;
  for (const auto& cl : ours) a.insert(std::set<int>(cl.begin(), cl.end()));
  for (const auto& cl : theirs) b.insert(std::set<int>(cl.indices.begin(), cl.indices.end()));
  EXPECT_TRUE(a == b);
}

TEST(Clustering, EmptyAndNanInput) {
  Cloud c;
  EXPECT_TRUE(euclideanClusters(c, ClusteringConfig()).empty());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < 100; ++i) c.push_back(pcl::PointXYZ(nan, nan, nan));
  EXPECT_TRUE(euclideanClusters(c, ClusteringConfig()).empty());
}

// ------------------------------------------------------------------ matcher
namespace {
struct Scene {
  Cloud cloud, ground;
  std::vector<std::vector<int>> clusters;
};
Scene segment(const Cloud& world) {
  Scene s;
  removeGround(world, GroundRemovalConfig(), &s.cloud, &s.ground);
  s.clusters = euclideanClusters(s.cloud, ClusteringConfig());
  return s;
}
}  // namespace

TEST(Matcher, FindsTheTurbineAmongClutterFromAnyYaw) {
  TurbineDimensions d;
  TurbineMatcher matcher(matcherConfig());
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
    const Pose4D truth{50.0 + seed, -30.0, 1.5, yaw(rng)};
    Cloud world = transformed(syntheticTurbine(d, rng), truth);
    addGround(&world, truth.x, truth.y, truth.z, 0, 0.05, 70, rng, 0.7);
    addMast(&world, truth.x + 60, truth.y + 20, truth.z, 45, rng);  // a distractor mast
    const Scene s = segment(world);
    ASSERT_GE(s.clusters.size(), 2u);
    matcher.reset();
    Evaluation ev;
    for (int k = 0; k < 3; ++k) ev = matcher.evaluate(s.cloud, s.clusters, &s.ground);
    ASSERT_TRUE(ev.accepted) << ev.status << " best x " << ev.best.T_world_turbine.x << " y "
                             << ev.best.T_world_turbine.y << " z " << ev.best.T_world_turbine.z
                             << " yaw " << ev.best.T_world_turbine.yaw << " truth " << truth.x
                             << " " << truth.y << " " << truth.z << " " << truth.yaw << " score "
                             << ev.best.score_m2;
    EXPECT_NEAR(ev.T_world_turbine.x, truth.x, 0.3);
    EXPECT_NEAR(ev.T_world_turbine.y, truth.y, 0.3);
    EXPECT_NEAR(ev.T_world_turbine.z, truth.z, 0.15);
    EXPECT_TRUE(ev.best.z_from_ground);
    EXPECT_LT(angleDiff(ev.T_world_turbine.yaw, truth.yaw) * 180 / M_PI,
              0.5);  // front/back resolved
    EXPECT_LT(ev.best.score_m2, 0.2);
    EXPECT_GT(ev.best.flipped_score_m2 - ev.best.score_m2, 0.05);
  }
}

TEST(Matcher, FindsATurbineSplitIntoTowerAndRotorClusters) {
  // No nacelle returns: tower and rotor are separate clusters (gap > tolerance); the merged
  // candidate must still be found.
  TurbineDimensions d;
  d.with_nacelle = false;
  TurbineMatcher matcher(matcherConfig());
  std::mt19937 rng(31);
  const Pose4D truth{-20, 35, 0.5, 2.0};
  Cloud world = transformed(syntheticTurbine(d, rng), truth);
  addGround(&world, truth.x, truth.y, truth.z, 0, 0.05, 60, rng, 0.7);
  const Scene s = segment(world);
  ASSERT_GE(s.clusters.size(), 2u) << "seed 31: the scene should split";
  Evaluation ev;
  for (int k = 0; k < 3; ++k) ev = matcher.evaluate(s.cloud, s.clusters, &s.ground);
  ASSERT_TRUE(ev.accepted) << ev.status;
  EXPECT_GE(ev.best.cluster_indices.size(), 2u);
  EXPECT_NEAR(std::hypot(ev.T_world_turbine.x - truth.x, ev.T_world_turbine.y - truth.y), 0, 0.3);
  EXPECT_LT(angleDiff(ev.T_world_turbine.yaw, truth.yaw) * 180 / M_PI, 0.5);
}

TEST(Matcher, NeverAcceptsAMastOrATreeAlone) {
  TurbineMatcher matcher(matcherConfig());
  std::mt19937 rng(17);
  Cloud world;
  addGround(&world, 0, 0, 0, 0, 0.05, 80, rng, 0.7);
  addMast(&world, 10, 10, 0, 48, rng);
  addMast(&world, -30, 25, 0, 35, rng);
  std::normal_distribution<float> n(0, 2.5f);
  for (int i = 0; i < 3000; ++i)
    world.push_back(pcl::PointXYZ(40 + n(rng), -20 + n(rng), 8 + n(rng)));  // a tree
  const Scene s = segment(world);
  for (int k = 0; k < 6; ++k) {
    const Evaluation ev = matcher.evaluate(s.cloud, s.clusters, &s.ground);
    EXPECT_FALSE(ev.accepted) << ev.status;
    EXPECT_FALSE(ev.best.plausible) << "score " << ev.best.score_m2;
  }
}

TEST(NearestGrid, AgreesWithTheKdTree) {
  TurbineMatcher matcher{MatcherConfig()};
  const auto& model = *matcher.model();
  NearestGrid grid(model, 7.0);
  pcl::KdTreeFLANN<pcl::PointXYZL> tree;
  tree.setInputCloud(matcher.model());
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> ux(-12, 12), uy(-35, 35), uz(-5, 80);
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  double worst = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3f q(ux(rng), uy(rng), uz(rng));
    const int g = grid.nearest(q);
    ASSERT_GE(g, 0);
    pcl::PointXYZL qq;
    qq.getVector3fMap() = q;
    tree.nearestKSearch(qq, 1, idx, d2);
    const double excess = (model[g].getVector3fMap() - q).norm() - std::sqrt(d2[0]);
    worst = std::max(worst, excess);
  }
  // Approximate NN: the site nearest to the cell centre is within one cell diagonal of the exact
  // answer; the two-pass propagation adds a little (measured 0.53 m vs 0.50 m at 0.29 m cells).
  EXPECT_LE(worst, 1.25 * grid.resolution() * std::sqrt(3.0));
  EXPECT_EQ(grid.nearest(Eigen::Vector3f(1000, 0, 0)), -1);
}

TEST(Matcher, NeedsStableConsecutiveEvaluations) {
  TurbineDimensions d;
  MatcherConfig cfg = matcherConfig();
  TurbineMatcher matcher(cfg);
  std::mt19937 rng(2);
  const Pose4D truth{10, 20, 0, 0.3};
  Cloud world = transformed(syntheticTurbine(d, rng), truth);
  addGround(&world, truth.x, truth.y, truth.z, 0, 0.05, 60, rng, 0.7);
  const Scene s = segment(world);
  for (int k = 1; k <= cfg.stable_evaluations; ++k) {
    const Evaluation ev = matcher.evaluate(s.cloud, s.clusters, &s.ground);
    EXPECT_EQ(ev.accepted, k >= cfg.stable_evaluations) << "evaluation " << k << ": " << ev.status;
  }
  matcher.reset();
  EXPECT_FALSE(matcher.accepted());
  // empty input: no crash, nothing accepted
  const Evaluation ev = matcher.evaluate(Cloud(), {});
  EXPECT_FALSE(ev.accepted);
  EXPECT_FALSE(ev.have_match);
}

// ------------------------------------------------------------------ configuration
TEST(Config, InvalidValuesAreRejectedWithTheirNames) {
  PipelineConfig c;
  EXPECT_EQ(validate(c), "");
  c.registration.map.leaf_size_m = 0;
  c.registration.filter.max_range_m = 0.5;
  c.ground.max_slope_deg = 80;
  c.clustering.tolerance_m = -1;
  c.matcher.turbine.rotor_radius = 60;  // above the 45 m hub: blades would hit the ground
  c.matcher.stable_evaluations = 0;
  const std::string e = validate(c);
  for (const char* name : {"leaf_size_m", "max_range_m", "max_slope_deg", "tolerance_m",
                           "rotor_radius", "stable_evaluations"})
    EXPECT_NE(e.find(name), std::string::npos) << name << " not named in: " << e;
}

TEST(Pipeline, TimeJumpBackwardsResets) {
  PipelineConfig cfg;
  Pipeline p(cfg);
  Cloud c;
  for (int i = 0; i < 100; ++i) c.push_back(pcl::PointXYZ(10.f + float(i) * 0.5f, 0, 0));
  ScanInput in;
  in.points = &c;
  EXPECT_TRUE(p.addScan(in, 100.0));
  EXPECT_TRUE(p.addScan(in, 100.1));
  EXPECT_GT(p.map().size(), 0u);
  EXPECT_FALSE(p.addScan(in, 50.0));  // bag loop
  EXPECT_EQ(p.map().scans(), 1u);
  PipelineResult r;
  p.evaluate(50.0, &r);  // tiny map: runs, finds nothing
  EXPECT_FALSE(r.evaluation.accepted);
}

// ------------------------------------------------------------------ match states (CONTRACTS 8.2)
namespace {
Scene turbineScene(const Pose4D& truth, std::uint32_t seed, double noise = 0.05) {
  TurbineDimensions d;
  std::mt19937 rng(seed);
  Cloud world = transformed(syntheticTurbine(d, rng, noise), truth);
  addGround(&world, truth.x, truth.y, truth.z, 0, 0.05, 60, rng, 0.7);
  return segment(world);
}
Scene groundOnly(std::uint32_t seed) {
  std::mt19937 rng(seed);
  Cloud world;
  addGround(&world, 10, 20, 0, 0, 0.05, 60, rng, 0.7);
  return segment(world);
}
}  // namespace

TEST(States, SearchingCandidateTrackingWithTheEvidenceStamp) {
  SCOPED_TRACE("seed 2");
  MatcherConfig cfg = matcherConfig();
  TurbineMatcher matcher(cfg);
  EXPECT_EQ(matcher.state(), MatchState::kSearching);
  const Scene none = groundOnly(2);
  Evaluation ev = matcher.evaluate(none.cloud, none.clusters, &none.ground, 100.0);
  EXPECT_EQ(ev.state, MatchState::kSearching) << ev.status;
  const Pose4D truth{10, 20, 0, 0.3};
  const Scene s = turbineScene(truth, 2);
  for (int k = 1; k <= cfg.stable_evaluations; ++k) {
    ev = matcher.evaluate(s.cloud, s.clusters, &s.ground, 100.0 + k);
    const MatchState want =
        k < cfg.stable_evaluations ? MatchState::kCandidate : MatchState::kTracking;
    EXPECT_EQ(ev.state, want) << "evaluation " << k << ": " << ev.status;
    EXPECT_EQ(ev.accepted, isAccepted(ev.state));
  }
  EXPECT_TRUE(ev.new_evidence);
  EXPECT_DOUBLE_EQ(ev.evidence_stamp_s, 100.0 + cfg.stable_evaluations);
  EXPECT_DOUBLE_EQ(matcher.evidenceAge(), 0.0);
  matcher.noteScan(104.5);  // newer scans reach the map: the evidence ages
  EXPECT_NEAR(matcher.evidenceAge(), 104.5 - (100.0 + cfg.stable_evaluations), 1e-9);
  ev = matcher.evaluate(s.cloud, s.clusters, &s.ground, 105.0);
  EXPECT_EQ(ev.state, MatchState::kTracking);
  EXPECT_DOUBLE_EQ(ev.evidence_stamp_s, 105.0);
  EXPECT_STREQ(toString(MatchState::kStale), "STALE");
}

TEST(States, ScanGapIsLostThenTheWholeMapIsSearchedAgain) {
  SCOPED_TRACE("seed 3");
  MatcherConfig cfg = matcherConfig();
  TurbineMatcher matcher(cfg);
  const Pose4D truth{-15, 40, 1, -2.0};
  const Scene s = turbineScene(truth, 3);
  for (int k = 1; k <= cfg.stable_evaluations; ++k)
    matcher.evaluate(s.cloud, s.clusters, &s.ground, 10.0 + k);
  ASSERT_EQ(matcher.state(), MatchState::kTracking);
  matcher.noteScan(13.1);
  EXPECT_FALSE(matcher.checkClock(13.1 + cfg.max_scan_gap_s - 0.05));
  EXPECT_EQ(matcher.state(), MatchState::kTracking);
  EXPECT_TRUE(matcher.checkClock(13.1 + cfg.max_scan_gap_s + 0.05));
  EXPECT_EQ(matcher.state(), MatchState::kLost);
  EXPECT_EQ(matcher.lostReason(), LostReason::kScanGap);
  EXPECT_FALSE(matcher.accepted());
  // Scans again: a new acceptance needs stable_evaluations evaluations of the whole map.
  for (int k = 1; k <= cfg.stable_evaluations; ++k) {
    const Evaluation ev = matcher.evaluate(s.cloud, s.clusters, &s.ground, 20.0 + k);
    EXPECT_TRUE(ev.searched_globally);
    EXPECT_EQ(ev.accepted, k == cfg.stable_evaluations) << ev.status;
  }
  EXPECT_EQ(matcher.state(), MatchState::kTracking);
  EXPECT_EQ(matcher.lostReason(), LostReason::kNone);
}

TEST(States, StaleThenLostWhenReverificationKeepsFailing) {
  SCOPED_TRACE("seed 4");
  MatcherConfig cfg = matcherConfig();
  TurbineMatcher matcher(cfg);
  const Pose4D truth{30, -10, 0.5, 1.0};
  const Scene s = turbineScene(truth, 4), none = groundOnly(4);
  for (int k = 1; k <= cfg.stable_evaluations; ++k)
    matcher.evaluate(s.cloud, s.clusters, &s.ground, double(k));
  ASSERT_EQ(matcher.state(), MatchState::kTracking);
  const double evidence = matcher.evidenceStamp();
  // The turbine is gone from the map (re-verification fails): accepted, the evidence ages ...
  Evaluation ev = matcher.evaluate(none.cloud, none.clusters, &none.ground, evidence + 1.0);
  EXPECT_EQ(ev.state, MatchState::kTracking) << ev.status;
  EXPECT_FALSE(ev.new_evidence);
  ev =
      matcher.evaluate(none.cloud, none.clusters, &none.ground, evidence + cfg.stale_after_s + 0.5);
  EXPECT_EQ(ev.state, MatchState::kStale) << ev.status;
  EXPECT_TRUE(ev.accepted);
  EXPECT_DOUBLE_EQ(ev.evidence_stamp_s, evidence);
  // ... and the lost_after_evaluations-th failure drops it.
  ev =
      matcher.evaluate(none.cloud, none.clusters, &none.ground, evidence + cfg.stale_after_s + 1.5);
  EXPECT_EQ(ev.state, MatchState::kLost) << ev.status;
  EXPECT_EQ(ev.lost_reason, LostReason::kVerification);
  EXPECT_FALSE(ev.accepted);
  // Nothing found afterwards: it stays LOST (not SEARCHING) until a candidate appears.
  ev = matcher.evaluate(none.cloud, none.clusters, &none.ground, evidence + 10);
  EXPECT_EQ(ev.state, MatchState::kLost);
  EXPECT_EQ(ev.lost_reason, LostReason::kVerification);
}

TEST(States, AYawingTurbineIsFollowedAndAJumpIsLostThenReacquired) {
  const std::uint32_t seed = 5;
  SCOPED_TRACE("seed " + std::to_string(seed));
  MatcherConfig cfg = matcherConfig();
  TurbineMatcher matcher(cfg);
  Pose4D truth{5, 5, 0, 0.2};
  double t = 0;
  for (int k = 1; k <= cfg.stable_evaluations; ++k) {
    const Scene s = turbineScene(truth, seed + k);
    matcher.evaluate(s.cloud, s.clusters, &s.ground, t += 1.0);
  }
  ASSERT_EQ(matcher.state(), MatchState::kTracking);
  // 3 deg per evaluation (1 s apart): 3 deg/s, above the 2 deg/s of issue 12, for 20 deg.
  for (int k = 0; k < 7; ++k) {
    truth.yaw += 3.0 * M_PI / 180;
    const Scene s = turbineScene(truth, seed + 10 + k);
    const Evaluation ev = matcher.evaluate(s.cloud, s.clusters, &s.ground, t += 1.0);
    ASSERT_EQ(ev.state, MatchState::kTracking) << "step " << k << ": " << ev.status;
    EXPECT_TRUE(ev.new_evidence);
    EXPECT_LT(angleDiff(ev.T_world_turbine.yaw, truth.yaw) * 180 / M_PI, 0.5) << "step " << k;
    EXPECT_LT(std::hypot(ev.T_world_turbine.x - truth.x, ev.T_world_turbine.y - truth.y), 0.3);
  }
  // A 40 deg jump: never a silent TF jump. LOST within lost_after_evaluations evaluations, the
  // accepted pose meanwhile stays the old one; then re-acquired at the new yaw.
  const double old_yaw = matcher.acceptedPose().yaw;
  truth.yaw += 40.0 * M_PI / 180;
  const Scene jumped = turbineScene(truth, seed + 30);
  int evaluations_to_lost = 0;
  for (int k = 1; k <= cfg.lost_after_evaluations && matcher.state() != MatchState::kLost; ++k) {
    const Evaluation ev = matcher.evaluate(jumped.cloud, jumped.clusters, &jumped.ground, t += 1);
    evaluations_to_lost = k;
    if (ev.accepted) {
      EXPECT_LT(angleDiff(ev.T_world_turbine.yaw, old_yaw) * 180 / M_PI, cfg.track_gate_yaw_deg);
    }
  }
  EXPECT_EQ(matcher.state(), MatchState::kLost);
  EXPECT_TRUE(matcher.lostReason() == LostReason::kJump ||
              matcher.lostReason() == LostReason::kVerification)
      << toString(matcher.lostReason());
  std::printf("[seed %u] 40 deg yaw jump: LOST after %d evaluation(s) (%s)\n", seed,
              evaluations_to_lost, toString(matcher.lostReason()));
  Evaluation ev;
  for (int k = 1; k <= cfg.stable_evaluations; ++k)
    ev = matcher.evaluate(jumped.cloud, jumped.clusters, &jumped.ground, t += 1);
  ASSERT_EQ(ev.state, MatchState::kTracking) << ev.status;
  EXPECT_LT(angleDiff(ev.T_world_turbine.yaw, truth.yaw) * 180 / M_PI, 0.5);
}

TEST(States, AYawingNacelleInAnAccumulatedMapIsFollowedFromTheRecentPoints) {
  // The accumulated map keeps every old rotor orientation (a smeared disc); the recent points hold
  // the current one. With rotor_from_recent the track follows the yaw; without, it lags and fails.
  const std::uint32_t seed = 8;
  SCOPED_TRACE("seed " + std::to_string(seed));
  TurbineDimensions d;
  for (const bool from_recent : {true, false}) {
    MatcherConfig cfg = matcherConfig();
    cfg.rotor_from_recent = from_recent;
    TurbineMatcher matcher(cfg);
    std::mt19937 rng(seed);
    Pose4D truth{20, -40, 0, 0.5};
    Cloud map;
    addGround(&map, truth.x, truth.y, truth.z, 0, 0.05, 60, rng, 0.7);
    double t = 0, worst_deg = 0;
    bool lost = false;
    for (int k = 0; k < 3 + 12; ++k) {
      if (k >= 3) truth.yaw += 2.0 * M_PI / 180;  // 2 deg per evaluation (1 s): 24 deg in all
      const Cloud now = transformed(syntheticTurbine(d, rng, 0.05, 0.7), truth);
      map += now;  // the map accumulates every orientation
      Cloud recent = now;
      const Scene s = segment(map);
      const Evaluation ev = matcher.evaluate(s.cloud, s.clusters, &s.ground, t += 1.0, &recent);
      if (k < 3) continue;
      if (!ev.accepted) {
        lost = true;
        continue;
      }
      worst_deg = std::max(worst_deg, angleDiff(ev.T_world_turbine.yaw, truth.yaw) * 180 / M_PI);
    }
    std::printf("[seed %u] rotor_from_recent %d: worst yaw error while accepted %.2f deg, %s\n",
                seed, int(from_recent), worst_deg, lost ? "lost" : "never lost");
    if (from_recent) {
      EXPECT_FALSE(lost);
      EXPECT_LT(worst_deg, 1.0);
    } else {
      EXPECT_TRUE(lost || worst_deg > 2.0) << "the smeared map should not be followed";
    }
  }
}

TEST(States, OdometryDriftIsFollowedInTheCurrentFrame) {
  // The odometry drifts: each evaluation's scans see the turbine 0.13 m further along a line (1.4 m
  // in all, and 0.05 deg of yaw each). The accumulated map holds every drifted copy (its fit sits
  // in the flight-averaged frame); the recent points hold the current one. With
  // track_current_frame the accepted pose follows the current frame; without, it lags by about
  // half the drift history.
  const std::uint32_t seed = 11;
  SCOPED_TRACE("seed " + std::to_string(seed));
  TurbineDimensions d;
  double final_error[2] = {0, 0};
  for (const bool current : {true, false}) {
    MatcherConfig cfg = matcherConfig();
    cfg.track_current_frame = current;
    TurbineMatcher matcher(cfg);
    std::mt19937 rng(seed);
    const Pose4D start{-30, 25, 0, 0.4};
    Cloud map;
    addGround(&map, start.x, start.y, start.z, 0, 0.05, 60, rng, 0.7);
    double t = 0, worst_current = 0;
    Pose4D now = start;
    Evaluation ev;
    for (int k = 0; k < 12; ++k) {
      now.x = start.x + 0.13 * k * std::cos(1.0);  // the apparent pose drifts
      now.y = start.y + 0.13 * k * std::sin(1.0);
      now.yaw = start.yaw + 0.05 * k * M_PI / 180;
      const Cloud scan = transformed(syntheticTurbine(d, rng, 0.05, 0.7), now);
      map += scan;
      Cloud recent = scan;
      const Scene s = segment(map);
      ev = matcher.evaluate(s.cloud, s.clusters, &s.ground, t += 1.0, &recent);
      if (k < cfg.stable_evaluations) continue;
      ASSERT_TRUE(ev.accepted) << "evaluation " << k << ": " << ev.status;
      const double e = std::hypot(ev.T_world_turbine.x - now.x, ev.T_world_turbine.y - now.y);
      if (current) {
        EXPECT_TRUE(ev.current_used) << "evaluation " << k << ": " << ev.current_reason;
        worst_current = std::max(worst_current, e);
      }
    }
    final_error[current ? 0 : 1] =
        std::hypot(ev.T_world_turbine.x - now.x, ev.T_world_turbine.y - now.y);
    std::printf("[seed %u] track_current_frame %d: final error %.3f m (drift history 1.4 m)%s\n",
                seed, int(current), final_error[current ? 0 : 1],
                current ? (", worst " + std::to_string(worst_current) + " m").c_str() : "");
    if (current) {
      EXPECT_LT(worst_current, 0.1);
      EXPECT_LT(angleDiff(ev.T_world_turbine.yaw, now.yaw) * 180 / M_PI, 0.3);
    }
  }
  EXPECT_GT(final_error[1], 0.2) << "the map alone should lag the drift";
  EXPECT_LT(final_error[0], 0.1);
}

TEST(States, AWrongLockIsDroppedAndTheTurbineReacquired) {
  // A decoy (the same shape, rougher: scores worse) is accepted while the turbine is hidden; once
  // the turbine is in the map, the periodic whole-map search finds the clearly better match.
  const std::uint32_t seed = 6;
  SCOPED_TRACE("seed " + std::to_string(seed));
  MatcherConfig cfg = matcherConfig();
  cfg.recheck_every_evaluations = 1;
  TurbineMatcher matcher(cfg);
  TurbineDimensions d;
  std::mt19937 rng(seed);
  const Pose4D decoy{-60, 10, 0, 1.2}, truth{40, -20, 0.3, -0.7};
  Cloud decoy_pts = transformed(syntheticTurbine(d, rng, 0.8), decoy);
  Cloud only_decoy = decoy_pts;
  addGround(&only_decoy, -10, 0, 0, 0, 0.05, 90, rng, 0.9);
  const Scene a = segment(only_decoy);
  Evaluation ev;
  double t = 0;
  for (int k = 1; k <= cfg.stable_evaluations; ++k)
    ev = matcher.evaluate(a.cloud, a.clusters, &a.ground, t += 1);
  ASSERT_EQ(ev.state, MatchState::kTracking) << "the decoy should be accepted: " << ev.status;
  ASSERT_LT(std::hypot(ev.T_world_turbine.x - decoy.x, ev.T_world_turbine.y - decoy.y), 1.0);
  Cloud both = transformed(syntheticTurbine(d, rng, 0.05), truth);
  both += decoy_pts;
  addGround(&both, -10, 0, 0, 0, 0.05, 90, rng, 0.9);
  const Scene b = segment(both);
  int to_lost = 0;
  for (int k = 1; k <= 2 * cfg.lost_after_evaluations && ev.state != MatchState::kLost; ++k) {
    ev = matcher.evaluate(b.cloud, b.clusters, &b.ground, t += 1);
    to_lost = k;
  }
  ASSERT_EQ(ev.state, MatchState::kLost) << ev.status;
  EXPECT_EQ(ev.lost_reason, LostReason::kBetterElsewhere);
  EXPECT_EQ(to_lost, cfg.lost_after_evaluations);
  for (int k = 1; k <= cfg.stable_evaluations; ++k)
    ev = matcher.evaluate(b.cloud, b.clusters, &b.ground, t += 1);
  ASSERT_EQ(ev.state, MatchState::kTracking) << ev.status;
  EXPECT_LT(std::hypot(ev.T_world_turbine.x - truth.x, ev.T_world_turbine.y - truth.y), 0.3);
  EXPECT_LT(angleDiff(ev.T_world_turbine.yaw, truth.yaw) * 180 / M_PI, 0.5);
}

TEST(States, AFarmPriorRefusesATurbineFarFromItsPosition) {
  // issue 18: the farm file's position of the inspected turbine. The turbine in the map stands
  // 120 m from the prior: refused with the reason (the inspected one is elsewhere); at the prior:
  // accepted as without one.
  SCOPED_TRACE("seed 12");
  const Pose4D truth{-20, 35, 0, 0.8};
  const Scene s = turbineScene(truth, 12);
  for (const bool at_turbine : {false, true}) {
    MatcherConfig cfg = matcherConfig();
    cfg.prior_enabled = true;
    cfg.prior_radius_m = 30.0;
    cfg.prior_x_m = at_turbine ? truth.x + 5 : truth.x + 120;
    cfg.prior_y_m = truth.y;
    ASSERT_EQ(validate(cfg), "");
    TurbineMatcher matcher(cfg);
    Evaluation ev;
    for (int k = 1; k <= cfg.stable_evaluations; ++k)
      ev = matcher.evaluate(s.cloud, s.clusters, &s.ground, double(k));
    if (at_turbine) {
      ASSERT_EQ(ev.state, MatchState::kTracking) << ev.status;
      EXPECT_LT(std::hypot(ev.T_world_turbine.x - truth.x, ev.T_world_turbine.y - truth.y), 0.3);
    } else {
      EXPECT_EQ(ev.state, MatchState::kSearching) << ev.status;
      EXPECT_FALSE(ev.accepted);
      EXPECT_EQ(ev.best.rejection, Rejection::kFarFromPrior) << ev.status;
      EXPECT_NE(ev.status.find("farm position"), std::string::npos) << ev.status;
      EXPECT_EQ(ev.candidates_evaluated, 0) << "refused before any ICP";
      // the status says what was refused: the candidate's position (its footprint's centre, the
      // tower plus the rotor disc: within a rotor radius of the tower foot), the farm position
      // and the radius
      double cx = 0, cy = 0, d = 0, px = 0, py = 0, r = 0;
      ASSERT_EQ(std::sscanf(ev.status.c_str(),
                            "best cluster rejected (farther than prior_radius_m from the farm "
                            "position): candidate at (%lf, %lf): its footprint is %lf m from the "
                            "farm position (%lf, %lf) > prior_radius_m %lf",
                            &cx, &cy, &d, &px, &py, &r),
                6)
          << ev.status;
      EXPECT_LT(std::hypot(cx - truth.x, cy - truth.y), 30.0) << ev.status;
      EXPECT_DOUBLE_EQ(px, cfg.prior_x_m);
      EXPECT_DOUBLE_EQ(r, 30.0);
      EXPECT_GT(d, 60.0) << ev.status;
      std::printf("[seed 12] prior 120 m away: %s\n", ev.status.c_str());
    }
  }
  MatcherConfig bad = matcherConfig();
  bad.prior_enabled = true;
  bad.prior_radius_m = -1;
  EXPECT_NE(validate(bad).find("prior"), std::string::npos);
}

TEST(States, RejectionsAreEnumsWithAHumanString) {
  TurbineMatcher matcher(matcherConfig());
  Cloud tiny;
  for (int i = 0; i < 5; ++i) tiny.push_back(pcl::PointXYZ(float(i), 0, 0));
  EXPECT_EQ(matcher.matchCluster(tiny, nullptr).rejection, Rejection::kTooFewPoints);
  std::mt19937 rng(7);
  Cloud mast;
  addMast(&mast, 0, 0, 0, 48, rng);
  const ClusterMatch m = matcher.matchCluster(mast, nullptr);
  EXPECT_FALSE(m.plausible);
  EXPECT_NE(m.rejection, Rejection::kNone);
  EXPECT_STRNE(toString(m.rejection), "?");
  Cloud low;
  for (int i = 0; i < 200; ++i) low.push_back(pcl::PointXYZ(float(i % 20), float(i / 20), 1.0f));
  EXPECT_EQ(matcher.matchCluster(low, nullptr).rejection, Rejection::kTooLow);
  EXPECT_TRUE(rejectedBeforeIcp(Rejection::kTooLow));
  EXPECT_FALSE(rejectedBeforeIcp(Rejection::kScore));
}

// ------------------------------------------------------------------ input validation
TEST(ScanGuard, StampsAreCheckedBeforeAnyStateChanges) {
  ScanGuardConfig cfg;
  ScanGuard g(cfg);
  bool jumped = false;
  EXPECT_EQ(g.check(100.0, 0.0, &jumped), ScanVerdict::kNoClock);
  EXPECT_EQ(g.check(0.0, 100.0, &jumped), ScanVerdict::kZeroStamp);
  EXPECT_EQ(g.check(std::nan(""), 100.0, &jumped), ScanVerdict::kZeroStamp);
  EXPECT_EQ(g.check(100.0 + cfg.max_future_s + 0.1, 100.0, &jumped), ScanVerdict::kFutureStamp);
  EXPECT_EQ(g.check(100.0 - cfg.max_past_s - 0.1, 100.0, &jumped), ScanVerdict::kPastStamp);
  EXPECT_EQ(g.check(99.9, 100.0, &jumped), ScanVerdict::kAccept);
  g.accepted(99.9);
  EXPECT_EQ(g.check(100.0, 100.1, &jumped), ScanVerdict::kAccept);
  g.accepted(100.0);
  EXPECT_FALSE(jumped);
  // One stale cloud (old stamp) while the clock goes on: refused, no jump, the newest is kept.
  EXPECT_EQ(g.check(95.0, 100.2, &jumped), ScanVerdict::kBackwards);
  EXPECT_FALSE(jumped);
  EXPECT_DOUBLE_EQ(g.newest(), 100.0);
  // Slightly out of order (within time_jump_back_s): accepted, the map does not care.
  EXPECT_EQ(g.check(99.5, 100.3, &jumped), ScanVerdict::kAccept);
  EXPECT_EQ(g.refused(), 6u);
  EXPECT_EQ(g.count(ScanVerdict::kBackwards), 1u);
  EXPECT_EQ(g.last_refusal(), ScanVerdict::kBackwards);
  EXPECT_EQ(g.jumps(), 0u);
  // The clock itself goes back (bag loop): a confirmed jump, and the old stamps are fine again.
  EXPECT_EQ(g.check(90.0, 90.05, &jumped), ScanVerdict::kAccept);
  EXPECT_TRUE(jumped);
  EXPECT_EQ(g.jumps(), 1u);
  g.accepted(90.0);
  EXPECT_DOUBLE_EQ(g.newest(), 90.0);
  EXPECT_EQ(g.check(90.1, 90.15, &jumped), ScanVerdict::kAccept);
  EXPECT_FALSE(jumped);
  EXPECT_STRNE(toString(ScanVerdict::kBackwards), "?");
  EXPECT_STREQ(key(ScanVerdict::kFutureStamp), "future_stamp");
  EXPECT_NE(validate(ScanGuardConfig{0, 1, 1}).find("max_future_s"), std::string::npos);
}

TEST(ScanGuard, CountsValidPoints) {
  Cloud c;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  c.push_back(pcl::PointXYZ(nan, 0, 0));
  c.push_back(pcl::PointXYZ(inf, 1, 1));
  c.push_back(pcl::PointXYZ(0, 0, 0));
  EXPECT_EQ(countValidPoints(c), 0u);
  c.push_back(pcl::PointXYZ(1, 2, 3));
  EXPECT_EQ(countValidPoints(c), 1u);
}

TEST(RecentPoints, NewestScanWinsEachCellAndOldScansExpire) {
  // Reference: the definition (newest scan first, first point of a leaf cell wins, scans older than
  // the window dropped), written out plainly; the class thins on add() and must return the same
  // points in the same order.
  const std::uint32_t seed = 11;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-6.f, 6.f);
  const double window_s = 2.0, leaf_m = 0.5;
  RecentPoints recent(window_s, leaf_m);
  std::vector<std::pair<double, Cloud>> all;
  for (int k = 0; k < 40; ++k) {
    Cloud c;
    for (int i = 0; i < 3000; ++i) c.push_back(pcl::PointXYZ(u(rng), u(rng), 0.2f * u(rng)));
    const double t = 0.1 * k;
    all.emplace_back(t, c);
    recent.add(t, std::move(c));
  }
  std::set<std::uint64_t> seen;
  Cloud want;
  std::size_t kept = 0;
  for (auto it = all.rbegin(); it != all.rend(); ++it) {
    if (it->first < all.back().first - window_s) continue;
    ++kept;
    for (const auto& p : it->second) {
      const auto k = [&](float v) { return std::int64_t(std::floor(v / leaf_m)) & 0x1FFFFF; };
      const std::uint64_t key =
          std::uint64_t(k(p.x)) | (std::uint64_t(k(p.y)) << 21) | (std::uint64_t(k(p.z)) << 42);
      if (seen.insert(key).second) want.push_back(p);
    }
  }
  Cloud got;
  recent.extract(&got);
  EXPECT_EQ(recent.scans(), kept);
  EXPECT_GE(kept, 20u);  // a 2 s window at 10 Hz
  EXPECT_LT(kept, all.size());
  ASSERT_EQ(got.size(), want.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < got.size(); ++i)
    differ += got[i].x != want[i].x || got[i].y != want[i].y || got[i].z != want[i].z;
  EXPECT_EQ(differ, 0u) << differ << " of " << got.size() << " points differ from the reference";
  recent.extract(&got);  // the reused scratch gives the same again
  EXPECT_EQ(got.size(), want.size());
}

TEST(RecentPoints, TheMapsFirstPointPerVoxelIsTheSameThinning) {
  // The map builder hands RecentPoints the map's first point of the scan in each voxel
  // (ScanInput::first_in_voxel_out) instead of every inserted point: the recent points must be
  // the same points in the same order as RecentPoints' own thinning of all inserted points, also
  // when voxels already hold earlier scans, are evicted and come back, and for negative
  // coordinates.
  const std::uint32_t seed = 23;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-4.f, 4.f);  // ~8 points per voxel and scan
  VoxelMapConfig cfg;
  cfg.leaf_size_m = 0.5;
  cfg.max_distance_m = 6;  // evictions as the sensor moves
  cfg.prune_every_scans = 3;
  VoxelMap map(cfg);
  RecentPoints own(2.0, 0.5), from_map(2.0, 0.5);
  ASSERT_TRUE(from_map.sameCells(map));
  EXPECT_FALSE(RecentPoints(2.0, 0.4).sameCells(map));
  std::size_t thinned_total = 0, inserted_total = 0;
  std::set<std::uint64_t> ever;  // every voxel key that ever held a point
  for (int k = 0; k < 60; ++k) {
    Cloud scan;
    for (int i = 0; i < 4000; ++i) scan.push_back(pcl::PointXYZ(u(rng), u(rng), 0.3f * u(rng)));
    ScanInput in;
    in.points = &scan;
    in.T_world_sensor_start.translation() = Eigen::Vector3f(-3.f + 0.4f * float(k), 0.1f * k, 2);
    Cloud all, first;
    in.world_points_out = &all;
    in.first_in_voxel_out = &first;
    const ScanStats st = map.insertScan(in, ScanFilterConfig());
    ASSERT_EQ(st.inserted, all.size());
    for (const auto& p : all) {
      std::uint64_t key;
      if (map.key(p.getVector3fMap(), &key)) ever.insert(key);
    }
    inserted_total += all.size();
    thinned_total += first.size();
    own.add(0.1 * k, std::move(all));
    from_map.add(0.1 * k, std::move(first), true);
    Cloud a, b;
    own.extract(&a);
    from_map.extract(&b);
    ASSERT_EQ(a.size(), b.size()) << "scan " << k;
    std::size_t differ = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      differ += a[i].x != b[i].x || a[i].y != b[i].y || a[i].z != b[i].z;
    ASSERT_EQ(differ, 0u) << "scan " << k << ": " << differ << " of " << a.size()
                          << " recent points differ";
  }
  EXPECT_LT(thinned_total, inserted_total / 2) << "the scans were not thinned";
  EXPECT_GT(ever.size(), map.size() + 100)
      << "no voxel was evicted: the test does not cover eviction";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
