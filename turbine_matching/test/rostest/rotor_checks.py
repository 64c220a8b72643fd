#!/usr/bin/env python3
"""rostest: a simulator bag through launch/matching.launch; /turbine_matching/rotor_state is scored
against the truth file's rotor (RotorState convention: rotor_angular_velocity_rad_s,
blade_azimuth_at_start_rad). Issue 15's bars: the first valid state within 10 s (bag time) of the
first accepted match; every valid state after it within max(1 % of the true rpm, 0.1 rpm) and 5 deg
of blade azimuth (a stopped rotor: < 0.2 rpm); published at >= 2 Hz once accepted; the fields as
the message defines them (frame, ranges, rpm = |omega|).
"""
import math
import os
import statistics
import subprocess
import sys
import time
import unittest

import rospy
import rostest
from turbine_matching.msg import RotorState, TurbineMatch
from visualization_msgs.msg import Marker

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from sim_bags import make_bag  # noqa: E402

PITCH = 2 * math.pi / 3
FIRST_VALID_AFTER_ACCEPT_S, AZ_ERR_DEG = 10.0, 5.0


def blade_diff(a, b):
    d = (a - b) % PITCH
    return min(d, PITCH - d)


class CheckRotor(unittest.TestCase):
    def setUp(self):
        self.states, self.matches, self.markers = [], [], []
        rospy.Subscriber("/turbine_matching/rotor/blades_out", Marker, self.markers.append, queue_size=1000)
        rospy.Subscriber("/turbine_matching/rotor_state", RotorState, self.states.append, queue_size=1000)
        rospy.Subscriber("/turbine_matching/matcher/match_out", TurbineMatch, self.matches.append,
                         queue_size=100)

    def test_rotor_state(self):
        scenario = rospy.get_param("~scenario")
        seed = int(rospy.get_param("~seed", 1))
        bag, truth = make_bag(scenario, seed)
        where = f"scenario {scenario} seed {seed}"
        cmd = ["rosbag", "play", "--clock", "-q", "--delay=2", bag]
        proc = subprocess.run(cmd, timeout=300, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        self.assertEqual(proc.returncode, 0, proc.stderr.decode()[-2000:])
        time.sleep(2.0)
        start = truth["start_time"]
        w_true = truth["rotor_angular_velocity_rad_s"]
        az0 = truth["blade_azimuth_at_start_rad"]
        true_rpm = abs(w_true) * 60 / (2 * math.pi)
        rpm_bar = max(0.01 * true_rpm, 0.1) if true_rpm > 0 else 0.2
        # the matcher's state changes (a LOST resets the rotor stage): said in every failure message
        changes, last = [], None
        for m in self.matches:
            if m.state_name != last:
                changes.append(f"{m.header.stamp.to_sec() - truth['start_time']:.1f} s {m.state_name}"
                               + (f" ({m.status[:80]})" if m.state_name == "LOST" else ""))
                last = m.state_name
        where += "; matcher states: " + ", ".join(changes[:12]) + (" ..." if len(changes) > 12 else "")
        accepted = [m for m in self.matches if m.accepted]
        self.assertTrue(accepted, f"{where}: the match was never accepted")
        t_accept = accepted[0].header.stamp.to_sec()
        self.assertTrue(self.states, f"{where}: no RotorState on /turbine_matching/rotor_state")
        for s in self.states:
            self.assertEqual(s.header.frame_id, "turbine")
            self.assertTrue(0 <= s.blade_azimuth_rad < PITCH, f"{where}: azimuth {s.blade_azimuth_rad}")
            self.assertAlmostEqual(s.rpm, abs(s.angular_velocity_rad_s) * 60 / (2 * math.pi), places=9)
            self.assertGreaterEqual(s.header.stamp.to_sec(), t_accept - 1.0,
                                    f"{where}: RotorState before the match was accepted")
        stamps = [s.header.stamp.to_sec() for s in self.states]
        gaps = [b - a for a, b in zip(stamps, stamps[1:])]
        valid = [s for s in self.states if s.valid]
        self.assertTrue(valid, f"{where}: no valid RotorState (last: rpm {self.states[-1].rpm:.3f}, "
                        f"std {self.states[-1].angular_velocity_std_rad_s:.5f} rad/s, "
                        f"{self.states[-1].blade_observations} sightings)")
        t_valid = valid[0].header.stamp.to_sec()
        worst_rpm = worst_az = 0.0
        for s in valid:
            t = s.header.stamp.to_sec()
            rpm_err = abs(s.angular_velocity_rad_s - w_true) * 60 / (2 * math.pi)
            az_err = math.degrees(blade_diff(s.blade_azimuth_rad, az0 + w_true * (t - start)))
            worst_rpm, worst_az = max(worst_rpm, rpm_err), max(worst_az, az_err)
        invalid_after = sum(1 for s in self.states if not s.valid and s.header.stamp.to_sec() > t_valid)
        summary = (f"[{where}] {len(self.states)} states ({len(valid)} valid, {invalid_after} invalid after the "
                   f"first valid), accepted at {t_accept - start:.1f} s, first valid {t_valid - t_accept:.2f} s "
                   f"later; worst |rpm error| {worst_rpm:.4f} (bar {rpm_bar:.3f}), worst azimuth error "
                   f"{worst_az:.2f} deg (bar {AZ_ERR_DEG}); median/max interval "
                   f"{statistics.median(gaps) if gaps else 0:.3f}/{max(gaps) if gaps else 0:.3f} s")
        rospy.loginfo(summary)
        print(summary)
        self.assertLessEqual(t_valid - t_accept, FIRST_VALID_AFTER_ACCEPT_S, summary)
        self.assertLessEqual(worst_rpm, rpm_bar, summary)
        self.assertLessEqual(worst_az, AZ_ERR_DEG, summary)
        self.assertTrue(gaps and statistics.median(gaps) <= 0.5, f"{where}: not published at >= 2 Hz: {summary}")
        # the RVIZ marker: three lines in the disc at the published azimuth (+120, +240 deg)
        self.assertTrue(self.markers, f"{where}: no blade marker on /turbine_matching/rotor/blades_out")
        by_stamp = {s.header.stamp: s for s in self.states}
        tilt = math.radians(truth["rotor_tilt_deg"])
        hub = (truth["rotor_overhang"], 0.0, truth["hub_height"])
        checked = 0
        for m in self.markers:
            self.assertEqual((m.header.frame_id, len(m.points)), ("turbine", 6))
            s = by_stamp.get(m.header.stamp)
            if s is None:
                continue
            for k in range(3):
                p = m.points[2 * k + 1]
                d = (p.x - hub[0], p.y - hub[1], p.z - hub[2])
                up = -math.sin(tilt) * d[0] + math.cos(tilt) * d[2]
                az = math.atan2(-d[1], up)  # about +x of the rotor from "up"
                self.assertLess(blade_diff(az, s.blade_azimuth_rad), 1e-4)
                self.assertLess(abs((az - s.blade_azimuth_rad - k * PITCH + math.pi) % (2 * math.pi) - math.pi), 1e-4)
            checked += 1
        self.assertGreater(checked, 0, f"{where}: no blade marker matched a RotorState stamp")


if __name__ == "__main__":
    rospy.init_node("check_rotor")
    rostest.rosrun("turbine_matching", "check_rotor", CheckRotor, sys.argv)
