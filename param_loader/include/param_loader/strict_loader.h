// The stack's one strict parameter loader for C++ (docs/CONTRACTS.md 8.1; the Python module
// `param_loader` follows the same rules). Every key is required: its default lives once, in the
// package's YAML. A missing key, a wrong type, a non-finite or out-of-range value, or a key under
// the node's private namespace that nobody reads (a typo) is an error that names the key and the
// value. finish() logs everything that was loaded and returns false on any error: a nodelet then
// refuses to start (returns from onInit, the manager keeps running), a node exits with status 2.
//
//   auto p = param_loader::StrictLoader::fromNodeHandle(getPrivateNodeHandle(), getName());
//   p.get("voxel_size_m", &cfg.voxel_size_m, param_loader::Range::above(0.0));
//   p.getOneOf("lidar_driver", &driver, {"auto", "velodyne"});
//   p.check(validate(cfg));          // a struct's own cross-field message ("" = fine)
//   if (!p.finish()) return;
//
// The rules work on a parameter tree (XmlRpc struct), so they are unit-tested without a master.
#pragma once

#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "param_loader/range.h"

namespace param_loader {

class StrictLoader {
 public:
  /// `tree` is the node's private namespace as an XmlRpc struct (an invalid value = no parameters);
  /// `ns` is only used in messages.
  StrictLoader(XmlRpc::XmlRpcValue tree, std::string ns, std::string log_name)
      : tree_(std::move(tree)), ns_(std::move(ns)), name_(std::move(log_name)) {}

  static StrictLoader fromNodeHandle(const ros::NodeHandle& pnh, const std::string& log_name) {
    XmlRpc::XmlRpcValue tree;
    if (!pnh.getParam(pnh.getNamespace(), tree)) tree = XmlRpc::XmlRpcValue();
    return StrictLoader(tree, pnh.getNamespace(), log_name);
  }

  // ------------------------------------------------------------------ scalars
  bool get(const std::string& key, bool* out) {
    const XmlRpc::XmlRpcValue* v = find(key);
    if (!v) return false;
    if (v->getType() != XmlRpc::XmlRpcValue::TypeBoolean) return wrongType(key, *v, "a bool");
    *out = bool(const_cast<XmlRpc::XmlRpcValue&>(*v));
    return loaded(key, *out ? "true" : "false");
  }
  bool get(const std::string& key, double* out, const Range& r = Range::any()) {
    double d = 0;
    if (!number(key, &d, false)) return false;
    if (!inRange(key, d, r)) return false;
    *out = d;
    return loaded(key, d);
  }
  bool get(const std::string& key, float* out, const Range& r = Range::any()) {
    double d = 0;
    if (!get(key, &d, r)) return false;
    *out = float(d);
    return true;
  }
  bool get(const std::string& key, int* out, const Range& r = Range::any()) {
    double d = 0;
    if (!number(key, &d, true)) return false;
    if (!inRange(key, d, r)) return false;
    *out = int(d);
    return loaded(key, *out);
  }
  /// A count: an int >= 0 (and within `r`).
  bool get(const std::string& key, std::size_t* out, const Range& r = Range::atLeast(0)) {
    int i = 0;
    if (!get(key, &i, r)) return false;
    if (i < 0) return fail(key, std::to_string(i), "must be >= 0");
    *out = std::size_t(i);
    return true;
  }
  bool get(const std::string& key, std::uint32_t* out, const Range& r = Range::atLeast(0)) {
    std::size_t n = 0;
    if (!get(key, &n, r)) return false;
    *out = std::uint32_t(n);
    return true;
  }
  /// A string; `allow_empty` false refuses "".
  bool get(const std::string& key, std::string* out, bool allow_empty = true) {
    const XmlRpc::XmlRpcValue* v = find(key);
    if (!v) return false;
    if (v->getType() != XmlRpc::XmlRpcValue::TypeString) return wrongType(key, *v, "a string");
    const std::string s = std::string(const_cast<XmlRpc::XmlRpcValue&>(*v));
    if (!allow_empty && s.empty()) return fail(key, "''", "must not be empty");
    *out = s;
    return loaded(key, "'" + s + "'");
  }
  /// A string that must be one of `allowed`.
  bool getOneOf(const std::string& key, std::string* out, const std::vector<std::string>& allowed) {
    std::string s;
    if (!get(key, &s)) return false;
    for (const auto& a : allowed)
      if (a == s) {
        *out = s;
        return true;
      }
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    return fail(key, "'" + s + "'", "must be one of {" + list + "}");
  }

  // ------------------------------------------------------------------ lists
  /// A list of numbers; `size` > 0 requires exactly that many.
  bool get(const std::string& key, std::vector<double>* out, std::size_t size = 0,
           const Range& r = Range::any()) {
    const XmlRpc::XmlRpcValue* v = find(key);
    if (!v) return false;
    if (v->getType() != XmlRpc::XmlRpcValue::TypeArray) return wrongType(key, *v, "a list");
    auto& a = const_cast<XmlRpc::XmlRpcValue&>(*v);
    if (size > 0 && std::size_t(a.size()) != size)
      return fail(key, show(*v), "must be a list of " + std::to_string(size) + " numbers");
    std::vector<double> values;
    for (int i = 0; i < a.size(); ++i) {
      const auto t = a[i].getType();
      double d;
      if (t == XmlRpc::XmlRpcValue::TypeDouble)
        d = double(a[i]);
      else if (t == XmlRpc::XmlRpcValue::TypeInt)
        d = double(int(a[i]));
      else
        return fail(key, show(*v), "must be a list of numbers");
      if (!std::isfinite(d)) return fail(key, show(*v), "must hold finite numbers only");
      if (!r.contains(d)) return fail(key, show(*v), "every element must be in " + r.str());
      values.push_back(d);
    }
    *out = values;
    return loaded(key, show(*v));
  }
  bool get(const std::string& key, std::vector<std::string>* out) {
    const XmlRpc::XmlRpcValue* v = find(key);
    if (!v) return false;
    if (v->getType() != XmlRpc::XmlRpcValue::TypeArray) return wrongType(key, *v, "a list");
    auto& a = const_cast<XmlRpc::XmlRpcValue&>(*v);
    std::vector<std::string> values;
    for (int i = 0; i < a.size(); ++i) {
      if (a[i].getType() != XmlRpc::XmlRpcValue::TypeString)
        return fail(key, show(*v), "must be a list of strings");
      values.push_back(std::string(a[i]));
    }
    *out = values;
    return loaded(key, show(*v));
  }

  // ------------------------------------------------------------------ the rest
  /// Keys (or whole groups, by prefix) read by someone else under this namespace.
  void ignore(const std::string& key_or_group) { used_.insert(key_or_group); }
  /// Adds a cross-field error when `ok` is false.
  void check(bool ok, const std::string& message) {
    if (!ok) errors_ << "\n  " << message;
  }
  /// Adds a struct validator's message ("" = fine).
  void check(const std::string& message) {
    if (!message.empty()) errors_ << "\n  " << message;
  }
  /// Unknown keys become errors; logs what was loaded; false when anything was wrong.
  bool finish() {
    for (const std::string& k : unknownKeys())
      errors_ << "\n  " << k << ": unknown parameter under " << ns_ << " (a typo? not read by "
              << name_ << ")";
    ROS_INFO_STREAM_NAMED(name_, name_ << ": parameters from " << ns_ << ":" << log_.str());
    if (!ok()) {
      ROS_ERROR_STREAM_NAMED(name_, name_ << ": invalid parameters, NOT starting:" << errors());
      return false;
    }
    return true;
  }
  bool ok() const { return errors_.str().empty(); }
  std::string errors() const { return errors_.str(); }

  /// Leaf keys of the tree that no get()/ignore() covered.
  std::vector<std::string> unknownKeys() const {
    std::vector<std::string> leaves, out;
    collectLeaves(tree_, "", &leaves);
    for (const auto& leaf : leaves) {
      bool covered = false;
      for (const auto& u : used_)
        if (leaf == u || leaf.compare(0, u.size() + 1, u + "/") == 0) covered = true;
      if (!covered) out.push_back(leaf);
    }
    return out;
  }

 private:
  const XmlRpc::XmlRpcValue* find(const std::string& key) {
    used_.insert(key);
    const XmlRpc::XmlRpcValue* v = &tree_;
    std::size_t start = 0;
    while (true) {
      const std::size_t slash = key.find('/', start);
      const std::string part =
          key.substr(start, slash == std::string::npos ? slash : slash - start);
      if (v->getType() != XmlRpc::XmlRpcValue::TypeStruct ||
          !const_cast<XmlRpc::XmlRpcValue*>(v)->hasMember(part)) {
        errors_ << "\n  " << key << ": required parameter missing under " << ns_
                << " (its default belongs in the package's YAML)";
        return nullptr;
      }
      v = &(*const_cast<XmlRpc::XmlRpcValue*>(v))[part];
      if (slash == std::string::npos) return v;
      start = slash + 1;
    }
  }
  bool number(const std::string& key, double* out, bool integer) {
    const XmlRpc::XmlRpcValue* v = find(key);
    if (!v) return false;
    auto& x = const_cast<XmlRpc::XmlRpcValue&>(*v);
    if (x.getType() == XmlRpc::XmlRpcValue::TypeInt) {
      *out = double(int(x));
      return true;
    }
    if (integer || x.getType() != XmlRpc::XmlRpcValue::TypeDouble)
      return wrongType(key, *v, integer ? "an integer" : "a number");
    *out = double(x);
    if (!std::isfinite(*out)) return fail(key, show(*v), "must be a finite number");
    return true;
  }
  bool inRange(const std::string& key, double d, const Range& r) {
    if (r.contains(d)) return true;
    std::ostringstream s;
    s << d;
    return fail(key, s.str(), "must be in " + r.str());
  }
  bool wrongType(const std::string& key, const XmlRpc::XmlRpcValue& v, const char* expected) {
    return fail(key, show(v), std::string("wrong type: ") + typeName(v) + ", expected " + expected);
  }
  bool fail(const std::string& key, const std::string& value, const std::string& why) {
    errors_ << "\n  " << key << " = " << value << ": " << why;
    return false;
  }
  template <typename T>
  bool loaded(const std::string& key, const T& value) {
    log_ << "\n  " << key << " = " << value;
    return true;
  }
  static std::string show(const XmlRpc::XmlRpcValue& v) {
    std::ostringstream s;
    v.write(s);
    return s.str();
  }
  static const char* typeName(const XmlRpc::XmlRpcValue& v) {
    switch (v.getType()) {
      case XmlRpc::XmlRpcValue::TypeBoolean:
        return "bool";
      case XmlRpc::XmlRpcValue::TypeInt:
        return "int";
      case XmlRpc::XmlRpcValue::TypeDouble:
        return "double";
      case XmlRpc::XmlRpcValue::TypeString:
        return "string";
      case XmlRpc::XmlRpcValue::TypeArray:
        return "list";
      case XmlRpc::XmlRpcValue::TypeStruct:
        return "dict";
      default:
        return "other";
    }
  }
  static void collectLeaves(const XmlRpc::XmlRpcValue& v, const std::string& prefix,
                            std::vector<std::string>* out) {
    if (v.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
      if (!prefix.empty()) out->push_back(prefix);
      return;
    }
    auto& s = const_cast<XmlRpc::XmlRpcValue&>(v);
    for (auto it = s.begin(); it != s.end(); ++it)
      collectLeaves(it->second, prefix.empty() ? it->first : prefix + "/" + it->first, out);
  }

  XmlRpc::XmlRpcValue tree_;
  std::string ns_, name_;
  std::set<std::string> used_;
  std::ostringstream log_, errors_;
};

}  // namespace param_loader
