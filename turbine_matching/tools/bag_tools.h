// What the offline tools (match_bag, rotor_bag, bench_stages) share around the core's matching
// glue (pipeline.h, docs/CONTRACTS.md 8.6): the config file's pipeline sections, the bag's TF as
// the core's TfLookup, the simulator's truth file, and the `key: value` report as JSON. Tools
// only (rosbag, tf2, yaml-cpp); never used by the nodelets.
#pragma once

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/buffer_core.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_msgs/TFMessage.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "turbine_matching/config_keys.h"
#include "turbine_matching/pipeline.h"
#include "yaml_source.h"

namespace turbine_matching {
namespace tools {

/// The four pipeline sections of config/matching.yaml, read with the nodelets' keys.
struct PipelineSections {
  explicit PipelineSections(const YAML::Node& root)
      : map_builder(root["map_builder"], "map_builder"),
        ground_filter(root["ground_filter"], "ground_filter"),
        clusterer(root["clusterer"], "clusterer"),
        matcher(root["matcher"], "matcher") {
    ignoreNodeletOnlyKeys(&map_builder, &matcher);
  }
  void load(PipelineConfig* cfg) {
    loadRegistration(map_builder, &cfg->registration);
    loadGround(ground_filter, &cfg->ground);
    loadClustering(clusterer, &cfg->clustering);
    loadMatcher(matcher, &cfg->matcher);
  }
  /// Every problem of the four sections and of `others`, one line ("" = fine).
  std::string errors(std::initializer_list<const YamlSource*> others = {},
                     const std::string& extra = "") const {
    std::string out = allErrors({&map_builder, &ground_filter, &clusterer, &matcher}, extra);
    for (const YamlSource* s : others) {
      const std::string e = s->errors();
      if (!e.empty()) out += (out.empty() ? "" : "; ") + e;
    }
    return out;
  }
  YamlSource map_builder, ground_filter, clusterer, matcher;
};

/// The truth file next to a bag: FILE.bag -> FILE.truth.yaml.
inline std::string truthPathOf(const std::string& bag) {
  const bool has_ext = bag.size() > 4 && bag.substr(bag.size() - 4) == ".bag";
  return (has_ext ? bag.substr(0, bag.size() - 4) : bag) + ".truth.yaml";
}

/// [x, y, z, yaw] of a truth file.
inline Pose4D poseOf(const YAML::Node& n) {
  return Pose4D{n[0].as<double>(), n[1].as<double>(), n[2].as<double>(), n[3].as<double>()};
}

/// The turbine dimensions a truth file has (the simulator's turbine) over the config's.
inline void dimensionsFromTruth(const YAML::Node& t, TurbineDimensions* d) {
  const std::pair<const char*, double*> keys[] = {{"hub_height", &d->hub_height},
                                                  {"rotor_radius", &d->rotor_radius},
                                                  {"rotor_width", &d->rotor_width},
                                                  {"rotor_overhang", &d->rotor_overhang},
                                                  {"rotor_tilt_deg", &d->rotor_tilt_deg},
                                                  {"tower_diameter_foot", &d->tower_diameter_foot},
                                                  {"tower_diameter_top", &d->tower_diameter_top},
                                                  {"nacelle_length", &d->nacelle_length},
                                                  {"nacelle_width", &d->nacelle_width},
                                                  {"nacelle_height", &d->nacelle_height}};
  for (const auto& [key, field] : keys)
    if (t[key]) *field = t[key].as<double>();
}

/// The frames of a truth file (odom_frame, base_frame) over the config's.
inline void framesFromTruth(const YAML::Node& t, RegistrationConfig* c) {
  if (t["odom_frame"]) c->world_frame = t["odom_frame"].as<std::string>();
  if (t["base_frame"]) c->body_frame = t["base_frame"].as<std::string>();
}

/// Every /tf and /tf_static message of the bag, in one buffer that never expires.
inline void loadBagTf(const rosbag::Bag& bag, tf2::BufferCore* tfb) {
  rosbag::View v(bag, rosbag::TopicQuery(std::vector<std::string>{"/tf", "/tf_static"}));
  for (const auto& m : v) {
    auto tfm = m.instantiate<tf2_msgs::TFMessage>();
    if (!tfm) continue;
    for (const auto& t : tfm->transforms) tfb->setTransform(t, "bag", m.getTopic() == "/tf_static");
  }
}

/// The core's TfLookup on a bag's buffer, at `stamp` + offset (ros::Time arithmetic, as the map
/// builder's). The timeout means nothing offline: the whole bag is in the buffer.
inline TfLookup bagTfLookup(const tf2::BufferCore& tfb, const ros::Time& stamp) {
  return [&tfb, stamp](const std::string& target, const std::string& source, double offset_s,
                       bool latest, double, Eigen::Isometry3f* T, std::string* error) {
    try {
      const ros::Time t = latest ? ros::Time(0) : stamp + ros::Duration(offset_s);
      *T = tf2::transformToEigen(tfb.lookupTransform(target, source, t)).cast<float>();
      return true;
    } catch (const tf2::TransformException& e) {
      *error = e.what();
      return false;
    }
  };
}

/// The points topic: the truth file's, else the bag's (last) PointCloud2 topic.
inline std::string pointsTopic(const rosbag::Bag& bag, const std::string& from_truth) {
  if (!from_truth.empty()) return from_truth;
  std::string topic;
  rosbag::View all(bag);
  for (const auto* c : all.getConnections())
    if (c->datatype == "sensor_msgs/PointCloud2") topic = c->topic;
  return topic;
}

/// p50 / p95 / max of a sample (nearest rank), 0 for an empty one.
struct Dist {
  double p50 = 0, p95 = 0, max = 0;
};
inline Dist distOf(std::vector<double> v) {
  Dist d;
  if (v.empty()) return d;
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {
    return v[std::min(v.size() - 1, std::size_t(std::ceil(q * double(v.size()))) - 1)];
  };
  d.p50 = rank(0.5);
  d.p95 = rank(0.95);
  d.max = v.back();
  return d;
}

/// A `key: value` report (one per line) as one JSON object: numbers and booleans bare, the rest
/// strings. False when the file could not be written.
inline bool writeJsonReport(const std::string& report, const std::string& path) {
  std::ofstream j(path);
  j << "{";
  std::istringstream lines(report);
  std::string line;
  bool first = true;
  while (std::getline(lines, line)) {
    const auto c = line.find(": ");
    const std::string k = line.substr(0, c), v = line.substr(c + 2);
    const bool num = !v.empty() && (std::isdigit(static_cast<unsigned char>(v[0])) ||
                                    (v[0] == '-' && v.size() > 1));
    const bool boolean = v == "true" || v == "false";
    j << (first ? "" : ", ") << "\"" << k << "\": " << (num || boolean ? v : "\"" + v + "\"");
    first = false;
  }
  j << "}\n";
  j.close();
  return bool(j);
}

}  // namespace tools
}  // namespace turbine_matching
