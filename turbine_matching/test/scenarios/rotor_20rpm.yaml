# Rotor state (issue 15): the paper turbine turning fast (20 rpm, clockwise from the front).
base: paper_os1_64
name: rotor_20rpm
seed: 21
turbine: {rpm: 20.0, blade_angle_at_start_deg: 75.0}
