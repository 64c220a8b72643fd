"""The turbine contract of docs/CONTRACTS.md sections 1-2, the one Python definition of the stack.

``TurbineDimensions`` (names, units, defaults, ranges as config/dimensions.schema.yaml), one
validator (``problems`` / ``validate`` / ``check``), a strict reader (``from_mapping``,
``load_yaml``) and the derived geometry (``geometry``: hub, axis, tower top, nacelle box, disc,
ray-disc intersection). ROS-free: numpy (geometry) and PyYAML (``load_yaml``) only.
"""
from turbine_description.dimensions import (  # noqa: F401
    FIELDS, GROUND_CLEARANCE_M, MIN_TOWER_HEIGHT_M, NACELLE_GAP_M, FieldSpec, InvalidDimensions,
    TurbineDimensions, check, format_number, from_mapping, load_yaml, problems, range_text,
    to_dict, validate)
from turbine_description.geometry import (  # noqa: F401
    DiscHit, blade_chord, blade_root, disc_side, disc_up, hub_centre, intersect_disc,
    intersect_disc_turbine, nacelle_box, rotor_axis, tower_top_z)
