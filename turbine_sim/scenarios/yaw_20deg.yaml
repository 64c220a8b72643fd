# The paper flight while the nacelle yaws (issue 12): 20 deg at 1.5 deg/s from 10 s on (the rotor
# plane turns about the tower axis; the tower, ground and clutter do not move). The truth file's
# turbine_pose_series gives the pose at every scan stamp.
base: paper_os1_64
name: yaw_20deg
turbine:
  nacelle_yaw_start_s: 10.0      # s after the start
  nacelle_yaw_rate_deg_s: 1.5    # deg/s
  nacelle_yaw_total_deg: 20.0    # deg, + = counter-clockwise seen from above
