# uav_sim_node parameters (private namespace): the demo's UAV, a LARICS TOPP tracker emulator and
# a multirotor model (defaults: a 5 kg multirotor, 0.3-0.5 m position error in 5 m/s gusts).
world_frame: world            # frame of odometry and of the tracker's input
base_frame: base_link         # child frame of the odometry
publish_tf: false             # also broadcast TF world -> base_link (false when another node does)
rate_hz: 100.0                # Hz, simulation step (the model is sub-stepped at <= 0.01 s)
odometry_rate_hz: 50.0        # Hz, nav_msgs/Odometry and status publication
topp:                         # as uav_ros_tracker's topp_tracker parameters
  sampling_frequency: 100.0   # Hz, one point popped per period
  request_permission: false   # hold a new trajectory (WAIT) until tracker/enable
  velocity: [2.0, 2.0, 2.0]   # m/s, x y z (set to trajectory_gen's v_max: the tracker re-times)
  acceleration: 1.0           # m/s^2 (trajectory_gen's a_max)
  approach_resolution_m: 1.0  # m, points from the current reference to the first input point
uav:
  mass_kg: 5.0                # kg
  drag_area_m2: 0.25          # m^2, drag coefficient x frontal area
  air_density: 1.225          # kg/m^3
  kp: 2.0                     # 1/s^2, position gain
  kd: 2.6                     # 1/s, velocity gain
  ki: 0.35                    # 1/s^3, integral gain
  lag_s: 0.25                 # s, attitude (acceleration) response time constant
  a_max: 4.0                  # m/s^2, acceleration command limit
  v_max: 5.0                  # m/s
  yaw_rate_max: 1.0           # rad/s
  wind_mean_mps: [0.0, 0.0, 0.0]  # m/s, world x y z
  gust_amplitude_mps: 5.0     # m/s, peak of a (1 - cos) gust
  gust_duration_s: [2.0, 6.0] # s, range of a gust's length
  gust_interval_s: [4.0, 12.0]  # s, range between gust starts
  turbulence_sigma_mps: 0.5   # m/s, horizontal turbulence (Ornstein-Uhlenbeck)
  turbulence_tau_s: 2.0       # s
  seed: 1                     # wind seed
