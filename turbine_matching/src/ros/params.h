// Parameter loading for the nodelets: the stack's strict loader (package param_loader,
// docs/CONTRACTS.md 8.1) behind the get(key, T*) / check(msg) interface of config_keys.h. Every key
// is required (defaults live once, in config/matching.yaml); a missing key, a wrong type, a value
// failing validate() or an unknown key (a typo) refuses to start, naming the key.
#pragma once

#include <param_loader/strict_loader.h>
#include <ros/ros.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "turbine_matching/config_keys.h"

namespace turbine_matching {

class ParamLoader {
 public:
  ParamLoader(const ros::NodeHandle& pnh, const std::string& log_name)
      : p_(param_loader::StrictLoader::fromNodeHandle(pnh, log_name)) {}

  /// True when the key was read and is valid.
  template <typename T>
  bool get(const std::string& key, T* value) {
    return p_.get(key, value);
  }
  bool get(const std::string& key, Eigen::Vector3f* value) {
    std::vector<double> v;
    if (!p_.get(key, &v, 3)) return false;
    *value = Eigen::Vector3f(float(v[0]), float(v[1]), float(v[2]));
    return true;
  }
  /// Appends a validation message (empty = fine).
  void check(const std::string& msg) { p_.check(msg); }
  void check(bool ok, const std::string& msg) { p_.check(ok, msg); }
  /// Unknown keys are errors; logs what was loaded; false when anything was invalid.
  bool finish() { return p_.finish(); }

 private:
  param_loader::StrictLoader p_;
};

}  // namespace turbine_matching
