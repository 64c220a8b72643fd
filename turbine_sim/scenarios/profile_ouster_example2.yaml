# paper_os1_64's turbine and flight, the LiDAR message exactly as ouster_example2 publishes it (os1-64);
# the still-UAV reference of profile_ouster_example2_yaw (docs/CONTRACTS.md 3, turbine_sim/README.md).
base: paper_os1_64
name: profile_ouster_example2
lidar:
  model: os1-64
  driver: ouster_example2
