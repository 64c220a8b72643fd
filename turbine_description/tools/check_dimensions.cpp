// check_dimensions: the C++ validator and ray-disc intersection on the command line, so that the
// Python tests can compare the two implementations on many generated inputs, and a user can check
// a turbine before a flight.
//   check_dimensions [name=value ...] [--ray x y z yaw_deg ox oy oz dx dy dz]
// Prints `problem: <sentence>` per problem (exit 1 if any, 0 if none; 2 on a usage error), then
// with --ray one line `hits=<0|1> distance_m=... radial_m=... blade_angle_rad=... slab_length_m=...
// incidence_cos=... front_side=<0|1> reason=<text>` (numbers as %.17g).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "turbine_description/dimensions.h"
#include "turbine_description/geometry.h"

namespace td = turbine_description;

static bool parseDouble(const char* s, double* v) {
  char* end = nullptr;
  *v = std::strtod(s, &end);
  return end != s && *end == '\0';
}

int main(int argc, char** argv) {
  td::TurbineDimensions dims;
  bool ray = false;
  double r[10] = {0};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--ray") {
      if (argc - i - 1 < 10) {
        std::fprintf(stderr, "--ray needs 10 numbers: x y z yaw_deg ox oy oz dx dy dz\n");
        return 2;
      }
      for (int k = 0; k < 10; ++k) {
        if (!parseDouble(argv[i + 1 + k], &r[k])) {
          std::fprintf(stderr, "--ray: '%s' is not a number\n", argv[i + 1 + k]);
          return 2;
        }
      }
      i += 10;
      ray = true;
      continue;
    }
    const auto eq = arg.find('=');
    double v = 0.0;
    std::string error;
    if (eq == std::string::npos || !parseDouble(arg.c_str() + eq + 1, &v)) {
      std::fprintf(stderr, "expected name=value, got '%s'\n", arg.c_str());
      return 2;
    }
    if (!td::setField(&dims, arg.substr(0, eq), v, &error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return 2;
    }
  }
  const auto problems = td::problems(dims);
  for (const auto& p : problems) std::printf("problem: %s\n", p.c_str());
  if (ray) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(r[0], r[1], r[2]);
    T.linear() =
        Eigen::AngleAxisd(r[3] * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const td::DiscHit h = td::intersectDisc(dims, T, Eigen::Vector3d(r[4], r[5], r[6]),
                                            Eigen::Vector3d(r[7], r[8], r[9]));
    std::printf(
        "hits=%d distance_m=%.17g radial_m=%.17g blade_angle_rad=%.17g slab_length_m=%.17g "
        "incidence_cos=%.17g front_side=%d reason=%s\n",
        h.hits ? 1 : 0, h.distance_m, h.radial_m, h.blade_angle_rad, h.slab_length_m,
        h.incidence_cos, h.front_side ? 1 : 0, h.reason.c_str());
  }
  return problems.empty() ? 0 : 1;
}
