# mission_node parameters (private namespace). Units in the comments. Every key is required and
# typed (param_loader): a missing, mistyped or unknown key stops the node (exit 2). output_dir is
# the campaign root: each run files into output_dir/<farm>/<turbine_id>/<UTC date-time>/.
output_dir: out/demo           # campaign root (relative: to the working directory); the launch file sets it
trajectory_dir: ""            # where trajectory_node writes its CSVs; the launch file sets it
scenario: paper_os1_64        # turbine_sim scenario: the truth, rotor speed/phase, range finder
seed: 1                       # range-finder noise seed of station 0 (station k: seed + k)
max_stations: 0               # 0 = fly every station; N = only the first N (short test runs)
time_scale: 20.0              # x real time for the simulated flight between stations; 0 = no pacing
accept_timeout_s: 300.0       # s (wall) to wait for an accepted match before giving up
trajectory_timeout_s: 60.0    # s (wall) after the lock-on to wait for the trajectory
stop_simulator: true          # stop the LiDAR simulator once the trajectory is in (phase 2 is LiDAR-free)
simulator_node: /turbine_sim  # node name of turbine_sim's sim_node
trajectory_node: /trajectory_node  # where trajectory_gen's parameters (turbine/, inspection/) live
world_frame: world            # odometry / map frame
base_frame: base_link         # UAV body frame (TF published in phase 2 when stop_simulator)
firmware_dir: ""              # firmware/ sources (Makefile); the launch file sets it
firmware_build_dir: ""        # where camera_trigger.elf and fw_sim are; "" = firmware_dir/build
build_firmware: true          # run `make -C firmware_dir BUILD_DIR=... elf sim` if the ELF or fw_sim is missing
coverage_sections: 10         # radial sections from the hub sphere to the tip
rangefinder_rate_hz: 250.0    # Hz, Benewake frame rate
window_margin_m: 2.0          # m, trigger window beyond the blade slab (as trigger_bridge)
uart1_start_s: 0.5            # s simulated before the first range-finder frame (after setup())
jpeg_quality: 95              # 1..100, JPEG quality of the geotagged stills
farm_file: ""                 # farm layout CSV (turbine_inspection/config/farms/); the launch file sets it
turbine_id: ""                # the inspected turbine's id in farm_file; the launch file sets it
prior_max_distance_m: 30.0    # m, refuse a match further than this (horizontally) from the farm position
simulated_turbine_id: T01     # demo only: the farm row the simulator's turbine stands at (georeferences world)
blur_threshold: 100.0         # variance of the Laplacian below which an image counts as blurred
level_tolerance_m: 2.0        # m, the tagger's "on" band around hub height
accept_max_horizontal_error_m: 0.5  # m, the report's pass criterion for the match
accept_max_yaw_error_deg: 2.0       # deg
camera:
  width_px: 640               # px
  height_px: 480              # px
  hfov_deg: 40.0              # deg, horizontal field of view (trajectory_gen's camera_hfov_deg)
  make: turbine_inspection    # EXIF Make of the rendered stills
  model: simulated gimbal camera  # EXIF Model
  sensor_width_mm: 13.2       # mm, sensor width (1" type): with hfov_deg gives the EXIF focal length
firmware_backend: auto        # auto (simavr ELF if available, else host build) | simavr | host
