"""Turbine dimensions: the dataclass, its field table, the validator and a strict reader.

Checked against config/dimensions.schema.yaml and test/cases.yaml by test/test_dimensions.py,
exactly as the C++ header include/turbine_description/dimensions.h is (test/test_dimensions.cpp):
both print the same messages for the same dimensions.
"""
import math
from collections import namedtuple
from dataclasses import dataclass, fields as _dataclass_fields
from typing import Dict, List, Mapping

NACELLE_GAP_M = 1.5  # m, the nacelle box ends this far behind the hub centre (toward -x)
GROUND_CLEARANCE_M = 2.0  # m, the blade tips must stay at least this far above the ground
MIN_TOWER_HEIGHT_M = 1.0  # m, the tower (foot to nacelle bottom) must be taller than this


@dataclass
class TurbineDimensions:
    """One turbine (docs/CONTRACTS.md section 2); the defaults are the paper's turbine."""

    hub_height: float = 45.0  # m, ground to hub centre
    rotor_radius: float = 30.0  # m, hub centre to blade tip
    rotor_width: float = 2.0  # m, thickness of the model disc along the rotor axis
    rotor_overhang: float = 4.0  # m, tower axis to hub centre / disc plane (along +x)
    rotor_tilt_deg: float = 5.0  # deg, upward tilt of the rotor axis, [0, 15]
    tower_diameter_foot: float = 4.0  # m, at the ground
    tower_diameter_top: float = 2.5  # m, at hub_height - nacelle_height/2
    nacelle_length: float = 10.0  # m, along -x, starting NACELLE_GAP_M behind the hub
    nacelle_width: float = 3.5  # m, along y
    nacelle_height: float = 3.5  # m, along z, centred on hub_height
    hub_diameter: float = 3.0  # m, spinner sphere; the blades start at its surface
    blade_chord_root: float = 3.0  # m, blade chord at the root
    blade_chord_tip: float = 1.0  # m, blade chord at the tip
    blades: int = 3  # number of blades, evenly spaced


FieldSpec = namedtuple("FieldSpec", "name unit type lo lo_inclusive hi hi_inclusive")

FIELDS = (
    FieldSpec("hub_height", "m", float, 0.0, False, 300.0, True),
    FieldSpec("rotor_radius", "m", float, 0.0, False, 200.0, True),
    FieldSpec("rotor_width", "m", float, 0.0, False, 20.0, True),
    FieldSpec("rotor_overhang", "m", float, 0.0, False, 30.0, True),
    FieldSpec("rotor_tilt_deg", "deg", float, 0.0, True, 15.0, True),
    FieldSpec("tower_diameter_foot", "m", float, 0.0, False, 20.0, True),
    FieldSpec("tower_diameter_top", "m", float, 0.0, False, 20.0, True),
    FieldSpec("nacelle_length", "m", float, 0.0, False, 50.0, True),
    FieldSpec("nacelle_width", "m", float, 0.0, False, 20.0, True),
    FieldSpec("nacelle_height", "m", float, 0.0, False, 20.0, True),
    FieldSpec("hub_diameter", "m", float, 0.0, False, 20.0, True),
    FieldSpec("blade_chord_root", "m", float, 0.0, False, 15.0, True),
    FieldSpec("blade_chord_tip", "m", float, 0.0, False, 15.0, True),
    FieldSpec("blades", "", int, 1.0, True, 6.0, True),
)
_BY_NAME = {f.name: f for f in FIELDS}


class InvalidDimensions(ValueError):
    """Refused dimensions; ``problems`` holds one sentence per violated check."""

    def __init__(self, problems_list, where=""):
        self.problems = list(problems_list)
        prefix = (where + ": ") if where else ""
        super().__init__(prefix + "invalid turbine dimensions: " + "; ".join(self.problems))


def format_number(v) -> str:
    """The number format of every message, C's "%g"."""
    return "%g" % v


def range_text(f: FieldSpec) -> str:
    return "%s%s, %s%s" % ("[" if f.lo_inclusive else "(", format_number(f.lo),
                           format_number(f.hi), "]" if f.hi_inclusive else ")")


def _in_range(f: FieldSpec, v) -> bool:
    if not math.isfinite(v):
        return False
    if f.type is int and v != math.floor(v):
        return False
    return (v >= f.lo if f.lo_inclusive else v > f.lo) and (v <= f.hi if f.hi_inclusive
                                                            else v < f.hi)


def problems(d: TurbineDimensions) -> List[str]:
    """One sentence per violated check, in the schema's order (fields, then the rules, the rules
    only when every field is in range). Empty when the dimensions are consistent."""
    out = []
    for f in FIELDS:
        v = getattr(d, f.name)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            out.append("%s must be a number, got %r" % (f.name, v))
            continue
        if _in_range(f, v):
            continue
        unit = (" " + f.unit) if f.unit else ""
        out.append("%s (%s%s) must be in %s%s" % (f.name, format_number(v), unit, range_text(f),
                                                 unit))
    if out:
        return out
    n = format_number
    if not d.rotor_radius + GROUND_CLEARANCE_M < d.hub_height:
        out.append("rotor_radius (%s m) + 2 m must be below hub_height (%s m): the blade tips "
                   "would hit the ground" % (n(d.rotor_radius), n(d.hub_height)))
    if not d.rotor_overhang > d.tower_diameter_top / 2 + d.rotor_width / 2:
        out.append("rotor_overhang (%s m) must exceed tower_diameter_top/2 + rotor_width/2 "
                   "(%s/2 + %s/2 m): the disc would cut the tower"
                   % (n(d.rotor_overhang), n(d.tower_diameter_top), n(d.rotor_width)))
    if not d.tower_diameter_top <= d.tower_diameter_foot:
        out.append("tower_diameter_top (%s m) must not exceed tower_diameter_foot (%s m)"
                   % (n(d.tower_diameter_top), n(d.tower_diameter_foot)))
    if not d.hub_diameter / 2 < d.rotor_radius:
        out.append("hub_diameter/2 (%s/2 m) must be below rotor_radius (%s m): the blades would "
                   "have no length" % (n(d.hub_diameter), n(d.rotor_radius)))
    if not d.nacelle_height / 2 + MIN_TOWER_HEIGHT_M < d.hub_height:
        out.append("nacelle_height/2 (%s/2 m) + 1 m must be below hub_height (%s m): the tower "
                   "would be 1 m tall or less" % (n(d.nacelle_height), n(d.hub_height)))
    return out


def validate(d: TurbineDimensions) -> str:
    """"" when consistent, otherwise every problem joined with "; " (as the C++ validate())."""
    return "; ".join(problems(d))


def check(d: TurbineDimensions, where: str = "") -> TurbineDimensions:
    """Returns d, or raises InvalidDimensions naming every problem (prefixed by `where`)."""
    p = problems(d)
    if p:
        raise InvalidDimensions(p, where)
    return d


def from_mapping(values: Mapping, require_all: bool = False, where: str = "",
                 defaults: TurbineDimensions = None) -> TurbineDimensions:
    """Strict reader: builds and checks dimensions from a mapping of contract names.

    An unknown key, a value of the wrong type (an int is accepted for a float, a whole float for
    `blades`; strings and bools are never converted), or, with require_all, a missing key is
    refused like a failed check (InvalidDimensions, every problem at once). Keys not given take
    `defaults` (the contract defaults when None)."""
    base = defaults if defaults is not None else TurbineDimensions()
    kwargs: Dict = {f.name: getattr(base, f.name) for f in FIELDS}
    errs = []
    for key in values:
        if key not in _BY_NAME:
            errs.append("unknown turbine dimension %r" % (key,))
    for f in FIELDS:
        if f.name not in values:
            if require_all:
                errs.append("missing turbine dimension %r" % f.name)
            continue
        v = values[f.name]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            errs.append("%s must be a number, got %r" % (f.name, v))
        elif f.type is int:
            if isinstance(v, float) and not (math.isfinite(v) and v == math.floor(v)):
                errs.append("%s must be a whole number, got %r" % (f.name, v))
            else:
                kwargs[f.name] = int(v)
        else:
            kwargs[f.name] = float(v)
    if errs:
        raise InvalidDimensions(errs, where)
    return check(TurbineDimensions(**kwargs), where)


def load_yaml(path: str, require_all: bool = True) -> TurbineDimensions:
    """Reads a turbine file (config/turbines/*.yaml: one `name: value` line per dimension)."""
    import yaml  # PyYAML, only needed here

    with open(path) as f:
        data = yaml.safe_load(f)
    if not isinstance(data, dict):
        raise InvalidDimensions(["the file must hold a mapping of turbine dimensions"], path)
    return from_mapping(data, require_all=require_all, where=path)


def to_dict(d: TurbineDimensions) -> Dict:
    return {f.name: getattr(d, f.name) for f in _dataclass_fields(d)}
