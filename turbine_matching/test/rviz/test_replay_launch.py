"""launch/replay.launch and rviz/inspection.rviz, checked without running anything: roslaunch's own
loader on the argument combinations that change what is started (Debian's roslaunch-check cannot
check files outside a package), every node's executable found, the args reaching the nodes, and the
RVIZ config's displays on the topics the pipeline publishes, in the colours the screenshot test
looks for."""
import os
import sys
import xml.etree.ElementTree as ET

import pytest
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
REPLAY = os.path.join(ROOT, "launch", "replay.launch")
CONFIG = os.path.join(ROOT, "rviz", "inspection.rviz")
TEST = os.path.join(HERE, "rviz_screenshot.test")


def load(path, args):
    import roslaunch.config
    old = sys.argv
    sys.argv = ["roslaunch"] + args  # roslaunch resolves args from the command line
    try:
        return roslaunch.config.load_config_default([path], None, verbose=False)
    finally:
        sys.argv = old


def node(cfg, name):
    found = [n for n in cfg.nodes if n.name == name]
    assert len(found) == 1, f"{name}: {len(found)} nodes"
    return found[0]


def executables_missing(cfg):
    import roslib.packages
    return [(n.package, n.type) for n in cfg.nodes if not roslib.packages.find_node(n.package, n.type)]


@pytest.mark.parametrize("args", [[], ["loop:=true"], ["rviz:=false", "trajectory:=false"],
                                  ["points:=/velodyne_points", "rate:=0.5", "start:=4"]])
def test_replay_loads(args):
    cfg = load(REPLAY, ["bag:=/tmp/none.bag"] + args)
    names = {n.name for n in cfg.nodes}
    assert {"turbine_matching_manager", "map_builder", "ground_filter", "clusterer", "matcher", "player"} <= names
    assert ("rviz" in names) == ("rviz:=false" not in args)
    assert ("trajectory_node" in names) == ("trajectory:=false" not in args)
    assert not executables_missing(cfg)
    assert cfg.params["/use_sim_time"].value is True
    player = node(cfg, "player").args.split()
    assert "--clock" in player and player[-1] == "/tmp/none.bag"
    assert ("--loop" in player) == ("loop:=true" in args)
    assert player[player.index("-r") + 1] == ("0.5" if "rate:=0.5" in args else "1.0")
    assert player[player.index("-s") + 1] == ("4" if "start:=4" in args else "0.0")
    topic = "/velodyne_points" if "points:=/velodyne_points" in args else "/os_cloud_node/points"
    assert ["~points_in", topic] in [list(r) for r in node(cfg, "map_builder").remap_args]
    if "rviz" in names:
        rviz_args = node(cfg, "rviz").args.split()
        assert os.path.samefile(rviz_args[rviz_args.index("-d") + 1], CONFIG)


def test_dimensions_reach_matcher_and_trajectory(tmp_path):
    """turbine_file:= (a turbine_description turbine file) reaches the matcher and the trajectory
    node, every dimension."""
    d = yaml.safe_load(open(os.path.join(ROOT, "turbine_description", "config", "turbines",
                                         "default.yaml")))
    d.update(hub_height=80.0, rotor_radius=45.0, tower_diameter_top=3.0)
    turbine = tmp_path / "turbine.yaml"
    turbine.write_text(yaml.safe_dump(d))
    cfg = load(REPLAY, ["bag:=/tmp/none.bag", "turbine_file:=%s" % turbine])
    for ns in ("/turbine_matching/matcher/turbine/", "/trajectory_node/turbine/"):
        assert cfg.params[ns + "hub_height"].value == 80.0, ns
        assert cfg.params[ns + "rotor_radius"].value == 45.0, ns
        assert cfg.params[ns + "tower_diameter_top"].value == 3.0, ns
        assert cfg.params[ns + "blades"].value == 3, ns
    # the rest of trajectory_gen's YAML is still loaded
    assert cfg.params["/trajectory_node/inspection/safe_distance"].value == 15.0


def test_bag_is_required():
    import roslaunch.core
    with pytest.raises(roslaunch.core.RLException, match="bag"):
        load(REPLAY, [])


@pytest.mark.parametrize("path", [REPLAY, TEST])
def test_every_arg_documented(path):
    args = ET.parse(path).getroot().findall("arg")
    assert not [a.get("name") for a in args if not (a.get("doc") or "").strip()]


@pytest.mark.parametrize("args", [[], ["trajectory:=true"]])
def test_screenshot_test_loads(args):
    cfg = load(TEST, args)
    names = {n.name for n in cfg.nodes}
    assert {"map_builder", "matcher"} <= names
    assert ("trajectory_node" in names) == ("trajectory:=true" in args)
    assert not executables_missing(cfg)
    assert len(cfg.tests) == 1
    assert os.path.samefile(cfg.params["/" + cfg.tests[0].name + "/rviz_config"].value, CONFIG)


def displays():
    with open(CONFIG) as f:
        cfg = yaml.safe_load(f)
    assert cfg["Visualization Manager"]["Global Options"]["Fixed Frame"] == "world"
    return {d["Name"]: d for d in cfg["Visualization Manager"]["Displays"]}


def test_rviz_config_colours_and_topics():
    d = displays()
    model, match = d["Model at best match (yellow)"], d["Matched cluster (red)"]
    assert (model["Topic"], model["Color Transformer"], model["Color"]) == \
        ("/turbine_matching/matcher/model_out", "FlatColor", "255; 255; 0")
    assert (match["Topic"], match["Color Transformer"], match["Color"]) == \
        ("/turbine_matching/matcher/best_cluster_out", "FlatColor", "255; 0; 0")
    assert d["Clusters"]["Topic"] == "/turbine_matching/clusterer/clusters_viz_out"
    assert d["Clusters"]["Color Transformer"] == "RGB8"
    assert d["Map"]["Topic"] == "/turbine_matching/map_builder/map_out"
    assert d["Trajectory path"]["Topic"] == "/trajectory_node/path_out"
    markers = d["Trajectory markers (stations, gimbal, keep-out)"]
    assert markers["Marker Topic"] == "/trajectory_node/markers_out"
    assert all(markers["Namespaces"][ns] for ns in ("stations", "gimbal", "keep_out"))
    # issue 15: the rotor stage's estimated blades (three lines in the disc, turbine frame)
    blades = d["Estimated blades (rotor state; green = valid)"]
    assert (blades["Class"], blades["Marker Topic"]) == ("rviz/Marker",
                                                         "/turbine_matching/rotor/blades_out")
    assert blades["Namespaces"]["rotor_blades"]
    tf = d["TF (world, turbine, base_link)"]
    assert tf["Frames"]["turbine"]["Value"] and tf["Frames"]["world"]["Value"]
    assert all(x["Enabled"] for x in d.values())
