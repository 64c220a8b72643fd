# mission_node parameters (private namespace). Units in the comments. Every key is required
# (param_loader, docs/CONTRACTS.md 8.1): the defaults live here only. output_dir is the campaign
# root: each run files into output_dir/<farm>/<turbine_id>/<UTC date-time>/. trajectory/ is not
# here: the launch file loads trajectory_gen's config/trajectory.yaml and the turbine (the farm row)
# there, as for the executive.
output_dir: out/demo           # campaign root (relative: to the working directory); the launch file sets it
trajectory_dir: ""            # trajectory_gen's staging folder of this launch (filed into the run's trajectory/); the launch file sets it
scenario: paper_os1_64        # turbine_sim scenario: the truth, rotor speed/phase, range finder
seed: 1                       # range-finder noise seed of station 0 (station k: seed + k)
max_stations: 0               # 0 = every station; N = only the first N (short test runs; the executive's max_stations)
accept_timeout_s: 300.0       # s (wall) to wait for an accepted match (and the climb) before giving up
mission_timeout_s: 1800.0     # s (wall) after the hand-over for the executive to finish
handover_min_height_m: 10.0   # m, the simulated UAV takes over once the simulator's UAV is this high
executive_node: /executive    # the executive (its tracker adapter is named in the report)
uav_sim_node: /uav_sim        # the simulated UAV's parameters (written into the report)
world_frame: world            # odometry / map frame
base_frame: base_link         # UAV body frame (the simulator's TF at the hand-over)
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
dwell_tolerance: 0.1          # the report's pass criterion: dwell held within this fraction of the planned
camera:
  width_px: 640               # px
  height_px: 480              # px
  hfov_deg: 40.0              # deg, horizontal field of view (trajectory_gen's camera_hfov_deg)
  make: turbine_inspection    # EXIF Make of the rendered stills
  model: simulated gimbal camera  # EXIF Model
  sensor_width_mm: 13.2       # mm, sensor width (1" type): with hfov_deg gives the EXIF focal length
  shutter_lag_ms: 80          # ms, the shutter pulse -> exposure lag: the still shows the rotor at pulse + lag; the board is told `LAG` (0..2000)
rotor_state:                  # issue 15: seeded prediction from turbine_matching/RotorState (~rotor_state_in)
  use: true                   # seed the board (MODE P + SEED) from a valid, fresh rotor state; false = the reactive mode (the old behaviour)
  max_age_s: 2.0              # s, a rotor state older than this at the arrival is not used (reactive instead); the loaded demo machine delivers them up to ~1.2 s after their stamp, and 2 s x the estimate's <= 0.05 rpm error is < 1 deg
  seed_resend_period_s: 0.5   # s, SEED re-sent this often during the dwell (0.05..0.5: >= 2 Hz, CONTRACTS 6)
  reactive_baseline: true     # also run the reactive mode on each seeded station's stream (the report's reactive figure; no images stored)
sim_start_timeout_s: 10.0     # s (wall) to wait for the live simulator's start time (~sim_start_time_in, latched) at the hand-over
nacelle_yaw_at_fraction: 0.0  # 0 = a still turbine; f in (0, 1]: call sim_node's ~start_nacelle_yaw once this fraction of the target stations is done (demo nacelle_yaw:=true: 0.5, halfway)
sim_node: /turbine_sim        # the live simulator (its ~start_nacelle_yaw service)
record_bag: true              # record the matching topics into the inspection folder's matching.bag (rosbag record; no LiDAR clouds: ~6-7 MB/s)
bag_topics: [/tf, /tf_static, /turbine_matching/matcher/match_out, /turbine_matching/rotor_state, /diagnostics, /odometry, /executive/state, /executive/replans, /sim/base_link_pose_true, /turbine_sim/true_turbine_pose_out]  # what matching.bag holds
firmware_backend: auto        # auto (simavr ELF if available, else host build) | simavr | host
