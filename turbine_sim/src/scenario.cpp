#include "turbine_sim/scenario.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace turbine_sim {
namespace {

/// Reads the keys of one YAML map into fields, remembering which keys were used so that unknown
/// (misspelled) keys are reported instead of silently ignored.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path) : node_(node), path_(std::move(path)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) {
      throw ScenarioError("'" + path_ + "' must be a map");
    }
  }
  ~MapReader() = default;

  void num(const char* key, double* out) {
    const YAML::Node v = get(key);
    if (!v) return;
    try {
      *out = v.as<double>();
    } catch (const YAML::Exception&) {
      throw ScenarioError("'" + full(key) + "' must be a number, got '" + v.as<std::string>("?") +
                          "'");
    }
    if (!std::isfinite(*out)) throw ScenarioError("'" + full(key) + "' must be finite");
  }
  void integer(const char* key, uint64_t* out) {
    const YAML::Node v = get(key);
    if (!v) return;
    try {
      const long long value = v.as<long long>();
      if (value < 0) throw ScenarioError("'" + full(key) + "' must be >= 0");
      *out = static_cast<uint64_t>(value);
    } catch (const YAML::Exception&) {
      throw ScenarioError("'" + full(key) + "' must be a non-negative integer");
    }
  }
  void boolean(const char* key, bool* out) {
    const YAML::Node v = get(key);
    if (!v) return;
    try {
      *out = v.as<bool>();
    } catch (const YAML::Exception&) {
      throw ScenarioError("'" + full(key) + "' must be true or false");
    }
  }
  void str(const char* key, std::string* out) {
    const YAML::Node v = get(key);
    if (!v) return;
    if (!v.IsScalar()) throw ScenarioError("'" + full(key) + "' must be a string");
    *out = v.as<std::string>();
  }
  YAML::Node sub(const char* key) { return get(key); }
  std::string full(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  /// Throws on keys that were never read.
  void finish() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!used_.count(k)) throw ScenarioError("unknown key '" + full(k) + "'");
    }
  }

 private:
  YAML::Node get(const char* key) {
    used_.insert(key);
    if (!node_ || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node v = node_[key];
    if (v && v.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
    return v;
  }
  YAML::Node node_;
  std::string path_;
  std::set<std::string> used_;
};

/// Deep merge: values of `over` replace those of `base`; maps are merged recursively.
YAML::Node merge(const YAML::Node& base, const YAML::Node& over) {
  if (!over.IsMap() || !base.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : over) {
    const std::string k = kv.first.as<std::string>();
    if (out[k] && out[k].IsMap() && kv.second.IsMap()) {
      out[k] = merge(out[k], kv.second);
    } else {
      out[k] = YAML::Clone(kv.second);
    }
  }
  return out;
}

bool looksLikePath(const std::string& s) {
  return s.find('/') != std::string::npos ||
         (s.size() > 5 && s.compare(s.size() - 5, 5, ".yaml") == 0);
}

std::string dirOf(const std::string& path) {
  const size_t p = path.rfind('/');
  return p == std::string::npos ? std::string(".") : path.substr(0, p);
}

YAML::Node loadFile(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ScenarioError("cannot open scenario file '" + path + "'");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ScenarioError("scenario file '" + path + "' is not valid YAML: " + e.what());
  }
}

bool fileExists(const std::string& path) {
  return std::ifstream(path).good();
}

/// Resolves `base:` chains (depth-limited against cycles). A base name is looked up beside the
/// file that names it, then in the package's scenario directory. The result has no `base` key.
YAML::Node resolveBase(YAML::Node node, const std::string& dir, const std::string& scenario_dir,
                       const std::string& origin, int depth) {
  if (!node || node.IsNull()) node = YAML::Node(YAML::NodeType::Map);
  if (!node.IsMap()) throw ScenarioError(origin + ": a scenario must be a YAML map");
  if (!node["base"]) return node;
  if (depth > 8) throw ScenarioError(origin + ": 'base' chain too deep (cycle?)");
  const std::string base = node["base"].as<std::string>("");
  if (base.empty()) throw ScenarioError(origin + ": 'base' must be a scenario name");
  std::string path = base;
  if (!looksLikePath(base)) {
    path = dir + "/" + base + ".yaml";
    if (!fileExists(path)) path = scenario_dir + "/" + base + ".yaml";
  }
  YAML::Node base_node = resolveBase(loadFile(path), dirOf(path), scenario_dir, path, depth + 1);
  node.remove("base");
  return merge(base_node, node);
}

template <typename T, typename F>
std::vector<T> readList(MapReader* parent, const char* key, F read_one) {
  std::vector<T> out;
  const YAML::Node list = parent->sub(key);
  if (!list) return out;
  if (!list.IsSequence()) throw ScenarioError("'" + parent->full(key) + "' must be a list");
  for (size_t i = 0; i < list.size(); ++i) {
    T item;
    MapReader r(list[i], parent->full(key) + "[" + std::to_string(i) + "]");
    read_one(&r, &item);
    r.finish();
    out.push_back(item);
  }
  return out;
}

/// The `turbine:` section.
void readTurbine(MapReader* root, TurbineParams* p) {
  MapReader t(root->sub("turbine"), "turbine");
  for (const turbine_description::FieldSpec& f : turbine_description::fields()) {
    if (f.real) t.num(f.name, &(p->*f.real));  // `blades` is not a scenario key: 3 are drawn
  }
  t.num("blade_pitch_deg", &p->blade_pitch_deg);
  t.num("rpm", &p->rpm);
  t.num("blade_angle_at_start_deg", &p->blade_angle_at_start_deg);
  t.num("yaw_world_deg", &p->yaw_world_deg);
  t.num("nacelle_yaw_start_s", &p->nacelle_yaw_start_s);
  t.num("nacelle_yaw_rate_deg_s", &p->nacelle_yaw_rate_deg_s);
  t.num("nacelle_yaw_total_deg", &p->nacelle_yaw_total_deg);
  t.finish();
}

/// The `ground:` section.
void readGround(MapReader* root, GroundParams* p) {
  MapReader g(root->sub("ground"), "ground");
  g.num("slope_deg", &p->slope_deg);
  g.num("slope_direction_deg", &p->slope_direction_deg);
  g.num("roughness_m", &p->roughness_m);
  g.num("roughness_wavelength_m", &p->roughness_wavelength_m);
  g.finish();
}

/// The `clutter:` section.
void readClutter(MapReader* root, ClutterParams* p) {
  MapReader c(root->sub("clutter"), "clutter");
  p->trees = readList<Tree>(&c, "trees", [](MapReader* m, Tree* o) {
    m->num("x", &o->x);
    m->num("y", &o->y);
    m->num("height", &o->height);
    m->num("crown_radius", &o->crown_radius);
    m->num("trunk_radius", &o->trunk_radius);
  });
  p->bushes = readList<Bush>(&c, "bushes", [](MapReader* m, Bush* o) {
    m->num("x", &o->x);
    m->num("y", &o->y);
    m->num("radius", &o->radius);
  });
  p->buildings = readList<Building>(&c, "buildings", [](MapReader* m, Building* o) {
    m->num("x", &o->x);
    m->num("y", &o->y);
    m->num("yaw_deg", &o->yaw_deg);
    m->num("length", &o->length);
    m->num("width", &o->width);
    m->num("height", &o->height);
  });
  p->masts = readList<Mast>(&c, "masts", [](MapReader* m, Mast* o) {
    m->str("type", &o->type);
    m->num("x", &o->x);
    m->num("y", &o->y);
    m->num("height", &o->height);
    m->num("face_width", &o->face_width);
    m->num("diameter", &o->diameter);
  });
  c.finish();
}

/// The `lidar:` section.
void readLidar(MapReader* root, LidarParams* p) {
  MapReader l(root->sub("lidar"), "lidar");
  l.str("model", &p->model);
  l.str("driver", &p->driver);
  l.num("range_noise_m", &p->range_noise_m);
  l.num("dropout_prob", &p->dropout_prob);
  l.num("mount_x", &p->mount_x);
  l.num("mount_y", &p->mount_y);
  l.num("mount_z", &p->mount_z);
  l.num("mount_pitch_deg", &p->mount_pitch_deg);
  l.finish();
}

/// The `flight:` section.
void readFlight(MapReader* root, FlightParams* p) {
  MapReader f(root->sub("flight"), "flight");
  f.num("distance_m", &p->distance_m);
  f.num("bearing_deg", &p->bearing_deg);
  f.num("start_height_agl_m", &p->start_height_agl_m);
  f.num("hold_s", &p->hold_s);
  f.num("climb_rate_mps", &p->climb_rate_mps);
  f.num("climb_accel_mps2", &p->climb_accel_mps2);
  f.num("final_height_above_hub_m", &p->final_height_above_hub_m);
  f.num("hover_s", &p->hover_s);
  f.num("sway_m", &p->sway_m);
  f.num("vertical_sway_m", &p->vertical_sway_m);
  f.num("yaw_wobble_deg", &p->yaw_wobble_deg);
  f.num("tilt_wobble_deg", &p->tilt_wobble_deg);
  f.num("climb_yaw_rate_deg_s", &p->climb_yaw_rate_deg_s);
  f.finish();
}

/// The `odometry:` section.
void readOdometry(MapReader* root, OdometryParams* p) {
  MapReader o(root->sub("odometry"), "odometry");
  o.boolean("enabled", &p->enabled);
  o.num("rate_hz", &p->rate_hz);
  o.num("position_random_walk_m_per_sqrt_s", &p->position_random_walk_m_per_sqrt_s);
  o.num("vertical_random_walk_m_per_sqrt_s", &p->vertical_random_walk_m_per_sqrt_s);
  o.num("yaw_random_walk_deg_per_sqrt_s", &p->yaw_random_walk_deg_per_sqrt_s);
  o.num("yaw_bias_deg", &p->yaw_bias_deg);
  o.num("position_noise_m", &p->position_noise_m);
  o.num("yaw_noise_deg", &p->yaw_noise_deg);
  o.finish();
}

/// The `rangefinder:` section.
void readRangefinder(MapReader* root, RangefinderParams* p) {
  MapReader g(root->sub("rangefinder"), "rangefinder");
  g.num("rate_hz", &p->rate_hz);
  g.num("max_range_m", &p->max_range_m);
  g.num("min_range_m", &p->min_range_m);
  g.num("noise_m", &p->noise_m);
  g.num("dropout_prob", &p->dropout_prob);
  g.num("temperature_c", &p->temperature_c);
  g.num("beam_divergence_deg", &p->beam_divergence_deg);
  g.num("min_strength", &p->min_strength);
  g.finish();
}

Scenario fromNode(const YAML::Node& root, const std::string& origin) {
  Scenario s;
  try {
    MapReader r(root, "");
    r.str("name", &s.name);
    r.integer("seed", &s.seed);
    r.num("start_time", &s.start_time);
    readTurbine(&r, &s.turbine);
    readGround(&r, &s.ground);
    readClutter(&r, &s.clutter);
    readLidar(&r, &s.lidar);
    readFlight(&r, &s.flight);
    readOdometry(&r, &s.odometry);
    readRangefinder(&r, &s.rangefinder);
    r.finish();
  } catch (const ScenarioError& e) {
    throw ScenarioError(origin + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw ScenarioError(origin + ": " + e.what());
  }
  try {
    validateScenario(s);
  } catch (const ScenarioError& e) {
    throw ScenarioError(origin + ": " + e.what());
  }
  return s;
}

void require(bool ok, const std::string& msg) {
  if (!ok) throw ScenarioError(msg);
}

// validateScenario, one section each (the first violated rule throws, in the file's order).
void validateTurbine(const TurbineParams& t) {
  const std::string dims = turbine_description::validate(t);
  require(dims.empty(), "turbine: " + dims);
  require(t.blades == 3, "turbine.blades must be 3 (the simulator draws three blades)");
  require(t.blade_pitch_deg >= 0 && t.blade_pitch_deg <= 60, "blade_pitch_deg must be in [0, 60]");
  require(std::fabs(t.rpm) <= 40, "|rpm| must be <= 40");
  require(t.nacelle_yaw_start_s >= 0, "turbine.nacelle_yaw_start_s must be >= 0 s");
  require(t.nacelle_yaw_rate_deg_s > 0 && t.nacelle_yaw_rate_deg_s <= 20,
          "turbine.nacelle_yaw_rate_deg_s must be in (0, 20] deg/s");
  require(std::fabs(t.nacelle_yaw_total_deg) <= 360,
          "turbine.nacelle_yaw_total_deg must be in [-360, 360] deg");
}

void validateGround(const GroundParams& g) {
  require(g.slope_deg >= 0 && g.slope_deg <= 20, "ground.slope_deg must be in [0, 20]");
  require(g.roughness_m >= 0 && g.roughness_m <= 1.0, "ground.roughness_m must be in [0, 1]");
  require(g.roughness_wavelength_m >= 0.5, "ground.roughness_wavelength_m must be >= 0.5 m");
}

/// Trees, bushes, buildings and masts must keep clear of the tower and the rotor of `t`.
void validateClutter(const ClutterParams& clutter, const TurbineParams& t) {
  const double keep_out = t.rotor_radius + 5.0;  // clutter must not touch the turbine
  auto clear_of_turbine = [&](double x, double y, double radius, const std::string& what) {
    require(std::hypot(x, y) - radius > t.tower_diameter_foot / 2 + 2.0,
            what + " must not touch the tower");
  };
  for (size_t i = 0; i < clutter.trees.size(); ++i) {
    const Tree& c = clutter.trees[i];
    const std::string n = "clutter.trees[" + std::to_string(i) + "]";
    require(c.height > 0 && c.height <= 40, n + ".height must be in (0, 40] m");
    require(c.crown_radius > 0 && 2 * c.crown_radius <= c.height,
            n + ".crown_radius must be > 0 and <= height/2");
    require(c.trunk_radius > 0 && c.trunk_radius < c.crown_radius,
            n + ".trunk_radius must be in (0, crown_radius)");
    require(c.height < t.hub_height - t.rotor_radius - 0.5 || std::hypot(c.x, c.y) > keep_out,
            n + " is so tall and close that it would touch the rotor");
    clear_of_turbine(c.x, c.y, c.crown_radius, n);
  }
  for (size_t i = 0; i < clutter.bushes.size(); ++i) {
    const Bush& c = clutter.bushes[i];
    const std::string n = "clutter.bushes[" + std::to_string(i) + "]";
    require(c.radius > 0 && c.radius <= 5, n + ".radius must be in (0, 5] m");
    clear_of_turbine(c.x, c.y, c.radius, n);
  }
  for (size_t i = 0; i < clutter.buildings.size(); ++i) {
    const Building& c = clutter.buildings[i];
    const std::string n = "clutter.buildings[" + std::to_string(i) + "]";
    require(c.length > 0 && c.width > 0 && c.height > 0, n + " dimensions must be > 0 m");
    require(c.height < t.hub_height - t.rotor_radius - 0.5 ||
                std::hypot(c.x, c.y) > keep_out + std::hypot(c.length, c.width) / 2,
            n + " would touch the rotor");
    clear_of_turbine(c.x, c.y, std::hypot(c.length, c.width) / 2, n);
  }
  for (size_t i = 0; i < clutter.masts.size(); ++i) {
    const Mast& c = clutter.masts[i];
    const std::string n = "clutter.masts[" + std::to_string(i) + "]";
    require(c.type == "lattice" || c.type == "pole", n + ".type must be 'lattice' or 'pole'");
    require(c.height > 0 && c.height <= 200, n + ".height must be in (0, 200] m");
    require(c.face_width > 0 && c.diameter > 0, n + ".face_width and .diameter must be > 0 m");
    require(std::hypot(c.x, c.y) > keep_out + c.face_width,
            n + " must stand outside the rotor radius + 5 m");
  }
}

void validateLidar(const LidarParams& l) {
  require(l.model == "os1-64" || l.model == "os1-32" || l.model == "vlp16" || l.model == "mid360",
          "lidar.model must be one of os1-64, os1-32, vlp16, mid360 (got '" + l.model + "')");
  {
    const std::string d = lidarDriver(l);
    const bool ouster = l.model == "os1-64" || l.model == "os1-32";
    require((ouster && (d == "ouster_example1" || d == "ouster_example2" || d == "ouster_ros")) ||
                (l.model == "vlp16" && d == "velodyne") ||
                (l.model == "mid360" && d == "livox_ros_driver2"),
            "lidar.driver '" + l.driver + "' does not publish a " + l.model +
                " (os1-*: ouster_example1 | ouster_example2 | ouster_ros, vlp16: velodyne, "
                "mid360: livox_ros_driver2, or default)");
  }
  require(l.range_noise_m >= 0 && l.range_noise_m <= 1.0, "lidar.range_noise_m must be in [0, 1]");
  require(l.dropout_prob >= 0 && l.dropout_prob < 1, "lidar.dropout_prob must be in [0, 1)");
  require(std::fabs(l.mount_pitch_deg) <= 60, "lidar.mount_pitch_deg must be in [-60, 60]");
}

/// The flight around the turbine `t`.
void validateFlight(const FlightParams& f, const TurbineParams& t) {
  require(f.distance_m > t.rotor_radius + t.rotor_overhang + 5.0,
          "flight.distance_m must exceed rotor_radius + rotor_overhang + 5 m (safe distance)");
  require(f.distance_m <= 500, "flight.distance_m must be <= 500 m");
  require(std::fabs(f.bearing_deg) <= 180, "flight.bearing_deg must be in [-180, 180]");
  require(f.start_height_agl_m > 0.2, "flight.start_height_agl_m must be > 0.2 m");
  require(f.hold_s >= 0 && f.hover_s >= 0, "flight.hold_s and flight.hover_s must be >= 0 s");
  require(f.climb_rate_mps > 0.1 && f.climb_rate_mps <= 10,
          "flight.climb_rate_mps must be in (0.1, 10] m/s");
  require(f.climb_accel_mps2 > 0.05 && f.climb_accel_mps2 <= 10,
          "flight.climb_accel_mps2 must be in (0.05, 10] m/s^2");
  require(t.hub_height + f.final_height_above_hub_m > f.start_height_agl_m + 1.0,
          "the final height must be above the take-off height");
  require(f.sway_m >= 0 && f.sway_m <= 5 && f.vertical_sway_m >= 0 && f.vertical_sway_m <= 5,
          "flight.sway_m / vertical_sway_m must be in [0, 5] m");
  require(f.yaw_wobble_deg >= 0 && f.yaw_wobble_deg <= 30 && f.tilt_wobble_deg >= 0 &&
              f.tilt_wobble_deg <= 15,
          "flight.yaw_wobble_deg must be in [0, 30] and tilt_wobble_deg in [0, 15]");
  require(std::fabs(f.climb_yaw_rate_deg_s) <= 180,
          "flight.climb_yaw_rate_deg_s must be in [-180, 180] deg/s");
}

void validateOdometry(const OdometryParams& o) {
  require(o.rate_hz >= 1 && o.rate_hz <= 1000, "odometry.rate_hz must be in [1, 1000]");
  require(o.position_random_walk_m_per_sqrt_s >= 0 && o.vertical_random_walk_m_per_sqrt_s >= 0 &&
              o.yaw_random_walk_deg_per_sqrt_s >= 0 && o.position_noise_m >= 0 &&
              o.yaw_noise_deg >= 0,
          "odometry noise and random-walk densities must be >= 0");
  require(std::fabs(o.yaw_bias_deg) <= 30, "odometry.yaw_bias_deg must be in [-30, 30]");
}

void validateRangefinder(const RangefinderParams& r) {
  require(r.rate_hz >= 1 && r.rate_hz <= 10000, "rangefinder.rate_hz must be in [1, 10000]");
  require(r.min_range_m >= 0 && r.max_range_m > r.min_range_m && r.max_range_m <= 600,
          "rangefinder ranges must satisfy 0 <= min_range_m < max_range_m <= 600 (655.35 m is "
          "the protocol's limit)");
  require(r.beam_divergence_deg >= 0 && r.beam_divergence_deg <= 10,
          "rangefinder.beam_divergence_deg must be in [0, 10]");
  require(r.min_strength >= 0 && r.min_strength < 65535,
          "rangefinder.min_strength must be in [0, 65535)");
  require(r.noise_m >= 0 && r.dropout_prob >= 0 && r.dropout_prob < 1,
          "rangefinder.noise_m must be >= 0 and dropout_prob in [0, 1)");
}

}  // namespace

Scenario loadScenario(const std::string& name_or_path, const std::string& scenario_dir) {
  if (name_or_path.empty()) throw ScenarioError("empty scenario name");
  const std::string path =
      looksLikePath(name_or_path) ? name_or_path : scenario_dir + "/" + name_or_path + ".yaml";
  YAML::Node top = loadFile(path);
  const bool named = top && top.IsMap() && top["name"];
  YAML::Node node = resolveBase(top, dirOf(path), scenario_dir, path, 0);
  if (!named && node.IsMap()) {
    // A file without `name:` is named after itself, not after its base.
    std::string stem = path.substr(path.rfind('/') == std::string::npos ? 0 : path.rfind('/') + 1);
    if (stem.size() > 5 && stem.compare(stem.size() - 5, 5, ".yaml") == 0)
      stem.resize(stem.size() - 5);
    node["name"] = stem;
  }
  return fromNode(node, path);
}

Scenario parseScenario(const std::string& yaml_text, const std::string& scenario_dir,
                       const std::string& origin) {
  YAML::Node node;
  try {
    node = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(origin + " is not valid YAML: " + e.what());
  }
  return fromNode(resolveBase(node, scenario_dir, scenario_dir, origin, 0), origin);
}

std::string lidarDriver(const LidarParams& l) {
  if (l.driver != "default") return l.driver;
  if (l.model == "vlp16") return "velodyne";
  if (l.model == "mid360") return "livox_ros_driver2";
  return "ouster_example2";
}

void validateScenario(const Scenario& s) {
  validateTurbine(s.turbine);
  require(s.start_time > 1.0, "start_time must be a positive bag time in s");
  validateGround(s.ground);
  validateClutter(s.clutter, s.turbine);
  validateLidar(s.lidar);
  validateFlight(s.flight, s.turbine);
  validateOdometry(s.odometry);
  validateRangefinder(s.rangefinder);
}

std::string scenarioToYaml(const Scenario& s) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << s.name;
  e << YAML::Key << "seed" << YAML::Value << s.seed;
  e << YAML::Key << "start_time" << YAML::Value << s.start_time;
  const TurbineParams& t = s.turbine;
  e << YAML::Key << "turbine" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "hub_height" << YAML::Value << t.hub_height;
  e << YAML::Key << "rotor_radius" << YAML::Value << t.rotor_radius;
  e << YAML::Key << "rotor_width" << YAML::Value << t.rotor_width;
  e << YAML::Key << "rotor_overhang" << YAML::Value << t.rotor_overhang;
  e << YAML::Key << "rotor_tilt_deg" << YAML::Value << t.rotor_tilt_deg;
  e << YAML::Key << "tower_diameter_foot" << YAML::Value << t.tower_diameter_foot;
  e << YAML::Key << "tower_diameter_top" << YAML::Value << t.tower_diameter_top;
  e << YAML::Key << "nacelle_length" << YAML::Value << t.nacelle_length;
  e << YAML::Key << "nacelle_width" << YAML::Value << t.nacelle_width;
  e << YAML::Key << "nacelle_height" << YAML::Value << t.nacelle_height;
  e << YAML::Key << "hub_diameter" << YAML::Value << t.hub_diameter;
  e << YAML::Key << "blade_chord_root" << YAML::Value << t.blade_chord_root;
  e << YAML::Key << "blade_chord_tip" << YAML::Value << t.blade_chord_tip;
  e << YAML::Key << "blade_pitch_deg" << YAML::Value << t.blade_pitch_deg;
  e << YAML::Key << "rpm" << YAML::Value << t.rpm;
  e << YAML::Key << "blade_angle_at_start_deg" << YAML::Value << t.blade_angle_at_start_deg;
  e << YAML::Key << "yaw_world_deg" << YAML::Value << t.yaw_world_deg;
  e << YAML::Key << "nacelle_yaw_start_s" << YAML::Value << t.nacelle_yaw_start_s;
  e << YAML::Key << "nacelle_yaw_rate_deg_s" << YAML::Value << t.nacelle_yaw_rate_deg_s;
  e << YAML::Key << "nacelle_yaw_total_deg" << YAML::Value << t.nacelle_yaw_total_deg;
  e << YAML::EndMap;
  e << YAML::Key << "ground" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "slope_deg" << YAML::Value << s.ground.slope_deg;
  e << YAML::Key << "slope_direction_deg" << YAML::Value << s.ground.slope_direction_deg;
  e << YAML::Key << "roughness_m" << YAML::Value << s.ground.roughness_m;
  e << YAML::Key << "roughness_wavelength_m" << YAML::Value << s.ground.roughness_wavelength_m;
  e << YAML::EndMap;
  e << YAML::Key << "lidar" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "model" << YAML::Value << s.lidar.model;
  e << YAML::Key << "driver" << YAML::Value << lidarDriver(s.lidar);
  e << YAML::Key << "range_noise_m" << YAML::Value << s.lidar.range_noise_m;
  e << YAML::Key << "dropout_prob" << YAML::Value << s.lidar.dropout_prob;
  e << YAML::Key << "mount_x" << YAML::Value << s.lidar.mount_x;
  e << YAML::Key << "mount_y" << YAML::Value << s.lidar.mount_y;
  e << YAML::Key << "mount_z" << YAML::Value << s.lidar.mount_z;
  e << YAML::Key << "mount_pitch_deg" << YAML::Value << s.lidar.mount_pitch_deg;
  e << YAML::EndMap;
  const FlightParams& f = s.flight;
  e << YAML::Key << "flight" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "distance_m" << YAML::Value << f.distance_m;
  e << YAML::Key << "bearing_deg" << YAML::Value << f.bearing_deg;
  e << YAML::Key << "start_height_agl_m" << YAML::Value << f.start_height_agl_m;
  e << YAML::Key << "hold_s" << YAML::Value << f.hold_s;
  e << YAML::Key << "climb_rate_mps" << YAML::Value << f.climb_rate_mps;
  e << YAML::Key << "climb_accel_mps2" << YAML::Value << f.climb_accel_mps2;
  e << YAML::Key << "final_height_above_hub_m" << YAML::Value << f.final_height_above_hub_m;
  e << YAML::Key << "hover_s" << YAML::Value << f.hover_s;
  e << YAML::Key << "sway_m" << YAML::Value << f.sway_m;
  e << YAML::Key << "vertical_sway_m" << YAML::Value << f.vertical_sway_m;
  e << YAML::Key << "yaw_wobble_deg" << YAML::Value << f.yaw_wobble_deg;
  e << YAML::Key << "tilt_wobble_deg" << YAML::Value << f.tilt_wobble_deg;
  e << YAML::Key << "climb_yaw_rate_deg_s" << YAML::Value << f.climb_yaw_rate_deg_s;
  e << YAML::EndMap;
  const OdometryParams& o = s.odometry;
  e << YAML::Key << "odometry" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "enabled" << YAML::Value << o.enabled;
  e << YAML::Key << "drift" << YAML::Value
    << (o.enabled &&
        (o.position_random_walk_m_per_sqrt_s > 0 || o.vertical_random_walk_m_per_sqrt_s > 0 ||
         o.yaw_random_walk_deg_per_sqrt_s > 0 || o.yaw_bias_deg != 0));
  e << YAML::Key << "rate_hz" << YAML::Value << o.rate_hz;
  e << YAML::Key << "position_random_walk_m_per_sqrt_s" << YAML::Value
    << o.position_random_walk_m_per_sqrt_s;
  e << YAML::Key << "vertical_random_walk_m_per_sqrt_s" << YAML::Value
    << o.vertical_random_walk_m_per_sqrt_s;
  e << YAML::Key << "yaw_random_walk_deg_per_sqrt_s" << YAML::Value
    << o.yaw_random_walk_deg_per_sqrt_s;
  e << YAML::Key << "yaw_bias_deg" << YAML::Value << o.yaw_bias_deg;
  e << YAML::Key << "position_noise_m" << YAML::Value << o.position_noise_m;
  e << YAML::Key << "yaw_noise_deg" << YAML::Value << o.yaw_noise_deg;
  e << YAML::EndMap;
  const RangefinderParams& r = s.rangefinder;
  e << YAML::Key << "rangefinder" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "rate_hz" << YAML::Value << r.rate_hz;
  e << YAML::Key << "max_range_m" << YAML::Value << r.max_range_m;
  e << YAML::Key << "min_range_m" << YAML::Value << r.min_range_m;
  e << YAML::Key << "noise_m" << YAML::Value << r.noise_m;
  e << YAML::Key << "dropout_prob" << YAML::Value << r.dropout_prob;
  e << YAML::Key << "temperature_c" << YAML::Value << r.temperature_c;
  e << YAML::Key << "beam_divergence_deg" << YAML::Value << r.beam_divergence_deg;
  e << YAML::Key << "min_strength" << YAML::Value << r.min_strength;
  e << YAML::EndMap;
  e << YAML::EndMap;
  return e.c_str();
}

}  // namespace turbine_sim
