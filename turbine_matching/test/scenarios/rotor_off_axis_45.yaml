# Rotor state (issue 15): the disc seen 45 deg off its axis (an ellipse), 15 rpm, OS1-64.
base: paper_os1_64
name: rotor_off_axis_45
seed: 22
turbine: {rpm: 15.0, blade_angle_at_start_deg: 200.0, yaw_world_deg: -40.0}
flight: {bearing_deg: 45.0, distance_m: 65.0}
