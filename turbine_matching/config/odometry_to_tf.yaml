# odometry_to_tf: nav_msgs/Odometry -> TF world_frame -> base_frame (stamped with the message).
world_frame: ""         # parent frame of the TF; "" = the message's header.frame_id
base_frame: ""          # child frame of the TF; "" = the message's child_frame_id
time_jump_back_s: 1.0   # s, a stamp older than the last by more than this restarts the stream (bag loop)
