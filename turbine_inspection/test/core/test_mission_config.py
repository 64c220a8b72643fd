"""config/mission.yaml is the one place of the station work's parameters: MissionConfig and
CameraModel have no defaults; mission.mission_config (mission_node's reader, on a
param_loader.StrictLoader) maps every key, refusing a missing or bad one by its name;
default_config is the YAML's values, then a test's own."""
import copy
from dataclasses import MISSING, fields

import pytest
import yaml

from param_loader import ParamError, StrictLoader
from turbine_inspection.camera import CameraModel
from turbine_inspection.mission import (MissionConfig, default_config, mission_config,
                                        mission_yaml)

# MissionConfig field -> its key in mission.yaml
KEYS = {"scenario": "scenario", "seed": "seed", "max_stations": "max_stations",
        "coverage_sections": "coverage_sections", "rangefinder_rate_hz": "rangefinder_rate_hz",
        "window_margin_m": "window_margin_m", "uart1_start_s": "uart1_start_s",
        "jpeg_quality": "jpeg_quality", "blur_threshold": "blur_threshold",
        "level_tolerance_m": "level_tolerance_m", "shutter_lag_ms": "camera/shutter_lag_ms",
        "use_rotor_state": "rotor_state/use", "rotor_state_max_age_s": "rotor_state/max_age_s",
        "seed_resend_period_s": "rotor_state/seed_resend_period_s",
        "reactive_baseline": "rotor_state/reactive_baseline"}
CAMERA_KEYS = {"width_px": "camera/width_px", "height_px": "camera/height_px",
               "hfov_deg": "camera/hfov_deg"}


def _yaml():
    with open(mission_yaml()) as f:
        return yaml.safe_load(f)


def _get(tree, key):
    for part in key.split("/"):
        tree = tree[part]
    return tree


def _drop(tree, key):
    t = copy.deepcopy(tree)
    *head, last = key.split("/")
    g = t
    for part in head:
        g = g[part]
    del g[last]
    return t


def _loader(tree):
    return StrictLoader(tree, "mission", "/mission/")


def test_no_defaults_in_the_code():
    for cls in (MissionConfig, CameraModel):
        with_default = [f.name for f in fields(cls)
                        if f.default is not MISSING or f.default_factory is not MISSING]
        assert with_default == [], "%s repeats mission.yaml: %s" % (cls.__name__, with_default)
    assert set(KEYS) | {"camera"} == {f.name for f in fields(MissionConfig)}
    assert set(CAMERA_KEYS) == {f.name for f in fields(CameraModel)}


def test_default_config_is_the_yaml():
    y = _yaml()
    cfg = default_config()
    for name, key in KEYS.items():
        assert getattr(cfg, name) == _get(y, key), (name, getattr(cfg, name), _get(y, key))
    for name, key in CAMERA_KEYS.items():
        assert getattr(cfg.camera, name) == _get(y, key), (name, getattr(cfg.camera, name))
    # the node's reader on the same tree gives the same config
    assert mission_config(_loader(y)) == cfg


def test_overrides_are_the_tests_own_and_checked():
    cfg = default_config(seed=5, shutter_lag_ms=120, camera=CameraModel(320, 240, 60.0))
    assert (cfg.seed, cfg.shutter_lag_ms, cfg.camera) == (5, 120, CameraModel(320, 240, 60.0))
    assert cfg.jpeg_quality == _yaml()["jpeg_quality"]
    with pytest.raises(ValueError, match="shutter_lag_ms must be an integer in"):
        default_config(shutter_lag_ms=2500)


@pytest.mark.parametrize("key", sorted(KEYS.values()) + sorted(CAMERA_KEYS.values()))
def test_a_missing_key_is_refused_by_name(key):
    p = _loader(_drop(_yaml(), key))
    assert mission_config(p) is None
    problems = [m for m in p.problems() if "unknown parameter" not in m]
    assert problems == ["%s: required parameter missing under /mission/ (its default belongs in "
                        "the package's YAML)" % key], problems


def test_bad_values_are_refused_by_name():
    y = _yaml()
    y["jpeg_quality"] = 101
    y["rotor_state"]["use"] = "yes"
    y["camera"]["width_px"] = 640.0
    p = _loader(y)
    assert mission_config(p) is None
    problems = [m for m in p.problems() if "unknown parameter" not in m]
    assert problems == ["camera/width_px = 640.0: wrong type: float, expected an integer",
                        "jpeg_quality = 101: must be <= 100",
                        "rotor_state/use = 'yes': wrong type: str, expected a bool"], problems
    # a value the key's own range lets through but validate() refuses (the camera's 16 px floor)
    y = _yaml()
    y["camera"]["height_px"] = 8
    p = _loader(y)
    assert mission_config(p) is None
    assert any("camera width_px/height_px must be integers in [16, 8192], got 640 x 8" in m
               for m in p.problems()), p.problems()


def test_default_config_refuses_a_yaml_without_a_key(tmp_path, monkeypatch):
    bad = tmp_path / "mission.yaml"
    bad.write_text(yaml.safe_dump(_drop(_yaml(), "rotor_state/max_age_s")))
    import turbine_inspection.mission as mission
    monkeypatch.setattr(mission, "mission_yaml", lambda: str(bad))
    with pytest.raises(ParamError, match="rotor_state/max_age_s: required parameter missing"):
        mission.default_config()
