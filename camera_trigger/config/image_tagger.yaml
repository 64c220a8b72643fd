# image_tagger parameters (private namespace). Units in the comments. Loaded strictly (param_loader):
# every key is required, typed and ranged; an unknown key stops the node (exit 2).
# The turbine (turbine/*, every dimension of docs/CONTRACTS.md section 2) is not here: the launch
# file loads turbine_description's config/turbines/default.yaml (turbine_file:=) or the farm row.
output_dir: /tmp/camera_trigger_images   # where images + sidecars go (created)
jpeg_quality: 95            # 1..100, JPEG quality of the stored images
pair_tolerance_s: 0.05      # s, an image further than this from its shot is not paired
image_delay_s: 0.0          # s, expected image stamp minus shot stamp (camera driver convention)
max_wait_s: 1.0             # s, wait this long for the image before saving the shot unpaired
blur_threshold: 100.0       # variance of the Laplacian (8-bit grey) below which an image is blurred
world_frame: world
base_frame: base_link
turbine_frame: turbine
gimbal_offset_m: [0.0, 0.0, 0.0]   # m, gimbal position in base_link
gimbal_yaw_rad: 0.0         # rad about base_link z
gimbal_pitch_rad: 0.0       # rad, negative = down; ~gimbal_pitch_in overrides
level_tolerance_m: 2.0      # m, |UAV z - hub_height| within this is level "on"
tf_timeout_s: 0.2           # s, wait for TF at the shot's stamp
trajectory_csv: ""          # trajectory_gen CSV (station_id per hold); "" = no station ids
trajectory_frame: turbine   # frame of the CSV positions: turbine | world
station_radius_m: 1.5       # m, the UAV within this of a station's hold position is at it
rpm: 0.0                    # rotor speed for blade indexing; 0 = estimate from the shot intervals
camera:                     # EXIF Make/Model and optics (tools compute the field of view from them)
  make: "unknown"           # EXIF Make: set it to the real camera's
  model: "unknown"          # EXIF Model
  focal_length_mm: 8.8      # mm, lens focal length (EXIF FocalLength)
  sensor_width_mm: 13.2     # mm, sensor width (1" type; EXIF FocalPlaneXResolution)
  sensor_height_mm: 8.8     # mm, sensor height (EXIF FocalPlaneYResolution)
geo_source: georeference    # georeference (world frame -> WGS 84 below) | fix (~gps_fix_in NavSatFix)
fix_max_dt_s: 0.5           # s, a GPS fix further than this from the shot is not used (geo_source fix)
georeference:               # the world frame's origin on WGS 84 (world is ENU, REP-103/105); an
                            # EXAMPLE: drone.launch stops unless georeference:= or geo_source:=fix
  latitude_deg: 43.6        # deg, MADE-UP example (Pometeno Brdo area); set the real origin
  longitude_deg: 16.4       # deg, MADE-UP example
  ellipsoidal_height_m: 650.0  # m above the WGS 84 ellipsoid (not MSL)
  yaw_deg: 0.0              # deg, world +x counter-clockwise from East (0 = world is ENU)
