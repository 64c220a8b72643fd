# sim_node parameters (loaded by launch/sim.launch; launch args override the first four).
scenario: paper_os1_64   # name in turbine_sim/scenarios or a path to a scenario YAML
seed: -1                 # noise seed; -1 keeps the scenario's
publish_clock: false     # publish /clock from the scenario start_time [bool]
use_pose_topic: false    # UAV pose from ~uav_pose_in instead of the scenario flight [bool]
nacelle_yaw_on_request: false  # the scenario's nacelle yaw (rate, total) starts when ~start_nacelle_yaw is called, not at turbine.nacelle_yaw_start_s [bool]
world_frame: world       # odometry frame of /tf
base_frame: base_link    # UAV body frame of /tf
