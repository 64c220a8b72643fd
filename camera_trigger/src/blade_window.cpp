#include "camera_trigger/blade_window.h"

#include <algorithm>
#include <cmath>

namespace camera_trigger {

std::string validate(const WindowConfig& c) {
  if (!(c.margin_m >= 0.0) || !std::isfinite(c.margin_m)) return "window.margin_m must be >= 0";
  if (!(c.sensor_min_m >= 0.0)) return "window.sensor_min_m must be >= 0";
  if (!(c.sensor_max_m > c.sensor_min_m) || !std::isfinite(c.sensor_max_m)) {
    return "window.sensor_max_m must be finite and > sensor_min_m";
  }
  if (c.sensor_max_m > 655.0) return "window.sensor_max_m must be <= 655 m (uint16 cm on the wire)";
  if (!(c.min_incidence_cos > 0.0 && c.min_incidence_cos <= 1.0)) {
    return "window.min_incidence_cos must be in (0, 1]";
  }
  return "";
}

DistanceWindow computeWindow(const DiscHit& hit, const WindowConfig& config) {
  DistanceWindow w;
  if (!hit.hits || hit.incidence_cos < config.min_incidence_cos) return w;
  w.expected_m = hit.distance_m;
  w.min_m = std::max(config.sensor_min_m, hit.distance_m - hit.slab_length_m / 2 - config.margin_m);
  w.max_m = std::min(config.sensor_max_m, hit.distance_m + hit.slab_length_m / 2 + config.margin_m);
  w.valid = w.max_m > w.min_m;
  return w;
}

}  // namespace camera_trigger
