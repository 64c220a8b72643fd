# trigger_bridge parameters (private namespace). Units in the comments; validated at start.
# The turbine (turbine/*, every dimension of docs/CONTRACTS.md section 2) is not here: the launch
# file loads turbine_description's config/turbines/default.yaml (turbine_file:=) or the farm row.
port: /dev/ttyACM0          # serial device of the trigger board (a pty in the tests)
baud: 115200                # bit/s, 8N1 (docs/CONTRACTS.md section 6)
reconnect_period_s: 1.0     # s between attempts to reopen a lost port
ping_period_s: 1.0          # s between PING round trips (clock mapping; also the keep-alive of the firmware host-silence watchdog, 3 s: at most 1.5 s)
status_period_s: 1.0        # s between STATUS requests (verification of window/arming)
policy_rate_hz: 10.0        # Hz, evaluation of window and arming from TF
world_frame: world
base_frame: base_link       # odometry: TF world -> base_link
turbine_frame: turbine      # TF world -> turbine (turbine_matching)
turbine_publisher: /turbine_matching/turbine_matching_manager  # the only trusted publisher of world -> turbine (the matcher's nodelet manager)
max_turbine_age_s: 5.0      # s, the TurbineMatch evidence and the turbine TF must be younger, else DISARM (> the matcher's evaluation period 1 s + its processing time)
camera_frame: camera        # frame_id written into the Shot headers
gimbal_frame: ""            # if set, the ray is +x of TF world -> gimbal_frame; else the 3 below
gimbal_offset_m: [0.0, 0.0, 0.0]   # m, gimbal (range finder + camera) position in base_link
gimbal_yaw_rad: 0.0         # rad, gimbal yaw about base_link z (0 = looking along +x)
gimbal_pitch_rad: 0.0       # rad, initial pitch, negative = down (as trajectory_gen's gimbal_pitch); ~gimbal_pitch_in overrides

window:
  margin_m: 2.0             # m, added on both sides of the blade slab along the ray
  sensor_min_m: 0.3         # m, range finder minimum (TFmini-S 0.1, TF02-Pro 0.1, TF03 0.1)
  sensor_max_m: 40.0        # m, range finder maximum usable on blades
  min_incidence_cos: 0.26   # |cos| ray vs rotor axis below this (~75 deg) counts as a miss
  min_update_m: 0.25        # m, the board's window is re-sent only when an edge moves more

arming:
  arm_speed_mps: 0.3        # m/s, hover below this ...
  dwell_s: 2.0              # s, ... for this long with the ray on the disc: ARM
  disarm_speed_mps: 0.8     # m/s, above this: DISARM (transit)
  miss_dwell_s: 0.5         # s, ray off the disc this long: DISARM
  speed_window_s: 0.5       # s, speed = displacement over this window of odometry
  pose_timeout_s: 0.5       # s, odometry older than this: DISARM

clock:
  window_s: 300.0           # s of PING/PONG samples in the fit
  segments: 8               # minimum-delay samples used (one per segment of the window)
  min_drift_span_s: 20.0    # s, shorter spans estimate the offset only
  max_drift_ppm: 5000.0     # ppm, drift clamp (ceramic resonators are within 0.5 %)
  max_residual_s: 0.05      # s, a sample further from the fit is an outlier
  reset_after_outliers: 3   # consecutive outliers = the board clock restarted
  max_round_trip_s: 0.5     # s, slower round trips are ignored

board:                      # sent after every connect and boot; -1 or "" keeps the firmware's default
  n_frames: -1              # frames in the window to confirm a blade
  m_frames: -1              # clear frames to re-arm
  hold_ms: -1               # ms hold-off after a shot
  pulse_ms: -1              # ms shutter pulse width
  mode: ""                  # R (reactive) or P (learned predictive); the mode while not seeding ("" = the firmware's, R)

shutter_lag_ms: 80          # ms, the camera's shutter lag, sent as LAG: predictive pulses lead the blade by it (0-2000)

seed:                       # seeded prediction from turbine_matching/RotorState (~rotor_state_in), docs/CONTRACTS.md 6
  enabled: true             # false: never SEED (the board's own reactive / learned modes only)
  max_rotor_state_age_s: 1.0  # s, an older rotor state (or one further ahead) stops the seed (RotorState comes at >= 2 Hz)
  drop_holdoff_s: 10.0      # s without seeding after the board dropped a seed (it disagreed with the range finder)
