# turbine_matching pipeline parameters. Loaded into the namespace of the nodelet group; each
# stage reads its own section (the private namespace of the nodelet of that name). Units in comments.
# The turbine is not here: launch/matching.launch loads every dimension into matcher/turbine and
# rotor/turbine from turbine_description's config/turbines/*.yaml (turbine_file:=) or the farm file.

map_builder:
  world_frame: world         # frame the map is built in (odometry frame)
  body_frame: base_link      # frame of the UAV body, for the self-filter box ("" = sensor frame)
  scan_duration_s: 0.1       # s, one LiDAR revolution / Livox frame: the scan window of the point times
  lidar_driver: auto         # point-time convention: auto | velodyne | ouster_example1 | ouster_example2 | ouster_ros | livox_ros_driver2 (docs/CONTRACTS.md 8.3)
  point_time_margin_s: 0.02  # s, point times outside [-scan_duration_s - margin, scan_duration_s + margin] from the stamp are dropped and counted
  deskew: true               # false: every point at the pose of the stamp (for comparisons only)
  publish_period_s: 1.0      # s (scan time), how often the map goes to the next stages
  tf_timeout_s: 0.05         # s, wait at most this for the odometry TF of a scan
  time_jump_back_s: 1.0      # s, ROS time going back by more than this is a time jump: map and TF buffer cleared
  max_future_s: 0.5          # s, a scan stamped further ahead of ROS time is refused (counted, map kept)
  max_past_s: 10.0           # s, a scan stamped further behind ROS time is refused (counted, map kept)
  diagnostics_period_s: 1.0  # s (wall clock), period of the map builder's /diagnostics
  recent_window_s: 2.0       # s (scan time), the recent points (what the LiDAR sees now) span this; a yawing nacelle lags by rate x window / 2
  recent_leaf_m: 0.5         # m, the recent points are thinned to one per voxel of this edge
  filter:
    min_range_m: 1.0         # m, closer returns dropped
    max_range_m: 120.0       # m, farther returns dropped
    self_box_min_m: [-0.6, -0.6, -0.5]   # m, box around the UAV in body_frame: points inside dropped
    self_box_max_m: [0.6, 0.6, 0.4]      # m
  map:
    leaf_size_m: 0.5         # m, voxel edge (VoxelGrid semantics: one centroid per voxel)
    max_distance_m: 150.0    # m, voxels farther than this from the sensor are evicted
    max_voxels: 400000       # hard memory bound (~ 40 B/voxel); the least recently seen go first
    max_points_per_voxel: 20 # centroid averaging window
    prune_every_scans: 10    # distance eviction period [scans]

ground_filter:
  ground:
    distance_threshold_m: 0.5   # m, RANSAC inlier band
    max_slope_deg: 25.0         # deg, steeper planes are not ground
    remove_below_m: 0.6         # m, points up to this height above the plane are removed
    iterations: 200             # RANSAC hypotheses
    sample_size: 8000           # points each hypothesis is scored on
    min_inliers: 200            # fewer: no ground plane, nothing removed
    seed: 42

clusterer:
  clustering:
    tolerance_m: 1.5            # m, Euclidean cluster tolerance (> map leaf, < gap to clutter)
    min_points: 50              # smaller clusters dropped
    max_points: 2000000

matcher:
  world_frame: world
  turbine_frame: turbine
  state_check_rate_hz: 10.0     # Hz (wall clock), scan-gap / staleness check between evaluations
  model_pcd: ""                 # optional PCD (PointXYZL, label 0 tower / 1 disc / 2 nacelle); "" = build from turbine/*
  time_jump_back_s: 1.0         # s, ROS time (or the map stamps) going back by more than this resets the match
  model_with_nacelle: true      # the matching model includes the nacelle box (turbine/nacelle_*)
  model_spacing_m: 0.5          # m, point spacing of the matching model
  icp_voxel_m: 1.0              # m, clusters thinned to one point per voxel before ICP
  coarse_max_points: 600        # points per cluster, coarse stage (all initial yaws)
  fine_max_points: 2000         # points per cluster, final refinement and score
  yaw_hypotheses: 8             # uniform initial yaws besides the geometric (PCA) guesses
  coarse_iterations: 15         # ICP iterations per hypothesis in the coarse stage
  merge_gap_m: 4.0              # m, clusters whose footprints come this close are also matched as one
  ground_ring_min_m: 1.0        # m, tower-foot height = median of ground points from the tower surface + this ...
  ground_ring_max_m: 15.0       # m, ... out to this distance from the tower axis
  ground_min_points: 10         # fewer ground points there: keep the height ICP found
  ground_max_correction_m: 3.0  # m, ground and ICP heights disagreeing more: keep ICP's
  rotor_from_recent: true       # rotor and nacelle from the map builder's recent points, not the whole map (a yawing nacelle)
  recent_neighbourhood_m: 4.0   # m, recent points within about this (cells) of a candidate's map points belong to it
  prior:                        # the turbine's farm position in world (issue 18; launch/matching.launch prior_* args)
    enabled: false              # true: candidates searched nearest first, farther than radius_m refused (reason in TurbineMatch.status)
    x_m: 0.0                    # m, tower foot in world
    y_m: 0.0                    # m
    radius_m: 30.0              # m, a candidate's footprint / matched tower axis farther than this is refused
  current_frame:                # the accepted pose in the CURRENT odometry frame (odometry drift; README "Odometry drift")
    enabled: true               # refine the map's pose (x, y, yaw; z from the ground kept) on the recent points alone
    min_height_m: 1.0           # m, recent points lower than this above the tower foot (ground) are not used
    min_tower_points: 15        # tower inliers (any height) the recent points must hold, else the map's pose is used
    max_shift_m: 2.0            # m, a larger horizontal correction is not used (the map's pose is kept)
    max_shift_deg: 3.0          # deg, a larger yaw correction is not used
  icp:
    max_iterations: 40
    max_correspondence_start_m: 6.0   # m, correspondence gate, first iteration
    max_correspondence_end_m: 1.5     # m, gate after shrinking
  acceptance:
    max_score_m2: 1.0           # m^2, PCL fitness (mean squared distance cluster -> model) must be below
    inlier_distance_m: 1.0      # m
    min_inlier_fraction: 0.75
    min_front_back_margin_m2: 0.05    # m^2, the yaw+pi hypothesis must score at least this much worse
    min_disc_radius_fraction: 0.6     # disc inliers must reach 0.6 R ...
    min_disc_sectors: 2               # ... in at least this many of 12 30-deg sectors
    min_tower_points: 15              # inliers on the tower below the lowest blade tip
    extent_margin_m: 8.0              # m, cluster may exceed the turbine's extent by this
    stable_evaluations: 3             # consecutive consistent evaluations before the TF is published
    stable_translation_m: 0.5         # m
    stable_yaw_deg: 2.0               # deg
    track_gate_m: 10.0                # m, after acceptance only clusters this close are refined; a larger move is a jump (LOST)
  states:                       # docs/CONTRACTS.md 8.2
    track_gate_yaw_deg: 10.0          # deg, the tracked yaw turning more than this between two evaluations is a jump: LOST
    max_scan_gap_s: 2.0               # s, no scan reached the map for this long (ROS time): LOST, TF withdrawn
    stale_after_s: 3.0                # s, newest scan minus the newest supporting scan above this: STALE (TF still valid)
    lost_after_evaluations: 3         # consecutive failed re-verifications (or better matches elsewhere): LOST
    recheck_every_evaluations: 3      # while tracking, search the whole map every N evaluations (0 = never)
    better_elsewhere_margin_m2: 0.05  # m^2, a match elsewhere scoring lower by this is "clearly better"

rotor:                          # rotor speed and blade azimuth (issue 15; README "Rotor state")
  turbine_frame: turbine        # frame_id of RotorState (the matcher's turbine frame)
  publish_period_s: 0.25        # s (scan time), RotorState at most this often once accepted (4 Hz)
  slab:
    axial_margin_m: 0.25        # m, points within rotor_width/2 + this of the rotor plane (tilted axis)
    min_radius_m: 3.0           # m, ... and at least this far from the hub (spinner, nacelle front)
    radial_margin_m: 1.0        # m, ... and at most rotor_radius + this
  sightings:
    group_time_s: 0.01          # s, points of a scan this close in time ...
    group_radial_m: 3.0         # m, ... and in one radial bin of this width make one blade sighting
    min_group_points: 2         # smaller groups dropped
  fit:
    window_s: 20.0              # s, sliding window (data time)
    max_rpm: 30.0               # rev/min, search range (both directions)
    periodogram_oversampling: 6.0   # frequency grid step = 2 pi / (window span * this)
    gate_m: 1.5                 # m, tangential residual beyond this is an outlier ...
    gate_sigmas: 3.0            # ... or beyond this many robust sigmas (the smaller)
    accel_min_span_s: 3.0       # s, fit an angular acceleration once the window spans this
    pose_rebuild_m: 0.05        # m, a turbine pose moved more than this ...
    pose_rebuild_deg: 0.1       # deg, ... or this re-derives the window's sightings
    max_window_points: 600000   # memory bound on the stored slab points (~ 16 B each)
  valid:                        # RotorState.valid needs all of these
    min_span_s: 3.0             # s, data span of the window
    min_observations: 40        # inlier blade sightings
    min_inlier_fraction: 0.5    # of the sightings' weight
    max_angular_velocity_std_rad_s: 0.005   # rad/s, 1 sigma (0.05 rpm)
    max_azimuth_std_rad: 0.0175             # rad, 1 sigma (1 deg)
    max_peak_ratio: 0.8         # second periodogram peak / main peak (speed alias)
