# One station finished by the executive (executive_node ~station_report).
Header header
int32 station_index             # flight order
int32 station_id                # trajectory_gen station id
string side                     # front | back
string level                    # on | above | below
float64 radial_m                # planned radial position looked at
geometry_msgs/Point planned     # station position in world (the plan it was flown with)
geometry_msgs/Point arrived     # odometry position when the dwell started
float64 arrival_error_m         # |arrived - planned| (odometry)
float64 gimbal_pitch_rad        # commanded
float64 dwell_planned_s
float64 dwell_held_s            # arm -> disarm
uint32 shots                    # shots received while armed
bool timed_out                  # the dwell ended at its time-out without min_shots
