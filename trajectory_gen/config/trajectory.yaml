# trajectory_node parameters (private namespace). Units in the comments.
# The turbine (turbine/*, every dimension of docs/CONTRACTS.md section 2) is not here: the launch
# file loads turbine_description's config/turbines/default.yaml (turbine_file:=) or the farm row.
world_frame: world            # fixed frame the trajectory is published in
turbine_frame: turbine        # the accepted turbine TF (published by turbine_matching)
turbine_publisher: /turbine_matching/turbine_matching_manager  # the only trusted publisher of world -> turbine (node name on the master; a nodelet's manager)
max_turbine_age_s: 5.0        # s, the TurbineMatch evidence and the turbine TF must be younger, else HOLD (> the matcher's evaluation interval + delay)
max_uav_pose_age_s: 0.5       # s, a UAV pose (TF world -> body_frame) older than this is not re-planned from
station_done_radius_m: 0.5    # m, a station is done once the UAV held within this of it for its dwell
body_frame: base_link         # joint name of the MultiDOFJointTrajectory points
output_dir: /tmp/trajectory_gen  # directory of trajectory_world.csv / trajectory_turbine.csv ("" = none)
tf_check_period_s: 0.1        # s, how often the guard is evaluated and the TFs are looked up
tf_wait_log_period_s: 5.0     # s, throttle of the "waiting for TF" message
regen_translation_threshold_m: 0.5  # m, regenerate when the turbine TF moves more than this
regen_yaw_threshold_deg: 2.0  # deg, or turns by more than this about z

inspection:
  safe_distance: 15.0         # m, required clearance from rotor slab, hub, tower, nacelle
  # m, planning buffer on top of safe_distance. Budget (measured in the full demo, 5 m/s gusts):
  # tracking error of the TOPP emulator + multirotor <= 0.6 m, the plan lagging a drifting match by
  # up to the executive's replan_translation_m (0.5 m) before it re-plans, and the match's own error
  # against the physical turbine (acceptance bar 0.5 m; 0.06-0.5 m seen): with 1.0 m the demo flew
  # 14.85-14.86 m against the required 15 m in two runs, so 2.0 m.
  margin: 2.0
  camera_hfov_deg: 40.0       # deg, along the inspected line
  camera_vfov_deg: 30.0       # deg, across the blade
  overlap: 0.3                # fraction [0, 1) of the footprint shared by neighbouring stations
  gimbal_angle_deg: 45.0      # deg, |pitch| on the above / below levels
  level_offset: 0.0           # m, vertical offset of above/below lines; 0 = from gimbal_angle_deg
  v_max: 2.0                  # m/s
  a_max: 1.0                  # m/s^2 (tangential + centripetal)
  dwell_s: 0.0                # s per station; 0 = dwell_factor x one blade passage at min_rpm
  dwell_factor: 1.5           # safety factor on one blade passage
  min_rpm: 5.0                # rpm, lowest expected rotor speed
  blades: 3                   # passage period = 60 / (blades * rpm) s
  min_altitude: 5.0           # m above the ground
  approach_distance: 10.0     # m, start in front of the hub, further out along the axis
  sample_step: 0.1            # m, safety-check sampling (<= 0.1)
  output_dt: 0.01             # s, time step of the published / written samples (tracker: 100 Hz)
