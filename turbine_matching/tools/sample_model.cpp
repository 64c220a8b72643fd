// sample_model: turns the turbine model into a point cloud with uniform surface density.
//
//   rosrun turbine_matching sample_model --obj models/pometeno_brdo.obj --density 4 --out m.pcd
//   rosrun turbine_matching sample_model --hub-height 45 --rotor-radius 30 --rotor-width 2
//       --density 4 --out m.pcd
//
// Area-weighted sampling (sampleMesh() in turbine_model.h): each point picks a triangle with
// probability proportional to its area, then a uniform barycentric point; deterministic per --seed.
// Output: binary PCD, pcl::PointXYZL, label = ModelPart (0 tower, 1 rotor_disc, 2 nacelle).
// A plain command-line tool (no ROS node): it prints a summary on stdout, errors on stderr, and
// exits 0 on success, 2 on bad input, 1 if the output cannot be written.
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "param_loader/strict_cli.h"
#include "turbine_matching/turbine_model.h"

namespace tmod = turbine_matching;

namespace {

constexpr const char* kUsage =
    "usage: sample_model (--obj FILE.obj | --hub-height M --rotor-radius M --rotor-width M\n"
    "                     [--rotor-overhang M] [--rotor-tilt-deg DEG] [--tower-diameter-foot M]\n"
    "                     [--tower-diameter-top M] [--nacelle-length M] [--nacelle-width M]\n"
    "                     [--nacelle-height M] [--no-nacelle] [--segments N])\n"
    "                    --density PTS_PER_M2 --out FILE.pcd [--seed N]\n"
    "       sample_model --matching-model SPACING_M [dimension flags] --out FILE.pcd\n"
    "Samples the turbine model (an OBJ from models/generate_turbine_model.py, or the same mesh "
    "built\n"
    "directly from the dimensions, defaults as in docs/CONTRACTS.md) with area-weighted uniform\n"
    "sampling and writes a binary PCD (PointXYZL, label 0 tower, 1 rotor_disc, 2 nacelle).\n"
    "--matching-model writes buildMatchingModel() instead (the cloud the matcher aligns to: "
    "surfaces\n"
    "at SPACING_M, the disc as a volume) and prints how long building it takes.\n";

struct Options {
  std::string obj_path;
  std::string out_path;
  double density = std::nan("");
  double matching_spacing_m = std::nan("");
  std::uint32_t seed = 1;
  int segments = 64;
  tmod::TurbineDimensions dims;
  bool any_dimension = false;
  bool has_hub = false, has_radius = false, has_width = false;
};

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

double parseDouble(const std::string& flag, const char* text) {
  double v = 0;
  if (!param_loader::cli::parseDouble(text, &v)) {  // whole, finite (no " 5", "5x", "nan")
    throw UsageError(flag + " expects a finite number, got '" + text + "'");
  }
  return v;
}

long parseInt(const std::string& flag, const char* text, long lo, long hi) {
  long long v = 0;
  if (!param_loader::cli::parseInt(text, &v) || v < lo || v > hi) {
    throw UsageError(flag + " expects an integer in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "], got '" + text + "'");
  }
  return static_cast<long>(v);
}

Options parseArgs(int argc, char** argv) {
  Options o;
  std::map<std::string, double*> dim_flags = {
      {"--hub-height", &o.dims.hub_height},
      {"--rotor-radius", &o.dims.rotor_radius},
      {"--rotor-width", &o.dims.rotor_width},
      {"--rotor-overhang", &o.dims.rotor_overhang},
      {"--rotor-tilt-deg", &o.dims.rotor_tilt_deg},
      {"--tower-diameter-foot", &o.dims.tower_diameter_foot},
      {"--tower-diameter-top", &o.dims.tower_diameter_top},
      {"--nacelle-length", &o.dims.nacelle_length},
      {"--nacelle-width", &o.dims.nacelle_width},
      {"--nacelle-height", &o.dims.nacelle_height},
  };
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "-h" || flag == "--help") {
      std::cout << kUsage;
      std::exit(0);
    }
    if (flag == "--no-nacelle") {
      o.dims.with_nacelle = false;
      o.any_dimension = true;
      continue;
    }
    if (i + 1 >= argc) throw UsageError("missing value after " + flag);
    const char* value = argv[++i];
    if (dim_flags.count(flag)) {
      *dim_flags[flag] = parseDouble(flag, value);
      o.any_dimension = true;
      o.has_hub |= flag == "--hub-height";
      o.has_radius |= flag == "--rotor-radius";
      o.has_width |= flag == "--rotor-width";
    } else if (flag == "--segments") {
      o.segments = static_cast<int>(parseInt(flag, value, 8, 4096));
      o.any_dimension = true;
    } else if (flag == "--obj") {
      o.obj_path = value;
    } else if (flag == "--out") {
      o.out_path = value;
    } else if (flag == "--density") {
      o.density = parseDouble(flag, value);
    } else if (flag == "--matching-model") {
      o.matching_spacing_m = parseDouble(flag, value);
    } else if (flag == "--seed") {
      o.seed = static_cast<std::uint32_t>(parseInt(flag, value, 0, 4294967295L));
    } else {
      throw UsageError("unknown option '" + flag + "'");
    }
  }
  if (o.out_path.empty()) throw UsageError("--out FILE.pcd is required");
  if (!std::isnan(o.matching_spacing_m)) {
    if (!o.obj_path.empty())
      throw UsageError("--matching-model is built from dimensions, not --obj");
    if (!std::isnan(o.density)) throw UsageError("give either --density or --matching-model");
    if (!(o.matching_spacing_m > 0.0)) throw UsageError("--matching-model must be > 0 m");
    return o;  // dimensions default to docs/CONTRACTS.md
  }
  if (std::isnan(o.density)) throw UsageError("--density PTS_PER_M2 is required");
  if (!(o.density > 0.0)) throw UsageError("--density must be > 0 points per m^2");
  if (!o.obj_path.empty() && o.any_dimension) {
    throw UsageError("give either --obj or the dimensions, not both");
  }
  if (o.obj_path.empty() && !(o.has_hub && o.has_radius && o.has_width)) {
    throw UsageError(
        "give --obj FILE.obj, or at least --hub-height, --rotor-radius, --rotor-width");
  }
  return o;
}

double medianMs(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// --matching-model: writes buildMatchingModel() and prints its build time against a baseline
/// measured in the same run (sampleMesh() of the same turbine to the same number of points).
int writeMatchingModel(const Options& o) {
  using Clock = std::chrono::steady_clock;
  const std::string error = tmod::validateDimensions(o.dims);
  if (!error.empty()) {
    std::cerr << "sample_model: error: invalid turbine dimensions: " << error << "\n";
    return 2;
  }
  pcl::PointCloud<pcl::PointXYZL>::Ptr model;
  std::vector<double> build_ms, baseline_ms;
  const int kRepeats = 7;
  try {
    for (int r = 0; r < kRepeats; ++r) {
      const auto t0 = Clock::now();
      model = tmod::buildMatchingModel(o.dims, o.matching_spacing_m);
      build_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    const auto mesh = tmod::buildTurbineMesh(o.dims, o.segments);
    const double density = static_cast<double>(model->size()) / tmod::meshArea(mesh);
    for (int r = 0; r < kRepeats; ++r) {
      const auto t0 = Clock::now();
      const auto sampled = tmod::sampleMesh(mesh, density, static_cast<std::uint32_t>(r));
      baseline_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "sample_model: error: " << e.what() << "\n";
    return 2;
  }
  if (pcl::io::savePCDFileBinary(o.out_path, *model) != 0) {
    std::cerr << "sample_model: error: failed to write '" << o.out_path << "'\n";
    return 1;
  }
  std::array<std::size_t, 3> count{};
  for (const auto& p : model->points) ++count[p.label];
  const double build = medianMs(build_ms), baseline = medianMs(baseline_ms);
  std::cout << "sample_model: buildMatchingModel at " << o.matching_spacing_m
            << " m: " << model->size() << " points (tower " << count[0] << ", rotor_disc "
            << count[1] << ", nacelle " << count[2] << ") -> " << o.out_path << "\n"
            << "  build time (median of " << kRepeats << "): " << build
            << " ms; baseline sampleMesh of the same turbine to the same point count: " << baseline
            << " ms; ratio " << build / baseline << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parseArgs(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "sample_model: error: " << e.what() << "\n" << kUsage;
    return 2;
  }
  if (!std::isnan(o.matching_spacing_m)) return writeMatchingModel(o);
  tmod::TriangleMesh mesh;
  std::string source;
  if (!o.obj_path.empty()) {
    std::string error;
    if (!tmod::loadObj(o.obj_path, &mesh, &error)) {
      std::cerr << "sample_model: error: " << error << "\n";
      return 2;
    }
    source = o.obj_path;
  } else {
    const std::string error = tmod::validateDimensions(o.dims);
    if (!error.empty()) {
      std::cerr << "sample_model: error: invalid turbine dimensions: " << error << "\n";
      return 2;
    }
    mesh = tmod::buildTurbineMesh(o.dims, o.segments);
    source = "dimensions";
  }
  // Fail on an unwritable output before spending time on sampling (and leave no empty file).
  const bool existed = std::ifstream(o.out_path).good();
  {
    std::ofstream probe(o.out_path, std::ios::binary | std::ios::app);
    if (!probe) {
      std::cerr << "sample_model: error: cannot write '" << o.out_path
                << "': " << std::strerror(errno) << "\n";
      return 2;
    }
  }
  auto discard = [&]() {
    if (!existed) std::remove(o.out_path.c_str());
  };
  pcl::PointCloud<pcl::PointXYZL>::Ptr cloud;
  try {
    cloud = tmod::sampleMesh(mesh, o.density, o.seed);
  } catch (const std::invalid_argument& e) {
    std::cerr << "sample_model: error: " << e.what() << "\n";
    discard();
    return 2;
  }
  if (cloud->empty()) {
    std::cerr << "sample_model: error: the mesh area times the density gives no points\n";
    discard();
    return 2;
  }
  if (pcl::io::savePCDFileBinary(o.out_path, *cloud) != 0) {
    std::cerr << "sample_model: error: failed to write '" << o.out_path << "'\n";
    return 1;
  }
  // Per-part summary: area, points, achieved density.
  std::array<double, 3> area{};
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    area[static_cast<std::size_t>(mesh.triangle_parts[i])] += 0.5 * (b - a).cross(c - a).norm();
  }
  std::array<std::size_t, 3> count{};
  for (const auto& p : cloud->points) ++count[p.label];
  std::cout << "sample_model: " << cloud->size() << " points from " << source << " ("
            << mesh.triangles.size() << " triangles, " << tmod::meshArea(mesh) << " m^2) at "
            << o.density << " points/m^2, seed " << o.seed << " -> " << o.out_path << "\n";
  for (int p = 0; p < 3; ++p) {
    if (area[p] <= 0.0) continue;
    std::cout << "  " << tmod::partName(static_cast<tmod::ModelPart>(p)) << ": " << area[p]
              << " m^2, " << count[p] << " points, " << count[p] / area[p] << " points/m^2\n";
  }
  return 0;
}
