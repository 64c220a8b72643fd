"""Farm file, campaign layout and report.html (in headless chromium) on synthetic data."""
import json
import math
import os
import shutil

import numpy as np
import pytest

from turbine_inspection import campaign, farm, report_html, report_browser

HERE = os.path.dirname(os.path.abspath(__file__))
FARM = os.path.join(HERE, "..", "..", "config", "farms", "pometeno_brdo_example.csv")


def test_example_farm_file_loads_and_is_labelled():
    rows = farm.load(FARM)
    assert [r["turbine_id"] for r in rows] == ["T01", "T02", "T03"]
    t = farm.turbine(FARM, "T01")
    assert t["hub_height"] == 45.0 and t["rotor_radius"] == 30.0 and t["blades"] == 3
    assert all("made-up" in r["position_note"] for r in rows)
    assert "MADE UP" in open(FARM).read()


@pytest.mark.parametrize("col,value,msg", [
    ("hub_height", "31.0", "the blade tips would hit the ground"),
    ("rotor_tilt_deg", "20", "rotor_tilt_deg (20 deg) must be in [0, 15] deg"),
    ("latitude_deg", "nan", "latitude_deg must be finite"),
    ("tower_diameter_top", "5.0", "tower_diameter_top (5 m) must not exceed tower_diameter_foot"),
    ("blades", "7", "blades (7) must be in [1, 6]"),
    ("blades", "3.5", "blades is not an integer"),
    ("rotor_radius", "30x", "rotor_radius is not a number"),
])
def test_farm_file_refuses_bad_rows(tmp_path, col, value, msg):
    lines = open(FARM).read().splitlines()
    hdr = [ln for ln in lines if ln.startswith("farm,")][0].split(",")
    out = []
    for ln in lines:
        if ln.startswith("pometeno_brdo,T02,"):
            f = ln.split(",")
            f[hdr.index(col)] = value
            ln = ",".join(f)
        out.append(ln)
    p = tmp_path / "f.csv"
    p.write_text("\n".join(out) + "\n")
    with pytest.raises(farm.FarmError) as e:
        farm.load(str(p))
    assert msg in str(e.value) and "T02" in str(e.value)


def test_farm_unknown_id_and_columns(tmp_path):
    with pytest.raises(farm.FarmError, match="T09.*has T01, T02, T03"):
        farm.turbine(FARM, "T09")
    p = tmp_path / "f.csv"
    p.write_text(open(FARM).read().replace("blades,", "blade_count,"))
    with pytest.raises(farm.FarmError, match="missing columns \\['blades'\\].*blade_count"):
        farm.load(str(p))


def test_prior_is_the_farm_position_in_world():
    from camera_trigger import geotag
    t = farm.turbine(FARM, "T02")
    t1 = farm.turbine(FARM, "T01")
    g = geotag.Georeference(t1["latitude_deg"], t1["longitude_deg"],
                            t1["ground_ellipsoidal_height_m"])
    x, y, z = farm.prior_world(t, g)
    # T02 is 0.0025 deg north (~278 m) and 0.0029 deg east (~234 m) of T01
    assert abs(y - 0.0025 * 111_100) < 3 and abs(x - 0.0029 * 111_320 * math.cos(
        math.radians(43.61))) < 3 and abs(z - 9.0) < 0.1


def test_simulated_world_puts_the_simulated_turbine_on_its_farm_position():
    """The demo's georeference: the simulator's tower foot (any world position) lands on the farm
    position of the simulated row; the prior of that row is then that world position (< 1 cm)."""
    t1 = farm.turbine(FARM, "T01")
    for p in ([-60.62, -35.0, 0.04], [250.0, -410.0, 3.0]):
        g = farm.simulated_world_georeference(t1, p)
        lat, lon, h = g.to_geodetic(p)
        assert abs(lat - t1["latitude_deg"]) < 1e-8 and abs(lon - t1["longitude_deg"]) < 1e-8
        assert abs(h - t1["ground_ellipsoidal_height_m"]) < 1e-3
        assert math.dist(farm.prior_world(t1, g), p) < 0.001
    with pytest.raises(farm.FarmError, match="3 finite numbers"):
        farm.simulated_world_georeference(t1, [1.0, float("nan"), 0.0])


def test_campaign_folders_never_reused(tmp_path):
    a = campaign.inspection_dir(str(tmp_path), "pometeno_brdo", "T01", now_s=1797500000.0)
    b = campaign.inspection_dir(str(tmp_path), "pometeno_brdo", "T01", now_s=1797500000.0)
    c = campaign.inspection_dir(str(tmp_path), "pometeno_brdo", "T01", now_s=1797500000.0)
    assert a.endswith("pometeno_brdo/T01/20261217T093320Z")
    assert b == a + "-p%d" % os.getpid() and c == b + "-2"
    with pytest.raises(ValueError):
        campaign.inspection_dir(str(tmp_path), "../x", "T01")


def _synthetic_inspection(folder):
    """An inspection folder as the mission leaves it: 2 stations, 4 stored images (one blurred,
    one not stored), trajectory CSVs, report.json fields the page uses."""
    from camera_trigger import geotag, shot_files, store
    os.makedirs(os.path.join(folder, "images"))
    os.makedirs(os.path.join(folder, "trajectory"))
    g = geotag.Georeference(43.6124, 16.4783, 652.0)
    cam = geotag.CameraInfo.from_hfov("SimCam", "r", 40.0, 160, 120, 13.2)
    led = store.StoreLedger()
    imgs = []
    rng = np.random.default_rng(3)
    for k, (sid, blade, secs, blurred) in enumerate([(1, 0, [0, 1], False), (1, 1, [1], True),
                                                      (2, 2, [2, 3], False), (2, 0, [3], False)]):
        sc = {"shot": {"seq": k, "boot_count": 1, "stamp": 1797500000.0 + k}, "image": "x",
              "side": "front", "level": "on", "radial_m": 5.0 + 5 * sid, "station_id": sid,
              "blade_index": blade, "sharpness": 20.0 if blurred else 300.0, "blurred": blurred,
              "ray_on_disc": True, "sim_truth": {"blade_in_beam": blade,
                                                 "sections_visible": {str(blade): secs}}}
        geo = geotag.geo_block(georef=g, p_camera_world=np.array([k, 0.0, 45.0]),
                               R_world_base=np.eye(3), gimbal_yaw_rad=0.0, gimbal_pitch_rad=0.0,
                               relative_altitude_m=45.0, relative_altitude_basis="t")
        out = shot_files.save_shot(folder=os.path.join(folder, "images"),
                                   base=shot_files.base_name("R", 1, k),
                                   image=rng.integers(0, 255, (120, 160, 3)).astype(np.uint8),
                                   jpeg_quality=80, sidecar=sc, geo=geo, camera=cam, run_id="R",
                                   ledger=led)
        imgs.append({"file": "images/" + out["image"], "blade": blade})
    with open(os.path.join(folder, "trajectory", "trajectory_turbine.csv"), "w") as f:
        f.write("t_x,t_y,t_z,station_id\n")
        for i in range(50):
            f.write("%f,%f,%f,%d\n" % (20.0, -10 + i * 0.4, 45.0, 1 if i < 25 else 2))
    t = farm.turbine(FARM, "T01")
    return {"scenario": "synthetic", "success": False, "problems": ["1 image not stored"],
            "match": {"accepted": True, "horizontal_error_m": 0.1, "yaw_error_deg": 0.2},
            "trajectory": {"samples": 40, "stations_flown": 2},
            "stations": [{"index": 0, "id": 1, "side": "front", "level": "on", "radial_m": 10.0,
                          "shots": 2, "images": imgs[:2]},
                         {"index": 1, "id": 2, "side": "front", "level": "on", "radial_m": 15.0,
                          "shots": 3, "images": imgs[2:]},
                         {"index": 2, "id": 3, "side": "back", "level": "above",
                          "radial_m": 15.0, "shots": 0, "images": []}],
            "coverage": {"section_edges_m": [1.5, 8.0, 14.0, 20.0, 30.0], "cells": 72,
                         "cells_covered": 6, "coverage_fraction": 0.083},
            "shots_total": 5, "images_not_stored": [{"base": "shot_R_b001_s000009", "seq": 9,
                                                     "station_id": 2, "error": "ENOSPC: x"}],
            "campaign": {"farm": "pometeno_brdo", "turbine_id": "T01", "turbine": t}}


def test_report_html_content(tmp_path):
    folder = str(tmp_path / "insp")
    rep = _synthetic_inspection(folder)
    page = report_html.build(folder, rep)
    # coverage cells link to their images: blade 0 front/on section 3 has image 3
    assert "href='#cell-0-front-on-3'>1</a>" in page and "id='cell-0-front-on-3'" in page
    assert "BLURRED" in page and "shot_R_b001_s000009" in page and "ENOSPC" in page
    assert "Stations without a shot: 3 (back/above)" in page
    # re-shoot list: every unseen (face, level, section) once, with an action
    gaps = {(g["face"], g["level"], g["section"]) for g in rep["reshoot"]}
    assert ("front", "on", 0) in gaps and ("back", "below", 3) in gaps
    g = [g for g in rep["reshoot"] if (g["face"], g["level"], g["section"]) == ("front", "on", 2)]
    assert g and g[0]["blades_missing"] == [0, 1] and "station 2" in g[0]["action"]
    assert os.path.isfile(os.path.join(folder, "flown_path.png"))
    # gallery root to tip per blade
    b0 = page.index("<h3>blade 0 (2 images)")
    assert page.index("s000000.jpg", b0) < page.index("s000003.jpg", b0)
    assert "http" not in page.replace("http://www.w3", "")  # nothing fetched from a network


@pytest.mark.skipif(shutil.which("chromium") is None, reason="chromium not installed")
def test_report_in_headless_chromium_and_the_check_can_fail(tmp_path):
    folder = str(tmp_path / "insp")
    rep = _synthetic_inspection(folder)
    with open(os.path.join(folder, "report.json"), "w") as f:
        json.dump(rep, f)
    open(os.path.join(folder, "report.md"), "w").close()
    path = report_html.write(folder, rep)
    ok = report_browser.check(path, str(tmp_path / "shot.png"))
    assert ok["rendered"] and ok["images"] == 5 and ok["broken"] == 0, ok  # 4 + flown path
    assert ok["dead_links"] == [] and ok["screenshot"], ok
    # a missing image is seen by the browser and by the link check
    img = os.path.join(folder, rep["stations"][0]["images"][0]["file"])
    os.rename(img, img + ".gone")
    bad = report_browser.check(path)
    assert bad["broken"] == 1 and len(bad["dead_links"]) == 4, bad  # gallery img, its link, 2 cells
    with pytest.raises(FileExistsError):  # a second report never replaces the first
        report_html.write(folder, rep)


def test_report_html_of_a_failed_mission(tmp_path):
    """What finish_failed writes (no trajectory, no station, no coverage) still makes a page."""
    rep = {"scenario": "s", "success": False, "problems": ["no accepted match within 300 s"],
           "match": {"accepted": False}, "trajectory": {}, "stations": [], "shots_total": 0,
           "coverage_fraction": 0.0, "timing": {"wall_total_s": 300.0},
           "campaign": {"farm": "pometeno_brdo", "turbine_id": "T01",
                        "turbine": farm.turbine(FARM, "T01")}}
    page = report_html.build(str(tmp_path), rep)
    assert "FAILED" in page and "no accepted match within 300 s" in page and "NOT accepted" in page
