"""launch/matching.launch and launch/replay.launch (repository root, outside any package, where
Debian's roslaunch-check fails): roslaunch's own loader with the argument combinations that matter,
every node's executable found, every <arg> documented, the args reaching the nodelets."""
import os
import sys
import xml.etree.ElementTree as ET

import pytest

LAUNCH = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "..", "launch"))


def load(name, args):
    import roslaunch.config
    old = sys.argv
    sys.argv = ["roslaunch"] + args
    try:
        return roslaunch.config.load_config_default([os.path.join(LAUNCH, name)], None, verbose=False)
    finally:
        sys.argv = old


def big_turbine(tmp_path, hub_height, rotor_radius):
    """turbine_description's default turbine file with another hub height and rotor radius."""
    import yaml
    src = os.path.join(os.path.dirname(LAUNCH), "turbine_description", "config", "turbines",
                       "default.yaml")
    d = yaml.safe_load(open(src))
    d.update(hub_height=float(hub_height), rotor_radius=float(rotor_radius))
    path = tmp_path / "big_turbine.yaml"
    path.write_text(yaml.safe_dump(d))
    return str(path)


def turbine_param(cfg, ns, key):
    """A dimension as the master will hold it: a leaf (rosparam load of a turbine file) or a key
    of the one mapping a farm file's <param type="yaml"> sets."""
    if ns + key in cfg.params:
        return cfg.params[ns + key].value
    return cfg.params[ns.rstrip("/")].value[key]


def executables_missing(cfg):
    import roslib.packages
    return [(n.package, n.type) for n in cfg.nodes if not roslib.packages.find_node(n.package, n.type)]


@pytest.mark.parametrize("args", [[], ["points:=/velodyne_points", "turbine_file:=BIG"],
                                  ["start_manager:=false", "manager:=/drone_manager"]])
def test_matching_launch_loads(args, tmp_path):
    big = "turbine_file:=BIG" in args
    args = [("turbine_file:=" + big_turbine(tmp_path, 100, 60)) if a == "turbine_file:=BIG" else a
            for a in args]
    cfg = load("matching.launch", args)
    names = {n.name for n in cfg.nodes}
    assert {"map_builder", "ground_filter", "clusterer", "matcher"} <= names
    assert ("turbine_matching_manager" in names) == ("start_manager:=false" not in args)
    assert not executables_missing(cfg)
    mb = [n for n in cfg.nodes if n.name == "map_builder"][0]
    topic = "/velodyne_points" if "points:=/velodyne_points" in args else "/os_cloud_node/points"
    assert ["~points_in", topic] in [list(r) for r in mb.remap_args]
    # the turbine file (every dimension) reaches the matcher and the rotor stage
    for ns in ("/turbine_matching/matcher/turbine/", "/turbine_matching/rotor/turbine/"):
        assert turbine_param(cfg, ns, "hub_height") == (100.0 if big else 45.0), ns
        assert turbine_param(cfg, ns, "rotor_radius") == (60.0 if big else 30.0), ns
        assert turbine_param(cfg, ns, "blades") == 3, ns
    # the package YAML repeats no dimension: the turbine comes from the file only
    assert not [k for k in cfg.params if k.startswith("/turbine_matching/") and "turbine/" not in k
                and k.rsplit("/", 1)[-1] in ("hub_height", "rotor_radius")]
    # the YAML is loaded into every stage's namespace
    assert cfg.params["/turbine_matching/map_builder/map/leaf_size_m"].value == 0.5
    assert cfg.params["/turbine_matching/matcher/acceptance/max_score_m2"].value == 1.0


@pytest.mark.parametrize("given", [False, True])
def test_matching_launch_farm_prior(given):
    """The farm prior (issue 18) reaches the matcher's prior/* keys only when enabled; otherwise the
    YAML's (disabled) values stand."""
    args = ["prior_enabled:=true", "prior_x_m:=-60.5", "prior_y_m:=-35", "prior_radius_m:=25"] if given else []
    p = load("matching.launch", args).params
    assert p["/turbine_matching/matcher/prior/enabled"].value is given
    assert p["/turbine_matching/matcher/prior/x_m"].value == (-60.5 if given else 0.0)
    assert p["/turbine_matching/matcher/prior/y_m"].value == (-35.0 if given else 0.0)
    assert p["/turbine_matching/matcher/prior/radius_m"].value == (25.0 if given else 30.0)


@pytest.mark.skipif(not os.path.exists(os.path.join(LAUNCH, "replay.launch")), reason="no replay.launch")
def test_replay_launch_loads():
    cfg = load("replay.launch", ["bag:=/tmp/none.bag", "rviz:=false"])
    names = {n.name for n in cfg.nodes}
    assert {"map_builder", "matcher"} <= names
    assert not executables_missing(cfg)


@pytest.mark.parametrize("name", sorted(f for f in os.listdir(LAUNCH) if f.endswith(".launch")))
def test_every_arg_documented(name):
    args = ET.parse(os.path.join(LAUNCH, name)).getroot().findall("arg")
    assert not [a.get("name") for a in args if not (a.get("doc") or "").strip()]
