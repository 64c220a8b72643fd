#!/usr/bin/env python3
"""rostest: launch/drone.launch ns:=red odom_topic:=/red/odometry on a bag with namespaced frames
(red/map, red/base_link, red/os_sensor -> red/os_lidar) and nav_msgs/Odometry instead of TF.
The TF red/map -> red/base_link must be broadcast from the odometry topic with the messages'
stamps, and the TF red/map -> red/turbine must come before the climb ends, within the accuracy
bars of the matching rostests; no un-namespaced world/turbine frame may appear."""
import os
import subprocess
import sys
import time
import unittest

import rospy
import rostest
from tf2_msgs.msg import TFMessage

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, HERE)
from sim_bags import make_bag  # noqa: E402
from check_match import errors, WRONG_H_M, WRONG_YAW_DEG, FINAL_H_M, FINAL_V_M, FINAL_YAW_DEG  # noqa: E402


class CheckDroneNs(unittest.TestCase):
    def setUp(self):
        self.turbine, self.odom, self.plain = [], [], []
        rospy.Subscriber("/tf", TFMessage, self.on_tf, queue_size=200)

    def on_tf(self, msg):
        for t in msg.transforms:
            pair = (t.header.frame_id, t.child_frame_id)
            if pair == ("red/map", "red/turbine"):
                self.turbine.append(t)
            elif pair == ("red/map", "red/base_link"):
                self.odom.append(t)
            elif "world" in pair or "turbine" in pair or "base_link" in pair:
                self.plain.append(pair)

    def test_namespaced_frames_and_odometry_topic(self):
        seed = int(rospy.get_param("~seed", 1))
        bag, truth = make_bag("profile_ouster_ros_yaw", seed, 16.0,
                              ("--frame-prefix", "red/", "--odometry-topic", "/red/odometry"))
        self.assertEqual((truth["odom_frame"], truth["base_frame"], truth["sensor_frame"]),
                         ("red/map", "red/base_link", "red/os_lidar"))
        cmd = ["rosbag", "play", "--clock", "-q", "--delay=2", bag]
        proc = subprocess.run(cmd, timeout=240, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        self.assertEqual(proc.returncode, 0, proc.stderr.decode()[-2000:])
        time.sleep(2.0)
        where = f"drone.launch ns:=red seed {seed}"
        self.assertGreater(len(self.odom), 700, f"{where}: odometry_to_tf broadcast too little")
        stamps = [t.header.stamp.to_sec() for t in self.odom]
        self.assertTrue(all(b > a for a, b in zip(stamps, stamps[1:])), "odometry TF stamps not increasing")
        self.assertAlmostEqual(stamps[0], truth["start_time"], delta=0.05)  # the message stamps
        self.assertFalse(self.plain, f"{where}: un-namespaced frames on /tf: {set(self.plain)}")
        self.assertTrue(self.turbine, f"{where}: no TF red/map -> red/turbine")
        first = self.turbine[0].header.stamp.to_sec()
        self.assertLessEqual(first, truth["climb_end_time"])
        apparent = truth["turbine_pose_world_apparent"]
        for t in self.turbine:
            h, v, dyaw = errors(t, apparent)
            self.assertLess(h, WRONG_H_M)
            self.assertLess(dyaw, WRONG_YAW_DEG)
        h, v, dyaw = errors(self.turbine[-1], apparent)
        print(f"[{where}] final error: {h:.3f} m horizontal, {v:.3f} m vertical, {dyaw:.2f} deg; "
              f"first TF at {first - truth['start_time']:.1f} s")
        self.assertLessEqual(h, FINAL_H_M)
        self.assertLessEqual(v, FINAL_V_M)
        self.assertLessEqual(dyaw, FINAL_YAW_DEG)


if __name__ == "__main__":
    rospy.init_node("check_drone_ns")
    rostest.rosrun("turbine_matching", "check_drone_ns", CheckDroneNs, sys.argv)
