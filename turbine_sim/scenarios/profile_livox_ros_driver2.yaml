# paper_os1_64's turbine and flight, the LiDAR message exactly as livox_ros_driver2 publishes it (mid360);
# the still-UAV reference of profile_livox_ros_driver2_yaw (docs/CONTRACTS.md 3, turbine_sim/README.md).
base: paper_os1_64
name: profile_livox_ros_driver2
lidar:
  model: mid360
  driver: livox_ros_driver2
