# The turbine dimensions (docs/CONTRACTS.md section 2): THE one schema of the stack.
#
# The C++ header include/turbine_description/dimensions.h and the Python module
# turbine_description.dimensions are written by hand to read well, and are tested against this file
# (test/test_dimensions.cpp, test/test_dimensions.py): same names, types, units, defaults, ranges,
# constants, and the same validation messages (the shared cases in test/cases.yaml).
# Change a dimension here first, then in both implementations; the tests say what is missing.
#
# range: interval notation, "(" / ")" exclusive, "[" / "]" inclusive, "inf" for no bound.
# A value outside its range (or not finite) is refused with field_message; the rules are checked
# only when every field is in range, each refused with its own message. In the messages `{name}` is
# the field's value printed like C's "%g" (Python "%g" % v), `{value}` / `{unit}` / `{range}` the
# field's own.
version: 1

field_message: "{name} ({value}{unit}) must be in {range}{unit}"  # {unit} with a leading space when not empty

constants:
  nacelle_gap_m:
    value: 1.5
    unit: m
    meaning: the nacelle box ends this far behind the hub centre (toward -x)
  ground_clearance_m:
    value: 2.0
    unit: m
    meaning: the blade tips must stay at least this far above the ground
  min_tower_height_m:
    value: 1.0
    unit: m
    meaning: the tower (foot to nacelle bottom) must be at least this tall

fields:
  hub_height:          {type: float, unit: m,   default: 45.0, range: "(0, 300]", meaning: ground to hub centre}
  rotor_radius:        {type: float, unit: m,   default: 30.0, range: "(0, 200]", meaning: hub centre to blade tip}
  rotor_width:         {type: float, unit: m,   default: 2.0,  range: "(0, 20]",  meaning: thickness along the rotor axis of the disc that stands for the swept rotor}
  rotor_overhang:      {type: float, unit: m,   default: 4.0,  range: "(0, 30]",  meaning: horizontal distance from the tower axis to the hub centre / disc plane}
  rotor_tilt_deg:      {type: float, unit: deg, default: 5.0,  range: "[0, 15]",  meaning: upward tilt of the rotor axis (front end higher); real turbines 4-8}
  tower_diameter_foot: {type: float, unit: m,   default: 4.0,  range: "(0, 20]",  meaning: tower diameter at the ground}
  tower_diameter_top:  {type: float, unit: m,   default: 2.5,  range: "(0, 20]",  meaning: tower diameter at the tower top (hub_height - nacelle_height/2)}
  nacelle_length:      {type: float, unit: m,   default: 10.0, range: "(0, 50]",  meaning: nacelle box length along -x from nacelle_gap_m behind the hub centre}
  nacelle_width:       {type: float, unit: m,   default: 3.5,  range: "(0, 20]",  meaning: nacelle box width along y}
  nacelle_height:      {type: float, unit: m,   default: 3.5,  range: "(0, 20]",  meaning: nacelle box height along z, centred on hub_height}
  hub_diameter:        {type: float, unit: m,   default: 3.0,  range: "(0, 20]",  meaning: the spinner / hub sphere; the blades start at its surface}
  blade_chord_root:    {type: float, unit: m,   default: 3.0,  range: "(0, 15]",  meaning: blade chord at the root}
  blade_chord_tip:     {type: float, unit: m,   default: 1.0,  range: "(0, 15]",  meaning: blade chord at the tip}
  blades:              {type: int,   unit: "",  default: 3,    range: "[1, 6]",   meaning: number of blades, evenly spaced}

rules:
  - id: blade_tips_clear_ground
    check: rotor_radius + ground_clearance_m < hub_height
    message: "rotor_radius ({rotor_radius} m) + 2 m must be below hub_height ({hub_height} m): the blade tips would hit the ground"
  - id: disc_clears_tower
    check: rotor_overhang > tower_diameter_top / 2 + rotor_width / 2
    message: "rotor_overhang ({rotor_overhang} m) must exceed tower_diameter_top/2 + rotor_width/2 ({tower_diameter_top}/2 + {rotor_width}/2 m): the disc would cut the tower"
  - id: tower_tapers_upward
    check: tower_diameter_top <= tower_diameter_foot
    message: "tower_diameter_top ({tower_diameter_top} m) must not exceed tower_diameter_foot ({tower_diameter_foot} m)"
  - id: hub_inside_rotor
    check: hub_diameter / 2 < rotor_radius
    message: "hub_diameter/2 ({hub_diameter}/2 m) must be below rotor_radius ({rotor_radius} m): the blades would have no length"
  - id: tower_has_height
    check: nacelle_height / 2 + min_tower_height_m < hub_height
    message: "nacelle_height/2 ({nacelle_height}/2 m) + 1 m must be below hub_height ({hub_height} m): the tower would be 1 m tall or less"

# Derived geometry, in the turbine frame of docs/CONTRACTS.md section 1 (both implementations):
#   hub centre     (rotor_overhang, 0, hub_height)
#   rotor axis     (cos tilt, 0, sin tilt), out of the front face
#   disc up        (-sin tilt, 0, cos tilt): blade angle 0, positive toward +y (disc side = +y)
#   tower top z    hub_height - nacelle_height/2
#   nacelle box    x [rotor_overhang - nacelle_gap_m - nacelle_length, rotor_overhang - nacelle_gap_m],
#                  y [-nacelle_width/2, nacelle_width/2], z [tower top z, hub_height + nacelle_height/2]
#   disc           centred on the hub, normal = rotor axis, radius rotor_radius, thickness rotor_width,
#                  blades from hub_diameter/2 to rotor_radius
#   ray-disc       the ray against the disc mid-plane: distance, radial position, blade angle, slab
#                  length (rotor_width / |cos incidence|), side; misses with a reason
