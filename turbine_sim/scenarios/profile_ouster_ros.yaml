# paper_os1_64's turbine and flight, the LiDAR message exactly as ouster_ros publishes it (os1-32: 32 x 512, a quarter of the data);
# the still-UAV reference of profile_ouster_ros_yaw (docs/CONTRACTS.md 3, turbine_sim/README.md).
base: paper_os1_64
name: profile_ouster_ros
lidar:
  model: os1-32
  driver: ouster_ros
