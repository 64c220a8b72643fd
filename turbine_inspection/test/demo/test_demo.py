"""The demo end to end, short variant: `roslaunch launch/demo.launch max_stations:=2` (the full
phase 1: live simulator climb, matching lock-on; then the executive flies the first 2 of the 14
stations through the TOPP tracker emulator with 5 m/s gusts, in real time, and returns to the
start), on its own roscore on a free port. Checks the report: accepted match within the matching
accuracy (<= 0.5 m, <= 2 deg against the apparent pose), the clearance FLOWN >= the safe
distance, every station reached (arrival error), its dwell held within 10 %, >= 1 shot, images
with sidecars and geotags, the tracker section, the campaign layout, the HTML page, the seeded
prediction section (issue 15: each seeded station's images with the blade in the middle half at
the 80 ms lag; the hard bar over many stations is in test/core/test_seeded_station.py). And that
a bad parameter stops the mission at once with the reason."""
import glob
import json
import math
import os
import socket
import subprocess

import pytest
import yaml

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
    res = subprocess.run(["roslaunch", "-p", str(port), LAUNCH] + args, env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         timeout=timeout_s)
    return res


def test_short_demo_report(tmp_path):
    root = tmp_path / "demo"
    args = ["output:=%s" % root, "max_stations:=2", "firmware_backend:=host", "turbine_id:=T01"]
    if os.environ.get("TI_FW_BUILD_DIR"):  # the tests' own firmware build
        args.append("firmware_build_dir:=" + os.environ["TI_FW_BUILD_DIR"])
    res = _roslaunch(tmp_path, args, 480)
    log = res.stdout[-6000:]
    # campaign layout: OUTPUT/<farm>/<turbine_id>/<UTC date-time>/
    runs = glob.glob(str(root / "pometeno_brdo" / "T01" / "2*"))
    assert len(runs) == 1, (runs, log)
    out = __import__("pathlib").Path(runs[0])
    assert (out / "report.json").is_file(), log
    for name in ("report.html", "report.md", "coverage.png", "flown_path.png",
                 "trajectory/trajectory_world.csv", "trajectory/trajectory_turbine.csv"):
        assert (out / name).is_file(), name
    r = json.loads((out / "report.json").read_text())
    assert r["success"], (r.get("problems"), log)
    m = r["match"]
    assert m["accepted"] and m["reference"] == "apparent"
    assert m["horizontal_error_m"] <= 0.5 and m["yaw_error_deg"] <= 2.0, m
    t = r["trajectory"]
    assert not t["clearance_violation"] and t["min_clearance_m"] >= t["safe_distance_m"] == 15.0
    assert t["stations_flown"] == 2 and t["stations_planned"] == 13
    assert t["executive_final_state"] == "DONE", t
    assert t["planned_clearance_m"] == 18.0 and t["tracking_margin_m"] == 3.0
    assert len(r["stations"]) == 2 and all(s["shots"] >= 1 for s in r["stations"]), r["stations"]
    for s in r["stations"]:
        assert 0.0 <= s["arrival_error_m"] <= 1.0, s
        assert abs(s["dwell_held_s"] - s["dwell_planned_s"]) <= 0.1 * s["dwell_planned_s"], s
    assert r["tracker"]["model"] == "larics_topp_emulator"
    assert r["tracker"]["params"]["uav"]["gust_amplitude_mps"] == 5.0
    assert r["tracker"]["params"]["topp"]["sampling_frequency"] == 100.0
    assert "fw_host" in r["trigger_source"]
    assert 0.0 < r["coverage_fraction"] <= 1.0
    for s in r["stations"]:
        assert s["shots"] == len([im for im in s["images"] if im["released_while_armed"]])
        for im in s["images"]:
            jpg = out / im["file"]
            assert jpg.is_file() and jpg.suffix == ".jpg"
            side = yaml.safe_load(jpg.with_suffix(".yaml").read_text())
            assert side["station_id"] == s["id"] and side["ray_on_disc"] is True
            # the blade the firmware fired on is at the aim point at the pulse (within its
            # half-chord as an angle, ~9 deg at the root; a predictive pulse leads it by the
            # shutter lag, 80 ms = 5.8 deg at 12 rpm)
            assert side["sim_truth"]["blade_offset_from_aim_at_pulse_deg"] < 12.0, side
    # issue 15: the stations seeded from the live rotor state lead the blade by the 80 ms lag
    # (a station whose arm came while the rotor state was invalid, e.g. after a momentary LOST
    # on a loaded machine, is reactive and says why)
    pr = r["prediction"]
    assert pr["shutter_lag_ms"] == 80 and pr["rotor_state_used"], pr
    assert pr["first_shot_within_period_all"], pr
    for s in r["stations"]:
        p = s["prediction"]
        if not p["seeded"]:
            assert p["seed_not_used_because"], p
            continue
        assert not p["seeds_dropped_by_board"] and p["shots"]["predictive_shots"] >= 1, p
        assert p["pass_error_ms"]["max_abs"] < 100.0, p  # observed vs predicted passes
        assert p["shots"]["in_middle_half"] == p["shots"]["shots"], p
    assert (out / "coverage.png").read_bytes()[:4] == b"\x89PNG"
    assert "## Coverage" in (out / "report.md").read_text()
    assert "MISSION OK" in res.stdout
    assert r["campaign"]["turbine_id"] == "T01" and r["images_not_stored"] == []
    assert r["campaign"]["match_distance_from_prior_m"] < 1.0  # the farm position is the truth
    # every image's EXIF/XMP, read back by exiftool and GExiv2, agrees with its sidecar; the GPS
    # position reprojected to world lands within 0.1 m of the sidecar's camera position
    from camera_trigger import tag_check
    chk = tag_check.check_folder(str(out / "images"), tol_m=0.1)
    # every image on disk is listed: under its station, or under a dwell a re-plan interrupted
    listed = sum(len(s["images"]) for s in r["stations"]) + r["images_in_interrupted_dwells"]
    assert chk["images"] == listed, (chk, listed, r["stations"])
    assert not chk["problems"], chk
    # the page in a real headless browser: renders, every image loads, every link resolves
    from turbine_inspection import report_browser
    page = report_browser.check(str(out / "report.html"), str(tmp_path / "shot.png"))
    assert page["images"] > r["shots_total"] and page["broken"] == 0, page
    assert not page["dead_links"], page


def test_bad_parameter_refused(tmp_path):
    out = tmp_path / "bad"
    res = _roslaunch(tmp_path, ["output:=%s" % out, "max_stations:=-1"], 120)
    assert "max_stations = -1: must be >= 0" in res.stdout, res.stdout[-3000:]
    assert not (out / "report.json").exists()


FAR_FROM_PRIOR = "(farther than prior_radius_m from the farm position)"


def test_wrong_turbine_refused_by_the_matcher(tmp_path):
    """Sent to T02 while the simulated turbine stands at T01's farm position (~360 m away): the
    launch gives the matcher T02's farm position as its prior, the matcher refuses the turbine it
    sees (kFarFromPrior: no world -> turbine TF, the reason in TurbineMatch.status and on
    /diagnostics, read back from the inspection's matching.bag), and the mission stops saying so
    (what the matcher saw, where the farm file puts T02, the distance, the radius): nothing is
    flown, the failure report (report.json + report.html) is filed under T02."""
    import re
    import rosbag
    root = tmp_path / "demo"
    res = _roslaunch(tmp_path, ["output:=%s" % root, "turbine_id:=T02", "max_stations:=1",
                                "firmware_backend:=host"], 480)
    log = res.stdout[-4000:]
    runs = glob.glob(str(root / "pometeno_brdo" / "T02" / "2*"))
    assert len(runs) == 1, log
    r = json.loads(open(os.path.join(runs[0], "report.json")).read())
    assert not r["success"] and len(r["problems"]) == 1, (r["problems"], log)
    why = r["problems"][0]
    # the matcher's refusal, reported: its status (what it saw, the distance, the radius) and T02
    assert "the matcher refuses the turbine it sees" in why and FAR_FROM_PRIOR in why, why
    px, py = r["campaign"]["prior_world_m"]
    assert r["campaign"]["prior_radius_m"] == 30.0
    m = re.search(r"candidate at \(([-0-9.e]+), ([-0-9.e]+)\): its footprint is ([0-9.e]+) m from "
                  r"the farm position \(([-0-9.e]+), ([-0-9.e]+)\) > prior_radius_m 30", why)
    assert m, why
    cx, cy, d, fx, fy = (float(v) for v in m.groups())
    # the refused candidate (the one nearest the prior: the turbine, or a cluster between it and
    # the prior) is beyond the radius; its footprint is no farther than its centre
    assert math.hypot(fx - px, fy - py) < 0.01 and 30.0 < d <= math.hypot(cx - px, cy - py), \
        (why, px, py)
    tx, ty = r["match"]["true_pose"][:2]
    assert math.hypot(tx - px, ty - py) > 300.0, (r["match"]["true_pose"], px, py)
    m = re.search(r"puts T02 at 43\.614900, 16\.481200, \(([-0-9.]+), ([-0-9.]+)\) in world", why)
    assert m and math.hypot(float(m.group(1)) - px, float(m.group(2)) - py) < 0.01, (why, px, py)
    assert "prior/radius_m 30.0 m" in why, why
    assert r["stations"] == [] and not glob.glob(os.path.join(runs[0], "images", "*.jpg"))
    assert not r["match"]["accepted"]
    assert os.path.isfile(os.path.join(runs[0], "report.html"))
    # the matching topics as recorded: never a world -> turbine TF, never an accepted match, the
    # refusal in TurbineMatch.status and on /diagnostics
    assert r["bag"]["recorded"], r["bag"]
    tf_children, statuses, diag = set(), [], []
    with rosbag.Bag(os.path.join(runs[0], r["bag"]["file"])) as bag:
        for topic, msg, _ in bag.read_messages(topics=["/tf", "/turbine_matching/matcher/match_out",
                                                       "/diagnostics"]):
            if topic == "/tf":
                tf_children.update(t.child_frame_id for t in msg.transforms)
            elif topic == "/diagnostics":
                diag += [s.message for s in msg.status if "matcher" in s.name]
            else:
                statuses.append((msg.accepted, msg.status))
    assert "base_link" in tf_children and "turbine" not in tf_children, tf_children
    assert statuses and not any(a for a, _ in statuses), statuses[-3:]
    # the mission counts its 5 refusals once the recorder subscribes: >= 1 is in the bag
    far = [s for _, s in statuses if FAR_FROM_PRIOR in s]
    assert far, statuses[-5:]
    assert any(FAR_FROM_PRIOR in s for s in diag), diag[-3:]
