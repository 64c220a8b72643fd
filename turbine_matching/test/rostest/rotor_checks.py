"""The rotor-state checks of check_match.py's rostest (matching_bag.test rotor:=true: one play of
the bag scores both the TF and /turbine_matching/rotor_state), against the truth file's rotor
(RotorState convention: rotor_angular_velocity_rad_s, blade_azimuth_at_start_rad). Issue 15's
bars: the first valid state within 10 s (bag time) of the first accepted match; every valid state
after it within max(1 % of the true rpm, 0.1 rpm) and 5 deg of blade azimuth (a stopped rotor:
< 0.2 rpm); published at >= 2 Hz once accepted; the fields as the message defines them (frame,
ranges, rpm = |omega|).
"""
import math
import statistics

import rospy

PITCH = 2 * math.pi / 3
FIRST_VALID_AFTER_ACCEPT_S, AZ_ERR_DEG = 10.0, 5.0


def blade_diff(a, b):
    d = (a - b) % PITCH
    return min(d, PITCH - d)


def check_rotor_state(tc, truth, where, states, matches, markers):
    """Asserts issue 15's bars (with `tc`, a unittest.TestCase) on what one play of the bag gave:
    `states` (RotorState), `matches` (TurbineMatch), `markers` (the blade Marker)."""
    start = truth["start_time"]
    w_true = truth["rotor_angular_velocity_rad_s"]
    az0 = truth["blade_azimuth_at_start_rad"]
    true_rpm = abs(w_true) * 60 / (2 * math.pi)
    rpm_bar = max(0.01 * true_rpm, 0.1) if true_rpm > 0 else 0.2
    # the matcher's state changes (a LOST resets the rotor stage): said in every failure message
    changes, last = [], None
    for m in matches:
        if m.state_name != last:
            changes.append(f"{m.header.stamp.to_sec() - truth['start_time']:.1f} s {m.state_name}"
                           + (f" ({m.status[:80]})" if m.state_name == "LOST" else ""))
            last = m.state_name
    where += "; matcher states: " + ", ".join(changes[:12]) + (" ..." if len(changes) > 12 else "")
    accepted = [m for m in matches if m.accepted]
    tc.assertTrue(accepted, f"{where}: the match was never accepted")
    t_accept = accepted[0].header.stamp.to_sec()
    tc.assertTrue(states, f"{where}: no RotorState on /turbine_matching/rotor_state")
    for s in states:
        tc.assertEqual(s.header.frame_id, "turbine")
        tc.assertTrue(0 <= s.blade_azimuth_rad < PITCH, f"{where}: azimuth {s.blade_azimuth_rad}")
        tc.assertAlmostEqual(s.rpm, abs(s.angular_velocity_rad_s) * 60 / (2 * math.pi), places=9)
        tc.assertGreaterEqual(s.header.stamp.to_sec(), t_accept - 1.0,
                              f"{where}: RotorState before the match was accepted")
    stamps = [s.header.stamp.to_sec() for s in states]
    gaps = [b - a for a, b in zip(stamps, stamps[1:])]
    valid = [s for s in states if s.valid]
    tc.assertTrue(valid, f"{where}: no valid RotorState (last: rpm {states[-1].rpm:.3f}, "
                  f"std {states[-1].angular_velocity_std_rad_s:.5f} rad/s, "
                  f"{states[-1].blade_observations} sightings)")
    t_valid = valid[0].header.stamp.to_sec()
    worst_rpm = worst_az = 0.0
    for s in valid:
        t = s.header.stamp.to_sec()
        rpm_err = abs(s.angular_velocity_rad_s - w_true) * 60 / (2 * math.pi)
        az_err = math.degrees(blade_diff(s.blade_azimuth_rad, az0 + w_true * (t - start)))
        worst_rpm, worst_az = max(worst_rpm, rpm_err), max(worst_az, az_err)
    invalid_after = sum(1 for s in states if not s.valid and s.header.stamp.to_sec() > t_valid)
    summary = (f"[{where}] {len(states)} states ({len(valid)} valid, {invalid_after} invalid after the "
               f"first valid), accepted at {t_accept - start:.1f} s, first valid {t_valid - t_accept:.2f} s "
               f"later; worst |rpm error| {worst_rpm:.4f} (bar {rpm_bar:.3f}), worst azimuth error "
               f"{worst_az:.2f} deg (bar {AZ_ERR_DEG}); median/max interval "
               f"{statistics.median(gaps) if gaps else 0:.3f}/{max(gaps) if gaps else 0:.3f} s")
    rospy.loginfo(summary)
    print(summary)
    tc.assertLessEqual(t_valid - t_accept, FIRST_VALID_AFTER_ACCEPT_S, summary)
    tc.assertLessEqual(worst_rpm, rpm_bar, summary)
    tc.assertLessEqual(worst_az, AZ_ERR_DEG, summary)
    tc.assertTrue(gaps and statistics.median(gaps) <= 0.5, f"{where}: not published at >= 2 Hz: {summary}")
    # the RVIZ marker: three lines in the disc at the published azimuth (+120, +240 deg)
    tc.assertTrue(markers, f"{where}: no blade marker on /turbine_matching/rotor/blades_out")
    by_stamp = {s.header.stamp: s for s in states}
    tilt = math.radians(truth["rotor_tilt_deg"])
    hub = (truth["rotor_overhang"], 0.0, truth["hub_height"])
    checked = 0
    for m in markers:
        tc.assertEqual((m.header.frame_id, len(m.points)), ("turbine", 6))
        s = by_stamp.get(m.header.stamp)
        if s is None:
            continue
        for k in range(3):
            p = m.points[2 * k + 1]
            d = (p.x - hub[0], p.y - hub[1], p.z - hub[2])
            up = -math.sin(tilt) * d[0] + math.cos(tilt) * d[2]
            az = math.atan2(-d[1], up)  # about +x of the rotor from "up"
            tc.assertLess(blade_diff(az, s.blade_azimuth_rad), 1e-4)
            tc.assertLess(abs((az - s.blade_azimuth_rad - k * PITCH + math.pi) % (2 * math.pi) - math.pi), 1e-4)
        checked += 1
    tc.assertGreater(checked, 0, f"{where}: no blade marker matched a RotorState stamp")
