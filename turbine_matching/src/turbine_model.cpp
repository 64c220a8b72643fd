// The turbine model: mesh builder, OBJ loader, area-weighted sampler and the matcher's model cloud.
// Geometry and frame: docs/CONTRACTS.md sections 1-2 (see turbine_model.h).
#include "turbine_matching/turbine_model.h"

#include <turbine_description/geometry.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

namespace turbine_matching {
namespace {

constexpr double kPi = 3.14159265358979323846;
using turbine_description::kNacelleGap_m;
using turbine_description::rotorAxis;
using turbine_description::towerTop_m;

std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// Uniform double in [0, 1) from the raw (standardised) mt19937 output: unlike
/// std::uniform_real_distribution, identical with every standard library.
double uniform01(std::mt19937& rng) {
  const std::uint64_t hi = rng() >> 5;                                       // 27 bits
  const std::uint64_t lo = rng() >> 6;                                       // 26 bits
  return static_cast<double>((hi << 26) | lo) * (1.0 / 9007199254740992.0);  // 2^53
}

void checkPointBudget(double expected_points, const char* what) {
  if (!(expected_points <= static_cast<double>(kMaxModelPoints))) {
    throw std::invalid_argument(std::string(what) + " would produce " + fmt(expected_points) +
                                " points, more than the limit of " + fmt(kMaxModelPoints) +
                                ": use a lower density / larger spacing");
  }
}

/// Right-handed basis (e1, e2, axis) of the disc: e1 = y (disc side), e2 = axis x e1 (disc up).
void discBasis(const TurbineDimensions& d, Eigen::Vector3d* e1, Eigen::Vector3d* e2,
               Eigen::Vector3d* axis) {
  *axis = rotorAxis(d);
  *e1 = turbine_description::discSide(d);
  *e2 = turbine_description::discUp(d);
}

struct MeshBuilder {
  TriangleMesh* mesh;
  int add(const Eigen::Vector3d& p) {
    mesh->vertices.push_back(p.cast<float>());
    return static_cast<int>(mesh->vertices.size()) - 1;
  }
  void tri(int a, int b, int c, ModelPart part) {
    mesh->triangles.emplace_back(a, b, c);
    mesh->triangle_parts.push_back(part);
  }
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

ModelPart partFromName(const std::string& name) {
  const std::string n = lower(name);
  if (n.find("nacelle") != std::string::npos) return ModelPart::kNacelle;
  if (n.find("disc") != std::string::npos || n.find("rotor") != std::string::npos) {
    return ModelPart::kDisc;
  }
  return ModelPart::kTower;
}

pcl::PointXYZL makePoint(const Eigen::Vector3d& p, ModelPart part) {
  pcl::PointXYZL q;
  q.x = static_cast<float>(p.x());
  q.y = static_cast<float>(p.y());
  q.z = static_cast<float>(p.z());
  q.label = static_cast<std::uint32_t>(part);
  return q;
}

}  // namespace

const char* partName(ModelPart part) {
  switch (part) {
    case ModelPart::kTower:
      return "tower";
    case ModelPart::kDisc:
      return "rotor_disc";
    case ModelPart::kNacelle:
      return "nacelle";
  }
  return "unknown";
}

TriangleMesh buildTurbineMesh(const TurbineDimensions& d, int segments) {
  const std::string err = validateDimensions(d);
  if (!err.empty()) throw std::invalid_argument("invalid turbine dimensions: " + err);
  if (segments < 8 || segments > 4096) {
    throw std::invalid_argument("segments (" + std::to_string(segments) + ") must be in [8, 4096]");
  }
  TriangleMesh mesh;
  MeshBuilder b{&mesh};
  const int n = segments;
  auto ring = [n](int k) { return 2.0 * kPi * static_cast<double>(k % n) / n; };

  // Tower: open tapered tube, outward winding.
  const double z_top = towerTop_m(d);
  const int tower0 = static_cast<int>(mesh.vertices.size());
  for (int k = 0; k < n; ++k) {
    const double c = std::cos(ring(k)), s = std::sin(ring(k));
    b.add({0.5 * d.tower_diameter_foot * c, 0.5 * d.tower_diameter_foot * s, 0.0});
    b.add({0.5 * d.tower_diameter_top * c, 0.5 * d.tower_diameter_top * s, z_top});
  }
  for (int k = 0; k < n; ++k) {
    const int b0 = tower0 + 2 * k, t0 = b0 + 1;
    const int b1 = tower0 + 2 * ((k + 1) % n), t1 = b1 + 1;
    b.tri(b0, b1, t1, ModelPart::kTower);
    b.tri(b0, t1, t0, ModelPart::kTower);
  }

  // Disc: closed cylinder centred at the hub, axis tilted up.
  Eigen::Vector3d e1, e2, axis;
  discBasis(d, &e1, &e2, &axis);
  const Eigen::Vector3d hub = turbine_description::hubCentre(d);
  const Eigen::Vector3d back = hub - 0.5 * d.rotor_width * axis;
  const Eigen::Vector3d front = hub + 0.5 * d.rotor_width * axis;
  const int disc0 = static_cast<int>(mesh.vertices.size());
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d radial =
        d.rotor_radius * (std::cos(ring(k)) * e1 + std::sin(ring(k)) * e2);
    b.add(back + radial);
    b.add(front + radial);
  }
  const int c_back = b.add(back), c_front = b.add(front);
  for (int k = 0; k < n; ++k) {
    const int b0 = disc0 + 2 * k, f0 = b0 + 1;
    const int b1 = disc0 + 2 * ((k + 1) % n), f1 = b1 + 1;
    b.tri(b0, b1, f1, ModelPart::kDisc);
    b.tri(b0, f1, f0, ModelPart::kDisc);
    b.tri(c_front, f0, f1, ModelPart::kDisc);
    b.tri(c_back, b1, b0, ModelPart::kDisc);
  }

  // Nacelle: axis-aligned box behind the hub.
  if (d.with_nacelle) {
    const double x1 = d.rotor_overhang - kNacelleGap_m, x0 = x1 - d.nacelle_length;
    const double y0 = -0.5 * d.nacelle_width, y1 = 0.5 * d.nacelle_width;
    const double z0 = z_top, z1 = d.hub_height + 0.5 * d.nacelle_height;
    int v[8];
    for (int i = 0; i < 8; ++i) {
      v[i] = b.add({(i & 1) ? x1 : x0, (i & 2) ? y1 : y0, (i & 4) ? z1 : z0});
    }
    // Faces as quads (outward, counter-clockwise seen from outside).
    const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads) {
      b.tri(v[q[0]], v[q[1]], v[q[2]], ModelPart::kNacelle);
      b.tri(v[q[0]], v[q[2]], v[q[3]], ModelPart::kNacelle);
    }
  }
  return mesh;
}

bool loadObj(const std::string& path, TriangleMesh* mesh, std::string* error) {
  auto fail = [&](const std::string& msg) {
    if (error) *error = msg;
    return false;
  };
  if (!mesh) return fail("loadObj: mesh is null");
  std::ifstream in(path);
  if (!in) return fail("cannot open OBJ file '" + path + "'");
  TriangleMesh out;
  ModelPart part = ModelPart::kTower;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string tag;
    if (!(ls >> tag) || tag[0] == '#') continue;
    if (tag == "v") {
      double x, y, z;
      if (!(ls >> x >> y >> z)) return fail(where + "malformed vertex '" + line + "'");
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        return fail(where + "non-finite vertex '" + line + "'");
      }
      out.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y),
                                static_cast<float>(z));
    } else if (tag == "f") {
      std::vector<int> idx;
      std::string tok;
      while (ls >> tok) {
        const std::string first = tok.substr(0, tok.find('/'));
        char* end = nullptr;
        const long i = std::strtol(first.c_str(), &end, 10);
        if (first.empty() || *end != '\0') {
          return fail(where + "malformed face index '" + tok + "'");
        }
        const long nv = static_cast<long>(out.vertices.size());
        const long resolved = i > 0 ? i - 1 : nv + i;  // OBJ: 1-based, negative = relative
        if (i == 0 || resolved < 0 || resolved >= nv) {
          return fail(where + "face index " + first + " out of range (" + std::to_string(nv) +
                      " vertices so far)");
        }
        idx.push_back(static_cast<int>(resolved));
      }
      if (idx.size() < 3) return fail(where + "face with fewer than 3 vertices");
      for (std::size_t k = 1; k + 1 < idx.size(); ++k) {
        out.triangles.emplace_back(idx[0], idx[k], idx[k + 1]);
        out.triangle_parts.push_back(part);
      }
    } else if (tag == "o" || tag == "g") {
      std::string name;
      std::getline(ls, name);
      part = partFromName(name);
    }
    // vn, vt, s, usemtl, mtllib, l, ...: not needed for the geometry.
  }
  if (in.bad()) return fail("error reading OBJ file '" + path + "'");
  if (out.triangles.empty()) return fail("OBJ file '" + path + "' has no faces");
  *mesh = std::move(out);
  return true;
}

double meshArea(const TriangleMesh& mesh) {
  double area = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

pcl::PointCloud<pcl::PointXYZL>::Ptr sampleMesh(const TriangleMesh& mesh, double points_per_m2,
                                                std::uint32_t seed) {
  if (!std::isfinite(points_per_m2) || points_per_m2 <= 0.0) {
    throw std::invalid_argument("points_per_m2 (" + fmt(points_per_m2) +
                                ") must be finite and > 0");
  }
  const std::size_t nt = mesh.triangles.size();
  if (mesh.triangle_parts.size() != nt) {
    throw std::invalid_argument("mesh has " + std::to_string(nt) + " triangles but " +
                                std::to_string(mesh.triangle_parts.size()) + " triangle_parts");
  }
  const int nv = static_cast<int>(mesh.vertices.size());
  for (std::size_t i = 0; i < nt; ++i) {
    const auto& t = mesh.triangles[i];
    if ((t.array() < 0).any() || (t.array() >= nv).any()) {
      throw std::invalid_argument("mesh triangle " + std::to_string(i) +
                                  " indexes a vertex outside [0, " + std::to_string(nv) + ")");
    }
  }
  pcl::PointCloud<pcl::PointXYZL>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZL>);
  std::vector<double> cumulative(nt);
  double total = 0.0;
  for (std::size_t i = 0; i < nt; ++i) {
    const auto& t = mesh.triangles[i];
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[i] = total;
  }
  const double expected = total * points_per_m2;
  checkPointBudget(expected, "sampleMesh");
  const std::size_t count = static_cast<std::size_t>(std::llround(expected));
  if (count == 0 || !(total > 0.0)) return cloud;
  cloud->points.reserve(count);
  std::mt19937 rng(seed);
  for (std::size_t i = 0; i < count; ++i) {
    const double pick = uniform01(rng) * total;
    std::size_t ti = static_cast<std::size_t>(
        std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin());
    ti = std::min(ti, nt - 1);
    double u = uniform01(rng), v = uniform01(rng);
    if (u + v > 1.0) {  // reflect into the triangle: uniform barycentric coordinates
      u = 1.0 - u;
      v = 1.0 - v;
    }
    const auto& t = mesh.triangles[ti];
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    cloud->points.push_back(makePoint(a + u * (b - a) + v * (c - a), mesh.triangle_parts[ti]));
  }
  cloud->width = static_cast<std::uint32_t>(cloud->points.size());
  cloud->height = 1;
  cloud->is_dense = true;
  return cloud;
}

pcl::PointCloud<pcl::PointXYZL>::Ptr buildMatchingModel(const TurbineDimensions& d,
                                                        double spacing_m) {
  const std::string err = validateDimensions(d);
  if (!err.empty()) throw std::invalid_argument("invalid turbine dimensions: " + err);
  if (!std::isfinite(spacing_m) || spacing_m <= 0.0) {
    throw std::invalid_argument("spacing_m (" + fmt(spacing_m) + " m) must be finite and > 0");
  }
  const double s = spacing_m;
  const double z_top = towerTop_m(d);
  const double r_foot = 0.5 * d.tower_diameter_foot, r_top = 0.5 * d.tower_diameter_top;
  const double slant = std::hypot(z_top, r_foot - r_top);
  const int disc_layers = std::max(2, static_cast<int>(std::lround(d.rotor_width / s)) + 1);
  const double expected = (kPi * (r_foot + r_top) * slant +
                           (d.with_nacelle ? 2.0 * (d.nacelle_length * d.nacelle_width +
                                                    d.nacelle_length * d.nacelle_height +
                                                    d.nacelle_width * d.nacelle_height)
                                           : 0.0) +
                           disc_layers * kPi * d.rotor_radius * d.rotor_radius) /
                          (s * s);
  checkPointBudget(expected, "buildMatchingModel");

  pcl::PointCloud<pcl::PointXYZL>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZL>);
  cloud->points.reserve(static_cast<std::size_t>(expected * 1.1) + 16);
  constexpr double kGolden = 2.39996322972865332;  // rad: staggers rings so no radial seams

  // Tower: rings at cell centres along the slant, points spacing_m apart around each ring.
  const int n_rings = std::max(1, static_cast<int>(std::lround(slant / s)));
  for (int i = 0; i < n_rings; ++i) {
    const double f = (i + 0.5) / n_rings;
    const double r = r_foot + f * (r_top - r_foot), z = f * z_top;
    const int n_around = std::max(3, static_cast<int>(std::lround(2.0 * kPi * r / s)));
    for (int k = 0; k < n_around; ++k) {
      const double phi = i * kGolden + 2.0 * kPi * k / n_around;
      cloud->points.push_back(
          makePoint({r * std::cos(phi), r * std::sin(phi), z}, ModelPart::kTower));
    }
  }

  // Nacelle: cell-centred grid on each of the six faces (no duplicate edge points).
  if (d.with_nacelle) {
    const double x1 = d.rotor_overhang - kNacelleGap_m, x0 = x1 - d.nacelle_length;
    const Eigen::Vector3d lo(x0, -0.5 * d.nacelle_width, z_top);
    const Eigen::Vector3d size(d.nacelle_length, d.nacelle_width, d.nacelle_height);
    for (int axis = 0; axis < 3; ++axis) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      const int na = std::max(1, static_cast<int>(std::lround(size[a] / s)));
      const int nb = std::max(1, static_cast<int>(std::lround(size[b] / s)));
      for (int side = 0; side < 2; ++side) {
        for (int i = 0; i < na; ++i) {
          for (int j = 0; j < nb; ++j) {
            Eigen::Vector3d p = lo;
            p[axis] += side * size[axis];
            p[a] += (i + 0.5) * size[a] / na;
            p[b] += (j + 0.5) * size[b] / nb;
            cloud->points.push_back(makePoint(p, ModelPart::kNacelle));
          }
        }
      }
    }
  }

  // Disc: layers from the back face to the front face; each layer is concentric rings.
  Eigen::Vector3d e1, e2, axis;
  discBasis(d, &e1, &e2, &axis);
  const Eigen::Vector3d hub = turbine_description::hubCentre(d);
  const int n_radial = std::max(1, static_cast<int>(std::lround(d.rotor_radius / s)));
  for (int l = 0; l < disc_layers; ++l) {
    const Eigen::Vector3d centre =
        hub + (-0.5 + static_cast<double>(l) / (disc_layers - 1)) * d.rotor_width * axis;
    cloud->points.push_back(makePoint(centre, ModelPart::kDisc));
    for (int k = 1; k <= n_radial; ++k) {
      const double r = d.rotor_radius * k / n_radial;
      const int n_around = std::max(3, static_cast<int>(std::lround(2.0 * kPi * r / s)));
      for (int m = 0; m < n_around; ++m) {
        const double phi = k * kGolden + 2.0 * kPi * m / n_around;
        cloud->points.push_back(
            makePoint(centre + r * (std::cos(phi) * e1 + std::sin(phi) * e2), ModelPart::kDisc));
      }
    }
  }
  cloud->width = static_cast<std::uint32_t>(cloud->points.size());
  cloud->height = 1;
  cloud->is_dense = true;
  return cloud;
}

}  // namespace turbine_matching
