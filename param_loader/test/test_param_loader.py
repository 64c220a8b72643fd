"""The Python loader's rules on in-memory parameter trees (no master)."""
import math
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "src"))
# StrictLoader.turbine() imports turbine_description (its source tree, as this package's)
sys.path.insert(1, os.path.join(os.path.dirname(__file__), "..", "..", "turbine_description", "src"))
from param_loader import ParamError, StrictLoader  # noqa: E402


def loader(tree):
    return StrictLoader(tree, "test_node", "/test_node/")


def test_reads_every_type():
    p = loader({"a": 1.5, "n": 3, "i_as_f": 2, "b": True, "s": "x", "l": [1, 2.5], "g": {"h": 4.0},
                "names": ["a", "b"]})
    assert p.float("a") == 1.5
    assert p.int("n") == 3
    assert p.float("i_as_f") == 2.0 and isinstance(p.values["i_as_f"], float)
    assert p.bool("b") is True
    assert p.str("s") == "x"
    assert p.float_list("l", length=2) == [1.0, 2.5]
    assert p.float("g/h") == 4.0
    assert p.str_list("names") == ["a", "b"]
    assert p.finish() == p.values


@pytest.mark.parametrize("tree,call,needle", [
    ({}, lambda p: p.float("rate_hz"), "rate_hz: required parameter missing"),
    ({"rate_hz": "10"}, lambda p: p.float("rate_hz"), "wrong type: str, expected a number"),
    ({"n": 2.5}, lambda p: p.int("n"), "wrong type: float, expected an integer"),
    ({"b": 1}, lambda p: p.bool("b"), "wrong type: int, expected a bool"),
    ({"x": True}, lambda p: p.float("x"), "wrong type: bool"),
    ({"x": float("nan")}, lambda p: p.float("x"), "must be a finite number"),
    ({"x": math.inf}, lambda p: p.float("x", minimum=0), "must be a finite number"),
    ({"x": -1.0}, lambda p: p.float("x", minimum=0.0), "x = -1.0: must be >= 0.0"),
    ({"x": 0.0}, lambda p: p.float("x", above=0.0), "must be > 0.0"),
    ({"x": 5}, lambda p: p.int("x", maximum=4), "must be <= 4"),
    ({"m": "fast"}, lambda p: p.choice("m", ("a", "b")), "must be one of {a, b}"),
    ({"s": ""}, lambda p: p.str("s", non_empty=True), "must not be empty"),
    ({"l": [1, 2]}, lambda p: p.float_list("l", length=3), "must be a list of 3 numbers"),
    ({"l": [1, "a"]}, lambda p: p.float_list("l"), "list of finite numbers"),
    ({"g": {"h": 1}}, lambda p: p.float("g/k"), "g/k: required parameter missing"),
])
def test_each_problem_refuses_and_names_the_key(tree, call, needle):
    p = loader(tree)
    assert call(p) is None
    with pytest.raises(ParamError) as e:
        p.finish()
    assert needle in str(e.value), str(e.value)
    assert "NOT starting" in str(e.value)


def test_unknown_keys_are_refused_typos_named():
    p = loader({"rate_hz": 10.0, "rate_hzz": 5.0, "group": {"known": 1, "typo": 2}})
    p.float("rate_hz")
    p.int("group/known")
    assert sorted(p.unknown_keys()) == ["group/typo", "rate_hzz"]
    with pytest.raises(ParamError) as e:
        p.finish()
    assert "rate_hzz: unknown parameter" in str(e.value)


def test_ignore_covers_a_group_read_elsewhere():
    p = loader({"mine": 1.0, "theirs": {"a": 1, "b": {"c": 2}}})
    p.float("mine")
    p.ignore("theirs")
    assert p.finish() == {"mine": 1.0}


def test_all_problems_are_listed_at_once():
    p = loader({"a": "x", "typo": 1})
    p.float("a")
    p.float("b")
    with pytest.raises(ParamError) as e:
        p.finish()
    assert len(e.value.problems) == 3


def test_check_adds_cross_field_errors():
    p = loader({"lo": 2.0, "hi": 1.0})
    lo, hi = p.float("lo"), p.float("hi")
    p.check(lo < hi, "lo must be < hi")
    p.check("", "unused")
    with pytest.raises(ParamError, match="lo must be < hi"):
        p.finish()


# ------------------------------------------------------------------ the turbine (turbine/*)
def _default_turbine():
    import yaml
    path = os.path.join(os.path.dirname(__file__), "..", "..", "turbine_description", "config",
                        "turbines", "default.yaml")
    with open(path) as f:
        return yaml.safe_load(f)


def test_turbine_reads_every_dimension_of_the_default_file():
    p = loader({"turbine": _default_turbine()})
    d = p.turbine("turbine")
    p.finish()
    assert (d.hub_height, d.rotor_radius, d.blades, d.nacelle_length) == (45.0, 30.0, 3, 10.0)


@pytest.mark.parametrize("change,needle", [
    (("DELETE", "nacelle_width"), "turbine/nacelle_width: required parameter missing"),
    (("blades", 2.5), "turbine/blades = 2.5: wrong type: float, expected an integer"),
    (("hub_height", "high"), "turbine/hub_height = 'high': wrong type: str, expected a number"),
    (("hub_heigth", 45.0), "turbine/hub_heigth: unknown parameter"),
    (("rotor_tilt_deg", 20.0), "turbine: rotor_tilt_deg (20 deg) must be in [0, 15] deg"),
    (("rotor_radius", 50.0), "turbine: rotor_radius (50 m) + 2 m must be below hub_height (45 m): "
                             "the blade tips would hit the ground"),
])
def test_turbine_refuses_missing_wrong_type_unknown_and_nonsense(change, needle):
    t = _default_turbine()
    if change[0] == "DELETE":
        del t[change[1]]
    else:
        t[change[0]] = change[1]
    p = loader({"turbine": t})
    got = p.turbine("turbine")
    assert (got is None) == (change[0] != "hub_heigth")  # a typo beside a full turbine: finish()
    with pytest.raises(ParamError) as e:
        p.finish()
    assert needle in str(e.value), str(e.value)
