"""The Python module against the schema, the shared cases, and the C++ header (check_dimensions).

The C++ tool is found in TURBINE_DESCRIPTION_BIN_DIR (set by catkin run_tests) or the workspace's
devel/lib/turbine_description; the cross-language tests fail, never skip, when it is missing.
"""
import math
import os
import random
import re
import subprocess
import sys

import numpy as np
import pytest
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
PKG = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(PKG, "src"))

import turbine_description as td  # noqa: E402

SCHEMA = yaml.safe_load(open(os.path.join(PKG, "config", "dimensions.schema.yaml")))
CASES = yaml.safe_load(open(os.path.join(HERE, "cases.yaml")))
CONSTANTS = {k: v["value"] for k, v in SCHEMA["constants"].items()}
SEED = 20261218


def dims_of(overrides):
    return td.TurbineDimensions(**{**td.to_dict(td.TurbineDimensions()), **overrides})


def parse_range(text):
    m = re.fullmatch(r"([\[(])\s*([-+.\w]+)\s*,\s*([-+.\w]+)\s*([\])])", text)
    assert m, "bad range %r in the schema" % text
    return float(m.group(2)), m.group(1) == "[", float(m.group(3)), m.group(4) == "]"


def fill(template, d, **extra):
    """A schema message with {field}, {value}, {unit}, {range} filled in like the code does."""
    values = {k: td.format_number(v) for k, v in td.to_dict(d).items()}
    values.update(extra)
    return template.format(**values)


# ---------------------------------------------------------------------------------- schema
def test_fields_match_the_schema_in_order_name_unit_type_default_and_range():
    names = list(SCHEMA["fields"])
    assert names == [f.name for f in td.FIELDS], "schema and dimensions.py list different fields"
    assert names == list(td.to_dict(td.TurbineDimensions())), "dataclass order differs"
    defaults = td.TurbineDimensions()
    for f in td.FIELDS:
        s = SCHEMA["fields"][f.name]
        assert s["unit"] == f.unit, f.name
        assert {"float": float, "int": int}[s["type"]] is f.type, f.name
        assert s["default"] == getattr(defaults, f.name), f.name
        assert type(getattr(defaults, f.name)) is f.type, f.name
        assert parse_range(s["range"]) == (f.lo, f.lo_inclusive, f.hi, f.hi_inclusive), f.name
        assert td.range_text(f) == s["range"], f.name


def test_constants_match_the_schema():
    assert CONSTANTS == {"nacelle_gap_m": td.NACELLE_GAP_M,
                         "ground_clearance_m": td.GROUND_CLEARANCE_M,
                         "min_tower_height_m": td.MIN_TOWER_HEIGHT_M}


def test_out_of_range_fields_say_the_schema_field_message():
    for f in td.FIELDS:
        for bad in (f.lo - 1.0, f.hi + 1.0) + (() if f.type is int else (math.inf,)):
            d = dims_of({f.name: int(bad) if f.type is int else bad})
            unit = (" " + f.unit) if f.unit else ""
            want = SCHEMA["field_message"].format(name=f.name, value=td.format_number(bad),
                                                  unit=unit, range=SCHEMA["fields"][f.name]["range"])
            assert td.problems(d) == [want], (f.name, bad)


def test_rules_are_the_schema_rules_on_generated_turbines():
    """Each rule's `check` expression (evaluated here) decides whether its message appears."""
    rng = random.Random(SEED)
    rules = SCHEMA["rules"]
    fired = {r["id"]: 0 for r in rules}
    for i in range(3000):
        d = td.TurbineDimensions(
            hub_height=rng.uniform(3, 80), rotor_radius=rng.uniform(1, 60),
            rotor_width=rng.uniform(0.5, 4), rotor_overhang=rng.uniform(0.5, 6),
            rotor_tilt_deg=rng.uniform(0, 15), tower_diameter_foot=rng.uniform(1, 6),
            tower_diameter_top=rng.uniform(1, 6), nacelle_length=rng.uniform(2, 15),
            nacelle_width=rng.uniform(1, 5), nacelle_height=rng.uniform(1, 20),
            hub_diameter=rng.uniform(0.5, 20), blade_chord_root=rng.uniform(0.5, 5),
            blade_chord_tip=rng.uniform(0.2, 3), blades=rng.randint(1, 6))
        got = td.problems(d)
        env = {**td.to_dict(d), **CONSTANTS}
        want = [fill(r["message"], d) for r in rules if not eval(r["check"], {}, env)]
        assert got == want, "seed %d, turbine %d: %r" % (SEED, i, d)
        for r in rules:
            fired[r["id"]] += fill(r["message"], d) in got
    assert all(n > 0 for n in fired.values()), fired


def test_default_turbine_file_is_the_contract_default():
    path = os.path.join(PKG, "config", "turbines", "default.yaml")
    assert td.load_yaml(path) == td.TurbineDimensions()


# ---------------------------------------------------------------------------------- shared cases
@pytest.mark.parametrize("case", CASES["validation"], ids=lambda c: c["name"])
def test_shared_validation_cases(case):
    d = dims_of(case["set"])
    assert td.problems(d) == case["problems"]
    assert td.validate(d) == "; ".join(case["problems"])
    if case["problems"]:
        with pytest.raises(td.InvalidDimensions) as e:
            td.check(d, where="farm.csv:3")
        assert str(e.value) == "farm.csv:3: invalid turbine dimensions: " + td.validate(d)
        assert e.value.problems == case["problems"]


def test_every_rule_is_exercised_by_a_shared_case():
    for r in SCHEMA["rules"]:
        head = r["message"].split("{")[0]
        assert any(p.startswith(head) for c in CASES["validation"] for p in c["problems"]), r["id"]


def pose_matrix(pose):
    x, y, z, yaw_deg = pose
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    T = np.eye(4)
    T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    T[:3, 3] = [x, y, z]
    return T


@pytest.mark.parametrize("case", CASES["rays"], ids=lambda c: c["name"])
def test_shared_ray_cases(case):
    d = dims_of(case["set"])
    h = td.intersect_disc(d, pose_matrix(case["pose"]), case["origin"], case["direction"])
    e = case["expect"]
    assert h.hits == e["hits"], h
    for key in ("distance_m", "radial_m", "slab_length_m", "incidence_cos"):
        if key in e:
            assert getattr(h, key) == pytest.approx(e[key], abs=1e-9), key
    if "reason" in e:
        assert h.reason == e["reason"]
    if "blade_angle_deg" in e:
        assert math.degrees(h.blade_angle_rad) == pytest.approx(e["blade_angle_deg"], abs=1e-7)
    if "front_side" in e:
        assert h.front_side == e["front_side"]
    if "point_turbine" in e:
        assert np.allclose(h.point_turbine, e["point_turbine"], atol=1e-9)


def test_derived_parts_of_the_default_turbine():
    g = CASES["geometry_default"]
    d = td.TurbineDimensions()
    assert np.allclose(td.hub_centre(d), g["hub_centre"], atol=1e-12)
    assert np.allclose(td.rotor_axis(d), g["rotor_axis"], atol=1e-12)
    assert np.allclose(td.disc_up(d), g["disc_up"], atol=1e-12)
    assert np.allclose(np.cross(td.disc_up(d), td.rotor_axis(d)), td.disc_side(d), atol=1e-12)
    assert td.tower_top_z(d) == g["tower_top_z"]
    lo, hi = td.nacelle_box(d)
    assert np.allclose(lo, g["nacelle_box_min"]) and np.allclose(hi, g["nacelle_box_max"])
    assert td.blade_root(d) == g["blade_root_m"]
    for r, chord in g["blade_chord_m"]:
        assert float(td.blade_chord(d, r)) == pytest.approx(chord, abs=1e-12), r


# ---------------------------------------------------------------------------------- strict reader
def test_from_mapping_refuses_unknown_keys_wrong_types_and_missing_keys_naming_them():
    with pytest.raises(td.InvalidDimensions) as e:
        td.from_mapping({"hub_heigth": 50.0, "rotor_radius": "30", "blades": 2.5, "rotor_width": True})
    assert e.value.problems == ["unknown turbine dimension 'hub_heigth'",
                                "rotor_radius must be a number, got '30'",
                                "rotor_width must be a number, got True",
                                "blades must be a whole number, got 2.5"]
    with pytest.raises(td.InvalidDimensions) as e:
        td.from_mapping({"hub_height": 50}, require_all=True, where="t.yaml")
    assert "missing turbine dimension 'rotor_radius'" in e.value.problems
    assert str(e.value).startswith("t.yaml: invalid turbine dimensions: ")


def test_from_mapping_accepts_ints_for_floats_and_checks_the_result():
    d = td.from_mapping({"hub_height": 60, "blades": 2.0})
    assert d.hub_height == 60.0 and type(d.hub_height) is float and d.blades == 2
    with pytest.raises(td.InvalidDimensions, match=r"rotor_tilt_deg \(20 deg\) must be in \[0, 15\]"):
        td.from_mapping({"rotor_tilt_deg": 20})


# ---------------------------------------------------------------------------------- C++ == Python
def check_tool():
    candidates = [os.environ.get("TURBINE_DESCRIPTION_BIN_DIR", ""),
                  os.path.join(PKG, "..", "devel", "lib", "turbine_description")]
    for c in candidates:
        path = os.path.join(c, "check_dimensions")
        if c and os.access(path, os.X_OK):
            return path
    pytest.fail("check_dimensions not found in %s (build the workspace first)" % candidates)


def run_cpp(d, ray=None):
    args = [check_tool()] + ["%s=%.17g" % (k, v) for k, v in td.to_dict(d).items()]
    if ray is not None:
        args += ["--ray"] + ["%.17g" % x for x in ray]
    p = subprocess.run(args, capture_output=True, text=True)
    assert p.returncode in (0, 1), (args, p.returncode, p.stderr)
    lines = p.stdout.splitlines()
    problems = [ln[len("problem: "):] for ln in lines if ln.startswith("problem: ")]
    assert (p.returncode == 1) == bool(problems)
    hit = None
    if ray is not None:
        head, reason = lines[-1].split(" reason=")
        hit = {k: float(v) for k, v in (kv.split("=") for kv in head.split())}
        hit["reason"] = reason
    return problems, hit


def test_cpp_and_python_agree_on_generated_turbines_and_rays():
    rng = random.Random(SEED + 1)
    for i in range(150):
        d = td.TurbineDimensions(
            hub_height=rng.choice([rng.uniform(-5, 90), 45.0]), rotor_radius=rng.uniform(1, 60),
            rotor_width=rng.uniform(0.5, 4), rotor_overhang=rng.uniform(0.5, 6),
            rotor_tilt_deg=rng.uniform(-2, 17), tower_diameter_foot=rng.uniform(1, 6),
            tower_diameter_top=rng.uniform(1, 6), nacelle_length=rng.uniform(2, 15),
            nacelle_width=rng.uniform(1, 5), nacelle_height=rng.uniform(1, 20),
            hub_diameter=rng.uniform(0.5, 8), blade_chord_root=rng.uniform(0.5, 5),
            blade_chord_tip=rng.uniform(0.2, 3), blades=rng.randint(0, 7))
        pose = [rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-3, 3), rng.uniform(-180, 180)]
        origin = [rng.uniform(-60, 60), rng.uniform(-60, 60), rng.uniform(0, 90)]
        direction = [rng.uniform(-1, 1) for _ in range(3)]
        cpp_problems, cpp_hit = run_cpp(d, pose + origin + direction)
        where = "seed %d, case %d: %r" % (SEED + 1, i, d)
        assert cpp_problems == td.problems(d), where
        h = td.intersect_disc(d, pose_matrix(pose), origin, direction)
        assert cpp_hit["reason"] == h.reason and bool(cpp_hit["hits"]) == h.hits, where
        assert bool(cpp_hit["front_side"]) == h.front_side, where
        for key in ("distance_m", "radial_m", "blade_angle_rad", "slab_length_m", "incidence_cos"):
            assert cpp_hit[key] == pytest.approx(getattr(h, key), rel=1e-9, abs=1e-9), (key, where)


def test_cpp_tool_refuses_an_unknown_name_with_status_2():
    p = subprocess.run([check_tool(), "hub_heigth=50"], capture_output=True, text=True)
    assert p.returncode == 2 and "unknown turbine dimension 'hub_heigth'" in p.stderr
