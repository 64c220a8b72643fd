"""roslaunch's own checker on the repository-root launch files (what roslaunch_add_file_check
does, which needs the file inside a package), with the argument combinations that change what is
included, and every <arg> documented."""
import os
import xml.etree.ElementTree as ET

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "..", "launch"))
PKG = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "launch"))


def _load(name, args, root=ROOT):
    """roslaunch's loader (args, includes, $(find), $(eval)) on a launch file."""
    import sys
    import roslaunch.config
    old = sys.argv
    sys.argv = ["roslaunch"] + args  # roslaunch resolves args from the command line
    try:
        return roslaunch.config.load_config_default([os.path.join(root, name)], None,
                                                    verbose=False)
    finally:
        sys.argv = old


@pytest.mark.parametrize("name,args", [("demo.launch", []), ("demo.launch", ["rviz:=true"]),
                                       ("drone.launch", []), ("drone.launch", ["lidar_driver:=velodyne"]),
                                       ("drone.launch", ["rviz:=true"])])
def test_loads_and_every_node_executable_exists(name, args):
    """What roslaunch-check does for a file in a package (that one also checks the package.xml
    dependencies: done on turbine_inspection/launch/, which includes these files)."""
    import roslib.packages
    cfg = _load(name, args)
    assert cfg.nodes
    missing = [(n.package, n.type) for n in cfg.nodes
               if not roslib.packages.find_node(n.package, n.type)]
    assert not missing
    names = {n.name for n in cfg.nodes}
    assert ("rviz" in names) == ("rviz:=true" in args)
    if name == "demo.launch":
        assert {"turbine_sim", "map_builder", "matcher", "trajectory_node", "mission",
                "executive", "uav_sim"} <= names
        mission = [n for n in cfg.nodes if n.name == "mission"][0]
        assert mission.required
    else:
        assert {"map_builder", "matcher", "trajectory_node", "trigger_bridge",
                "image_tagger", "executive"} <= names
        assert "uav_sim" not in names  # the real flight has a real tracker


@pytest.mark.parametrize("name,args", [("demo.launch", ["max_stations:=3", "output:=/tmp/x"]),
                                       ("drone.launch", ["lidar_driver:=velodyne"])])
def test_package_wrappers_include_the_root_files(name, args):
    cfg = _load(name, args, PKG)
    names = {n.name for n in cfg.nodes}
    assert "map_builder" in names and "trajectory_node" in names
    if name == "demo.launch":
        assert cfg.params["/mission/max_stations"].value == 3
        assert cfg.params["/mission/output_dir"].value == "/tmp/x"


@pytest.mark.parametrize("path", [os.path.join(ROOT, "demo.launch"),
                                  os.path.join(ROOT, "drone.launch"),
                                  os.path.join(ROOT, "ground.launch"),
                                  os.path.join(PKG, "demo.launch"),
                                  os.path.join(PKG, "drone.launch")])
def test_every_arg_documented(path):
    args = ET.parse(path).getroot().findall("arg")  # the file's own
    undocumented = [a.get("name") for a in args if not (a.get("doc") or "").strip()]
    assert not undocumented


def test_lidar_arg_chooses_the_points_topic_and_dimensions_reach_every_node(tmp_path):
    turbine = _turbine_file(tmp_path, hub_height=80.0, rotor_radius=45.0)
    for lidar, topic in (("velodyne", "/velodyne_points"), ("auto", "/os_cloud_node/points"),
                         ("ouster_example1", "/os1_node/points"),
                         ("ouster_example2", "/os_cloud_node/points"),
                         ("ouster_ros", "/ouster/points"), ("livox_ros_driver2", "/livox/lidar")):
        cfg = _load("drone.launch", ["lidar_driver:=" + lidar, "turbine_file:=" + turbine])
        assert cfg.params["/turbine_matching/map_builder/lidar_driver"].value == lidar
        mb = [n for n in cfg.nodes if n.name == "map_builder"][0]
        assert ["~points_in", topic] in [list(r) for r in mb.remap_args]
        _assert_turbine(cfg, ("/turbine_matching/matcher/turbine/",
                              "/turbine_matching/rotor/turbine/", "/trajectory_node/turbine/",
                              "/trigger_bridge/turbine/", "/image_tagger/turbine/",
                              "/executive/trajectory/turbine/"), 80.0, 45.0)


def test_ns_names_the_frames_and_odom_topic_starts_odometry_to_tf():
    cfg = _load("drone.launch", ["ns:=red", "odom_topic:=/red/odometry"])
    assert cfg.params["/red/turbine_matching/map_builder/world_frame"].value == "red/map"
    assert cfg.params["/red/turbine_matching/map_builder/body_frame"].value == "red/base_link"
    assert cfg.params["/red/turbine_matching/matcher/turbine_frame"].value == "red/turbine"
    odo = [n for n in cfg.nodes if n.name == "odometry_to_tf"]
    assert odo and ["~odom_in", "/red/odometry"] in [list(r) for r in odo[0].remap_args]
    assert cfg.params["/red/odometry_to_tf/world_frame"].value == "red/map"
    assert cfg.params["/red/odometry_to_tf/base_frame"].value == "red/base_link"
    plain = _load("drone.launch", [])
    assert not [n for n in plain.nodes if n.name == "odometry_to_tf"]
    assert plain.params["/turbine_matching/map_builder/world_frame"].value == "world"


def _turbine_file(tmp_path, **changes):
    """turbine_description's default turbine file with some dimensions changed."""
    import yaml
    src = os.path.join(os.path.dirname(os.path.dirname(PKG)), "turbine_description", "config",
                       "turbines", "default.yaml")
    d = yaml.safe_load(open(src))
    d.update(changes)
    path = tmp_path / "turbine.yaml"
    path.write_text(yaml.safe_dump(d))
    return str(path)


def _turbine_param(cfg, ns, key):
    """A dimension as the master will hold it: a leaf (rosparam load of a turbine file) or a key
    of the one mapping the farm file's <param type="yaml" command=...> sets."""
    if ns + key in cfg.params:
        return cfg.params[ns + key].value
    return cfg.params[ns.rstrip("/")].value[key]


def _assert_turbine(cfg, namespaces, hub_height, rotor_radius):
    """The one turbine reached every namespace: the given dimensions and the file's blades."""
    for ns in namespaces:
        got = [_turbine_param(cfg, ns, k) for k in ("hub_height", "rotor_radius", "blades")]
        assert got == [hub_height, rotor_radius, 3], (ns, got)


def _resolve(name, node):
    """A name as the running node resolves it: its namespace, ~ = the node's private namespace,
    then the node's remaps (resolved the same way)."""
    def res(n):
        if n.startswith("/"):
            return n
        if n.startswith("~"):
            return node.namespace + node.name + "/" + n[1:]
        return node.namespace + n
    remaps = {res(a): res(b) for a, b in node.remap_args}
    r = res(name)
    return remaps.get(r, r)


# uav_ros_tracker's TOPP tracker (scripts/topp_tracker.py) runs in the UAV namespace with these
# names unremapped (its launch file only remaps output/point and odometry): the truth to match
TOPP_TRACKER_NAMES = ["tracker/input_trajectory", "tracker/input_pose", "tracker/status",
                      "tracker/enable", "tracker/reset"]


def test_drone_ns_red_topp_resolves_to_the_topp_trackers_names():
    from turbine_inspection.tracker_names import TOPP
    cfg = _load("drone.launch", ["ns:=red", "tracker:=topp"])
    ex = [n for n in cfg.nodes if n.name == "executive"][0]
    assert ex.namespace == "/red/"
    assert cfg.params["/red/executive/tracker"].value == "topp"
    got = sorted(_resolve(v, ex) for v in TOPP.values())
    assert got == sorted("/red/" + n for n in TOPP_TRACKER_NAMES)
    assert _resolve("odometry", ex) == "/red/mavros/global_position/local"
    assert _resolve("~match_in", ex) == "/red/turbine_matching/matcher/match_out"
    assert _resolve("trigger/arm", ex) == "/red/trigger_bridge/arm"
    assert _resolve("trigger/shots_in", ex) == "/red/trigger_bridge/shots_out"
    # the only accepted TurbineMatch publisher is the matcher's manager, as named on the master
    mgr = [n for n in cfg.nodes if n.name == "turbine_matching_manager"][0]
    assert cfg.params["/red/executive/turbine_publisher"].value == mgr.namespace + mgr.name
    # nobody else feeds the tracker: the trajectory node's output goes to a display topic
    tn = [n for n in cfg.nodes if n.name == "trajectory_node"][0]
    assert _resolve("tracker/input_trajectory", tn) == "/red/trajectory_node/planned_trajectory"
    # every node of the flight is in the UAV's namespace
    assert all(n.namespace.startswith("/red/") for n in cfg.nodes), \
        [(n.namespace, n.name) for n in cfg.nodes]


def test_drone_pose_tracker_and_gimbal_interface():
    cfg = _load("drone.launch", ["ns:=blue", "tracker:=pose", "gimbal_interface:=float64"])
    assert cfg.params["/blue/executive/tracker"].value == "pose"
    assert cfg.params["/blue/executive/gimbal/interface"].value == "float64"
    ex = [n for n in cfg.nodes if n.name == "executive"][0]
    assert _resolve("tracker/input_pose", ex) == "/blue/tracker/input_pose"


def test_relative_output_is_relative_to_the_callers_directory(monkeypatch):
    monkeypatch.setenv("PWD", "/some/where")
    cfg = _load("demo.launch", ["output:=out/demo"])
    assert cfg.params["/mission/output_dir"].value == "/some/where/out/demo"
    # trajectory_gen writes into a staging folder unique to the launch; the mission files it into
    # OUTPUT/<farm>/<turbine_id>/<date-time>/trajectory/
    staging = cfg.params["/trajectory_node/output_dir"].value
    assert staging.startswith("/some/where/out/demo/.staging/trajectory")
    assert cfg.params["/mission/trajectory_dir"].value == staging
    cfg = _load("demo.launch", ["output:=/abs/demo"])
    assert cfg.params["/mission/output_dir"].value == "/abs/demo"
    monkeypatch.delenv("PWD")
    cfg = _load("demo.launch", ["output:=out/demo"])
    assert cfg.params["/mission/output_dir"].value == "./out/demo"


def test_turbine_id_takes_the_dimensions_from_the_farm_file(tmp_path):
    """turbine_id:= selects a row of the farm file; its dimensions reach the matcher and
    trajectory_gen (a farm row with other dimensions than the defaults shows it)."""
    src = os.path.join(os.path.dirname(PKG), "config", "farms", "pometeno_brdo_example.csv")
    lines = open(src).read().splitlines()
    row = [ln for ln in lines if ln.startswith("pometeno_brdo,T02,")][0].split(",")
    row[1], row[5], row[6] = "BIG", "80.0", "45.0"  # hub_height, rotor_radius
    farm = tmp_path / "farm.csv"
    farm.write_text("\n".join(lines + [",".join(row)]) + "\n")
    cfg = _load("demo.launch", ["farm_file:=%s" % farm, "turbine_id:=BIG"])
    _assert_turbine(cfg, ("/turbine_matching/matcher/turbine/", "/turbine_matching/rotor/turbine/",
                          "/trajectory_node/turbine/", "/executive/trajectory/turbine/",
                          "/mission/trajectory/turbine/"), 80.0, 45.0)
    assert _turbine_param(cfg, "/trajectory_node/turbine/", "nacelle_length") == 10.0
    assert cfg.params["/mission/turbine_id"].value == "BIG"
    with pytest.raises(Exception) as e:
        _load("demo.launch", ["farm_file:=%s" % farm, "turbine_id:=NOPE"])
    # the lookup command failed for the matcher's turbine (farm_turbine said why on stderr)
    assert "farm_turbine" in str(e.value) and 'name="turbine"' in str(e.value), str(e.value)


def test_ground_station_rviz_in_the_uav_namespace_without_raw_clouds():
    import roslib.packages
    import yaml
    cfg = _load("ground.launch", ["ns:=red"])
    names = {n.name: n for n in cfg.nodes}
    assert set(names) == {"ground_rviz", "executive_state_echo"}
    assert all(roslib.packages.find_node(n.package, n.type) for n in cfg.nodes)
    rv = names["ground_rviz"]
    assert rv.namespace == "/red/"
    assert _resolve("odometry", rv) == "/red/mavros/global_position/local"
    conf = [a for a in rv.args.split() if a.endswith(".rviz")][0]
    d = yaml.safe_load(open(conf))["Visualization Manager"]["Displays"]
    topics = [x.get("Topic") or x.get("Marker Topic") for x in d if x.get("Topic") or
              x.get("Marker Topic")]
    assert topics and not [t for t in topics if t.startswith("/")], topics  # relative to ns
    for heavy in ("os_cloud_node/points", "velodyne_points", "map_builder/map_out",
                  "clusterer/clusters_viz_out"):
        assert not [t for t in topics if t.endswith(heavy)], heavy
    assert "executive/leg_path" in topics and "odometry" in topics
