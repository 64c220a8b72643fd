# The mission executive's state (turbine_inspection executive_node ~state), published on every
# transition (latched) and at 1 Hz.
Header header
uint8 WAIT_MATCH=0    # waiting for an accepted, fresh match, odometry and the tracker
uint8 TRANSFER=1      # flying a leg to a station
uint8 DWELL=2         # at a station: gimbal pointed, trigger armed
uint8 HOLD=3          # match not accepted / stale, odometry stale, no safe leg: holding
uint8 RETREAT=4       # held too long: flying to the standoff distance
uint8 HOLD_SAFE=5     # at the standoff distance, waiting for the match
uint8 PAUSED=6        # operator pause
uint8 RETURN=7        # all stations done: flying to the start point
uint8 ABORT=8         # operator abort: flying to the start point
uint8 DONE=9          # at the start point after the inspection: landing hand-over
uint8 ABORTED=10      # at the start point after an abort: landing hand-over
uint8 FAILED=11       # no safe path exists: holding, the pilot takes over
uint8 code
string name           # the code as text (WAIT_MATCH ...)
string reason         # why the executive is in this state
int32 station_index   # flight-order index of the current station (-1: none)
int32 station_id      # trajectory_gen station id of the current station (-1: none)
uint32 stations_done
uint32 stations_total
uint32 legs_sent
