"""The yawing-nacelle demo (issue 12.5), short: `roslaunch launch/demo.launch nacelle_yaw:=true
max_stations:=4` on its own roscore. The mission asks the live simulator to start the nacelle yaw
(20 deg at 1 deg/s, scenario yaw_demo) once 2 of the 4 stations are done; the matcher follows it,
the executive re-plans from where the UAV is. Checked on report.json:

* the yaw happened (the simulator's truth turned 20 deg) and the executive re-planned at least
  once with a join leg to the first station not done;
* the clearance flown against the PHYSICAL MOVING rotor (every odometry sample against the
  simulator's true turbine pose at its own stamp) >= the safe distance;
* coverage: every target station not named as "not re-planned" was shot, and the nominal coverage
  reached >= the still demo's minus those stations;
* the bag of the matching topics (issue 18.4) is in the inspection folder, closed, with /tf,
  TurbineMatch and RotorState messages (test_demo.py reads the wrong-turbine case's bag).

Seen to fail with re-planning switched off: TI_YAW_REPLAN=false runs the same launch with
`replan:=false` (the executive flies the plan made before the yaw): no re-plan, and station 3
(back, where the +20 deg yaw swings the disc towards the UAV) is flown ~8 m from the moving rotor.
"""
import glob
import json
import os
import pathlib
import socket
import subprocess

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
LAUNCH = os.path.join(REPO, "launch", "demo.launch")


def _free_port():
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def _roslaunch(tmp, args, timeout_s):
    port = _free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port,
               ROS_HOME=str(tmp / "ros_home"), ROS_LOG_DIR=str(tmp / "ros_home" / "log"))
    return subprocess.run(["roslaunch", "-p", str(port), LAUNCH] + args, env=env,
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          timeout=timeout_s)


def test_yawing_nacelle_demo(tmp_path):
    root = tmp_path / "demo"
    args = ["output:=%s" % root, "max_stations:=4", "nacelle_yaw:=true",
            "firmware_backend:=host", "turbine_id:=T01",
            "replan:=%s" % os.environ.get("TI_YAW_REPLAN", "true")]
    if os.environ.get("TI_FW_BUILD_DIR"):
        args.append("firmware_build_dir:=" + os.environ["TI_FW_BUILD_DIR"])
    res = _roslaunch(tmp_path, args, 600)
    log = res.stdout[-5000:]
    runs = glob.glob(str(root / "pometeno_brdo" / "T01" / "2*"))
    assert len(runs) == 1, (runs, log)
    out = pathlib.Path(runs[0])
    r = json.loads((out / "report.json").read_text())
    y = r.get("nacelle_yaw")
    assert y is not None, ("no nacelle_yaw section", r.get("problems"), log)
    # the yaw: requested halfway, seen in the truth
    assert y["request"]["success"] and "2 of 4 stations done" in y["request"]["when"], y["request"]
    assert abs(y["yaw_observed_deg"] - 20.0) < 0.1, y["yaw_observed_deg"]
    # the re-plans: at least one, each joining the first station not done from the UAV
    joined = [p for p in y["replans"] if p.get("join")]
    assert y["replan_count"] >= 1 and joined, (
        "no re-plan with a join leg while the nacelle yawed %.1f deg: %s"
        % (y["yaw_observed_deg"], y["replans"]))
    for p in joined:
        assert p["join"]["station_id"] not in p["stations_done"], p
        assert p["skipped_already_done"] == p["stations_done"], p
    # the clearance against the physical, moving rotor, at every sample
    assert y["clearance_samples"] > 1000, y["clearance_samples"]
    assert y["min_clearance_moving_rotor_m"] >= y["safe_distance_m"] == 15.0, (
        "flown %.3f m from the moving rotor (< %.1f m): worst %s; re-plans %d" % (
            y["min_clearance_moving_rotor_m"], y["safe_distance_m"], y["worst_sample"],
            y["replan_count"]))
    assert r["trajectory"]["min_clearance_m"] == y["min_clearance_moving_rotor_m"]
    # coverage: the still demo's minus the stations not re-planned, which are named
    not_replanned = [s["station_id"] for s in y["stations_not_replanned"]]
    assert sorted(y["stations_done"] + not_replanned) == sorted(y["stations_target"]), y
    assert all(s["why"] for s in y["stations_not_replanned"]), y["stations_not_replanned"]
    assert y["coverage_nominal_reached_fraction"] >= y["coverage_nominal_expected_fraction"] > 0, y
    assert r["coverage_fraction"] > 0.0
    assert all(s["shots"] >= 1 for s in r["stations"]), [(s["id"], s["shots"])
                                                          for s in r["stations"]]
    assert r["success"], (r["problems"], log)
    md = (out / "report.md").read_text()
    assert "## Yawing nacelle" in md and "re-plan(s)" in md and "PHYSICAL MOVING rotor" in md
    assert "id='yaw'" in (out / "report.html").read_text()
    # the bag of the matching topics, closed, in the inspection folder
    b = r["bag"]
    assert b["recorded"] and b["file"] == "matching.bag", b
    assert (out / "matching.bag").is_file() and not (out / "matching.bag.active").exists()
    for topic in ("/tf", "/tf_static", "/turbine_matching/matcher/match_out",
                  "/turbine_matching/rotor_state", "/turbine_sim/true_turbine_pose_out"):
        assert b["topics"].get(topic, {}).get("messages", 0) >= 1, (topic, b["topics"])
    assert b["topics"]["/turbine_matching/matcher/match_out"]["type"] == \
        "turbine_matching/TurbineMatch"
    assert "/os_cloud_node/points" not in b["topics"]
    assert "## Matching bag" in md and "matching.bag" in md

