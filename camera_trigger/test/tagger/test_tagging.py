"""pytest: the image tagger's ROS-free core (camera_trigger.tagging)."""
import math
import os
import sys

import cv2
import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "src"))
from camera_trigger import tagging as tg  # noqa: E402

SEED = 1234


def textured(seed=SEED, size=(240, 320)):
    """A sharp synthetic image: random blocks with hard edges (known to have high Laplacian var)."""
    rng = np.random.default_rng(seed)
    small = rng.integers(0, 256, (size[0] // 8, size[1] // 8), dtype=np.uint8)
    return cv2.resize(small, (size[1], size[0]), interpolation=cv2.INTER_NEAREST)


def yaw_T(x, y, z, yaw):
    T = np.eye(4)
    T[:3, :3] = [[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]]
    T[:3, 3] = [x, y, z]
    return T


def test_sharp_scores_far_above_blurred():
    sharp = textured()
    blurred = cv2.GaussianBlur(sharp, (0, 0), 4.0)
    s, b = tg.laplacian_variance(sharp), tg.laplacian_variance(blurred)
    assert s > 20 * b, "seed %d: sharp %.1f blurred %.1f" % (SEED, s, b)
    # colour, 16-bit and float versions of the same image score alike
    assert tg.laplacian_variance(cv2.cvtColor(sharp, cv2.COLOR_GRAY2BGR)) == pytest.approx(s)
    assert tg.laplacian_variance(sharp.astype(np.uint16) * 257) == pytest.approx(s, rel=0.05)


def test_sharpness_rejects_empty_and_handles_flat():
    with pytest.raises(ValueError):
        tg.laplacian_variance(np.zeros((0, 0), np.uint8))
    assert tg.laplacian_variance(np.full((10, 10), 7, np.uint8)) == 0.0
    assert tg.laplacian_variance(np.full((10, 10), np.nan, np.float32)) == 0.0


def test_pairer_picks_closest_within_tolerance():
    p = tg.ShotImagePairer(tolerance_s=0.02, image_delay_s=0.01, max_wait_s=1.0)
    for k in range(10):  # 30 Hz camera
        p.add_image(100.0 + k / 30.0, "img%d" % k)
    p.add_shot(100.1, "shot_a")  # target 100.11: img3 at 100.1 (dt -0.01) vs img4 at 100.133
    p.add_shot(100.5, "shot_b")  # target 100.51: no image yet
    ready = p.pop_ready(now_s=100.3)
    assert [(s, i) for s, i, _ in ready] == [("shot_a", "img3")]
    assert ready[0][2] == pytest.approx(-0.01)
    assert p.pop_ready(now_s=101.0) == []  # shot_b still waits (< max_wait)
    ready = p.pop_ready(now_s=101.6)  # timed out: unpaired
    assert ready == [("shot_b", None, None)]


def test_pairer_waits_for_a_later_image_and_rejects_bad_args():
    p = tg.ShotImagePairer(tolerance_s=0.05)
    p.add_shot(10.0, "s")
    p.add_image(9.99, "early")
    assert p.pop_ready(10.0) == []  # a closer image may still come
    p.add_image(10.001, "close")
    p.add_image(10.2, "late")  # newer than the window: decided
    assert p.pop_ready(10.2)[0][1] == "close"
    with pytest.raises(ValueError):
        tg.ShotImagePairer(tolerance_s=0.0)


def test_pairer_restart_at_a_backward_time_jump():
    """A bag loop: the pending old shot is decided with its old image, the new timeline pairs with
    its own images only, and a shot of the new timeline already queued keeps waiting."""
    p = tg.ShotImagePairer(tolerance_s=0.02, max_wait_s=30.0)
    for k in range(5):
        p.add_image(1000.0 + 0.05 * k, "old%d" % k)
    p.add_shot(1000.201, "old_shot")  # waits for a newer image than old4 (1000.2)
    assert p.pop_ready(1000.3) == []
    p.add_image(100.0, "new0")  # after the jump: arrives before the tagger notices
    p.add_shot(100.05, "new_shot")
    ready = p.restart_at(100.06)  # the new clock (stamps of the new timeline are older)
    assert [(s, i) for s, i, _ in ready] == [("old_shot", "old4")]
    assert ready[0][2] == pytest.approx(-0.001)
    assert p.pop_ready(100.06) == []  # new_shot waits for its image
    p.add_image(100.05, "new1")
    p.add_image(100.1, "new2")
    assert [(s, i) for s, i, _ in p.pop_ready(100.1)] == [("new_shot", "new1")]
    # An old image never pairs with a new shot (old4 at 1000.2 is gone).
    p.add_shot(1000.2, "late")
    assert p.pop_ready(1031.0) == [("late", None, None)]


# Same hand-computed cases as the C++ gtests (test_blade_window.cpp).
def test_disc_front_straight_on():
    t = tg.Turbine(rotor_tilt_deg=0.0)
    h = tg.intersect_disc(t, np.eye(4), [24, 0, 55], [-1, 0, 0])
    assert h.hits and h.front_side
    assert h.distance_m == pytest.approx(20.0) and h.radial_m == pytest.approx(10.0)
    assert h.blade_angle_rad == pytest.approx(0.0)


def test_disc_tilted_and_yawed():
    h = tg.intersect_disc(tg.Turbine(), np.eye(4), [24, 0, 55], [-3, 0, 0])
    assert h.distance_m == pytest.approx(20 + 10 * math.tan(math.radians(5)))
    assert h.radial_m == pytest.approx(10 / math.cos(math.radians(5)))
    T = yaw_T(100, 50, 0, math.pi / 2)
    h = tg.intersect_disc(tg.Turbine(rotor_tilt_deg=0.0), T, [95, 69, 45], [0, -1, 0])
    assert h.hits and h.distance_m == pytest.approx(15.0) and h.radial_m == pytest.approx(5.0)
    assert h.blade_angle_rad == pytest.approx(math.pi / 2)


def test_disc_misses_and_back_side():
    t = tg.Turbine(rotor_tilt_deg=0.0)
    assert not tg.intersect_disc(t, np.eye(4), [24, 0, 85], [-1, 0, 0]).hits
    assert tg.intersect_disc(t, np.eye(4), [24, 0, 45.5], [-1, 0, 0]).reason == "ray hits the hub"
    assert not tg.intersect_disc(t, np.eye(4), [24, 0, 55], [1, 0, 0]).hits
    assert not tg.intersect_disc(t, np.eye(4), [24, 0, 55], [0, 0, 0]).hits
    assert not tg.intersect_disc(t, np.eye(4), [math.nan, 0, 55], [-1, 0, 0]).hits
    h = tg.intersect_disc(t, np.eye(4), [-16, 0, 35], [1, 0, 0])
    assert h.hits and not h.front_side and abs(h.blade_angle_rad) == pytest.approx(math.pi)


def test_gimbal_ray_pitch_convention():
    T = yaw_T(0, 0, 10, math.pi / 2)  # UAV facing world +y
    o, d = tg.gimbal_ray(T, [0.5, 0, 0], 0.0, -math.pi / 6)  # 30 deg down
    assert o == pytest.approx([0, 0.5, 10])
    assert d == pytest.approx([0, math.cos(math.pi / 6), -0.5])


def test_blade_indexer_counts_passes():
    bi = tg.BladeIndexer(blades=3, rpm=20.0)  # a blade every 1 s
    assert [bi.index("st", t) for t in (0.0, 1.02, 2.0, 4.01, 5.0)] == [0, 1, 2, 1, 2]
    assert bi.index("other", 7.0) == 0  # stations are independent
    assert bi.index("st", 5.5) is None  # half a pass: lost track
    est = tg.BladeIndexer(blades=3)  # period estimated from the shortest interval
    assert [est.index(1, t) for t in (0.0, 1.0, 3.0, 4.0)] == [0, 1, 0, 1]


def test_station_table(tmp_path):
    p = tmp_path / "traj.csv"
    p.write_text("t_x,t_y,t_z,q_x,q_y,q_z,q_w,time_from_start,gimbal_pitch,station_id,side,level,"
                 "radial_m,dwell_s\n"
                 "20,0,55,0,0,1,0,0,0,-1,front,transit,0,0\n"
                 "24,0,55,0,0,1,0,1,0,0,front,above,10,5\n"
                 "24,8,55,0,0,1,0,2,0,1,front,above,12.8,5\n")
    st = tg.StationTable(str(p), radius_m=1.0)
    assert len(st) == 2
    assert st.lookup([24.2, 7.9, 55.1])["station_id"] == 1
    assert st.lookup([20, 0, 55]) is None  # the moving row is not a station
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="missing CSV columns"):
        tg.StationTable(str(bad))


def test_sidecar_content():
    turbine = tg.Turbine(rotor_tilt_deg=0.0)
    T_wt = yaw_T(100, 50, 0, math.pi / 2)
    T_wb = yaw_T(100, 74, 55, -math.pi / 2)  # turbine (24, 0, 55) facing turbine -x
    o, d = tg.gimbal_ray(T_wb, [0, 0, 0], 0.0, 0.0)
    hit = tg.intersect_disc(turbine, T_wt, o, d)
    shot = {"seq": 3, "stamp": 12.5, "distance_m": 20.0}
    sc = tg.make_sidecar(shot=shot, image_file="a.png", image_stamp_s=12.51, sharpness=50.0,
                         blur_threshold=100.0, T_world_base=T_wb, T_world_turbine=T_wt,
                         turbine=turbine, hit=hit, level_tolerance_m=2.0, blade_index=1,
                         station={"station_id": 4})
    assert sc["side"] == "front" and sc["level"] == "above"
    assert sc["radial_m"] == pytest.approx(10.0) and sc["expected_distance_m"] == pytest.approx(20.0)
    assert sc["uav_pose_turbine"]["position"] == pytest.approx([24, 0, 55])
    assert sc["uav_pose_turbine"]["orientation_xyzw"] == pytest.approx([0, 0, 1, 0], abs=1e-6) or \
        sc["uav_pose_turbine"]["orientation_xyzw"] == pytest.approx([0, 0, -1, 0], abs=1e-6)
    assert sc["blurred"] is True and sc["pairing_dt_s"] == pytest.approx(0.01)
    assert sc["station_id"] == 4 and sc["blade_index"] == 1
    # no TF: unknowns are null, not guessed
    sc = tg.make_sidecar(shot=shot, image_file=None, image_stamp_s=None, sharpness=None,
                         blur_threshold=100.0, T_world_base=None, T_world_turbine=None,
                         turbine=turbine, hit=None, level_tolerance_m=2.0, blade_index=None,
                         station=None)
    assert sc["side"] is None and sc["radial_m"] is None and sc["blurred"] is None


def test_pose_dict_quaternion_roundtrip():
    for yaw in (0.0, 0.3, math.pi, -2.0):
        q = tg.pose_dict(yaw_T(1, 2, 3, yaw))["orientation_xyzw"]
        assert abs(q[2]) == pytest.approx(abs(math.sin(yaw / 2)), abs=1e-6)
        assert abs(q[3]) == pytest.approx(abs(math.cos(yaw / 2)), abs=1e-6)
