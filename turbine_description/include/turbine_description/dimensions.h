// The turbine dimensions of docs/CONTRACTS.md section 2: the one C++ definition of the stack.
// Header-only, standard library only (no ROS, no Eigen here; the geometry is in geometry.h).
// Names, units, defaults, ranges, constants and messages are those of
// config/dimensions.schema.yaml; test/test_dimensions.cpp checks this header against that file and
// against the cases the Python module is tested with (test/cases.yaml).
#pragma once

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace turbine_description {

/// The nacelle box ends this far behind the hub centre (toward -x), m.
constexpr double kNacelleGap_m = 1.5;
/// The blade tips must stay at least this far above the ground, m.
constexpr double kGroundClearance_m = 2.0;
/// The tower (foot to nacelle bottom) must be taller than this, m.
constexpr double kMinTowerHeight_m = 1.0;

/// Dimensions of one turbine (names, units and defaults as in docs/CONTRACTS.md section 2; the
/// defaults are the paper's turbine, config/turbines/default.yaml).
struct TurbineDimensions {
  double hub_height = 45.0;          ///< m, ground to hub centre
  double rotor_radius = 30.0;        ///< m, hub centre to blade tip
  double rotor_width = 2.0;          ///< m, thickness of the model disc along the rotor axis
  double rotor_overhang = 4.0;       ///< m, tower axis to hub centre / disc plane (along +x)
  double rotor_tilt_deg = 5.0;       ///< deg, upward tilt of the rotor axis, [0, 15]
  double tower_diameter_foot = 4.0;  ///< m, at the ground
  double tower_diameter_top = 2.5;   ///< m, at hub_height - nacelle_height/2
  double nacelle_length = 10.0;      ///< m, along -x, starting kNacelleGap_m behind the hub
  double nacelle_width = 3.5;        ///< m, along y
  double nacelle_height = 3.5;       ///< m, along z, centred on hub_height
  double hub_diameter = 3.0;         ///< m, spinner sphere; the blades start at its surface
  double blade_chord_root = 3.0;     ///< m, blade chord at the root
  double blade_chord_tip = 1.0;      ///< m, blade chord at the tip
  int blades = 3;                    ///< number of blades, evenly spaced
};

/// One field of TurbineDimensions as the schema describes it. Exactly one of `real` / `integer`
/// is set. The range is [lo, hi] with each end inclusive or exclusive as flagged.
struct FieldSpec {
  const char* name;
  const char* unit;  ///< "" for a count
  double TurbineDimensions::*real;
  int TurbineDimensions::*integer;
  double lo;
  bool lo_inclusive;
  double hi;
  bool hi_inclusive;

  double get(const TurbineDimensions& d) const {
    return real ? d.*real : static_cast<double>(d.*integer);
  }
  bool isInteger() const { return integer != nullptr; }
  bool inRange(double v) const {
    if (!std::isfinite(v)) return false;
    if (isInteger() && v != std::floor(v)) return false;
    return (lo_inclusive ? v >= lo : v > lo) && (hi_inclusive ? v <= hi : v < hi);
  }
};

using FieldTable = std::array<FieldSpec, 14>;

/// Every field, in the schema's order.
inline const FieldTable& fields() {
  using D = TurbineDimensions;
  static const FieldTable table{{
      {"hub_height", "m", &D::hub_height, nullptr, 0.0, false, 300.0, true},
      {"rotor_radius", "m", &D::rotor_radius, nullptr, 0.0, false, 200.0, true},
      {"rotor_width", "m", &D::rotor_width, nullptr, 0.0, false, 20.0, true},
      {"rotor_overhang", "m", &D::rotor_overhang, nullptr, 0.0, false, 30.0, true},
      {"rotor_tilt_deg", "deg", &D::rotor_tilt_deg, nullptr, 0.0, true, 15.0, true},
      {"tower_diameter_foot", "m", &D::tower_diameter_foot, nullptr, 0.0, false, 20.0, true},
      {"tower_diameter_top", "m", &D::tower_diameter_top, nullptr, 0.0, false, 20.0, true},
      {"nacelle_length", "m", &D::nacelle_length, nullptr, 0.0, false, 50.0, true},
      {"nacelle_width", "m", &D::nacelle_width, nullptr, 0.0, false, 20.0, true},
      {"nacelle_height", "m", &D::nacelle_height, nullptr, 0.0, false, 20.0, true},
      {"hub_diameter", "m", &D::hub_diameter, nullptr, 0.0, false, 20.0, true},
      {"blade_chord_root", "m", &D::blade_chord_root, nullptr, 0.0, false, 15.0, true},
      {"blade_chord_tip", "m", &D::blade_chord_tip, nullptr, 0.0, false, 15.0, true},
      {"blades", "", nullptr, &D::blades, 1.0, true, 6.0, true},
  }};
  return table;
}

/// The field called `name`, or nullptr.
inline const FieldSpec* findField(const std::string& name) {
  for (const FieldSpec& f : fields()) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

/// Sets the field called `name`. False (and *error says why) for an unknown name or, for
/// `blades`, a value that is not a whole number. Range checks are validate()'s job.
inline bool setField(TurbineDimensions* d, const std::string& name, double value,
                     std::string* error) {
  const FieldSpec* f = findField(name);
  if (!f) {
    if (error) *error = "unknown turbine dimension '" + name + "'";
    return false;
  }
  if (f->real) {
    d->*(f->real) = value;
    return true;
  }
  if (!std::isfinite(value) || value != std::floor(value) || std::fabs(value) > 1e9) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%g", value);
    if (error) *error = name + " must be a whole number, got " + buf;
    return false;
  }
  d->*(f->integer) = static_cast<int>(value);
  return true;
}

/// "%g" of a value: the number format of every message (Python: "%g" % v).
inline std::string formatNumber(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

/// "(0, 300]" / "[0, 15]": the range in the schema's notation.
inline std::string rangeText(const FieldSpec& f) {
  return std::string(f.lo_inclusive ? "[" : "(") + formatNumber(f.lo) + ", " + formatNumber(f.hi) +
         (f.hi_inclusive ? "]" : ")");
}

/// One sentence per violated check, in the schema's order (fields, then rules; the rules only
/// when every field is in range). Empty when the dimensions are consistent.
inline std::vector<std::string> problems(const TurbineDimensions& d) {
  std::vector<std::string> out;
  for (const FieldSpec& f : fields()) {
    const double v = f.get(d);
    if (f.inRange(v)) continue;
    const std::string unit = *f.unit ? std::string(" ") + f.unit : std::string();
    out.push_back(std::string(f.name) + " (" + formatNumber(v) + unit + ") must be in " +
                  rangeText(f) + unit);
  }
  if (!out.empty()) return out;
  const auto n = formatNumber;
  if (!(d.rotor_radius + kGroundClearance_m < d.hub_height)) {
    out.push_back("rotor_radius (" + n(d.rotor_radius) + " m) + 2 m must be below hub_height (" +
                  n(d.hub_height) + " m): the blade tips would hit the ground");
  }
  if (!(d.rotor_overhang > d.tower_diameter_top / 2 + d.rotor_width / 2)) {
    out.push_back("rotor_overhang (" + n(d.rotor_overhang) +
                  " m) must exceed tower_diameter_top/2 + rotor_width/2 (" +
                  n(d.tower_diameter_top) + "/2 + " + n(d.rotor_width) +
                  "/2 m): the disc would cut the tower");
  }
  if (!(d.tower_diameter_top <= d.tower_diameter_foot)) {
    out.push_back("tower_diameter_top (" + n(d.tower_diameter_top) +
                  " m) must not exceed tower_diameter_foot (" + n(d.tower_diameter_foot) + " m)");
  }
  if (!(d.hub_diameter / 2 < d.rotor_radius)) {
    out.push_back("hub_diameter/2 (" + n(d.hub_diameter) + "/2 m) must be below rotor_radius (" +
                  n(d.rotor_radius) + " m): the blades would have no length");
  }
  if (!(d.nacelle_height / 2 + kMinTowerHeight_m < d.hub_height)) {
    out.push_back("nacelle_height/2 (" + n(d.nacelle_height) +
                  "/2 m) + 1 m must be below hub_height (" + n(d.hub_height) +
                  " m): the tower would be 1 m tall or less");
  }
  return out;
}

/// "" when consistent, otherwise every problem, joined with "; ".
inline std::string validate(const TurbineDimensions& d) {
  std::string joined;
  for (const std::string& p : problems(d)) joined += (joined.empty() ? "" : "; ") + p;
  return joined;
}

}  // namespace turbine_description
