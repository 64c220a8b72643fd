// param_loader::Range: the interval check shared by the strict parameter loader (strict_loader.h)
// and the strict command-line parsing (strict_cli.h). No ROS needed.
#pragma once

#include <limits>
#include <sstream>
#include <string>

namespace param_loader {

/// An interval check for numbers; open or closed at either end.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;

  static Range any() { return Range{}; }
  static Range atLeast(double lo) { return Range{lo, std::numeric_limits<double>::infinity()}; }
  static Range above(double lo) {
    return Range{lo, std::numeric_limits<double>::infinity(), true, false};
  }
  static Range closed(double lo, double hi) { return Range{lo, hi, false, false}; }
  /// [lo, hi)
  static Range halfOpen(double lo, double hi) { return Range{lo, hi, false, true}; }
  /// (lo, hi]
  static Range leftOpen(double lo, double hi) { return Range{lo, hi, true, false}; }

  bool contains(double v) const {
    const bool lo_ok = min_open ? v > min : v >= min;
    const bool hi_ok = max_open ? v < max : v <= max;
    return lo_ok && hi_ok;
  }
  std::string str() const {
    std::ostringstream s;
    s << (min_open ? "(" : "[") << min << ", " << max << (max_open ? ")" : "]");
    return s.str();
  }
};

}  // namespace param_loader
