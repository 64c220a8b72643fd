# profile_ouster_example1 with the UAV turning at 40 deg/s during the climb: each 0.1 s scan is smeared by
# 4 deg (4.9 m at 70 m) unless the points are de-skewed with their own times.
base: profile_ouster_example1
name: profile_ouster_example1_yaw
flight:
  climb_yaw_rate_deg_s: 40.0   # deg/s
