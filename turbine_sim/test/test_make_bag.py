"""make_bag / make_rangefinder_stream / render_bag.py output against docs/CONTRACTS.md.

Fixtures are generated on the fly into a temp dir (short bags: --duration-s), never committed.
The tools come from TURBINE_SIM_BIN_DIR (set by CMake to the devel space).
"""
import hashlib
import math
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "scripts"))
import bag_tools  # noqa: E402

BIN = os.environ.get("TURBINE_SIM_BIN_DIR", "")
SIGMA = 0.03  # lidar.range_noise_m of paper_os1_64


def tool(name):
    path = os.path.join(BIN, name)
    if not os.access(path, os.X_OK):
        pytest.fail(f"{name} not found in TURBINE_SIM_BIN_DIR='{BIN}' (run through catkin run_tests)")
    return path


def run(args, check=True):
    proc = subprocess.run(args, capture_output=True, text=True)
    if check and proc.returncode != 0:
        raise AssertionError(f"{args} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


def make_bag(tmp, name, scenario, seed, duration=2.0):
    out = os.path.join(tmp, name + ".bag")
    run([tool("make_bag"), "--scenario", scenario, "--out", out, "--seed", str(seed),
         "--duration-s", str(duration)])
    return out


def md5(path):
    with open(path, "rb") as f:
        return hashlib.md5(f.read()).hexdigest()


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    tmp = str(tmp_path_factory.mktemp("bags"))
    return {
        "a": make_bag(tmp, "a", "paper_os1_64", 5),
        "a2": make_bag(tmp, "a2", "paper_os1_64", 5),
        "b": make_bag(tmp, "b", "paper_os1_64", 6),
        "vlp": make_bag(tmp, "vlp", "vlp16", 5, duration=1.0),
        "tmp": tmp,
    }


def test_same_seed_gives_byte_identical_bag_and_truth(bags):
    assert md5(bags["a"]) == md5(bags["a2"]), "seed 5 twice"
    with open(bag_tools.truth_path(bags["a"])) as f1, open(bag_tools.truth_path(bags["a2"])) as f2:
        t1, t2 = f1.read(), f2.read()
    # The truth files differ only in the comment naming the bag file.
    assert t1.split("\n", 2)[2] == t2.split("\n", 2)[2]
    assert md5(bags["a"]) != md5(bags["b"]), "seeds 5 and 6 must differ"


def test_truth_file_has_the_contract_keys(bags):
    t = bag_tools.load_truth(bags["a"])
    for key in ["scenario", "seed", "sensor", "points_topic", "sensor_frame", "start_time",
                "end_time", "climb_end_time", "turbine_pose_world", "turbine_pose_world_apparent",
                "hub_height", "rotor_radius", "rotor_overhang", "rotor_tilt_deg",
                "tower_diameter_foot", "tower_diameter_top", "rpm", "blade_angle_at_start_deg",
                "odometry", "distractors"]:
        assert key in t, key
    assert t["scenario"] == "paper_os1_64" and t["seed"] == 5 and t["sensor"] == "os1-64"
    assert isinstance(t["start_time"], float) and t["start_time"] == 1700000000.0
    assert t["end_time"] == pytest.approx(t["start_time"] + 2.0)
    assert len(t["turbine_pose_world"]) == 4 and len(t["turbine_pose_world_apparent"]) == 4
    # Take-off (world origin) is 70 m from the tower axis, in front of the rotor (+x of turbine).
    x, y, z, yaw = t["turbine_pose_world"]
    assert np.hypot(x, y) == pytest.approx(70.0, abs=1e-6)
    front = np.array([np.cos(yaw), np.sin(yaw)])
    assert np.dot(-np.array([x, y]) / 70.0, front) == pytest.approx(1.0, abs=1e-9)
    # Mild drift over 2 s: the apparent pose is close to, but not exactly, the true one.
    app = np.array(t["turbine_pose_world_apparent"])
    assert 0 < np.linalg.norm(app[:3] - np.array([x, y, z])) < 0.5
    assert t["odometry"]["drift"] is True


def test_bag_topics_types_latching_and_clock(bags):
    import rosbag
    t = bag_tools.load_truth(bags["a"])
    with rosbag.Bag(bags["a"]) as bag:
        info = bag.get_type_and_topic_info().topics
        assert info["/os_cloud_node/points"].msg_type == "sensor_msgs/PointCloud2"
        assert info["/tf"].msg_type == "tf2_msgs/TFMessage"
        assert info["/tf_static"].msg_type == "tf2_msgs/TFMessage"
        assert info["/os_cloud_node/points"].message_count == 20
        assert abs(info["/tf"].message_count - 101) <= 1  # 50 Hz over 2 s, both ends
        assert bag.get_start_time() == pytest.approx(t["start_time"])
        assert bag.get_compression_info().compression == "lz4"
        for _, msg, _, hdr in bag.read_messages(topics=["/tf_static"],
                                                return_connection_header=True):
            assert hdr["latching"] in ("1", b"1")
            tr = msg.transforms[0]
            assert (tr.header.frame_id, tr.child_frame_id) == ("base_link", "os_sensor")
        stamps = []
        for _, msg, _ in bag.read_messages(topics=["/tf"]):
            tr = msg.transforms[0]
            assert (tr.header.frame_id, tr.child_frame_id) == ("world", "base_link")
            stamps.append(tr.header.stamp.to_sec())
        assert np.allclose(np.diff(stamps), 0.02, atol=1e-6)
        for _, msg, bag_time in bag.read_messages(topics=["/os_cloud_node/points"]):
            # Stamp = start of the scan, written when the scan is complete.
            assert (bag_time - msg.header.stamp).to_sec() == pytest.approx(0.1, abs=1e-6)


def test_ouster_cloud_layout(bags):
    # the default profile of os1-*: ouster_example 2020 (ouster_ros::Point, 48 bytes)
    _, _, _, clouds = bag_tools.read_bag(bags["a"], every_nth_scan=7)
    for msg, arr in clouds:
        assert (msg.height, msg.width, msg.point_step, msg.row_step) == (64, 1024, 48, 48 * 1024)
        assert msg.header.frame_id == "os_sensor" and msg.is_dense and not msg.is_bigendian
        offs = {f.name: (f.offset, f.datatype) for f in msg.fields}
        assert offs == PROFILE_FIELDS["ouster_example2"]
        grid = arr.reshape(64, 1024)
        assert np.all(grid["ring"] == np.arange(64)[:, None])
        # t grows with the column over the 100 ms scan, equal within a column.
        assert np.all(np.diff(grid["t"][0].astype(np.int64)) > 0)
        assert np.all(grid["t"] == grid["t"][0][None, :])
        assert grid["t"][0][-1] < 100_000_000
        zero = (arr["x"] == 0) & (arr["y"] == 0) & (arr["z"] == 0)
        assert 0 < zero.sum() < arr.size  # sky gives zero points, the rest returns
        assert np.all(arr["range"][zero] == 0) and np.all(arr["range"][~zero] > 0)
        assert np.all(np.isfinite(arr["x"]))


def test_vlp16_cloud_layout(bags):
    t = bag_tools.load_truth(bags["vlp"])
    assert t["points_topic"] == "/velodyne_points" and t["sensor_frame"] == "velodyne"
    assert t["lidar_driver"] == "velodyne"
    _, _, _, clouds = bag_tools.read_bag(bags["vlp"])
    assert len(clouds) == 10
    for msg, arr in clouds:
        assert msg.height == 1 and msg.is_dense and msg.point_step == 22
        assert [f.name for f in msg.fields] == ["x", "y", "z", "intensity", "ring", "time"]
        assert not np.any((arr["x"] == 0) & (arr["y"] == 0) & (arr["z"] == 0))
        assert arr["ring"].max() <= 15
        # velodyne_pointcloud's default stamps the last packet: times run from about -0.1 s to
        # +1.3 ms (the last packet's 24 firings)
        assert np.all(np.diff(arr["time"]) >= 0)
        assert -0.1 <= arr["time"][0] < -0.09 and 0 < arr["time"][-1] < 0.0014


# The exact field layouts (name: (offset, PointField datatype)), from the drivers' sources
# (turbine_sim/README.md "Driver profiles").
PROFILE_FIELDS = {
    "ouster_example1": {"x": (0, 7), "y": (4, 7), "z": (8, 7), "t": (16, 7),
                        "reflectivity": (20, 4), "intensity": (22, 4), "ring": (24, 2)},
    "ouster_example2": {"x": (0, 7), "y": (4, 7), "z": (8, 7), "intensity": (16, 7),
                        "t": (20, 6), "reflectivity": (24, 4), "ring": (26, 2),
                        "ambient": (28, 4), "range": (32, 6)},
    "ouster_ros": {"x": (0, 7), "y": (4, 7), "z": (8, 7), "intensity": (16, 7), "t": (20, 6),
                   "reflectivity": (24, 4), "ring": (26, 4), "ambient": (28, 4),
                   "range": (32, 6)},
    "velodyne": {"x": (0, 7), "y": (4, 7), "z": (8, 7), "intensity": (12, 7), "ring": (16, 4),
                 "time": (18, 7)},
    "livox_ros_driver2": {"x": (0, 7), "y": (4, 7), "z": (8, 7), "intensity": (12, 7),
                          "tag": (16, 2), "line": (17, 2), "timestamp": (18, 8)},
}
# topic, frame, point_step, organized, is_dense, bag time (scan complete) - stamp [s]
PROFILE_META = {
    "ouster_example1": ("/os1_node/points", "os1", 32, False, True, 0.1),
    "ouster_example2": ("/os_cloud_node/points", "os_sensor", 48, True, True, 0.1),
    "ouster_ros": ("/ouster/points", "os_lidar", 48, True, True, 0.1),
    "velodyne": ("/velodyne_points", "velodyne", 22, False, True, 0.1 * 24 / 1800),
    "livox_ros_driver2": ("/livox/lidar", "livox_frame", 26, False, True, 0.1),
}


@pytest.mark.parametrize("driver", sorted(PROFILE_FIELDS))
def test_driver_profile_layout_stamp_and_times(driver, tmp_path):
    """Each profile exactly (fields, step, organization, frame, topic, stamp), and its point times
    mean what the driver says: with the UAV turning at 40 deg/s, the points moved with the true
    pose at their own time land on the tower; moved with the pose at the stamp they smear."""
    bag = make_bag(str(tmp_path), driver, f"profile_{driver}_yaw", 3, duration=1.6)
    truth, traj, T_bs, clouds = bag_tools.read_bag(bag)
    topic, frame, step, organized, dense, arrival = PROFILE_META[driver]
    assert truth["lidar_driver"] == driver and truth["points_topic"] == topic
    assert T_bs is not None, "no static TF chain base_link -> " + frame
    import rosbag
    with rosbag.Bag(bag) as b:
        for _, msg, bag_time in b.read_messages(topics=[topic]):
            assert (bag_time - msg.header.stamp).to_sec() == pytest.approx(arrival, abs=2e-6)
    n_points = []
    for msg, arr in clouds:
        assert {f.name: (f.offset, f.datatype) for f in msg.fields} == PROFILE_FIELDS[driver]
        assert all(f.count == 1 for f in msg.fields)
        assert msg.point_step == step and msg.header.frame_id == frame
        assert msg.is_dense == dense and not msg.is_bigendian
        assert msg.row_step == msg.width * step and len(msg.data) == msg.row_step * msg.height
        assert (msg.height > 1) == organized
        n_points.append(msg.width * msg.height)
        if driver == "livox_ros_driver2":
            # absolute ns; the stamp is the frame's first shot, every return within its 0.1 s
            rel = arr["timestamp"] * 1e-9 - msg.header.stamp.to_sec()
            assert 0 <= rel[0] and rel[-1] < 0.1 and np.all(np.diff(arr["timestamp"]) >= 0)
            assert set(np.unique(arr["line"])) <= {0, 1, 2, 3}
    if driver == "livox_ros_driver2":
        # returns of 20 000 shots per frame (200 000 points/s; upright, much of it sees the sky),
        # fired every 20 us, the 4 lines together
        assert 1000 < np.mean(n_points) <= 20000
        dt_us = np.diff(clouds[-1][1]["timestamp"]) * 1e-3
        assert np.all(np.abs(dt_us - 20 * np.round(dt_us / 20)) < 1.0)
    # scans during the climb (after hold_s = 1 s): the UAV turns
    turning = [(m, a) for m, a in clouds if m.header.stamp.to_sec() > truth["start_time"] + 1.0]
    assert len(turning) >= 4
    pts, _ = bag_tools.accumulate_turbine_frame(truth, traj, T_bs, turning)
    r = np.hypot(pts[:, 0], pts[:, 1])
    rf, rt = truth["tower_diameter_foot"] / 2, truth["tower_diameter_top"] / 2
    top = truth["hub_height"] - 3.5 / 2
    surface = rf + (rt - rf) * np.clip(pts[:, 2], 0, top) / top
    tower = (np.abs(r - surface) < 0.5) & (pts[:, 2] > 0.5) & (pts[:, 2] < top - 0.5)
    assert tower.sum() > 50, driver
    good = np.abs(r[tower] - surface[tower])
    assert np.percentile(good, 95) < 3 * SIGMA, f"{driver} seed 3"
    # the same points, every one moved with the pose at the stamp (no de-skew)
    stamped = []
    for msg, arr in turning:
        a = arr.copy()
        names = a.dtype.names
        key = "t" if "t" in names else ("time" if "time" in names else "timestamp")
        a[key] = msg.header.stamp.to_sec() * 1e9 if key == "timestamp" else 0
        stamped.append((msg, a))
    pts0, _ = bag_tools.accumulate_turbine_frame(truth, traj, T_bs, stamped)
    r0 = np.hypot(pts0[:, 0], pts0[:, 1])
    surface0 = rf + (rt - rf) * np.clip(pts0[:, 2], 0, top) / top
    bad = np.abs(r0[tower] - surface0[tower])
    assert np.median(bad) > 5 * np.median(good), f"{driver}: the yaw does not smear the scans"


def test_points_with_true_pose_land_on_tower_and_ground_within_noise(bags):
    truth, traj, T_bs, clouds = bag_tools.read_bag(bags["a"])
    pts, _ = bag_tools.accumulate_turbine_frame(truth, traj, T_bs, clouds)
    r = np.hypot(pts[:, 0], pts[:, 1])
    top = truth["hub_height"] - 3.5 / 2
    rf, rt = truth["tower_diameter_foot"] / 2, truth["tower_diameter_top"] / 2
    tower = (r < rf + 0.5) & (pts[:, 2] > 0.5) & (pts[:, 2] < top - 0.5)
    assert tower.sum() > 500
    z = pts[tower, 2]
    resid = r[tower] - (rf + (rt - rf) * z / top)
    assert np.percentile(np.abs(resid), 99.5) < 3.5 * SIGMA, "seed 5"
    assert np.abs(resid).max() < 6 * SIGMA + 0.01, "seed 5"
    assert abs(resid.mean()) < 0.01
    ground = (r > 10) & (pts[:, 2] < 3)  # the lowest blade tip is 15 m up
    gz = pts[ground, 2]
    # Roughness 0.05 m amplitude plus the range noise projected on the vertical.
    assert np.abs(gz).max() < 0.05 + 6 * SIGMA
    assert abs(gz.mean()) < 0.02


def test_bad_arguments_and_scenarios_fail_clearly(bags):
    tmp = bags["tmp"]
    bad = os.path.join(tmp, "bad.yaml")
    with open(bad, "w") as f:
        f.write("base: paper_os1_64\nturbine: {rotor_radius: 50}\n")
    p = run([tool("make_bag"), "--scenario", bad, "--out", os.path.join(tmp, "x.bag")],
            check=False)
    assert p.returncode == 1 and "the blade tips would hit the ground" in p.stderr
    p = run([tool("make_bag"), "--scenario", "nonexistent_name", "--out",
             os.path.join(tmp, "x.bag")], check=False)
    assert p.returncode == 1 and "cannot open scenario file" in p.stderr
    p = run([tool("make_bag"), "--out", os.path.join(tmp, "x.bag")], check=False)
    assert p.returncode == 2 and "usage" in p.stderr
    p = run([tool("make_bag"), "--scenario", "paper_os1_64", "--out",
             os.path.join(tmp, "x.bag"), "--seed", "abc"], check=False)
    assert p.returncode == 2
    assert not os.path.exists(os.path.join(tmp, "x.bag"))


def test_scenario_file_with_base_is_named_after_itself(bags):
    tmp = bags["tmp"]
    mine = os.path.join(tmp, "my_case.yaml")
    with open(mine, "w") as f:
        f.write("base: paper_os1_64\nturbine: {rpm: 9.0}\n")
    out = os.path.join(tmp, "mine.bag")
    run([tool("make_bag"), "--scenario", mine, "--out", out, "--duration-s", "0.3"])
    t = bag_tools.load_truth(out)
    assert t["scenario"] == "my_case" and t["rpm"] == 9.0 and t["hub_height"] == 45.0
    # the same rotor in turbine_matching/RotorState's convention (clockwise from the front < 0)
    assert t["rotor_direction"] == "clockwise_from_front"
    assert abs(t["rotor_angular_velocity_rad_s"] + 9.0 * 2 * math.pi / 60) < 1e-9
    assert 0 <= t["blade_azimuth_at_start_rad"] < 2 * math.pi / 3


def _frames(path):
    data = np.fromfile(path, dtype=np.uint8)
    assert data.size % 9 == 0
    return data.reshape(-1, 9)


def test_rangefinder_stream_frames_and_csv(tmp_path):
    out, csv = str(tmp_path / "rf.bin"), str(tmp_path / "rf.csv")
    run([tool("make_rangefinder_stream"), "--distance-m", "12", "--radial-m", "18", "--rpm", "15",
         "--duration-s", "4", "--rate-hz", "250", "--out", out, "--csv", csv, "--seed", "2"])
    f = _frames(out)
    assert len(f) == 1000
    assert np.all(f[:, 0] == 0x59) and np.all(f[:, 1] == 0x59)
    assert np.all(f[:, :8].astype(np.uint32).sum(axis=1) % 256 == f[:, 8])
    dist = f[:, 2].astype(int) | (f[:, 3].astype(int) << 8)
    strength = f[:, 4].astype(int) | (f[:, 5].astype(int) << 8)
    rows = np.genfromtxt(csv, delimiter=",", names=True)
    assert list(rows.dtype.names) == ["t_s", "distance_m", "strength", "blade_present"]
    assert len(rows) == 1000
    assert np.allclose(rows["t_s"], np.arange(1000) / 250.0)
    assert np.allclose(rows["distance_m"], dist / 100.0)
    assert np.all(rows["strength"] == strength)
    assert np.all((dist == 0) == (strength == 0))
    blade = rows["blade_present"] == 1
    # 15 rpm, 3 blades: 0.75 passes per second -> 3 passes in 4 s (2 or 3 by phase).
    rising = np.flatnonzero(np.diff(blade.astype(int)) == 1)
    assert 2 <= len(rising) <= 4
    assert np.allclose(np.diff(rising) / 250.0, 60 / 15 / 3, atol=0.01)
    hit = blade & (dist > 0)
    assert hit.sum() >= 0.95 * blade.sum()  # 1 % dropout
    assert np.all(np.abs(dist[hit] / 100.0 - 12.0) < 1.0)
    # Behind the disc at 3 o'clock nothing is in range: returns off the blade axis are only the
    # footprint grazing a blade edge, next to a blade frame.
    near = np.convolve(blade.astype(int), np.ones(5, dtype=int), mode="same") > 0
    assert np.all(dist[~near] == 0)


def test_rangefinder_corruption_and_bad_setup(tmp_path):
    out = str(tmp_path / "rf.bin")
    run([tool("make_rangefinder_stream"), "--distance-m", "12", "--radial-m", "18", "--rpm", "12",
         "--duration-s", "4", "--out", out, "--corrupt-prob", "0.1", "--seed", "4"])
    f = _frames(out)
    bad = np.mean(f[:, :8].astype(np.uint32).sum(axis=1) % 256 != f[:, 8])
    assert 0.06 < bad < 0.14
    p = run([tool("make_rangefinder_stream"), "--distance-m", "12", "--radial-m", "45", "--rpm",
             "12", "--duration-s", "1", "--out", out], check=False)
    assert p.returncode == 1 and "radial_m must be in" in p.stderr
    p = run([tool("make_rangefinder_stream"), "--distance-m", "nan", "--radial-m", "10", "--rpm",
             "12", "--duration-s", "1", "--out", out], check=False)
    assert p.returncode == 2


def test_render_bag_writes_a_png(bags, tmp_path):
    png = str(tmp_path / "view.png")
    p = run([sys.executable, os.path.join(HERE, "..", "scripts", "render_bag.py"), bags["a"],
             "--out", png, "--every", "4", "--max-points", "50000"])
    assert "wrote" in p.stdout
    with open(png, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    assert os.path.getsize(png) > 20000
