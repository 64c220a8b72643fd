"""Geotags and never-overwrite storage (camera_trigger.geotag / store / shot_files / tag_check):
written with GExiv2, read back with exiftool and GExiv2, checked against the sidecar; the GPS
position reprojected to world within 0.1 m; PROJ against an independent geodesic distance."""
import math
import os

import numpy as np
import pytest
import yaml

from camera_trigger import geotag, shot_files, store, tag_check

SEED = 7


def yaw_R(a):
    return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])


def make_shot(folder, k, georef, cam, run_id="20261218T000000Z", p=(120.0, -35.0, 52.0),
              yaw=0.7, pitch=-0.2, stamp=1797500000.123456, ledger=None):
    geo = geotag.geo_block(georef=georef, p_camera_world=np.array(p), R_world_base=yaw_R(yaw),
                           gimbal_yaw_rad=0.0, gimbal_pitch_rad=pitch, relative_altitude_m=p[2],
                           relative_altitude_basis="turbine ground")
    sc = {"shot": {"seq": k, "boot_count": 1, "stamp": stamp + k}, "image": "x",
          "blade_index": k % 3, "side": "front", "level": "on", "radial_m": 12.5,
          "station_id": 4, "sharpness": 345.678, "blurred": False}
    img = np.random.default_rng(SEED + k).integers(0, 255, (120, 160, 3)).astype(np.uint8)
    led = ledger or store.StoreLedger()
    out = shot_files.save_shot(folder=str(folder), base=shot_files.base_name(run_id, 1, k),
                               image=img, jpeg_quality=90, sidecar=sc, geo=geo, camera=cam,
                               run_id=run_id, ledger=led)
    return out, led


@pytest.fixture
def georef():
    return geotag.Georeference(43.6124, 16.4783, 652.0, 10.0)


@pytest.fixture
def cam():
    return geotag.CameraInfo.from_hfov("SimCam", "render-160", 40.0, 160, 120, 13.2)


def test_georeference_round_trip_and_against_a_geodesic(georef):
    import pyproj
    p = np.array([300.0, -150.0, 40.0])
    lat, lon, h = georef.to_geodetic(p)
    np.testing.assert_allclose(georef.to_world(lat, lon, h), p, atol=1e-6)
    # independent check: the distance from the origin along the ellipsoid (Karney's geodesic in
    # PROJ's Geod) equals the ENU horizontal distance scaled down to the ellipsoid surface
    # (R / (R + h), h ~ 690 m: 3.6 cm over 335 m)
    az, _, dist = pyproj.Geod(ellps="WGS84").inv(georef.longitude_deg, georef.latitude_deg,
                                                 lon, lat)
    assert abs(dist - math.hypot(p[0], p[1]) * 6371000.0 / (6371000.0 + 672.0)) < 0.005
    # world is turned 10 deg counter-clockwise from ENU: world +x points 10 deg north of east
    e_dir = math.degrees(math.atan2(p[1], p[0])) + 10.0
    assert abs(geotag.wrap180(90.0 - e_dir) - az) < 0.01
    assert abs(h - (652.0 + 40.0)) < 0.02  # 335 m away: curvature drop ~9 mm
    assert abs(georef.heading_deg(0.0) - 80.0) < 1e-9  # world +x: heading 80 deg


def test_dms_rationals():
    for v in (43.6124, 16.4783, 0.0, 89.99999999, 12.999999999):
        d, m, s = (geotag.rational_value(x) for x in geotag.dms_rationals(v).split())
        assert d == int(d) and 0 <= m < 60 and 0 <= s < 60
        assert abs(d + m / 60 + s / 3600 - v) < 1e-9


def test_tags_read_back_by_exiftool_and_gexiv2_match_the_sidecar(tmp_path, georef, cam):
    for k in range(3):
        out, led = make_shot(tmp_path, k, georef, cam, p=(120.0 + 10 * k, -35.0, 52.0 - k))
        assert out["image"] and led.summary()["files_not_stored"] == 0
    chk = tag_check.check_folder(str(tmp_path), tol_m=0.1)
    assert chk["images"] == 3 and not chk["problems"], chk
    assert chk["max_reprojection_m"] < 0.01
    # the XMP properties are attributes on rdf:Description (as DJI writes them)
    raw = open(tmp_path / (shot_files.base_name("20261218T000000Z", 1, 0) + ".jpg"), "rb").read()
    assert b'drone-dji:GimbalPitchDegree="-11.46"' in raw
    assert b"<drone-dji:" not in raw


def test_check_fails_when_a_tag_disagrees_with_the_sidecar(tmp_path, georef, cam):
    """The checker can fail: move the sidecar's position 0.2 m and change the blade."""
    out, _ = make_shot(tmp_path, 0, georef, cam)
    sc = tmp_path / (shot_files.base_name("20261218T000000Z", 1, 0) + ".yaml")
    d = yaml.safe_load(sc.read_text())
    d["geo"]["position_world"][0] += 0.2
    d["blade_index"] = 2
    sc.write_text(yaml.safe_dump(d))
    probs = tag_check.check_folder(str(tmp_path), tol_m=0.1)["problems"]
    assert any("reprojects 0.2" in p for p in probs), probs
    assert any("Blade" in p for p in probs), probs


def test_never_overwrite(tmp_path, georef, cam):
    out, led = make_shot(tmp_path, 0, georef, cam)
    path = tmp_path / out["image"]
    before = path.read_bytes()
    with pytest.raises(FileExistsError):
        store.write_new(str(path), b"other")
    assert path.read_bytes() == before
    # the same shot again (a restart reusing the run id would do this): listed, not replaced
    out2, led2 = make_shot(tmp_path, 0, georef, cam)
    assert out2["image"] is None and "EEXIST" in out2["image_not_stored"]
    assert path.read_bytes() == before
    assert not [n for n in os.listdir(tmp_path) if n.endswith(".tmp")]


def test_unique_run_id_and_unwritable_folder(tmp_path, georef, cam):
    t = 1797500000.0
    rid = store.unique_run_id(str(tmp_path), "shot_", now_s=t)
    assert rid == "20261217T093320Z"
    (tmp_path / ("shot_%s_b001_s000000.yaml" % rid)).write_text("x")
    assert store.unique_run_id(str(tmp_path), "shot_", now_s=t) == "%s-p%d" % (rid, os.getpid())
    ro = tmp_path / "ro"
    ro.mkdir()
    os.chmod(ro, 0o500)
    try:
        if os.access(str(ro), os.W_OK):  # root ignores the mode: use a path under a file
            ro = tmp_path / "a_file"
            ro.write_text("")
            ro = ro / "sub"
        out, led = make_shot(ro, 0, georef, cam)
        s = led.summary()
        assert out["image"] is None and s["files_not_stored"] == 2 and s["files_stored"] == 0
        assert {e["what"] for e in s["not_stored"]} == {"image", "sidecar"}
    finally:
        os.chmod(tmp_path / "ro", 0o700)


def test_fix_buffer():
    fb = geotag.FixBuffer(0.5)
    for t in (10.0, 11.0, 12.0):
        fb.add(t, 43.0 + t / 1000, 16.0, 700.0)
    assert fb.nearest(11.3)[0] == 11.0
    assert fb.nearest(11.6)[0] == 12.0
    assert fb.nearest(13.0) is None


def test_position_from_the_gps_fix(tmp_path, georef, cam):
    """geo_source fix: the fix is written (not the georeferenced odometry), the check follows."""
    fix = (1797500000.0, 43.7, 16.5, 812.25)
    geo = geotag.geo_block(georef=georef, p_camera_world=np.array([1.0, 2.0, 3.0]),
                           R_world_base=np.eye(3), gimbal_yaw_rad=0.0, gimbal_pitch_rad=-1.0,
                           relative_altitude_m=3.0, relative_altitude_basis="world origin",
                           fix=fix)
    assert geo["source"] == "gps_fix" and geo["latitude_deg"] == 43.7
    assert geo["ellipsoidal_height_m"] == 812.25 and geo["gimbal_pitch_deg"] == -57.296
    sc = {"shot": {"seq": 0, "boot_count": 1, "stamp": fix[0]}, "image": "x", "side": None,
          "level": None, "radial_m": None, "station_id": None, "sharpness": 1.0, "blurred": True}
    out = shot_files.save_shot(folder=str(tmp_path), base="shot_F_b001_s000000",
                               image=np.zeros((60, 80, 3), np.uint8), jpeg_quality=80,
                               sidecar=sc, geo=geo, camera=cam, run_id="F",
                               ledger=store.StoreLedger())
    e = tag_check.exiftool_json([str(tmp_path / out["image"])])[out["image"]]
    assert abs(e["GPS:GPSLatitude"] - 43.7) < 1e-9 and abs(e["GPS:GPSAltitude"] - 812.25) < 1e-3
    assert "XMP-turbine:Face" not in e  # unknown values are not written
    assert not tag_check.check_folder(str(tmp_path))["problems"]
