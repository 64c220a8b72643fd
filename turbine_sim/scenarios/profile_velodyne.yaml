# paper_os1_64's turbine and flight, the LiDAR message exactly as velodyne publishes it (vlp16);
# the still-UAV reference of profile_velodyne_yaw (docs/CONTRACTS.md 3, turbine_sim/README.md).
base: paper_os1_64
name: profile_velodyne
lidar:
  model: vlp16
  driver: velodyne
