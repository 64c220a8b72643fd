#!/usr/bin/env python3
"""rostest: trajectory_node survives simulated time jumping backwards (a bag loop, a simulator
restart) and forwards. After each jump the turbine TF moves and the node must publish a new
trajectory for the new pose: with rospy's plain Timer its thread dies on the backward jump
(ROSTimeMovedBackwardsException) and nothing is published any more."""
import os
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from trajectory_msgs.msg import MultiDOFJointTrajectory

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sim_clock import RosoutWatcher, SimClock, TfPublisher  # noqa: E402

import trajectory_gen as tg  # noqa: E402

NODE = "/trajectory_node"
POSE0 = (10.0, -5.0, 0.5, 0.3)
POSE1 = (14.0, -2.0, 0.5, 0.5)
POSE2 = (-6.0, 3.0, 0.0, -0.4)
WAIT_S = 60.0


class TestTimeJump(unittest.TestCase):
    def setUp(self):
        rospy.init_node("test_trajectory_time_jump")
        self.msgs = []
        self.cv = threading.Condition()
        self.sub = rospy.Subscriber("/tracker/input_trajectory", MultiDOFJointTrajectory, self.cb)
        self.rosout = RosoutWatcher(NODE)
        self.clock = SimClock(start_s=1000.0)
        self.tf = TfPublisher(self.clock, {("world", "turbine"): POSE0})

    def tearDown(self):
        self.clock.stop()

    def cb(self, msg):
        with self.cv:
            self.msgs.append(msg)
            self.cv.notify_all()

    def wait_for(self, n, what):
        with self.cv:
            ok = self.cv.wait_for(lambda: len(self.msgs) >= n, WAIT_S)
        self.assertTrue(ok, f"no {what} (trajectory #{n}) within {WAIT_S} s of wall time")
        return self.msgs[n - 1]

    def assert_at(self, msg, pose):
        turbine = tg.turbine_from_dict(rospy.get_param(NODE + "/turbine"))
        insp = tg.inspection_from_dict(rospy.get_param(NODE + "/inspection"))
        exp = tg.transformed(tg.generate(turbine, insp), tg.pose4_to_matrix(*pose))
        pos = np.array([[p.transforms[0].translation.x, p.transforms[0].translation.y,
                         p.transforms[0].translation.z] for p in msg.points])
        np.testing.assert_allclose(pos, exp.pos, atol=1e-6)

    def test_survives_backward_and_forward_jumps(self):
        self.assert_at(self.wait_for(1, "first trajectory"), POSE0)
        stamp0 = self.msgs[0].header.stamp.to_sec()
        self.assertGreaterEqual(stamp0, 1000.0)

        # Bag loop: time goes back by ~900 s; then the turbine TF moves.
        self.clock.jump_to(100.0)
        self.assertTrue(self.rosout.wait_for("ROS time moved backwards", WAIT_S),
                        "the node did not report the backward time jump")
        t_move = time.time()
        self.tf.poses[("world", "turbine")] = POSE1
        msg = self.wait_for(2, "trajectory after the backward jump and a TF move")
        rospy.loginfo("FAULT time jump back: new trajectory %.2f s (wall) after the TF moved",
                      time.time() - t_move)
        self.assert_at(msg, POSE1)
        self.assertLess(msg.header.stamp.to_sec(), stamp0, "stamped with the old clock")

        # Forward jump by ~5000 s; then the turbine TF moves again.
        self.clock.jump_to(5000.0)
        time.sleep(0.5)
        t_move = time.time()
        self.tf.poses[("world", "turbine")] = POSE2
        msg = self.wait_for(3, "trajectory after the forward jump and a TF move")
        rospy.loginfo("FAULT time jump forward: new trajectory %.2f s (wall) after the TF moved",
                      time.time() - t_move)
        self.assert_at(msg, POSE2)
        self.assertGreaterEqual(msg.header.stamp.to_sec(), 5000.0)


if __name__ == "__main__":
    rostest.rosrun("trajectory_gen", "trajectory_node_time_jump", TestTimeJump)
