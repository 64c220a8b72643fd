# executive_node parameters (private namespace). Units in the comments. Every key is required
# (docs/CONTRACTS.md 8.1); launch files load this file and pass only what differs. The turbine
# and inspection parameters come from trajectory_gen's config/trajectory.yaml, loaded under
# ~trajectory by the launch file (one set for the trajectory node and the executive).
tracker: topp                 # topp (LARICS uav_ros_tracker TOPP tracker) | pose (tracker/input_pose only)
world_frame: world            # frame of the legs (the odometry frame)
turbine_publisher: ""         # node name the TurbineMatch must come from ("" = not checked)
rate_hz: 20.0                 # Hz, state machine tick
progress_file: ""             # JSON of the stations done ("" = not kept); launch files set OUTPUT/executive_progress.json
trigger_service_timeout_s: 1.0  # s, wait for trigger/arm, trigger/disarm
tracker_status_timeout_s: 1.0 # s, a tracker/status older than this counts as no tracker
max_turbine_age_s: 5.0        # s, TurbineMatch evidence older than this: hold (contract 8.2; > the matcher's evaluation interval + delay, as trajectory_gen and the trigger bridge)
max_odometry_age_s: 0.5       # s, odometry older than this: hold
arrival_tolerance_m: 1.0      # m, position error at which a station counts as reached
arrival_speed_mps: 0.3        # m/s, and slower than this
settle_s: 1.0                 # s, both held this long before the gimbal/arm/dwell
min_shots: 1                  # shots that complete a station (with its dwell held)
dwell_timeout_factor: 1.5     # the dwell ends at this x planned dwell even without min_shots
transfer_timeout_factor: 2.0  # a leg not reached in factor x planned duration + 30 s: hold
hold_timeout_s: 20.0          # s in HOLD before retreating to the standoff
standoff_m: 25.0              # m, clearance from every part of the turbine the retreat reaches
replan_translation_m: 0.5     # m, an accepted match this far from the planned pose: re-plan
replan_yaw_deg: 2.0           # deg, or turned this much
superseded_pose_s: 10.0       # s, a re-planned pose the matcher has held this long (no further move) refutes the pose flown before: joins are no longer checked against it
settled_yaw_deg: 0.5           # deg, a match held within this (and settled_translation_m) of itself for superseded_pose_s but this far off the plan's pose: re-plan once (the residual a moving turbine leaves below replan_yaw_deg); 0 = off
settled_translation_m: 0.2     # m
motion_retreat: true           # a match moving beyond replan_* while inspecting (a yawing nacelle): retreat to standoff_m against its newest pose and wait there until it has held still for superseded_pose_s; false = re-plan and join at once, following the motion
yaw_rate_threshold_deg_s: 0.2 # deg/s, a match yawing faster than this (least-squares slope of the accepted yaws by evidence stamp over yaw_rate_window_s) is a MOVING turbine: with motion_retreat the executive retreats at once (docs/CONTRACTS.md 8.7; 5x the slope noise of the 1 Hz match, 2x a 0.3 deg refinement step)
yaw_rate_window_s: 2.5        # s, the window of that fit (3 evaluations of the 1 Hz matcher; at least half of it must be spanned)
max_yaw_rate_deg_s: 1.0       # deg/s, the fastest the nacelle is assumed to turn (the yaw drive; the demo's scenario): while it moves every check covers the planes it reaches at this rate
yaw_reaction_s: 4.0           # s, reaction time the checks cover in either direction: the match's evidence age (~0.2 s) + its lag (~0.75 s) + the detection (<= 2 evaluations) + the tracker's restart (~1 s)
yaw_horizon_s: 10.0           # s, the retreat's end keeps standoff_m from every plane reached within this in the measured direction (not replaced while it stays safe)
max_stations: 0               # 0 = every station; N = only the first N, then return (short runs)
topp:
  sampling_frequency: 100.0   # Hz, the tracker's sampling_frequency (points per second it pops)
  request_permission: false   # the tracker's request_permission: call tracker/enable when it says WAIT
pose:
  step_m: 2.0                 # m, via-pose spacing along a leg
  via_tolerance_m: 1.5        # m, send the next via pose within this distance of the current
gimbal:
  interface: float64          # float64 (gimbal/pitch_command, rad) | mavros_mount (mavros_msgs/MountControl, deg) | auto
