"""seeding.py with known truth: crossing times in RotorState's convention, the board clock, the
range finder's observed passes, the blade's offset in the image; report_prediction's figures."""
import math

import numpy as np
import pytest

from turbine_inspection import report_prediction, seeding
from turbine_inspection.camera import CameraModel, RotorModel
from turbine_inspection.geometry import transform


def _truth(rpm, angle0_deg, t0=0.0):
    """turbine_sim's rotor (blade angle grows toward +y for rpm > 0) as a RotorEstimate."""
    return seeding.RotorEstimate(t0, True, -rpm * 2 * math.pi / 60,
                                 (-math.radians(angle0_deg)) % seeding.BLADE_PITCH_RAD)


@pytest.mark.parametrize("rpm", [12.0, -9.0])
@pytest.mark.parametrize("aim", [90.0, -90.0, 0.0, 200.0])
def test_crossings_match_the_simulated_rotor(rpm, aim):
    # the simulator's blade k is at angle0 + 6 rpm t + 120 k: it reaches the aim's clock angle when
    # that is 0 modulo 120 deg
    angle0 = 37.0
    est = _truth(rpm, angle0)
    c = seeding.crossings_s(est, seeding.aim_azimuth_rad(aim), 0.0, 10.0)
    period = 60.0 / (3 * abs(rpm))
    assert len(c) in (int(10.0 / period), int(10.0 / period) + 1), c
    assert np.allclose(np.diff(c), period)
    for t in c:
        rel = (angle0 + 6.0 * rpm * t - aim) % 120.0
        assert min(rel, 120.0 - rel) < 1e-6, (t, rel)
    assert 0.0 <= c[0] < period
    assert seeding.next_crossing_s(est, seeding.aim_azimuth_rad(aim), c[1]) == pytest.approx(c[1])


def test_stopped_rotor_gives_no_seed():
    est = seeding.RotorEstimate(0.0, True, 0.0, 0.3)
    assert seeding.pass_period_s(est) == float("inf")
    assert seeding.crossings_s(est, 0.0, 0.0, 100.0) == []
    assert seeding.seed_lines(est, 0.0, seeding.BoardClock(0.0), 0.0, 5.0, 0.5) == []
    assert seeding.seed_refusal(est, 0.1, 1.0) == "rotor stopped"


def test_seed_refusal():
    est = _truth(12.0, 0.0, t0=10.0)
    assert seeding.seed_refusal(None, 10.0, 1.0) == "no rotor state received"
    assert seeding.seed_refusal(est, 10.5, 1.0) == ""
    assert "old" in seeding.seed_refusal(est, 11.5, 1.0)
    est.valid = False
    assert seeding.seed_refusal(est, 10.5, 1.0) == "rotor state not valid"


def test_seed_lines_in_board_time_with_wrap():
    # board powered on at mission time 100 s: board time = (t - 100) s in us, mod 2^32
    clock = seeding.BoardClock(100.0)
    assert clock.to_board_us(100.5) == 500000
    assert clock.to_board_us(100.0 + 4294.967296 + 1.0) == 1000000  # wrapped
    est = _truth(12.0, 37.0, t0=99.7)
    aim = seeding.aim_azimuth_rad(90.0)
    lines = seeding.seed_lines(est, aim, clock, 100.5, 103.0, 0.5)
    assert [t for t, _ in lines] == pytest.approx([100.5, 101.0, 101.5, 102.0, 102.5])
    for t, line in lines:
        tok = line.split()
        assert tok[0] == "SEED" and int(tok[2]) == 1666667
        t_cross = int(tok[1]) / 1e6 + 100.0
        assert t <= t_cross < t + 1.6667  # the next crossing after the send time
        rel = (37.0 + 72.0 * (t_cross - 99.7) - 90.0) % 120.0
        assert min(rel, 120.0 - rel) < 1e-3
    assert clock.check_pongs([1.0, 2.0], [1000440, 2000400]) == 440
    assert clock.check_pongs([], []) is None


def test_observed_passes_leave_out_cut_runs():
    t = np.arange(0.0, 3.0, 0.004)
    d = np.zeros_like(t)
    for a, b in ((0.0, 0.03), (1.0, 1.06), (2.0, 2.05)):  # the first is cut by the stream start
        d[(t >= a - 1e-9) & (t <= b + 1e-9)] = 17.0
    d[np.argmin(np.abs(t - 1.02))] = 0.0  # a dropped frame inside a pass
    got = seeding.observed_passes_s(t, d, (1400, 2000))
    assert got == pytest.approx([1.03, 2.024], abs=0.003)
    pairs = seeding.pair_passes([1.02, 2.03, 5.0], got, 1.0)
    assert [p["error_ms"] for p in pairs] == pytest.approx([10.0, -6.0], abs=3.0)


def test_blade_offset_in_image_known_geometry():
    # untilted rotor, camera 17 m in front of the disc at 3 o'clock (y = 20 m), level, facing -x:
    # a blade exactly at 90 deg passes through the image centre; 1 deg further on (rpm > 0: the
    # blade angle grows) its centre line is 20 m x sin(1 deg) = 0.349 m below the centre, seen
    # from 17 m: f * 0.349 / 17 px, in the direction the blade moves (+); the line is horizontal,
    # so the half extent is the half height (240 px)
    # the camera stated (the 240 px below is its half height): 640 x 480 px, 40 deg
    cam = CameraModel(width_px=640, height_px=480, hfov_deg=40.0)
    rotor = RotorModel(rotor_tilt_deg=0.0)
    T_wb = transform([4.0 + 17.0, 20.0, 45.0], [0.0, 0.0, 1.0, 0.0])
    o = seeding.blade_offset_in_image(cam, rotor, np.eye(4), T_wb[:3, 3], T_wb[:3, :3], 0.0,
                                      90.0, 0, 12.0)
    assert o["offset_px"] == pytest.approx(0.0, abs=0.2) and o["half_extent_px"] == 240.0
    o = seeding.blade_offset_in_image(cam, rotor, np.eye(4), T_wb[:3, 3], T_wb[:3, :3], 0.0,
                                      91.0, 0, 12.0)
    expect = cam.f_px * 20.0 * math.sin(math.radians(1.0)) / 17.0
    assert o["offset_px"] == pytest.approx(expect, rel=0.02)
    assert o["fraction"] == pytest.approx(expect / 240.0, rel=0.02)
    # the same rotor turning the other way: that blade has not reached the centre yet
    o = seeding.blade_offset_in_image(cam, rotor, np.eye(4), T_wb[:3, 3], T_wb[:3, :3], 0.0,
                                      91.0, 0, -12.0)
    assert o["offset_px"] == pytest.approx(-expect, rel=0.02)
    # behind the camera: None (counted as outside)
    T_back = transform([4.0 + 17.0, 20.0, 45.0], [0.0, 0.0, 0.0, 1.0])
    assert seeding.blade_offset_in_image(cam, rotor, np.eye(4), T_back[:3, 3], T_back[:3, :3],
                                         0.0, 90.0, 0, 12.0) is None
    assert seeding.middle_half([{"fraction": 0.5}, {"fraction": -0.51}, None]) == (1, 3)


def _station(i, fracs, base, first, period=1.6667, seeded=True):
    return {"id": i, "images": [{"blade_offset_in_image": {"fraction": f}} for f in fracs],
            "prediction": {"seeded": seeded, "blade_period_s": period,
                           "shots": {"shots": len(fracs), "in_middle_half":
                                     sum(abs(f) <= 0.5 for f in fracs),
                                     "predictive_shots": len(fracs) if seeded else 0,
                                     "first_shot_delay_s": first,
                                     "first_shot_within_period": first <= period,
                                     "offset_fraction_abs_max": max(abs(f) for f in fracs)},
                           "reactive_baseline": {"shots": len(base), "in_middle_half":
                                                 sum(abs(f) <= 0.5 for f in base)},
                           "pass_error_ms": {"mean_abs": 4.0, "max_abs": 7.0}}}


def test_report_prediction_summary_and_sections():
    st = [_station(0, [0.1, -0.2, 0.05], [0.7, 0.6, 0.4], 0.3),
          _station(1, [0.1, 0.6], [0.8, 0.9], 1.9)]
    s = report_prediction.summary(st, 80, True)
    assert (s["images"], s["images_blade_in_middle_half"], s["middle_half_pct"]) == (5, 4, 80.0)
    assert s["reactive_baseline"] == {"shots": 5, "in_middle_half": 1, "middle_half_pct": 20.0}
    assert not s["bars"]["middle_half_met"] and not s["first_shot_within_period_all"]
    assert s["first_shot_delay_max_s"] == 1.9 and s["pass_error_max_abs_ms"] == 7.0
    md = "\n".join(report_prediction.markdown(s, st))
    assert "**80.0 %** (4 of 5; bar 95 %: NOT met)" in md and "**20.0 %** (1 of 5)" in md
    assert "| 1 | yes |" in md
    page = "\n".join(report_prediction.html_section(s, st))
    assert "<b>80.0 %</b>" in page and "NOT met" in page
    assert report_prediction.markdown(None, st) == [] and report_prediction.html_section({}, st) \
        == []
