// The parameter source of the offline tools (match_bag, rotor_bag, bench_stages): one section of
// config/matching.yaml read with the same keys as the nodelets' loader (config_keys.h's loadX
// templates). A wrongly typed value is an error. A missing key is an error when `strict`; otherwise
// the struct's value stays: the tools read the map builder / matcher sections, whose turbine
// dimensions come from the bag's truth file, not from the YAML. (The nodelets themselves load
// through param_loader, which refuses every missing or unknown key.)
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <sstream>
#include <string>

namespace turbine_matching {
namespace tools {

struct YamlSource {
  YamlSource(const YAML::Node& s, std::string section_name, bool strict_keys)
      : section(s), name(std::move(section_name)), strict(strict_keys) {}

  YAML::Node section;
  std::string name;
  bool strict = false;
  std::ostringstream errors;

  YAML::Node find(const std::string& key) const {
    YAML::Node n = YAML::Clone(section);
    std::stringstream ss(key);
    std::string part;
    while (std::getline(ss, part, '/')) {
      if (!n.IsMap() || !n[part]) return YAML::Node();
      n = n[part];
    }
    return n;
  }
  template <typename T>
  void get(const std::string& key, T* v) {
    const YAML::Node n = find(key);
    if (!n) {
      if (strict) errors << name << "/" << key << " missing; ";
      return;
    }
    try {
      *v = n.as<T>();
    } catch (const YAML::Exception& e) {
      errors << name << "/" << key << ": " << e.what() << "; ";
    }
  }
  void get(const std::string& key, Eigen::Vector3f* v) {
    const YAML::Node n = find(key);
    if (!n) {
      if (strict) errors << name << "/" << key << " missing; ";
      return;
    }
    if (!n.IsSequence() || n.size() != 3) {
      errors << name << "/" << key << " must be a list of 3 numbers; ";
      return;
    }
    try {
      *v = Eigen::Vector3f(n[0].as<float>(), n[1].as<float>(), n[2].as<float>());
    } catch (const YAML::Exception& e) {
      errors << name << "/" << key << ": " << e.what() << "; ";
    }
  }
  void check(const std::string& m) { errors << m; }
};

}  // namespace tools
}  // namespace turbine_matching
