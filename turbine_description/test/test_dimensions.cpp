// The C++ header against the schema (config/dimensions.schema.yaml), the default turbine file and
// the cases shared with the Python tests (test/cases.yaml).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <set>
#include <string>

#include "turbine_description/dimensions.h"
#include "turbine_description/geometry.h"
#include "turbine_description/load.h"

namespace td = turbine_description;

namespace {

const std::string kDir = TURBINE_DESCRIPTION_SOURCE_DIR;

YAML::Node schema() {
  return YAML::LoadFile(kDir + "/config/dimensions.schema.yaml");
}
YAML::Node cases() {
  return YAML::LoadFile(kDir + "/test/cases.yaml");
}

// The dimensions of a case: defaults, then the case's `set` mapping.
td::TurbineDimensions dimsOf(const YAML::Node& set) {
  td::TurbineDimensions d;
  for (const auto& kv : set) {
    std::string error;
    const std::string name = kv.first.as<std::string>();
    EXPECT_TRUE(td::setField(&d, name, kv.second.as<double>(), &error)) << error;
  }
  return d;
}

// "(0, 300]" -> lo, hi and the inclusive flags.
struct Range {
  double lo, hi;
  bool lo_inc, hi_inc;
};
Range parseRange(const std::string& s) {
  Range r{};
  r.lo_inc = s.front() == '[';
  r.hi_inc = s.back() == ']';
  const auto comma = s.find(',');
  r.lo = std::stod(s.substr(1, comma - 1));
  r.hi = std::stod(s.substr(comma + 1, s.size() - comma - 2));
  return r;
}

}  // namespace

TEST(Schema, FieldsMatchTheSchemaInOrderNameUnitTypeDefaultAndRange) {
  const YAML::Node fields = schema()["fields"];
  ASSERT_TRUE(fields.IsMap());
  ASSERT_EQ(fields.size(), td::fields().size())
      << "the schema and dimensions.h list different fields";
  const td::TurbineDimensions defaults;
  std::size_t i = 0;
  for (const auto& kv : fields) {
    const td::FieldSpec& f = td::fields()[i++];
    const std::string name = kv.first.as<std::string>();
    SCOPED_TRACE(name);
    EXPECT_EQ(name, f.name);
    EXPECT_EQ(kv.second["unit"].as<std::string>(), f.unit);
    EXPECT_EQ(kv.second["type"].as<std::string>() == "int", f.isInteger());
    EXPECT_EQ(kv.second["default"].as<double>(), f.get(defaults));
    const Range r = parseRange(kv.second["range"].as<std::string>());
    EXPECT_EQ(r.lo, f.lo);
    EXPECT_EQ(r.hi, f.hi);
    EXPECT_EQ(r.lo_inc, f.lo_inclusive);
    EXPECT_EQ(r.hi_inc, f.hi_inclusive);
    EXPECT_EQ(kv.second["range"].as<std::string>(), td::rangeText(f));
    EXPECT_EQ(td::findField(name), &f);
  }
}

TEST(Schema, ConstantsMatchTheSchema) {
  const YAML::Node c = schema()["constants"];
  EXPECT_EQ(c["nacelle_gap_m"]["value"].as<double>(), td::kNacelleGap_m);
  EXPECT_EQ(c["ground_clearance_m"]["value"].as<double>(), td::kGroundClearance_m);
  EXPECT_EQ(c["min_tower_height_m"]["value"].as<double>(), td::kMinTowerHeight_m);
  EXPECT_EQ(c.size(), 3u) << "a constant was added to the schema: add it to dimensions.h";
}

TEST(Schema, DefaultTurbineFileHoldsEveryFieldWithTheContractDefault) {
  const YAML::Node file = YAML::LoadFile(kDir + "/config/turbines/default.yaml");
  const td::TurbineDimensions defaults;
  std::set<std::string> seen;
  for (const auto& kv : file) {
    const std::string name = kv.first.as<std::string>();
    const td::FieldSpec* f = td::findField(name);
    ASSERT_NE(f, nullptr) << "default.yaml has an unknown key " << name;
    EXPECT_EQ(kv.second.as<double>(), f->get(defaults)) << name;
    seen.insert(name);
  }
  EXPECT_EQ(seen.size(), td::fields().size()) << "default.yaml misses a dimension";
  EXPECT_EQ(td::validate(defaults), "");
}

TEST(Validate, SharedCasesGiveExactlyTheSchemaMessages) {
  for (const auto& c : cases()["validation"]) {
    const std::string name = c["name"].as<std::string>();
    SCOPED_TRACE(name);
    const td::TurbineDimensions d = dimsOf(c["set"]);
    std::vector<std::string> expected;
    for (const auto& p : c["problems"]) expected.push_back(p.as<std::string>());
    EXPECT_EQ(td::problems(d), expected);
    std::string joined;
    for (const auto& p : expected) joined += (joined.empty() ? "" : "; ") + p;
    EXPECT_EQ(td::validate(d), joined);
  }
}

TEST(Validate, EveryRuleOfTheSchemaIsExercisedBySomeCase) {
  // Each rule's message starts with the text before its first '{': a case must produce it, or
  // the rule has no test in either language.
  for (const auto& rule : schema()["rules"]) {
    const std::string msg = rule["message"].as<std::string>();
    const std::string head = msg.substr(0, msg.find('{'));
    bool found = false;
    for (const auto& c : cases()["validation"]) {
      for (const auto& p : c["problems"]) found |= p.as<std::string>().rfind(head, 0) == 0;
    }
    EXPECT_TRUE(found) << "no case in test/cases.yaml for rule " << rule["id"].as<std::string>();
  }
}

TEST(SetField, RefusesAnUnknownNameAndAFractionalBladeCount) {
  td::TurbineDimensions d;
  std::string error;
  EXPECT_FALSE(td::setField(&d, "hub_heigth", 50.0, &error));
  EXPECT_EQ(error, "unknown turbine dimension 'hub_heigth'");
  EXPECT_FALSE(td::setField(&d, "blades", 2.5, &error));
  EXPECT_EQ(error, "blades must be a whole number, got 2.5");
  EXPECT_EQ(d.blades, 3);
  EXPECT_TRUE(td::setField(&d, "blades", 4.0, &error));
  EXPECT_EQ(d.blades, 4);
  EXPECT_TRUE(td::setField(&d, "hub_height", 60.0, &error));
  EXPECT_EQ(d.hub_height, 60.0);
}

TEST(Geometry, SharedRayCases) {
  for (const auto& c : cases()["rays"]) {
    const std::string name = c["name"].as<std::string>();
    SCOPED_TRACE(name);
    const td::TurbineDimensions d = dimsOf(c["set"]);
    const auto pose = c["pose"].as<std::vector<double>>();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(pose[0], pose[1], pose[2]);
    T.linear() =
        Eigen::AngleAxisd(pose[3] * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const auto o = c["origin"].as<std::vector<double>>();
    const auto v = c["direction"].as<std::vector<double>>();
    const td::DiscHit h = td::intersectDisc(d, T, Eigen::Vector3d(o[0], o[1], o[2]),
                                            Eigen::Vector3d(v[0], v[1], v[2]));
    const YAML::Node e = c["expect"];
    const double tol = 1e-9;
    EXPECT_EQ(h.hits, e["hits"].as<bool>());
    if (e["reason"]) {
      EXPECT_EQ(h.reason, e["reason"].as<std::string>());
    }
    if (e["distance_m"]) {
      EXPECT_NEAR(h.distance_m, e["distance_m"].as<double>(), tol);
    }
    if (e["radial_m"]) {
      EXPECT_NEAR(h.radial_m, e["radial_m"].as<double>(), tol);
    }
    if (e["blade_angle_deg"]) {
      EXPECT_NEAR(h.blade_angle_rad * 180.0 / M_PI, e["blade_angle_deg"].as<double>(), 1e-7);
    }
    if (e["slab_length_m"]) {
      EXPECT_NEAR(h.slab_length_m, e["slab_length_m"].as<double>(), tol);
    }
    if (e["incidence_cos"]) {
      EXPECT_NEAR(h.incidence_cos, e["incidence_cos"].as<double>(), tol);
    }
    if (e["front_side"]) {
      EXPECT_EQ(h.front_side, e["front_side"].as<bool>());
    }
    if (e["point_turbine"]) {
      const auto p = e["point_turbine"].as<std::vector<double>>();
      EXPECT_LT((h.point_turbine - Eigen::Vector3d(p[0], p[1], p[2])).norm(), 1e-9);
    }
  }
}

TEST(Geometry, DerivedPartsOfTheDefaultTurbine) {
  const YAML::Node g = cases()["geometry_default"];
  const td::TurbineDimensions d;
  auto vec = [&g](const char* key) {
    const auto v = g[key].as<std::vector<double>>();
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
  EXPECT_LT((td::hubCentre(d) - vec("hub_centre")).norm(), 1e-12);
  EXPECT_LT((td::rotorAxis(d) - vec("rotor_axis")).norm(), 1e-12);
  EXPECT_LT((td::discUp(d) - vec("disc_up")).norm(), 1e-12);
  EXPECT_NEAR(td::discUp(d).dot(td::rotorAxis(d)), 0.0, 1e-15);
  EXPECT_LT((td::discUp(d).cross(td::rotorAxis(d)) - td::discSide(d)).norm(), 1e-12)
      << "side must be up x axis (+y) for the blade angle convention";
  EXPECT_DOUBLE_EQ(td::towerTop_m(d), g["tower_top_z"].as<double>());
  const td::Box box = td::nacelleBox(d);
  EXPECT_LT((box.min - vec("nacelle_box_min")).norm(), 1e-12);
  EXPECT_LT((box.max - vec("nacelle_box_max")).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(td::bladeRoot_m(d), g["blade_root_m"].as<double>());
  for (const auto& rc : g["blade_chord_m"]) {
    const auto pair = rc.as<std::vector<double>>();
    EXPECT_NEAR(td::bladeChord_m(d, pair[0]), pair[1], 1e-12) << "r = " << pair[0];
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

// ------------------------------------------------------------------ loadDimensions
namespace {
// A parameter source as param_loader::StrictLoader looks to loadDimensions: get() false when the
// key is missing (the source records it).
struct MapSource {
  std::map<std::string, double> values;
  std::vector<std::string> missing;
  template <typename T>
  bool get(const std::string& key, T* out) {
    const auto it = values.find(key);
    if (it == values.end()) {
      missing.push_back(key);
      return false;
    }
    *out = static_cast<T>(it->second);
    return true;
  }
};
}  // namespace

TEST(Load, ReadsEveryFieldOfTheSchemaUnderThePrefix) {
  MapSource src;
  const td::TurbineDimensions defaults;
  for (const td::FieldSpec& f : td::fields())
    src.values[std::string("turbine/") + f.name] = f.get(defaults) + 1.0;
  td::TurbineDimensions d;
  EXPECT_TRUE(td::loadDimensions(src, "turbine/", &d));
  EXPECT_TRUE(src.missing.empty());
  for (const td::FieldSpec& f : td::fields()) EXPECT_EQ(f.get(d), f.get(defaults) + 1.0) << f.name;
}

TEST(Load, AMissingKeyIsTheSourcesErrorAndFalse) {
  MapSource src;
  const td::TurbineDimensions defaults;
  for (const td::FieldSpec& f : td::fields())
    src.values[std::string("t/") + f.name] = f.get(defaults);
  src.values.erase("t/blades");
  src.values.erase("t/nacelle_length");
  td::TurbineDimensions d;
  EXPECT_FALSE(td::loadDimensions(src, "t/", &d));
  EXPECT_EQ(src.missing, (std::vector<std::string>{"t/nacelle_length", "t/blades"}));
}
