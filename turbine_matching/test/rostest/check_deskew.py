#!/usr/bin/env python3
"""rostest: de-skew for one LiDAR driver profile (issue 16, docs/CONTRACTS.md 8.3).

Bags (the first 16 s of the climb): profile_<driver>_yaw (the UAV turns at 40 deg/s during the climb) and
profile_<driver> (still UAV, same flight otherwise), both in the driver's exact layout.
1. Side by side, offline (match_bag --map-only with config/matching.yaml, the launch defaults): the
   accumulated tower's circle-fit RMS of the turning UAV stays within the still UAV's
   (<= 1.3 x + 0.02 m), and with de-skew switched off it is visibly worse (>= 2 x de-skewed).
2. Live: the turning bag through launch/matching.launch with its default arguments: the TF
   world -> turbine is published before the climb ends, never wrong, and the final one within the
   accuracy bars of the other matching rostests.
"""
import os
import subprocess
import sys
import time
import unittest

import rospkg
import rospy
import rostest
from tf2_msgs.msg import TFMessage

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, HERE)
from sim_bags import make_bag  # noqa: E402
from check_match import errors, WRONG_H_M, WRONG_YAW_DEG, FINAL_H_M, FINAL_V_M, FINAL_YAW_DEG  # noqa: E402

BAG_S = 16.0  # s: hold 1 s + the first 15 s of the climb (CI time); the TF must come within it


def match_bag(bag, *args):
    pkg = rospkg.RosPack().get_path("turbine_matching")
    cmd = ["rosrun", "turbine_matching", "match_bag", "--bag", bag, "--config",
           os.path.join(pkg, "config", "matching.yaml"), *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if proc.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed: {proc.stderr[-2000:]}")
    return {k: v for k, _, v in (line.partition(": ") for line in proc.stdout.splitlines())}


class CheckDeskew(unittest.TestCase):
    def setUp(self):
        self.tfs = []
        rospy.Subscriber("/tf", TFMessage, self.on_tf, queue_size=100)

    def on_tf(self, msg):
        for t in msg.transforms:
            if t.header.frame_id == "world" and t.child_frame_id == "turbine":
                self.tfs.append(t)

    def test_deskew(self):
        driver = rospy.get_param("~driver")
        seed = int(rospy.get_param("~seed", 1))
        where = f"profile {driver} seed {seed}"
        yaw_bag, truth = make_bag(f"profile_{driver}_yaw", seed, BAG_S)
        still_bag, _ = make_bag(f"profile_{driver}", seed, BAG_S)
        self.assertEqual(truth["lidar_driver"], driver)

        # ---- 1. side by side (offline, the same core and config as the nodelets)
        still = match_bag(still_bag, "--map-only")
        turning = match_bag(yaw_bag, "--map-only")
        smeared = match_bag(yaw_bag, "--map-only", "--no-deskew")
        rms = {k: float(r["tower_fit_rms_m"]) for k, r in
               (("still", still), ("turning", turning), ("turning_no_deskew", smeared))}
        print(f"[{where}] tower circle-fit RMS: still {rms['still']:.3f} m ({still['tower_fit_points']} "
              f"points), turning {rms['turning']:.3f} m ({turning['tower_fit_points']}), turning without "
              f"de-skew {rms['turning_no_deskew']:.3f} m ({smeared['tower_fit_points']}); point times "
              f"{turning['point_time_field']}, {turning['point_times_out_of_scan']} out of the scan")
        for r in (still, turning):
            self.assertEqual(int(r["point_times_out_of_scan"]), 0, f"{where}: {r}")
            self.assertEqual(int(r["clouds_rejected"]), 0, f"{where}: {r}")
            self.assertEqual(int(r["scans_not_deskewed"]), 0, f"{where}: {r}")
            self.assertGreater(int(r["tower_fit_points"]), 100, f"{where}: too few tower points")
        self.assertLessEqual(rms["turning"], 1.3 * rms["still"] + 0.02,
                             f"{where}: de-skewed turning UAV's tower {rms}")
        self.assertGreaterEqual(rms["turning_no_deskew"], 2.0 * rms["turning"],
                                f"{where}: de-skew makes no visible difference {rms}")

        # ---- 2. live, launch/matching.launch defaults
        cmd = ["rosbag", "play", "--clock", "-q", "--delay=2", yaw_bag]
        proc = subprocess.run(cmd, timeout=300, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        self.assertEqual(proc.returncode, 0, proc.stderr.decode()[-2000:])
        time.sleep(2.0)
        self.assertTrue(self.tfs, f"{where}: no TF world -> turbine published")
        apparent = truth["turbine_pose_world_apparent"]
        first = self.tfs[0].header.stamp.to_sec()
        self.assertLessEqual(first, truth["climb_end_time"], f"{where}: TF only after the climb")
        for t in self.tfs:
            h, v, dyaw = errors(t, apparent)
            self.assertLess(h, WRONG_H_M, f"{where}: wrong TF {h:.2f} m off")
            self.assertLess(dyaw, WRONG_YAW_DEG, f"{where}: wrong TF yaw {dyaw:.1f} deg off")
        h, v, dyaw = errors(self.tfs[-1], apparent)
        print(f"[{where}] live final error (turning UAV): {h:.3f} m horizontal, {v:.3f} m vertical, "
              f"{dyaw:.2f} deg yaw; first TF at {first - truth['start_time']:.1f} s")
        self.assertLessEqual(h, FINAL_H_M, f"{where}: horizontal error {h:.3f} m")
        self.assertLessEqual(v, FINAL_V_M, f"{where}: vertical error {v:.3f} m")
        self.assertLessEqual(dyaw, FINAL_YAW_DEG, f"{where}: yaw error {dyaw:.2f} deg")


if __name__ == "__main__":
    rospy.init_node("check_deskew")
    rostest.rosrun("turbine_matching", "check_deskew", CheckDeskew, sys.argv)
