#!/usr/bin/env python3
"""rostest (issue 12): a wrong lock forced by a fixture is dropped and the turbine re-acquired.

The bag (test/wrong_lock_bag.py on the test/scenarios/wrong_lock.yaml flight) shows only a decoy
(the turbine's returns turned 100 deg about the take-off point, 0.4 m noise) for the first
`switch_s`, then the real turbine and the decoy. Asserted through launch/matching.launch:
- the fixture worked: a TF was accepted on the decoy (within 2 m of it) before the switch;
- the wrong lock is dropped: a TurbineMatch in state LOST after the switch, while on the decoy;
- the TF is withdrawn: no TF stamped between that LOST and the next acceptance;
- re-acquired on the real turbine: every TF after the LOST within 1 m / 5 deg of the real turbine
  (truth at its stamp), the last within 0.5 m / 0.5 m / 2 deg, before the bag ends.
With the whole-map re-check switched off (`recheck_every_evaluations:=0`) the decoy stays locked
and this test fails (tried; see the README).
"""
import math
import os
import subprocess
import sys
import time
import unittest

import rospy
import rostest
from tf2_msgs.msg import TFMessage
from turbine_matching.msg import TurbineMatch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from sim_bags import make_bag  # noqa: E402
from wrong_lock_bag import decoy_pose, make_wrong_lock_bag  # noqa: E402
from check_match import errors, pose_at  # noqa: E402  (same directory)

LOST = 4
WRONG_H_M, WRONG_YAW_DEG = 1.0, 5.0
FINAL_H_M, FINAL_V_M, FINAL_YAW_DEG = 0.5, 0.5, 2.0


class CheckWrongLock(unittest.TestCase):
    def setUp(self):
        self.tfs = []
        self.matches = []
        rospy.Subscriber("/tf", TFMessage, self.on_tf, queue_size=100)
        rospy.Subscriber("/turbine_matching/matcher/match_out", TurbineMatch, self.matches.append,
                         queue_size=100)

    def on_tf(self, msg):
        for t in msg.transforms:
            if t.header.frame_id == "world" and t.child_frame_id == "turbine":
                self.tfs.append(t)

    def test_wrong_lock(self):
        seed = int(rospy.get_param("~seed", 1))
        switch_s = float(rospy.get_param("~switch_s", 12.0))
        angle = float(rospy.get_param("~decoy_angle_deg", 100.0))
        scenario = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenarios", "wrong_lock.yaml")
        base, truth = make_bag(scenario, seed)
        bag = make_wrong_lock_bag(base, truth, switch_s=switch_s, angle_deg=angle, noise_m=0.4, seed=seed)
        start = truth["start_time"]
        where = f"wrong_lock seed {seed} (decoy {angle:g} deg, real turbine from {switch_s:g} s)"
        cmd = ["rosbag", "play", "--clock", "-q", "--delay=2", bag]
        proc = subprocess.run(cmd, timeout=400, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        self.assertEqual(proc.returncode, 0, proc.stderr.decode()[-2000:])
        time.sleep(2.0)

        def rel(stamp):
            return stamp - start

        def off(tf, pose):
            return errors(tf, pose)

        def summary():
            return "; ".join(f"{rel(m.header.stamp.to_sec()):.0f}s {m.state_name}" for m in self.matches
                             if m.state_name) [-1500:]

        self.assertTrue(self.tfs, f"{where}: no TF at all; states: {summary()}")
        # 1. the fixture forced a wrong lock
        on_decoy = [t for t in self.tfs if rel(t.header.stamp.to_sec()) < switch_s
                    and off(t, decoy_pose(pose_at(truth, t.header.stamp.to_sec()), angle))[0] < 2.0]
        self.assertTrue(on_decoy, f"{where}: the fixture did not force a wrong lock (no TF on the decoy "
                        f"before {switch_s:g} s); states: {summary()}")
        locked_s = rel(on_decoy[0].header.stamp.to_sec())
        # 2. dropped: LOST after the switch
        lost = [m for m in self.matches if m.state == LOST and rel(m.header.stamp.to_sec()) >= switch_s]
        self.assertTrue(lost, f"{where}: the wrong lock (accepted at {locked_s:.1f} s) was never dropped: no LOST "
                        f"after {switch_s:g} s; states: {summary()}")
        lost_stamp = lost[0].header.stamp.to_sec()
        last_decoy = [t for t in self.tfs if t.header.stamp.to_sec() <= lost_stamp]
        self.assertTrue(last_decoy and off(last_decoy[-1], decoy_pose(pose_at(truth, last_decoy[-1].header.stamp.to_sec()),
                                                                      angle))[0] < 2.0,
                        f"{where}: the LOST at {rel(lost_stamp):.1f} s did not drop the decoy track")
        # 3. withdrawn until a new acceptance, 4. re-acquired on the real turbine
        again = [m for m in self.matches if m.accepted and m.header.stamp.to_sec() > lost_stamp]
        self.assertTrue(again, f"{where}: LOST at {rel(lost_stamp):.1f} s ({lost[0].status}), never re-acquired; "
                        f"states: {summary()}")
        reaccept = again[0].header.stamp.to_sec()
        gap = [t for t in self.tfs if lost_stamp < t.header.stamp.to_sec() < reaccept]
        self.assertFalse(gap, f"{where}: {len(gap)} TF(s) stamped between the LOST at {rel(lost_stamp):.1f} s and the "
                         f"re-acceptance at {rel(reaccept):.1f} s (the TF was not withdrawn)")
        after = [t for t in self.tfs if t.header.stamp.to_sec() > lost_stamp]
        self.assertTrue(after, f"{where}: accepted again at {rel(reaccept):.1f} s but no TF after the LOST")
        for t in after:
            h, v, dyaw = off(t, pose_at(truth, t.header.stamp.to_sec()))
            self.assertLess(h, WRONG_H_M, f"{where}: TF at {rel(t.header.stamp.to_sec()):.1f} s after the re-acquisition "
                            f"{h:.2f} m off the real turbine (bar {WRONG_H_M} m)")
            self.assertLess(dyaw, WRONG_YAW_DEG, f"{where}: TF at {rel(t.header.stamp.to_sec()):.1f} s yaw {dyaw:.1f} deg "
                            f"off the real turbine (bar {WRONG_YAW_DEG} deg)")
        h, v, dyaw = off(after[-1], pose_at(truth, after[-1].header.stamp.to_sec()))
        print(f"FAULT wrong lock [{where}]: decoy locked at {locked_s:.1f} s, LOST at {rel(lost_stamp):.1f} s "
              f"({lost[0].status}), re-acquired at {rel(reaccept):.1f} s, {len(after)} TFs on the turbine, final "
              f"error {h:.3f} m / {v:.3f} m / {dyaw:.2f} deg")
        self.assertLessEqual(h, FINAL_H_M, f"{where}: final horizontal error {h:.3f} m > {FINAL_H_M} m")
        self.assertLessEqual(v, FINAL_V_M, f"{where}: final vertical error {v:.3f} m > {FINAL_V_M} m")
        self.assertLessEqual(dyaw, FINAL_YAW_DEG, f"{where}: final yaw error {dyaw:.2f} deg > {FINAL_YAW_DEG} deg")


if __name__ == "__main__":
    rospy.init_node("check_wrong_lock")
    rostest.rosrun("turbine_matching", "check_wrong_lock", CheckWrongLock, sys.argv)
