// Unit tests of the turbine model core (turbine_model.h): dimensions, mesh, OBJ loader, sampler,
// matching model. Synthetic geometry with analytic answers; random seeds are printed on failure.
#include <gtest/gtest.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include "turbine_matching/turbine_model.h"

namespace tmod = turbine_matching;
using tmod::ModelPart;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  void add(const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
};

/// Bounding box of the vertices used by the triangles of one part.
Box partBox(const tmod::TriangleMesh& mesh, ModelPart part) {
  Box box;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    if (mesh.triangle_parts[i] != part) continue;
    for (int k = 0; k < 3; ++k) box.add(mesh.vertices[mesh.triangles[i][k]].cast<double>());
  }
  return box;
}

Box cloudBox(const pcl::PointCloud<pcl::PointXYZL>& cloud, ModelPart part) {
  Box box;
  for (const auto& p : cloud.points) {
    if (p.label == static_cast<std::uint32_t>(part)) box.add({p.x, p.y, p.z});
  }
  return box;
}

/// Analytic bounding box of the tilted disc of the contract (circle extent along x and z).
Box expectedDiscBox(const tmod::TurbineDimensions& d) {
  const double t = d.rotor_tilt_deg * kPi / 180.0;
  const double R = d.rotor_radius, h = 0.5 * d.rotor_width;
  Box b;
  b.lo = {d.rotor_overhang - h * std::cos(t) - R * std::sin(t), -R,
          d.hub_height - h * std::sin(t) - R * std::cos(t)};
  b.hi = {d.rotor_overhang + h * std::cos(t) + R * std::sin(t), R,
          d.hub_height + h * std::sin(t) + R * std::cos(t)};
  return b;
}

void expectBoxNear(const Box& got, const Box& want, double tol, const std::string& what) {
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(got.lo[k], want.lo[k], tol) << what << " lo[" << k << "]";
    EXPECT_NEAR(got.hi[k], want.hi[k], tol) << what << " hi[" << k << "]";
  }
}

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "test_turbine_model_" + name;
}

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = tempPath(name);
  std::ofstream(path) << text;
  return path;
}

/// Mean distance from each point of `a` to its nearest neighbour in `b`.
double meanNearest(const pcl::PointCloud<pcl::PointXYZL>::Ptr& a,
                   const pcl::PointCloud<pcl::PointXYZL>::Ptr& b, double* max_out = nullptr) {
  pcl::KdTreeFLANN<pcl::PointXYZL> tree;
  tree.setInputCloud(b);
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  double sum = 0.0, mx = 0.0;
  for (const auto& p : a->points) {
    tree.nearestKSearch(p, 1, idx, d2);
    sum += std::sqrt(d2[0]);
    mx = std::max(mx, static_cast<double>(std::sqrt(d2[0])));
  }
  if (max_out) *max_out = mx;
  return sum / static_cast<double>(a->size());
}

}  // namespace

// ---------------------------------------------------------------- validateDimensions
TEST(ValidateDimensions, DefaultsArePometenoBrdoAndValid) {
  const tmod::TurbineDimensions d;
  EXPECT_EQ(d.hub_height, 45.0);
  EXPECT_EQ(d.rotor_radius, 30.0);
  EXPECT_EQ(d.rotor_width, 2.0);
  EXPECT_EQ(tmod::validateDimensions(d), "");
}

TEST(ValidateDimensions, EveryLengthMustBePositiveAndFinite) {
  double tmod::TurbineDimensions::*fields[] = {
      &tmod::TurbineDimensions::hub_height,          &tmod::TurbineDimensions::rotor_radius,
      &tmod::TurbineDimensions::rotor_width,         &tmod::TurbineDimensions::rotor_overhang,
      &tmod::TurbineDimensions::tower_diameter_foot, &tmod::TurbineDimensions::tower_diameter_top,
      &tmod::TurbineDimensions::nacelle_length,      &tmod::TurbineDimensions::nacelle_width,
      &tmod::TurbineDimensions::nacelle_height};
  const char* names[] = {"hub_height",     "rotor_radius",        "rotor_width",
                         "rotor_overhang", "tower_diameter_foot", "tower_diameter_top",
                         "nacelle_length", "nacelle_width",       "nacelle_height"};
  const double bad[] = {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()};
  for (std::size_t f = 0; f < std::size(fields); ++f) {
    for (double v : bad) {
      tmod::TurbineDimensions d;
      d.*fields[f] = v;
      const std::string msg = tmod::validateDimensions(d);
      EXPECT_NE(msg.find(names[f]), std::string::npos) << names[f] << " = " << v << ": " << msg;
      EXPECT_NE(msg.find("must be in (0, "), std::string::npos) << msg;
    }
  }
}

TEST(ValidateDimensions, BladesMustClearTheGround) {
  tmod::TurbineDimensions d;
  d.rotor_radius = 50.0;
  const std::string msg = tmod::validateDimensions(d);
  EXPECT_NE(msg.find("rotor_radius (50 m) + 2 m must be below hub_height (45 m)"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("hit the ground"), std::string::npos) << msg;
  d.rotor_radius = 43.0;  // exactly 2 m clearance is not enough (strict)
  EXPECT_FALSE(tmod::validateDimensions(d).empty());
  d.rotor_radius = 42.9;
  EXPECT_EQ(tmod::validateDimensions(d), "");
}

TEST(ValidateDimensions, DiscMustNotCutTheTower) {
  tmod::TurbineDimensions d;
  d.rotor_overhang = 2.0;  // <= 1.25 + 1.0
  EXPECT_NE(tmod::validateDimensions(d).find("the disc would cut the tower"), std::string::npos);
  d.rotor_overhang = 2.3;
  EXPECT_EQ(tmod::validateDimensions(d), "");
}

TEST(ValidateDimensions, TowerTaperAndTiltAndNacelleHeight) {
  tmod::TurbineDimensions d;
  d.tower_diameter_top = 5.0;
  d.rotor_overhang = 6.0;
  EXPECT_NE(tmod::validateDimensions(d).find("must not exceed tower_diameter_foot"),
            std::string::npos);
  d = {};
  for (double tilt : {-1.0, 15.5, 30.0, 90.0, std::nan("")}) {  // one range: [0, 15]
    d.rotor_tilt_deg = tilt;
    EXPECT_NE(tmod::validateDimensions(d).find("rotor_tilt_deg"), std::string::npos) << tilt;
  }
  d = {};
  d.rotor_tilt_deg = 0.0;
  EXPECT_EQ(tmod::validateDimensions(d), "");
  d.rotor_tilt_deg = 15.0;
  EXPECT_EQ(tmod::validateDimensions(d), "");
  d.hub_height = 10.5;
  d.rotor_radius = 5.0;
  d.nacelle_height = 20.0;
  EXPECT_NE(tmod::validateDimensions(d).find("the tower would be 1 m tall or less"),
            std::string::npos)
      << tmod::validateDimensions(d);
}

TEST(ValidateDimensions, ReportsAllProblemsAtOnce) {
  tmod::TurbineDimensions d;
  d.rotor_width = -2.0;
  d.nacelle_length = 0.0;
  const std::string msg = tmod::validateDimensions(d);
  EXPECT_NE(msg.find("rotor_width"), std::string::npos);
  EXPECT_NE(msg.find("nacelle_length"), std::string::npos);
}

// ---------------------------------------------------------------- buildTurbineMesh
TEST(BuildTurbineMesh, PartsBoundingBoxesAndFrameMatchTheContract) {
  tmod::TurbineDimensions d;
  const auto mesh = tmod::buildTurbineMesh(d, 64);
  ASSERT_EQ(mesh.triangles.size(), mesh.triangle_parts.size());
  // Tower: 64 quads; disc: 64 side quads + 2 x 64 cap triangles; nacelle: 6 quads.
  EXPECT_EQ(mesh.triangles.size(), 2u * 64 + 4u * 64 + 12u);
  const double z_top = d.hub_height - 0.5 * d.nacelle_height;
  Box tower;
  tower.lo = {-2.0, -2.0, 0.0};
  tower.hi = {2.0, 2.0, z_top};
  // 64 facets: the polygon's y extent is cos(pi/64)-short of the circle only along diagonals.
  expectBoxNear(partBox(mesh, ModelPart::kTower), tower, 2.0 * (1 - std::cos(kPi / 64)) + 1e-4,
                "tower");
  expectBoxNear(partBox(mesh, ModelPart::kDisc), expectedDiscBox(d), 0.03 + 1e-4, "disc");
  Box nacelle;
  nacelle.lo = {d.rotor_overhang - 1.5 - d.nacelle_length, -1.75, z_top};
  nacelle.hi = {d.rotor_overhang - 1.5, 1.75, d.hub_height + 1.75};
  expectBoxNear(partBox(mesh, ModelPart::kNacelle), nacelle, 1e-4, "nacelle");
  // Frame: the disc is in front (+x) of the tower axis, the nacelle behind it.
  const Box disc = partBox(mesh, ModelPart::kDisc);
  EXPECT_NEAR(0.5 * (disc.lo.x() + disc.hi.x()), d.rotor_overhang, 1e-4);
  EXPECT_NEAR(0.5 * (disc.lo.z() + disc.hi.z()), d.hub_height, 1e-4);
  EXPECT_LT(nacelle.lo.x(), 0.0);
}

TEST(BuildTurbineMesh, AreaMatchesTheAnalyticSurfaces) {
  tmod::TurbineDimensions d;
  d.with_nacelle = false;
  const int n = 256;
  const auto mesh = tmod::buildTurbineMesh(d, n);
  const double z_top = d.hub_height - 0.5 * d.nacelle_height;
  const double slant = std::hypot(z_top, 2.0 - 1.25);
  const double tower = kPi * (2.0 + 1.25) * slant;
  const double disc = 2.0 * kPi * 30.0 * 30.0 + 2.0 * kPi * 30.0 * 2.0;
  // An inscribed n-gon has sin(2 pi / n) / (2 pi / n) of the circle's area.
  const double polygon = std::sin(2.0 * kPi / n) / (2.0 * kPi / n);
  EXPECT_NEAR(tmod::meshArea(mesh), (tower + disc) * polygon, 1e-3 * (tower + disc));
  d.with_nacelle = true;
  const double nacelle = 2.0 * (10.0 * 3.5 + 10.0 * 3.5 + 3.5 * 3.5);
  EXPECT_NEAR(tmod::meshArea(tmod::buildTurbineMesh(d, n)) - tmod::meshArea(mesh), nacelle, 1e-2);
}

TEST(BuildTurbineMesh, TrianglesAreWoundOutward) {
  const tmod::TurbineDimensions d;
  const auto mesh = tmod::buildTurbineMesh(d, 32);
  const Eigen::Vector3d hub(d.rotor_overhang, 0, d.hub_height);
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    const Eigen::Vector3d centroid = (a + b + c) / 3.0;
    Eigen::Vector3d inside;
    if (mesh.triangle_parts[i] == ModelPart::kTower) {
      inside = {0, 0, centroid.z()};
    } else if (mesh.triangle_parts[i] == ModelPart::kDisc) {
      inside = hub;
    } else {
      inside = {d.rotor_overhang - 1.5 - 5.0, 0, d.hub_height};
    }
    EXPECT_GT((b - a).cross(c - a).dot(centroid - inside), 0.0) << "triangle " << i;
  }
}

TEST(BuildTurbineMesh, RejectsBadInput) {
  tmod::TurbineDimensions d;
  d.rotor_radius = 60.0;
  EXPECT_THROW(tmod::buildTurbineMesh(d), std::invalid_argument);
  EXPECT_THROW(tmod::buildTurbineMesh({}, 3), std::invalid_argument);
  EXPECT_THROW(tmod::buildTurbineMesh({}, 100000), std::invalid_argument);
}

// ---------------------------------------------------------------- loadObj
TEST(LoadObj, ReadsPartsNgonsAndIndexForms) {
  const std::string path = writeFile("good.obj",
                                     "# comment\r\n"
                                     "mtllib x.mtl\n"
                                     "o Tower.001\n"
                                     "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                     "vn 0 0 1\nvt 0 0\n"
                                     "s off\n"
                                     "f 1/1/1 2/1/1 3/1/1 4/1/1\n"
                                     "o rotor_disc\n"
                                     "v 0 0 5\nv 2 0 5\nv 0 2 5\n"
                                     "f -3//1 -2//1 -1//1\n"
                                     "g nacelle\n"
                                     "usemtl none\n"
                                     "f 1 2 5\n"
                                     "o something_else\n"
                                     "f 2 3 4\n");
  tmod::TriangleMesh mesh;
  std::string error;
  ASSERT_TRUE(tmod::loadObj(path, &mesh, &error)) << error;
  ASSERT_EQ(mesh.vertices.size(), 7u);
  ASSERT_EQ(mesh.triangles.size(), 5u);  // the quad is fanned into two triangles
  EXPECT_EQ(mesh.triangle_parts[0], ModelPart::kTower);
  EXPECT_EQ(mesh.triangle_parts[1], ModelPart::kTower);
  EXPECT_EQ(mesh.triangle_parts[2], ModelPart::kDisc);
  EXPECT_EQ(mesh.triangle_parts[3], ModelPart::kNacelle);
  EXPECT_EQ(mesh.triangle_parts[4], ModelPart::kTower);  // unknown names default to the tower
  EXPECT_EQ(mesh.triangles[2], Eigen::Vector3i(4, 5, 6));
  EXPECT_NEAR(tmod::meshArea(mesh), 1.0 + 2.0 + 2.5 + 0.5, 1e-5);
}

TEST(LoadObj, MissingFile) {
  tmod::TriangleMesh mesh;
  std::string error;
  EXPECT_FALSE(tmod::loadObj("/nonexistent/dir/model.obj", &mesh, &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos) << error;
  EXPECT_NE(error.find("/nonexistent/dir/model.obj"), std::string::npos) << error;
}

TEST(LoadObj, MalformedFilesFailWithLineNumbers) {
  const std::pair<const char*, const char*> cases[] = {
      {"v 0 0\nf 1 1 1\n", ":1: malformed vertex"},
      {"v 0 0 zero\n", ":1: malformed vertex"},
      {"v 0 0 nan\n", ":1: malformed vertex"},
      {"v 0 0 1e999\n", ":1: malformed vertex"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", ":4: face index 4 out of range"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", ":4: face index 0 out of range"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n", ":4: face index -4 out of range"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", ":4: face with fewer than 3 vertices"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 3\n", ":4: malformed face index 'x'"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\n", "has no faces"},
      {"", "has no faces"},
      {"\x01\x02\xff garbage\n\x7f", "has no faces"},
  };
  int i = 0;
  for (const auto& [text, expected] : cases) {
    const std::string path = writeFile("bad" + std::to_string(i++) + ".obj", text);
    tmod::TriangleMesh mesh;
    mesh.vertices.emplace_back(9, 9, 9);  // untouched on failure
    std::string error;
    EXPECT_FALSE(tmod::loadObj(path, &mesh, &error)) << text;
    EXPECT_NE(error.find(expected), std::string::npos) << "input: " << text << "\nerror: " << error;
    EXPECT_EQ(mesh.vertices.size(), 1u);
  }
}

TEST(LoadObj, RoundTripsTheCommittedBlenderModel) {
  // models/pometeno_brdo.obj, written by Blender: same bounding boxes as the C++ mesh.
  const std::string here = __FILE__;
  const std::string obj = here.substr(0, here.rfind('/')) + "/../../models/pometeno_brdo.obj";
  tmod::TriangleMesh blender;
  std::string error;
  ASSERT_TRUE(tmod::loadObj(obj, &blender, &error)) << error;
  const auto direct = tmod::buildTurbineMesh({}, 64);
  for (ModelPart part : {ModelPart::kTower, ModelPart::kDisc, ModelPart::kNacelle}) {
    expectBoxNear(partBox(blender, part), partBox(direct, part), 0.05, tmod::partName(part));
  }
  EXPECT_NEAR(tmod::meshArea(blender), tmod::meshArea(direct), 1e-3 * tmod::meshArea(direct));
  // With 64 segments (a multiple of 4) both have the same vertices, up to the OBJ's 6 decimals.
  ASSERT_EQ(blender.vertices.size(), direct.vertices.size());
  for (const auto& v : blender.vertices) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& w : direct.vertices) best = std::min(best, double((v - w).norm()));
    EXPECT_LT(best, 1e-4) << v.transpose();
  }
  // Chamfer distance: Blender-sampled vs directly built, against the sampling noise of two direct
  // samplings (about spacing/2 for uniform samples; see models/README.md for the bound).
  const double density = 4.0;  // spacing 0.5 m
  const auto b = tmod::sampleMesh(blender, density, 1);
  const auto d1 = tmod::sampleMesh(direct, density, 2);
  const auto d2 = tmod::sampleMesh(direct, density, 3);
  const double got = 0.5 * (meanNearest(b, d1) + meanNearest(d1, b));
  const double noise = 0.5 * (meanNearest(d2, d1) + meanNearest(d1, d2));
  EXPECT_LT(got, 1.1 * noise + 0.01) << "seeds 1, 2, 3";
  EXPECT_LT(got, 0.6 * 0.5);
}

// ---------------------------------------------------------------- sampleMesh
TEST(SampleMesh, DensityPerPartWithinStatisticalTolerance) {
  const std::uint32_t seed = 42;
  const tmod::TurbineDimensions d;
  const auto mesh = tmod::buildTurbineMesh(d, 64);
  const double density = 3.0;
  const auto cloud = tmod::sampleMesh(mesh, density, seed);
  const double total_area = tmod::meshArea(mesh);
  ASSERT_EQ(cloud->size(), static_cast<std::size_t>(std::llround(total_area * density)));
  std::array<double, 3> area{};
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    tmod::TriangleMesh one;
    one.vertices = mesh.vertices;
    one.triangles = {mesh.triangles[i]};
    area[static_cast<int>(mesh.triangle_parts[i])] += tmod::meshArea(one);
  }
  std::array<double, 3> count{};
  for (const auto& p : cloud->points) {
    ASSERT_LT(p.label, 3u);
    ++count[p.label];
  }
  const double n = static_cast<double>(cloud->size());
  for (int part = 0; part < 3; ++part) {
    // Multinomial: count ~ Binomial(n, area/total). 5 sigma: false alarm ~ 1e-6.
    const double p = area[part] / total_area;
    const double sigma = std::sqrt(n * p * (1 - p));
    EXPECT_NEAR(count[part], n * p, 5.0 * sigma)
        << tmod::partName(static_cast<ModelPart>(part)) << ", seed " << seed;
    EXPECT_NEAR(count[part] / area[part], density, 0.1 * density) << "seed " << seed;
  }
}

TEST(SampleMesh, UniformWithinATriangleFan) {
  // Disc caps are triangle fans around the centre: a wrong barycentric scheme clusters points
  // near the centre or the rim. The inner disc (r < R/2) must get a quarter of the cap points.
  const std::uint32_t seed = 7;
  tmod::TurbineDimensions d;
  d.rotor_tilt_deg = 0.0;
  const auto cloud = tmod::sampleMesh(tmod::buildTurbineMesh(d, 256), 2.0, seed);
  double cap = 0, inner = 0;
  for (const auto& p : cloud->points) {
    if (p.label != 1u || std::abs(std::abs(p.x - d.rotor_overhang) - 1.0) > 1e-3) continue;
    ++cap;
    const double r = std::hypot(p.y, p.z - d.hub_height);
    EXPECT_LE(r, d.rotor_radius + 1e-3);
    inner += r < 0.5 * d.rotor_radius;
  }
  ASSERT_GT(cap, 5000);
  EXPECT_NEAR(inner / cap, 0.25, 5.0 * std::sqrt(0.25 * 0.75 / cap)) << "seed " << seed;
}

TEST(SampleMesh, PointsLieOnTheSurface) {
  const tmod::TurbineDimensions d;
  const auto cloud = tmod::sampleMesh(tmod::buildTurbineMesh(d, 128), 1.0, 3);
  const double z_top = d.hub_height - 0.5 * d.nacelle_height;
  for (const auto& p : cloud->points) {
    if (p.label != 0u) continue;
    const double r_expected = 2.0 + (1.25 - 2.0) * p.z / z_top;
    EXPECT_NEAR(std::hypot(p.x, p.y), r_expected, r_expected * (1 - std::cos(kPi / 128)) + 1e-4);
    EXPECT_GE(p.z, -1e-4);
    EXPECT_LE(p.z, z_top + 1e-4);
  }
}

TEST(SampleMesh, DeterministicPerSeed) {
  const auto mesh = tmod::buildTurbineMesh({}, 64);
  const auto a = tmod::sampleMesh(mesh, 0.5, 123);
  const auto b = tmod::sampleMesh(mesh, 0.5, 123);
  const auto c = tmod::sampleMesh(mesh, 0.5, 124);
  ASSERT_EQ(a->size(), b->size());
  ASSERT_EQ(a->size(), c->size());
  std::size_t same_as_c = 0;
  for (std::size_t i = 0; i < a->size(); ++i) {
    ASSERT_EQ(a->points[i].x, b->points[i].x) << i;
    ASSERT_EQ(a->points[i].y, b->points[i].y) << i;
    ASSERT_EQ(a->points[i].z, b->points[i].z) << i;
    ASSERT_EQ(a->points[i].label, b->points[i].label) << i;
    same_as_c += a->points[i].x == c->points[i].x;
  }
  EXPECT_LT(same_as_c, a->size() / 100);
}

TEST(SampleMesh, RejectsBadDensityAndHandlesEmptyMeshes) {
  const auto mesh = tmod::buildTurbineMesh({}, 16);
  for (double bad : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(tmod::sampleMesh(mesh, bad, 1), std::invalid_argument) << bad;
  }
  EXPECT_THROW(tmod::sampleMesh(mesh, 1e6, 1), std::invalid_argument);  // ~7e9 points
  EXPECT_TRUE(tmod::sampleMesh(tmod::TriangleMesh{}, 10.0, 1)->empty());
  tmod::TriangleMesh degenerate;
  degenerate.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  degenerate.triangles = {{0, 1, 2}};
  degenerate.triangle_parts = {ModelPart::kTower};
  EXPECT_TRUE(tmod::sampleMesh(degenerate, 10.0, 1)->empty());
  tmod::TriangleMesh broken = degenerate;
  broken.triangles = {{0, 1, 3}};
  EXPECT_THROW(tmod::sampleMesh(broken, 1.0, 1), std::invalid_argument);  // vertex 3 missing
  broken.triangles = {{0, 1, -1}};
  EXPECT_THROW(tmod::sampleMesh(broken, 1.0, 1), std::invalid_argument);
  broken = degenerate;
  broken.triangle_parts.clear();
  EXPECT_THROW(tmod::sampleMesh(broken, 1.0, 1), std::invalid_argument);
}

// ---------------------------------------------------------------- buildMatchingModel
TEST(BuildMatchingModel, BoundsAndPartsMatchTheMesh) {
  const tmod::TurbineDimensions d;
  const double spacing = 0.5;
  const auto model = tmod::buildMatchingModel(d, spacing);
  const auto mesh = tmod::buildTurbineMesh(d, 256);
  std::set<std::uint32_t> labels;
  for (const auto& p : model->points) labels.insert(p.label);
  EXPECT_EQ(labels, (std::set<std::uint32_t>{0u, 1u, 2u}));
  EXPECT_EQ(model->width, model->size());
  EXPECT_TRUE(model->is_dense);
  // Cell-centred grids stay within half a spacing of the surface edges.
  for (ModelPart part : {ModelPart::kTower, ModelPart::kDisc, ModelPart::kNacelle}) {
    expectBoxNear(cloudBox(*model, part), partBox(mesh, part), 0.5 * spacing + 0.01,
                  tmod::partName(part));
  }
}

TEST(BuildMatchingModel, DiscIsAVolumeOfLayersAcrossTheWidth) {
  const tmod::TurbineDimensions d;
  const double spacing = 0.5;
  const auto model = tmod::buildMatchingModel(d, spacing);
  const double t = d.rotor_tilt_deg * kPi / 180.0;
  const Eigen::Vector3d axis(std::cos(t), 0, std::sin(t)), hub(d.rotor_overhang, 0, d.hub_height);
  std::set<long> layers;
  std::size_t n_disc = 0;
  for (const auto& p : model->points) {
    if (p.label != 1u) continue;
    ++n_disc;
    const Eigen::Vector3d q = Eigen::Vector3d(p.x, p.y, p.z) - hub;
    const double along = q.dot(axis);
    EXPECT_LE(std::abs(along), 0.5 * d.rotor_width + 1e-3);
    EXPECT_LE((q - along * axis).norm(), d.rotor_radius + 1e-3);
    layers.insert(std::lround(along * 1000.0));
  }
  EXPECT_EQ(layers.size(), 5u);  // 2 m / 0.5 m + 1: both faces and three inner layers
  // Each layer has about pi R^2 / spacing^2 points.
  EXPECT_NEAR(n_disc / 5.0, kPi * 900.0 / (spacing * spacing), 0.05 * kPi * 900.0 / 0.25);
}

TEST(BuildMatchingModel, CoversTheSurfaceAtTheSpacing) {
  // Every point of a dense random surface sample lies within one spacing of the model, and the
  // model's surface parts have no point farther than one spacing from the surface sample.
  const std::uint32_t seed = 11;
  const tmod::TurbineDimensions d;
  const double spacing = 0.5;
  const auto model = tmod::buildMatchingModel(d, spacing);
  const auto surface = tmod::sampleMesh(tmod::buildTurbineMesh(d, 256), 16.0, seed);
  double worst = 0.0;
  const double mean = meanNearest(surface, model, &worst);
  EXPECT_LT(mean, 0.5 * spacing) << "seed " << seed;
  EXPECT_LT(worst, spacing) << "seed " << seed;
}

TEST(BuildMatchingModel, NoNacelleAndBadInput) {
  tmod::TurbineDimensions d;
  d.with_nacelle = false;
  const auto model = tmod::buildMatchingModel(d, 1.0);
  for (const auto& p : model->points) ASSERT_NE(p.label, 2u);
  EXPECT_GT(model->size(), 1000u);
  for (double bad : {0.0, -0.5, std::nan("")}) {
    EXPECT_THROW(tmod::buildMatchingModel({}, bad), std::invalid_argument) << bad;
  }
  EXPECT_THROW(tmod::buildMatchingModel({}, 1e-4), std::invalid_argument);  // > kMaxModelPoints
  d.rotor_overhang = 0.1;
  try {
    tmod::buildMatchingModel(d, 0.5);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rotor_overhang"), std::string::npos) << e.what();
  }
}

TEST(BuildMatchingModel, SpacingScalesThePointCount) {
  const auto coarse = tmod::buildMatchingModel({}, 1.0);
  const auto fine = tmod::buildMatchingModel({}, 0.5);
  // Surfaces scale with 1/s^2, the disc volume adds layers (2 -> 3 -> 5): 4 x (5/3) for the disc.
  const double ratio = static_cast<double>(fine->size()) / coarse->size();
  EXPECT_GT(ratio, 4.0 * 0.9);
  EXPECT_LT(ratio, 4.0 * 5.0 / 3.0 * 1.1);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
