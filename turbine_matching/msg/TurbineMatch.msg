# The current best match of the turbine model against the accumulated LiDAR map.
Header header                    # frame_id = world frame, stamp = stamp of the newest scan used
geometry_msgs/Pose pose          # T_world_turbine: turbine frame (tower foot, +x rotor axis front) in world
float64 x_m                      # tower-foot position in world [m]
float64 y_m
float64 z_m
float64 yaw_rad                  # turbine yaw in world [rad], (-pi, pi]
float64 score_m2                 # PCL fitness: mean squared distance cluster -> model [m^2]; good < 1
float64 inlier_fraction          # fraction of cluster points within the inlier distance of the model
float64 front_back_margin_m2     # score of the flipped (yaw + pi) hypothesis minus score [m^2]
uint32 cluster_size              # points in the matched cluster
uint32 scans_used                # scans accumulated in the map at evaluation time
uint32 candidates_evaluated      # clusters that reached ICP in this evaluation
uint32 clusters_total            # clusters found in this evaluation
uint32 stable_count              # consecutive evaluations this match has been consistent
bool accepted                    # true once the match passed every acceptance check (TF published)
string status                    # human-readable reason (why not accepted yet)
# Match state (docs/CONTRACTS.md section 8.2). accepted is true exactly in TRACKING and STALE.
uint8 SEARCHING=0                # no candidate
uint8 CANDIDATE=1                # a candidate passes the checks, not yet stable
uint8 TRACKING=2                 # accepted, evidence fresh
uint8 STALE=3                    # accepted, no supporting scan for more than stale_after_s (TF still valid)
uint8 LOST=4                     # TF withdrawn, the whole map is searched again
uint8 state
string state_name                # the state as text (SEARCHING, CANDIDATE, TRACKING, STALE, LOST)
time evidence_stamp              # stamp of the newest scan that supports the pose (= the TF stamp)
float64 evidence_age_s           # (stamp of the newest scan in the map) - evidence_stamp at publication [s]
