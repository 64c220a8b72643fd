// Scenario files: every shipped scenario loads; bad files are rejected with a message that names
// the problem.
#include <gtest/gtest.h>

#include <dirent.h>

#include <string>
#include <vector>

#include "test_helpers.h"
#include "turbine_sim/scenario.h"

using turbine_sim::parseScenario;
using turbine_sim::ScenarioError;
using turbine_sim_test::scenarioDir;

namespace {

/// The message of the ScenarioError thrown by parsing `yaml`, or "" if it parsed.
std::string errorOf(const std::string& yaml) {
  try {
    parseScenario(yaml, scenarioDir(), "test.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Scenario, EveryShippedScenarioLoads) {
  DIR* d = opendir(scenarioDir().c_str());
  ASSERT_NE(d, nullptr);
  std::vector<std::string> names;
  while (dirent* e = readdir(d)) {
    const std::string f = e->d_name;
    if (f.size() > 5 && f.substr(f.size() - 5) == ".yaml")
      names.push_back(f.substr(0, f.size() - 5));
  }
  closedir(d);
  for (const char* required : {"paper_os1_64", "vlp16", "off_axis_60", "clutter_mast",
                               "stopped_rotor", "drift", "slope", "large_turbine"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  }
  for (const std::string& n : names) {
    turbine_sim::Scenario s;
    ASSERT_NO_THROW(s = turbine_sim::loadScenario(n, scenarioDir())) << n;
    EXPECT_EQ(s.name, n);
  }
}

TEST(Scenario, BaseIsOverriddenKeyByKey) {
  const turbine_sim::Scenario s = parseScenario(
      "base: paper_os1_64\nname: x\nturbine: {rpm: 7.5}\nlidar: {model: vlp16}\n", scenarioDir());
  EXPECT_EQ(s.name, "x");
  EXPECT_DOUBLE_EQ(s.turbine.rpm, 7.5);
  EXPECT_DOUBLE_EQ(s.turbine.hub_height, 45.0);  // from the base
  EXPECT_EQ(s.lidar.model, "vlp16");
  EXPECT_DOUBLE_EQ(s.lidar.range_noise_m, 0.03);
  const turbine_sim::Scenario m = turbine_sim::loadScenario("clutter_mast", scenarioDir());
  EXPECT_EQ(m.clutter.masts.size(), 2u);
  EXPECT_EQ(m.clutter.masts[0].type, "lattice");
  EXPECT_GE(m.clutter.masts[0].height, 30.0);
  EXPECT_LE(m.clutter.masts[0].height, 50.0);
}

TEST(Scenario, BadFilesAreRejectedWithClearMessages) {
  struct Case {
    const char* yaml;
    const char* expect;  ///< substring of the message
  };
  const Case cases[] = {
      {"turbine: {rotor_radius: -3}", "turbine: rotor_radius (-3 m) must be in (0, 200] m"},
      {"turbine: {rotor_radius: 44}", "the blade tips would hit the ground"},
      {"turbine: {rotor_tilt_deg: 16}", "turbine: rotor_tilt_deg (16 deg) must be in [0, 15] deg"},
      {"turbine: {rotor_overhang: 1.0}", "disc would cut"},
      {"turbine: {tower_diameter_top: 5}",
       "tower_diameter_top (5 m) must not exceed tower_diameter_foot"},
      {"turbine: {hub_height: .nan}", "'turbine.hub_height' must be finite"},
      {"turbine: {hub_height: tall}", "'turbine.hub_height' must be a number"},
      {"turbine: {hub_hieght: 45}", "unknown key 'turbine.hub_hieght'"},
      {"wind: 3", "unknown key 'wind'"},
      {"turbine: [1, 2]", "'turbine' must be a map"},
      {"lidar: {model: hdl64}", "lidar.model must be one of"},
      {"lidar: {dropout_prob: 1.5}", "dropout_prob"},
      {"flight: {distance_m: 20}", "flight.distance_m must exceed"},
      {"flight: {climb_rate_mps: 0}", "climb_rate_mps"},
      {"seed: -4", "'seed' must be >= 0"},
      {"odometry: {enabled: maybe}", "'odometry.enabled' must be true or false"},
      {"clutter: {masts: [{x: 10, y: 0}]}", "must stand outside the rotor radius"},
      {"clutter: {masts: [{type: tripod, x: 80, y: 0}]}", "'lattice' or 'pole'"},
      {"clutter: {trees: [{x: 1, y: 0}]}", "must not touch the tower"},
      {"clutter: {trees: [{x: 50, y: 0, heigth: 5}]}", "unknown key 'clutter.trees[0].heigth'"},
      {"clutter: {trees: {x: 1}}", "'clutter.trees' must be a list"},
      {"base: no_such_scenario", "cannot open scenario file"},
      {"{{{ not yaml", "not valid YAML"},
      {"- just\n- a list\n", "must be a YAML map"},
  };
  for (const Case& c : cases) {
    const std::string msg = errorOf(c.yaml);
    EXPECT_NE(msg.find(c.expect), std::string::npos)
        << "yaml: " << c.yaml << "\n  message: '" << msg << "'\n  expected: '" << c.expect << "'";
  }
  // An empty file is the default scenario (valid).
  EXPECT_EQ(errorOf(""), "");
  EXPECT_THROW(turbine_sim::loadScenario("/nonexistent/x.yaml", scenarioDir()), ScenarioError);
  EXPECT_THROW(turbine_sim::loadScenario("", scenarioDir()), ScenarioError);
}

TEST(Scenario, DumpRoundTrips) {
  const turbine_sim::Scenario s = turbine_sim::loadScenario("large_turbine", scenarioDir());
  const std::string yaml = turbine_sim::scenarioToYaml(s);
  // The dump drops the clutter lists and has the derived odometry.drift key:
  // parse it back after removing the derived key.
  std::string cleaned = yaml;
  const size_t p = cleaned.find("  drift: ");
  ASSERT_NE(p, std::string::npos);
  cleaned.erase(p, cleaned.find('\n', p) - p + 1);
  const turbine_sim::Scenario r = parseScenario(cleaned, scenarioDir());
  EXPECT_DOUBLE_EQ(r.turbine.hub_height, 100.0);
  EXPECT_EQ(r.lidar.model, "os1-32");
  EXPECT_DOUBLE_EQ(r.flight.climb_rate_mps, s.flight.climb_rate_mps);
  EXPECT_DOUBLE_EQ(r.rangefinder.beam_divergence_deg, s.rangefinder.beam_divergence_deg);
  EXPECT_DOUBLE_EQ(r.odometry.yaw_bias_deg, s.odometry.yaw_bias_deg);
}
