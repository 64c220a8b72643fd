// Scenario description of the simulator: every parameter of the world, the sensor, the flight and
// the odometry error, with units in the names. ROS-free (yaml-cpp only at the loading edge).
//
// A scenario file is YAML with the sections below; any key may be omitted (defaults here) and a
// file may name a `base:` scenario whose values it overrides. Unknown keys, wrong types, NaN and
// inconsistent dimensions are rejected with a ScenarioError that names the offending key.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "turbine_description/dimensions.h"

namespace turbine_sim {

/// Thrown for an unreadable, malformed or physically inconsistent scenario.
class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(const std::string& what) : std::runtime_error(what) {}
};

/// The turbine's dimensions (the stack's one definition, turbine_description/dimensions.h,
/// docs/CONTRACTS.md section 2; the simulator draws `blades` = 3) plus the simulator-only state.
struct TurbineParams : turbine_description::TurbineDimensions {
  double blade_pitch_deg = 15.0;  ///< deg, angle of the flat blade's chord out of the disc plane
  double rpm = 12.0;              ///< rev/min, clockwise seen from the front (+x); 0 = stopped
  double blade_angle_at_start_deg = 0.0;  ///< deg, blade 0 from straight up, clockwise from front
  double yaw_world_deg = 30.0;            ///< deg, yaw of the turbine frame in world
  // Nacelle yaw during the flight (issue 12): nacelle, hub and rotor turn about the tower axis,
  // starting at nacelle_yaw_start_s at nacelle_yaw_rate_deg_s until nacelle_yaw_total_deg is
  // reached (signed: + is counter-clockwise seen from above). 0 total = a still nacelle.
  double nacelle_yaw_start_s = 0.0;     ///< s since the scenario start
  double nacelle_yaw_rate_deg_s = 1.0;  ///< deg/s, > 0
  double nacelle_yaw_total_deg = 0.0;   ///< deg
};

struct GroundParams {
  double slope_deg = 0.0;               ///< deg, inclination of the ground plane
  double slope_direction_deg = 0.0;     ///< deg, uphill direction in the turbine frame (0 = +x)
  double roughness_m = 0.05;            ///< m, amplitude of the deterministic roughness
  double roughness_wavelength_m = 6.0;  ///< m, dominant wavelength of the roughness
};

struct Tree {
  double x = 0, y = 0;        ///< m, turbine frame
  double height = 8.0;        ///< m, top of the crown above the ground
  double crown_radius = 2.0;  ///< m
  double trunk_radius = 0.2;  ///< m
};
struct Bush {
  double x = 0, y = 0;  ///< m, turbine frame
  double radius = 1.0;  ///< m (a sphere sunk to 40 % into the ground)
};
struct Building {
  double x = 0, y = 0;                        ///< m, centre, turbine frame
  double yaw_deg = 0;                         ///< deg
  double length = 12, width = 8, height = 6;  ///< m
};
struct Mast {
  std::string type = "lattice";  ///< "lattice" (3-leg steel lattice) or "pole" (solid cylinder)
  double x = 0, y = 0;           ///< m, turbine frame
  double height = 40.0;          ///< m
  double face_width = 1.5;       ///< m, lattice face width (lattice only)
  double diameter = 0.5;         ///< m, pole diameter (pole only)
};
struct ClutterParams {
  std::vector<Tree> trees;
  std::vector<Bush> bushes;
  std::vector<Building> buildings;
  std::vector<Mast> masts;
};

struct LidarParams {
  std::string model = "os1-64";  ///< os1-64 | os1-32 | vlp16 | mid360
  /// Which driver's message the simulator writes (docs/CONTRACTS.md 3): "default" (os1-*:
  /// ouster_example2, vlp16: velodyne, mid360: livox_ros_driver2), ouster_example1 |
  /// ouster_example2 | ouster_ros (os1-*), velodyne (vlp16), livox_ros_driver2 (mid360).
  std::string driver = "default";
  double range_noise_m = 0.03;                          ///< m, 1-sigma Gaussian range noise
  double dropout_prob = 0.02;                           ///< probability that a valid return is lost
  double mount_x = 0.0, mount_y = 0.0, mount_z = 0.15;  ///< m, sensor origin in base_link
  double mount_pitch_deg = 0.0;  ///< deg, about base_link y (positive tilts the x axis down)
};

struct FlightParams {
  double distance_m = 70.0;         ///< m, horizontal distance of take-off from the tower axis
  double bearing_deg = 0.0;         ///< deg, take-off bearing in the turbine frame (0 = +x, front)
  double start_height_agl_m = 1.0;  ///< m, base_link above the ground at take-off
  double hold_s = 1.0;              ///< s, on the ground before the climb
  double climb_rate_mps = 1.75;     ///< m/s, vertical speed during the climb
  double climb_accel_mps2 = 0.5;    ///< m/s^2, vertical acceleration at both ends of the climb
  double final_height_above_hub_m = 5.0;  ///< m, final base_link height above hub_height
  double hover_s = 5.0;                   ///< s, hover after the climb
  double sway_m = 0.3;                    ///< m, amplitude of the horizontal sway
  double vertical_sway_m = 0.1;           ///< m, amplitude of the vertical sway
  double yaw_wobble_deg = 2.0;   ///< deg, amplitude of the yaw wobble around facing the tower
  double tilt_wobble_deg = 1.0;  ///< deg, amplitude of roll / pitch wobble
  /// deg/s, the UAV turns about z at this rate during the climb (0: faces the tower); after the
  /// climb it keeps the heading reached (for the de-skew tests: a scan is smeared by rate x 0.1 s)
  double climb_yaw_rate_deg_s = 0.0;
};

struct OdometryParams {
  bool enabled = true;                              ///< false: odometry = true pose
  double rate_hz = 50.0;                            ///< Hz, /tf rate
  double position_random_walk_m_per_sqrt_s = 0.02;  ///< m/sqrt(s), horizontal drift per axis
  double vertical_random_walk_m_per_sqrt_s = 0.01;  ///< m/sqrt(s), vertical drift
  double yaw_random_walk_deg_per_sqrt_s = 0.02;     ///< deg/sqrt(s), heading drift
  double yaw_bias_deg = 0.3;                        ///< deg, constant heading error
  double position_noise_m = 0.02;                   ///< m, white noise per axis on every /tf sample
  double yaw_noise_deg = 0.05;  ///< deg, white heading noise on every /tf sample
};

struct RangefinderParams {
  double rate_hz = 250.0;            ///< Hz, frame rate
  double max_range_m = 40.0;         ///< m, beyond: no return (distance 0, strength 0)
  double min_range_m = 0.1;          ///< m
  double noise_m = 0.02;             ///< m, 1-sigma distance noise
  double dropout_prob = 0.01;        ///< probability that a frame on a target reports no return
  double temperature_c = 25.0;       ///< degC, reported chip temperature
  double beam_divergence_deg = 1.0;  ///< deg, full angle of the beam (footprint of 7 sub-rays)
  double min_strength = 100.0;       ///< below this signal strength the sensor reports no return
};

struct Scenario {
  std::string name = "default";
  uint64_t seed = 1;
  double start_time = 1700000000.0;  ///< s, bag clock of the first message
  TurbineParams turbine;
  GroundParams ground;
  ClutterParams clutter;
  LidarParams lidar;
  FlightParams flight;
  OdometryParams odometry;
  RangefinderParams rangefinder;
};

/// Loads a scenario: `name_or_path` is a file path (contains '/' or ends with .yaml) or the name of
/// a file `<scenario_dir>/<name>.yaml`. `base:` chains are resolved in `scenario_dir` (or beside
/// the file). Throws ScenarioError with the file and key on any problem; the result is validated.
Scenario loadScenario(const std::string& name_or_path, const std::string& scenario_dir);

/// Parses YAML text (for tests). `base:` is resolved in `scenario_dir`.
Scenario parseScenario(const std::string& yaml_text, const std::string& scenario_dir,
                       const std::string& origin = "<string>");

/// The driver profile the scenario's LiDAR messages follow ("default" resolved by the model).
std::string lidarDriver(const LidarParams& lidar);

/// Throws ScenarioError if the scenario is inconsistent (contract section 2 rules and more).
void validateScenario(const Scenario& s);

/// A YAML dump of every parameter except the clutter lists (for logs), plus the derived
/// `odometry.drift` flag.
std::string scenarioToYaml(const Scenario& s);

}  // namespace turbine_sim
