"""roslaunch's own checker on the repository-root launch files (what roslaunch_add_file_check
does, which needs the file inside a package), with the argument combinations that change what is
included, and every <arg> documented."""
import math
import os
import xml.etree.ElementTree as ET

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "..", "launch"))
TI_DIR = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


# drone.launch refuses to start without the world frame's origin for the images (or geo_source:=fix);
# the tests that are about something else give it this one.
DRONE_GEOREFERENCE = "georeference:=43.6110 16.4790 700.0 0.0"


def _load(name, args, root=ROOT, add_georeference=True):
    """roslaunch's loader (args, includes, $(find), $(eval)) on a launch file; drone.launch gets
    DRONE_GEOREFERENCE unless the arguments choose the images' geotag source themselves."""
    import sys
    import roslaunch.config
    if name == "drone.launch" and add_georeference and \
            not any(a.startswith(("georeference:=", "geo_source:=")) for a in args):
        args = args + [DRONE_GEOREFERENCE]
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
    dependencies: done by turbine_bringup's roslaunch_add_file_check on these files)."""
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
def test_found_by_package_name(name, args):
    """`roslaunch turbine_bringup NAME` finds the repository-root file (the package owns launch/
    through its link) and it loads with its includes."""
    import roslaunch.rlutil
    path = roslaunch.rlutil.resolve_launch_arguments(["turbine_bringup", name])[0]
    assert os.path.realpath(path) == os.path.realpath(os.path.join(ROOT, name)), path
    cfg = _load(name, args, os.path.dirname(path))
    names = {n.name for n in cfg.nodes}
    assert "map_builder" in names and "trajectory_node" in names
    if name == "demo.launch":
        assert cfg.params["/mission/max_stations"].value == 3
        assert cfg.params["/mission/output_dir"].value == "/tmp/x"


@pytest.mark.parametrize("path", [os.path.join(ROOT, "demo.launch"),
                                  os.path.join(ROOT, "drone.launch"),
                                  os.path.join(ROOT, "ground.launch")])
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
    src = os.path.join(os.path.dirname(TI_DIR), "turbine_description", "config",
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
    src = os.path.join(TI_DIR, "config", "farms", "pometeno_brdo_example.csv")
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


FARM = os.path.join(TI_DIR, "config", "farms", "pometeno_brdo_example.csv")


@pytest.fixture(scope="module")
def sim_truth():
    """The demo scenario's truth (turbine_sim make_bag): the simulated turbine's pose in world."""
    from turbine_inspection import farm
    return farm.scenario_truth("paper_os1_64")


@pytest.mark.parametrize("turbine_id,simulated", [("T01", "T01"), ("T02", "T01"),
                                                  ("T03", "T01"), ("T02", "T02")])
def test_demo_turbine_id_sets_the_matchers_prior_to_its_farm_position(sim_truth, turbine_id,
                                                                      simulated):
    """issue 18.2: demo.launch turbine_id:=ID puts ID's farm position, converted to world through
    the simulated world's georeference, into the matcher's prior/* while roslaunch reads the file
    (before any node starts). Checked against the georeference conversion (within 0.01 m) and
    against an independent geodesic (pyproj.Geod: distance and azimuth from the simulated turbine's
    farm position, within 0.05 m)."""
    import pyproj
    from camera_trigger import geotag
    from turbine_inspection import farm
    cfg = _load("demo.launch", ["turbine_id:=" + turbine_id, "simulated_turbine_id:=" + simulated])
    p = {k: cfg.params["/turbine_matching/matcher/prior/" + k].value
         for k in ("enabled", "x_m", "y_m", "radius_m")}
    assert p["enabled"] is True, p
    assert p["radius_m"] == 30.0, p  # turbine_matching's config (one default)
    row, sim = farm.turbine(FARM, turbine_id), farm.turbine(FARM, simulated)
    t = sim_truth["turbine_pose_world"]
    # the world's georeference: the simulated tower foot t (world) stands at sim's farm position
    at_sim = geotag.Georeference(sim["latitude_deg"], sim["longitude_deg"],
                                 sim["ground_ellipsoidal_height_m"])
    g = geotag.Georeference(*at_sim.to_geodetic([-t[0], -t[1], -t[2]]))
    want = g.to_world(row["latitude_deg"], row["longitude_deg"], row["ground_ellipsoidal_height_m"])
    err = math.hypot(p["x_m"] - want[0], p["y_m"] - want[1])
    assert err < 0.01, "prior (%.3f, %.3f) vs the georeference's (%.3f, %.3f): %.4f m" % (
        p["x_m"], p["y_m"], want[0], want[1], err)
    az, _, dist = pyproj.Geod(ellps="WGS84").inv(sim["longitude_deg"], sim["latitude_deg"],
                                                 row["longitude_deg"], row["latitude_deg"])
    dist *= 1.0 + sim["ground_ellipsoidal_height_m"] / 6371000.0  # at the ground's height,
    # not on the ellipsoid (0.08 m over the 745 m to T03 at 652 m)
    geo = (t[0] + dist * math.sin(math.radians(az)), t[1] + dist * math.cos(math.radians(az)))
    err = math.hypot(p["x_m"] - geo[0], p["y_m"] - geo[1])
    assert err < 0.05, "prior (%.3f, %.3f) vs the geodesic's (%.3f, %.3f): %.4f m (%.1f m away)" \
        % (p["x_m"], p["y_m"], geo[0], geo[1], err, dist)
    if turbine_id == simulated:  # the simulated turbine stands at its own farm position
        assert math.hypot(p["x_m"] - t[0], p["y_m"] - t[1]) < 0.01, (p, t)
    else:  # the example farm's turbines are 300-700 m apart: far beyond the radius
        assert dist > 10 * p["radius_m"], dist
    # the mission reads the matcher's prior from there (it refuses to start without one)
    assert cfg.params["/mission/matcher_node"].value == "/turbine_matching/matcher"


def test_drone_farm_file_gives_dimensions_prior_and_image_georeference():
    """issue 18.2 on the real flight: drone.launch farm_file:= turbine_id:= georeference:= gives
    every node the farm row's dimensions, the matcher the row's position converted into world
    through that georeference (the conversion of turbine_inspection.farm, within 0.01 m), and the
    tagger the same georeference for the images."""
    from camera_trigger import geotag
    from turbine_inspection import farm
    ref = (43.6110, 16.4790, 700.0, 15.0)  # world origin near the example farm, world +x 15 deg N of E
    cfg = _load("drone.launch", ["ns:=red", "farm_file:=" + FARM, "turbine_id:=T02",
                                 "georeference:=%s %s %s %s" % ref])
    row = farm.turbine(FARM, "T02")
    _assert_turbine(cfg, ("/red/turbine_matching/matcher/turbine/", "/red/turbine_matching/rotor/turbine/",
                          "/red/trajectory_node/turbine/", "/red/executive/trajectory/turbine/",
                          "/red/trigger_bridge/turbine/", "/red/image_tagger/turbine/"),
                    row["hub_height"], row["rotor_radius"])
    p = {k: cfg.params["/red/turbine_matching/matcher/prior/" + k].value for k in ("enabled", "x_m", "y_m")}
    want = geotag.Georeference(*ref).to_world(row["latitude_deg"], row["longitude_deg"],
                                              row["ground_ellipsoidal_height_m"])
    assert p["enabled"] is True, p
    err = math.hypot(p["x_m"] - want[0], p["y_m"] - want[1])
    assert err < 0.01, "prior (%.3f, %.3f) vs the georeference's (%.3f, %.3f)" % (p["x_m"], p["y_m"], *want[:2])
    assert math.hypot(*want[:2]) > 50.0, want  # a real offset, not the origin
    got = [cfg.params["/red/image_tagger/georeference/" + k].value
           for k in ("latitude_deg", "longitude_deg", "ellipsoidal_height_m", "yaw_deg")]
    assert got == list(ref), got
    plain = _load("drone.launch", [])  # no farm: no prior, the turbine file's dimensions
    assert plain.params["/turbine_matching/matcher/prior/enabled"].value is False


@pytest.mark.parametrize("args,says", [(["turbine_id:=T02"], "georeference"),
                                       (["georeference:=43.6 16.4 650 0"], "TURBINE_ID_NOT_SET")])
def test_drone_farm_file_without_its_georeference_or_id_stops_the_launch(args, says, capfd):
    """A farm file without the world's georeference (or without the turbine id) cannot give a
    prior: roslaunch stops while reading the file (farm_turbine exits 2), and farm_turbine's one
    line on the console names what is missing."""
    with pytest.raises(Exception) as e:
        _load("drone.launch", ["farm_file:=" + FARM] + args, add_georeference=False)
    assert "farm_turbine" in str(e.value) and "code [2]" in str(e.value), str(e.value)
    err = capfd.readouterr().err
    assert says in err, err


def test_drone_without_a_georeference_or_gps_fix_stops_the_launch(capfd):
    """The images' GPS needs the world frame's origin: without georeference:= (and without
    geo_source:=fix) drone.launch stops while roslaunch reads it, with one line saying both ways,
    instead of tagging every image with image_tagger.yaml's example origin."""
    with pytest.raises(Exception) as e:
        _load("drone.launch", ["ns:=red"], add_georeference=False)
    assert "georeference_required" in str(e.value), str(e.value)
    err = capfd.readouterr().err
    assert "drone.launch: the images need the world frame origin" in err and \
        "geo_source:=fix" in err, err


def test_drone_malformed_georeference_stops_the_launch(capfd):
    """Three numbers instead of four: one line naming the argument and its form."""
    with pytest.raises(Exception) as e:
        _load("drone.launch", ["georeference:=43.6 16.4 650"])
    assert "georeference_malformed" in str(e.value), str(e.value)
    err = capfd.readouterr().err
    assert "must be four numbers: LAT_DEG LON_DEG ELLIPSOIDAL_HEIGHT_M YAW_DEG" in err, err


def test_drone_geo_source_fix_tags_from_the_autopilots_navsatfix():
    """geo_source:=fix needs no georeference: the tagger takes the position from the autopilot's
    NavSatFix (mavros/global_position/global in ns by default, gps_fix_topic:= to change it)."""
    cfg = _load("drone.launch", ["ns:=red", "geo_source:=fix"])
    assert cfg.params["/red/image_tagger/geo_source"].value == "fix"
    tagger = [n for n in cfg.nodes if n.name == "image_tagger"][0]
    assert _resolve("gps_fix_in", tagger) == "/red/mavros/global_position/global"
    cfg = _load("drone.launch", ["ns:=red", "geo_source:=fix", "gps_fix_topic:=/red/gps/fix"])
    tagger = [n for n in cfg.nodes if n.name == "image_tagger"][0]
    assert _resolve("gps_fix_in", tagger) == "/red/gps/fix"
    cfg = _load("drone.launch", ["ns:=red"])  # with DRONE_GEOREFERENCE: the georeference's position
    assert cfg.params["/red/image_tagger/geo_source"].value == "georeference"
    assert cfg.params["/red/image_tagger/georeference/latitude_deg"].value == 43.6110


def test_demo_prior_refused_without_a_georeference_or_with_a_bad_one(tmp_path):
    """farm_turbine's prior fields need the world's georeference; a bad one is one line, exit 2
    (roslaunch then refuses the file naming the matcher's parameter)."""
    import subprocess
    tool = os.path.join(TI_DIR, "scripts", "farm_turbine")
    r = subprocess.run([tool, FARM, "T02", "prior_x_m"], capture_output=True, text=True)
    assert r.returncode == 2 and "need the world's georeference" in r.stderr, r.stderr
    r = subprocess.run([tool, FARM, "T02", "--georeference", "43.6124", "16.4783", "652", "0",
                        "prior_x_m", "prior_y_m"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    x, y = (float(v) for v in r.stdout.split())
    assert 225 < x < 245 and 270 < y < 285, (x, y)  # ~234 m east, ~278 m north of T01
    with pytest.raises(Exception) as e:
        _load("demo.launch", ["scenario:=no_such_scenario"])
    assert "prior" in str(e.value) and "no_such_scenario" in str(e.value), str(e.value)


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
