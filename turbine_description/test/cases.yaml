# Shared test cases of the C++ header and the Python module (test_dimensions.cpp, test_dimensions.py):
# the same input must give exactly these messages and these intersections in both languages.
# Dimensions not named take the contract defaults. Truths are constructed by hand from the
# definitions (a point put at a known place on the disc, then a ray aimed back at it).

validation:
  - name: defaults
    set: {}
    problems: []
  - name: tilt_at_its_upper_bound
    set: {rotor_tilt_deg: 15.0}
    problems: []
  - name: negative_hub_height_skips_the_rules
    set: {hub_height: -1.0}
    problems: ["hub_height (-1 m) must be in (0, 300] m"]
  - name: tilt_above_range
    set: {rotor_tilt_deg: 20.0}
    problems: ["rotor_tilt_deg (20 deg) must be in [0, 15] deg"]
  - name: tilt_negative
    set: {rotor_tilt_deg: -0.5}
    problems: ["rotor_tilt_deg (-0.5 deg) must be in [0, 15] deg"]
  - name: millimetres_instead_of_metres
    set: {hub_height: 45000.0, rotor_radius: 30000.0}
    problems: ["hub_height (45000 m) must be in (0, 300] m", "rotor_radius (30000 m) must be in (0, 200] m"]
  - name: not_finite
    set: {rotor_width: .inf, nacelle_length: .nan}
    problems: ["rotor_width (inf m) must be in (0, 20] m", "nacelle_length (nan m) must be in (0, 50] m"]
  - name: blades_out_of_range
    set: {blades: 7}
    problems: ["blades (7) must be in [1, 6]"]
  - name: no_blades
    set: {blades: 0}
    problems: ["blades (0) must be in [1, 6]"]
  - name: blades_hit_the_ground
    set: {rotor_radius: 50.0}
    problems: ["rotor_radius (50 m) + 2 m must be below hub_height (45 m): the blade tips would hit the ground"]
  - name: clearance_exactly_2_m_is_refused
    set: {rotor_radius: 43.0}
    problems: ["rotor_radius (43 m) + 2 m must be below hub_height (45 m): the blade tips would hit the ground"]
  - name: disc_cuts_the_tower
    set: {rotor_overhang: 1.5}
    problems: ["rotor_overhang (1.5 m) must exceed tower_diameter_top/2 + rotor_width/2 (2.5/2 + 2/2 m): the disc would cut the tower"]
  - name: tower_wider_at_the_top
    set: {tower_diameter_top: 6.0}
    problems: ["rotor_overhang (4 m) must exceed tower_diameter_top/2 + rotor_width/2 (6/2 + 2/2 m): the disc would cut the tower",
               "tower_diameter_top (6 m) must not exceed tower_diameter_foot (4 m)"]
  - name: hub_bigger_than_rotor
    set: {hub_diameter: 20.0, rotor_radius: 9.0}
    problems: ["hub_diameter/2 (20/2 m) must be below rotor_radius (9 m): the blades would have no length"]
  - name: no_tower_left
    set: {hub_height: 10.0, rotor_radius: 5.0, nacelle_height: 20.0}
    problems: ["nacelle_height/2 (20/2 m) + 1 m must be below hub_height (10 m): the tower would be 1 m tall or less"]

# pose: [x, y, z, yaw_deg] of the turbine in world (docs/CONTRACTS.md section 1); the ray in world.
# Expected values absent from a case are not compared; blade_angle_deg in degrees.
rays:
  - name: front_straight_on_above_the_hub
    set: {rotor_tilt_deg: 0.0}
    pose: [0, 0, 0, 0]
    origin: [20, 0, 55]
    direction: [-1, 0, 0]
    expect: {hits: true, reason: "", distance_m: 16, radial_m: 10, blade_angle_deg: 0, slab_length_m: 2,
             incidence_cos: 1, front_side: true, point_turbine: [4, 0, 55]}
  - name: blade_angle_90_toward_plus_y
    set: {rotor_tilt_deg: 0.0}
    pose: [0, 0, 0, 0]
    origin: [20, 10, 45]
    direction: [-1, 0, 0]
    expect: {hits: true, distance_m: 16, radial_m: 10, blade_angle_deg: 90, front_side: true}
  - name: placed_and_yawed_turbine
    set: {rotor_tilt_deg: 0.0}
    pose: [100, 50, 2, 90]
    origin: [100, 70, 57]
    direction: [0, -1, 0]
    expect: {hits: true, distance_m: 16, radial_m: 10, blade_angle_deg: 0, front_side: true, point_turbine: [4, 0, 55]}
  - name: along_the_tilted_axis_hits_the_hub
    set: {}
    pose: [0, 0, 0, 0]
    origin: [23.92389396183491, 0, 46.74311485495316]
    direction: [-0.9961946980917455, 0, -0.08715574274765817]
    expect: {hits: false, reason: "ray hits the hub", distance_m: 20, radial_m: 0, incidence_cos: 1}
  - name: tilted_disc_8_m_up_the_blade
    set: {rotor_tilt_deg: 10.0}
    pose: [0, 0, 0, 0]
    origin: [17.382930873847677, 0, 55.48318468910162]
    direction: [-0.984807753012208, 0, -0.17364817766693033]
    expect: {hits: true, distance_m: 15, radial_m: 8, blade_angle_deg: 0, slab_length_m: 2, front_side: true}
  - name: oblique_not_unit_direction
    set: {rotor_tilt_deg: 0.0}
    pose: [0, 0, 0, 0]
    origin: [20, 0, 45]
    direction: [-2, 2, 0]
    expect: {hits: true, distance_m: 22.627416997969522, radial_m: 16, blade_angle_deg: 90,
             slab_length_m: 2.8284271247461903, incidence_cos: 0.7071067811865476}
  - name: from_behind
    set: {rotor_tilt_deg: 0.0}
    pose: [0, 0, 0, 0]
    origin: [-10, 0, 55]
    direction: [1, 0, 0]
    expect: {hits: true, distance_m: 14, radial_m: 10, front_side: false}
  - name: outside_the_rotor
    set: {rotor_tilt_deg: 0.0}
    pose: [0, 0, 0, 0]
    origin: [20, 0, 76]
    direction: [-1, 0, 0]
    expect: {hits: false, reason: "ray passes outside the rotor", distance_m: 16, radial_m: 31}
  - name: disc_behind
    set: {rotor_tilt_deg: 0.0}
    pose: [0, 0, 0, 0]
    origin: [20, 0, 55]
    direction: [1, 0, 0]
    expect: {hits: false, reason: "disc behind the sensor", front_side: true}
  - name: parallel
    set: {rotor_tilt_deg: 0.0}
    pose: [0, 0, 0, 0]
    origin: [20, 0, 55]
    direction: [0, 0, 1]
    expect: {hits: false, reason: "ray parallel to the disc"}
  - name: zero_direction
    set: {}
    pose: [0, 0, 0, 0]
    origin: [20, 0, 55]
    direction: [0, 0, 0]
    expect: {hits: false, reason: "invalid ray"}
  - name: nan_origin
    set: {}
    pose: [0, 0, 0, 0]
    origin: [.nan, 0, 55]
    direction: [-1, 0, 0]
    expect: {hits: false, reason: "invalid ray"}

# Derived geometry of the default turbine (contract defaults, tilt 5 deg).
geometry_default:
  hub_centre: [4, 0, 45]
  rotor_axis: [0.9961946980917455, 0, 0.08715574274765817]
  disc_up: [-0.08715574274765817, 0, 0.9961946980917455]
  tower_top_z: 43.25
  nacelle_box_min: [-7.5, -1.75, 43.25]
  nacelle_box_max: [2.5, 1.75, 46.75]
  blade_root_m: 1.5
  blade_chord_m: [[1.5, 3.0], [30.0, 1.0], [15.75, 2.0], [0.0, 3.0], [40.0, 1.0]]
