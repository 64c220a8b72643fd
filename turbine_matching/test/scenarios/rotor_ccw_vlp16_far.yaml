# Rotor state (issue 15): a counter-clockwise rotor (rpm < 0 in the simulator) at 9 rpm seen by a
# VLP-16 from 90 m, 30 deg off axis: the 30 deg fan covers +-24 m around the hub, few points/blade.
base: vlp16
name: rotor_ccw_vlp16_far
seed: 23
turbine: {rpm: -9.0, blade_angle_at_start_deg: 10.0, yaw_world_deg: 150.0}
flight: {bearing_deg: -30.0, distance_m: 90.0}
