// The parameter source of the offline tools (match_bag, rotor_bag, bench_stages): one section of
// config/matching.yaml read with the same keys as the nodelets (config_keys.h's loadX templates)
// and by the same rules, through the stack's strict loader (param_loader::StrictLoader,
// docs/CONTRACTS.md 8.1): the YAML section becomes the XmlRpc tree rosparam would have made of it
// (plain scalars resolved as YAML 1.1 does: true/false/yes/no/on/off, decimal integers, floats
// with a dot, .inf/.nan; quoted scalars stay strings), so a missing key, a wrong type (an int is
// accepted for a float, nothing else is converted), a non-finite value or a key nobody reads (a
// typo) is an error naming the section and the key. Keys a tool does not use (frames, the
// nodelets' own timing) are ignore()d by name, so a typo among them is still an error.
#pragma once

#include <param_loader/strict_loader.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace turbine_matching {
namespace tools {

/// A YAML node as the XmlRpc value rosparam would store. `bad` collects what cannot be one
/// (a null value, an integer out of int range).
inline XmlRpc::XmlRpcValue yamlToXmlRpc(const YAML::Node& n, const std::string& path,
                                        std::string* bad) {
  XmlRpc::XmlRpcValue v;
  if (n.IsMap()) {
    v = XmlRpc::XmlRpcValue();
    v.begin();  // makes it an (empty) struct
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      v[k] = yamlToXmlRpc(kv.second, path.empty() ? k : path + "/" + k, bad);
    }
    return v;
  }
  if (n.IsSequence()) {
    v.setSize(int(n.size()));
    for (std::size_t i = 0; i < n.size(); ++i)
      v[int(i)] = yamlToXmlRpc(n[i], path + "[" + std::to_string(i) + "]", bad);
    return v;
  }
  if (!n.IsScalar()) {
    *bad += (bad->empty() ? "" : "; ") + path + ": no value (null)";
    return XmlRpc::XmlRpcValue(std::string());
  }
  const std::string s = n.Scalar();
  if (n.Tag() != "?") return XmlRpc::XmlRpcValue(s);  // quoted or tagged: a string
  static const std::regex kTrue("^(true|True|TRUE|yes|Yes|YES|on|On|ON)$");
  static const std::regex kFalse("^(false|False|FALSE|no|No|NO|off|Off|OFF)$");
  static const std::regex kInt("^[-+]?(0|[1-9][0-9]*)$");
  static const std::regex kFloat(
      "^([-+]?[0-9][0-9]*\\.[0-9]*([eE][-+][0-9]+)?|[-+]?\\.[0-9]+([eE][-+][0-9]+)?)$");
  static const std::regex kInf("^[-+]?\\.(inf|Inf|INF)$");
  static const std::regex kNan("^\\.(nan|NaN|NAN)$");
  if (std::regex_match(s, kTrue)) return XmlRpc::XmlRpcValue(true);
  if (std::regex_match(s, kFalse)) return XmlRpc::XmlRpcValue(false);
  if (std::regex_match(s, kInt)) {
    errno = 0;
    const long long i = std::strtoll(s.c_str(), nullptr, 10);
    if (errno == ERANGE || i < INT_MIN || i > INT_MAX) {
      *bad += (bad->empty() ? "" : "; ") + path + ": integer '" + s + "' out of range";
      return XmlRpc::XmlRpcValue(s);
    }
    return XmlRpc::XmlRpcValue(int(i));
  }
  if (std::regex_match(s, kFloat)) return XmlRpc::XmlRpcValue(std::strtod(s.c_str(), nullptr));
  if (std::regex_match(s, kInf)) return XmlRpc::XmlRpcValue(s[0] == '-' ? -HUGE_VAL : HUGE_VAL);
  if (std::regex_match(s, kNan)) return XmlRpc::XmlRpcValue(std::nan(""));
  return XmlRpc::XmlRpcValue(s);
}

class YamlSource {
 public:
  /// `section` is root[name]; a missing section means every key is missing.
  YamlSource(const YAML::Node& section, const std::string& name)
      : name_(name), p_(tree(section, name, &bad_), name, name) {}

  /// True when the key was read and is valid.
  template <typename T>
  bool get(const std::string& key, T* v) {
    return p_.get(key, v);
  }
  bool get(const std::string& key, Eigen::Vector3f* v) {
    std::vector<double> d;
    if (!p_.get(key, &d, 3)) return false;
    *v = Eigen::Vector3f(float(d[0]), float(d[1]), float(d[2]));
    return true;
  }
  /// A key or group of this section read by someone else (the nodelets), not by the tool.
  void ignore(const std::string& key_or_group) { p_.ignore(key_or_group); }
  void ignore(std::initializer_list<const char*> keys) {
    for (const char* k : keys) p_.ignore(k);
  }
  void check(const std::string& message) { p_.check(message); }

  /// "" when fine; otherwise one line: every problem ("section/key: why"), "; "-separated,
  /// unknown keys included. Call after every get()/ignore().
  std::string errors() const {
    std::string out = bad_;
    auto add = [&out](const std::string& s) { out += (out.empty() ? "" : "; ") + s; };
    std::istringstream lines(p_.errors());
    std::string line;
    while (std::getline(lines, line)) {
      const std::size_t first = line.find_first_not_of(' ');
      if (first != std::string::npos) add(name_ + "/" + line.substr(first));
    }
    for (const std::string& k : p_.unknownKeys())
      add(name_ + "/" + k + ": unknown parameter (a typo? not read by this tool)");
    return out;
  }

 private:
  static XmlRpc::XmlRpcValue tree(const YAML::Node& section, const std::string& name,
                                  std::string* bad) {
    if (!section || !section.IsMap()) {
      if (section && !section.IsNull()) *bad = name + ": must be a map of parameters";
      return XmlRpc::XmlRpcValue();
    }
    std::string b;
    XmlRpc::XmlRpcValue v = yamlToXmlRpc(section, "", &b);
    if (!b.empty()) {
      // prefix each problem with the section
      std::istringstream parts(b);
      std::string part, out;
      while (std::getline(parts, part, ';')) {
        const std::size_t first = part.find_first_not_of(' ');
        out += (out.empty() ? "" : "; ") + name + "/" + part.substr(first);
      }
      *bad = out;
    }
    return v;
  }

  std::string name_;
  std::string bad_;
  param_loader::StrictLoader p_;
};

/// The keys of config/matching.yaml that only the nodelets read (frames, TF and time-jump
/// handling, diagnostics): the offline tools have no TF listener, no ROS clock and no model file.
inline void ignoreNodeletOnlyKeys(YamlSource* map_builder, YamlSource* matcher) {
  map_builder->ignore({"world_frame", "body_frame", "tf_timeout_s", "time_jump_back_s",
                       "max_future_s", "max_past_s", "diagnostics_period_s"});
  matcher->ignore(
      {"world_frame", "turbine_frame", "state_check_rate_hz", "model_pcd", "time_jump_back_s"});
}

/// All problems of the given sources, one line ("" = fine).
inline std::string allErrors(std::initializer_list<const YamlSource*> sources,
                             const std::string& extra = "") {
  std::string out;
  for (const YamlSource* s : sources) {
    const std::string e = s->errors();
    if (!e.empty()) out += (out.empty() ? "" : "; ") + e;
  }
  if (!extra.empty()) out += (out.empty() ? "" : "; ") + extra;
  return out;
}

}  // namespace tools
}  // namespace turbine_matching
