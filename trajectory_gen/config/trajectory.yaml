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
  # m, planning buffer on top of safe_distance. Budget (5 m/s gusts): tracking error of the TOPP
  # emulator + multirotor <= 0.6 m; the match's own error against the physical turbine (acceptance
  # bar 0.5 m; 0.06-0.5 m seen); and the larger of (a) the plan lagging a drifting match by up to
  # the executive's replan_translation_m (0.5 m) before it re-plans and (b) the disc's swing
  # towards the UAV while the executive reacts to a yawing nacelle (turbine_inspection
  # executive.yaml yaw_*): max_yaw_rate_deg_s 1 deg/s x ~3.5 s (the yaw seen in the 1 Hz match
  # 1.4-2.4 s after it starts, then ~1 s until the retreating UAV outruns the disc, rest to rest
  # at a_max) x 30.6 m (the plan's sweep radius, the tip from the tower axis) = 1.87 m:
  # 0.6 + 0.5 + 1.87 = 2.97 m, so 3.0 m. The executive checks this budget at its first plan and
  # refuses to fly a max_yaw_rate_deg_s (or a larger rotor) it does not cover.
  # Measured: 1.0 m flew 14.85-14.86 m (still demo, two runs); the synthetic 1 deg/s yaw ramps
  # (turbine_inspection test_yaw_reaction.py) keep 16.3-17.5 m with 3.0 m and 15.1 m with 2.0 m.
  margin: 3.0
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
