#!/usr/bin/env python3
"""rostest: a simulator bag through the matching pipeline, scored against the truth file.

accuracy mode: the TF world -> turbine must appear before the climb ends, every published TF must be
near the truth (no wrong TF ever), and the final one within 0.5 m horizontally and vertically and
2 deg in yaw (full circle: front and back are resolved) of the pose a perfect matcher sees through
the drifting odometry. Every TF is scored against that pose at its own stamp (the truth file's
turbine_pose_series: the nacelle may yaw during the flight; older truth files: the constant
turbine_pose_world_apparent). Each TF stamp is sent once (docs/CONTRACTS.md 8.2). No widening for
odometry drift: the matcher refines the pose on the recent points (the current odometry frame).
loop mode: the first 12 s are played twice; the jump back in time must reset the pipeline (no TF
from the first pass survives, the match is found again).
rotor:=true: the same play is also scored for /turbine_matching/rotor_state (rotor_checks.py,
issue 15's bars), so a scenario's bag is played once for both.
"""
import bisect
import math
import os
import subprocess
import sys
import time
import unittest

import rospy
import rostest
from tf2_msgs.msg import TFMessage
from turbine_matching.msg import RotorState, TurbineMatch
from visualization_msgs.msg import Marker

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from sim_bags import make_bag  # noqa: E402  (test/sim_bags.py, shared with the RVIZ test)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rotor_checks import check_rotor_state  # noqa: E402

WRONG_H_M, WRONG_YAW_DEG = 1.0, 5.0  # a TF this far off would send the UAV to the wrong place
FINAL_H_M, FINAL_V_M, FINAL_YAW_DEG = 0.5, 0.5, 2.0


def pose_at(truth, t):
    """The apparent turbine pose [x, y, z, yaw] at stamp t (linear interpolation of the series)."""
    rows = (truth.get("turbine_pose_series") or {}).get("apparent")
    if not rows:
        return truth["turbine_pose_world_apparent"]
    if t <= rows[0][0]:
        return rows[0][1:]
    if t >= rows[-1][0]:
        return rows[-1][1:]
    i = bisect.bisect_left([r[0] for r in rows], t)
    lo, hi = rows[i - 1], rows[i]
    a = (t - lo[0]) / (hi[0] - lo[0])
    out = [lo[k] + a * (hi[k] - lo[k]) for k in (1, 2, 3)]
    return out + [lo[4] + a * math.remainder(hi[4] - lo[4], 2 * math.pi)]


def errors(tf, truth_pose):
    x, y, z, yaw = truth_pose
    t = tf.transform.translation
    q = tf.transform.rotation
    est_yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
    dyaw = abs(math.remainder(est_yaw - yaw, 2 * math.pi))
    return math.hypot(t.x - x, t.y - y), abs(t.z - z), math.degrees(dyaw)


class CheckMatch(unittest.TestCase):
    """Plays the bag once (twice in loop mode) in setUpClass; each test scores what it published."""

    @classmethod
    def setUpClass(cls):
        cls.tfs = []  # (receive order) TransformStamped world -> turbine
        cls.matches, cls.states, cls.markers = [], [], []
        rospy.Subscriber("/tf", TFMessage, cls.on_tf, queue_size=100)
        rospy.Subscriber("/turbine_matching/matcher/match_out", TurbineMatch, cls.matches.append, queue_size=100)
        rospy.Subscriber("/turbine_matching/rotor_state", RotorState, cls.states.append, queue_size=1000)
        rospy.Subscriber("/turbine_matching/rotor/blades_out", Marker, cls.markers.append, queue_size=1000)
        cls.scenario = rospy.get_param("~scenario")
        cls.seed = int(rospy.get_param("~seed", 1))
        cls.mode = rospy.get_param("~mode", "accuracy")
        cls.bag, cls.truth = make_bag(cls.scenario, cls.seed)
        cls.where = f"scenario {cls.scenario} seed {cls.seed}"
        cls.play_errors = []
        if cls.mode == "loop":  # the first 12 s twice: the matches of the second pass are kept
            cls.play(["-u", "12"])
            cls.first_pass_tfs = len(cls.tfs)
            cls.matches.clear()
            cls.play(["-u", "12"])
        else:
            cls.play([])

    @classmethod
    def on_tf(cls, msg):
        for t in msg.transforms:
            if t.header.frame_id == "world" and t.child_frame_id == "turbine":
                cls.tfs.append(t)

    @classmethod
    def play(cls, extra):
        cmd = ["rosbag", "play", "--clock", "-q", "--delay=2", *extra, cls.bag]
        rospy.loginfo("playing: %s", " ".join(cmd))
        proc = subprocess.run(cmd, timeout=300, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        if proc.returncode != 0:
            cls.play_errors.append(f"{' '.join(cmd)} exited {proc.returncode}: {proc.stderr.decode()[-2000:]}")
        time.sleep(2.0)

    def test_match(self):
        self.assertEqual(self.play_errors, [])
        truth, where = self.truth, self.where
        if self.mode == "loop":
            first_pass = self.first_pass_tfs
            self.assertGreater(first_pass, 0, f"{where}: no TF in the first 12 s")
            self.assertTrue(self.matches, f"{where}: no match messages after the loop")
            self.assertFalse(self.matches[0].accepted,
                             f"{where}: the first evaluation after the jump back is still accepted (no reset)")
            self.assertLess(self.matches[0].scans_used, 30, f"{where}: the map was not cleared")
            self.assertTrue(any(m.accepted for m in self.matches), f"{where}: not found again after the reset")
            again = next(m for m in self.matches if m.accepted)
            print(f"FAULT bag loop: reset (first message after the jump: {self.matches[0].state_name}, "
                  f"{self.matches[0].scans_used} scans), accepted again at "
                  f"{again.header.stamp.to_sec() - truth['start_time']:.1f} s of the second pass")
            return
        self.assertTrue(self.tfs, f"{where}: no TF world -> turbine published; last status: "
                        + (self.matches[-1].status if self.matches else "no match message"))
        first = self.tfs[0].header.stamp.to_sec()
        self.assertLessEqual(first, truth["climb_end_time"],
                             f"{where}: TF first published at {first - truth['start_time']:.1f} s, after the climb "
                             f"ended at {truth['climb_end_time'] - truth['start_time']:.1f} s")
        stamps = [t.header.stamp.to_sec() for t in self.tfs]
        self.assertEqual(len(stamps), len(set(stamps)), f"{where}: a TF stamp was sent twice")
        self.assertEqual(stamps, sorted(stamps), f"{where}: TF stamps went back")
        worst_h = worst_yaw = 0.0
        for t in self.tfs:
            h, v, dyaw = errors(t, pose_at(truth, t.header.stamp.to_sec()))
            worst_h, worst_yaw = max(worst_h, h), max(worst_yaw, dyaw)
            at = t.header.stamp.to_sec() - truth["start_time"]
            self.assertLess(h, WRONG_H_M, f"{where}: wrong TF published at {at:.1f} s: {h:.2f} m off (bar {WRONG_H_M} m)")
            self.assertLess(dyaw, WRONG_YAW_DEG, f"{where}: wrong TF published at {at:.1f} s: yaw {dyaw:.1f} deg off "
                            f"(bar {WRONG_YAW_DEG} deg)")
        h, v, dyaw = errors(self.tfs[-1], pose_at(truth, self.tfs[-1].header.stamp.to_sec()))
        rospy.loginfo("%s: %d TFs, first at %.1f s, final errors %.3f m horizontal, %.3f m vertical, %.2f deg; "
                      "worst %.3f m / %.2f deg", where, len(self.tfs), first - truth["start_time"], h, v, dyaw,
                      worst_h, worst_yaw)
        print(f"[{where}] final error: {h:.3f} m horizontal, {v:.3f} m vertical, {dyaw:.2f} deg yaw; "
              f"first TF at {first - truth['start_time']:.1f} s (climb ends {truth['climb_end_time'] - truth['start_time']:.1f} s); "
              f"worst while published {worst_h:.3f} m / {worst_yaw:.2f} deg")
        # The plain bars in every scenario, strong drift included: the matcher follows the pose in
        # the current odometry frame (README "Odometry drift").
        self.assertLessEqual(h, FINAL_H_M, f"{where}: final horizontal error {h:.3f} m > {FINAL_H_M} m")
        self.assertLessEqual(v, FINAL_V_M, f"{where}: final vertical error {v:.3f} m > {FINAL_V_M} m")
        self.assertLessEqual(dyaw, FINAL_YAW_DEG, f"{where}: final yaw error {dyaw:.2f} deg > {FINAL_YAW_DEG} deg")


class CheckMatchAndRotor(CheckMatch):
    """rotor:=true: the same play also scores /turbine_matching/rotor_state (rotor_checks.py)."""

    def test_rotor_state(self):
        self.assertEqual(self.play_errors, [])
        check_rotor_state(self, self.truth, self.where, self.states, self.matches, self.markers)


if __name__ == "__main__":
    rospy.init_node("check_match")
    rotor = rospy.get_param("~rotor", False)
    rostest.rosrun("turbine_matching", "check_match", CheckMatchAndRotor if rotor else CheckMatch, sys.argv)
