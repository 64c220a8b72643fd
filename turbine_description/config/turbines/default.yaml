# The default turbine: the paper's (45 m hub, 30 m rotor), docs/CONTRACTS.md section 2.
# Every dimension of config/dimensions.schema.yaml, one line each, unit in the comment.
# Launch files load it with <rosparam command="load" file="$(find turbine_description)/config/turbines/default.yaml" ns="turbine"/>.
hub_height: 45.0           # m, ground to hub centre
rotor_radius: 30.0         # m, hub centre to blade tip
rotor_width: 2.0           # m, thickness of the model disc along the rotor axis
rotor_overhang: 4.0        # m, tower axis to hub centre / disc plane
rotor_tilt_deg: 5.0        # deg, upward tilt of the rotor axis, [0, 15]
tower_diameter_foot: 4.0   # m
tower_diameter_top: 2.5    # m, at hub_height - nacelle_height/2
nacelle_length: 10.0       # m, along -x from 1.5 m behind the hub centre
nacelle_width: 3.5         # m, along y
nacelle_height: 3.5        # m, along z, centred on hub_height
hub_diameter: 3.0          # m, spinner sphere
blade_chord_root: 3.0      # m
blade_chord_tip: 1.0       # m
blades: 3                  # count
