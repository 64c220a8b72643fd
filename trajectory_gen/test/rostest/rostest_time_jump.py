#!/usr/bin/env python3
"""rostest: trajectory_node survives simulated time jumping backwards (a bag loop, a simulator
restart) and forwards. After each jump the turbine TF moves and the node must publish a new
trajectory for the new pose: with rospy's plain Timer its thread dies on the backward jump
(ROSTimeMovedBackwardsException) and nothing is published any more.

This test node is the trusted turbine publisher (docs/CONTRACTS.md 8.2): with the TF it publishes
an accepted TurbineMatch stamped with the simulated clock, and the UAV's world -> base_link. At a
jump the node may hold (the evidence belongs to the other timeline) until fresh evidence arrives;
the trajectories after the moves are re-planned from the UAV's position (trajectory_gen.replan)."""
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from trajectory_msgs.msg import MultiDOFJointTrajectory
from turbine_matching.msg import TurbineMatch

from param_loader.sim_clock import RosoutWatcher, SimClock, TfPublisher  # the fixture, shared

import trajectory_gen as tg  # noqa: E402

NODE = "/trajectory_node"
POSE0 = (10.0, -5.0, 0.5, 0.3)
POSE1 = (14.0, -2.0, 0.5, 0.5)
POSE2 = (16.0, -1.0, 0.5, 0.6)
WAIT_S = 60.0


class TestTimeJump(unittest.TestCase):
    def setUp(self):
        rospy.init_node("test_trajectory_time_jump")
        self.msgs = []
        self.cv = threading.Condition()
        self.sub = rospy.Subscriber("/tracker/input_trajectory", MultiDOFJointTrajectory, self.cb)
        self.rosout = RosoutWatcher(NODE)
        self.clock = SimClock(start_s=1000.0)
        self.start = self.expected(POSE0).pos[0]  # the UAV waits at the plan's first point
        self.tf = TfPublisher(self.clock, {("world", "turbine"): POSE0,
                                           ("world", "base_link"): tuple(self.start) + (0.0,)})
        self.match_pub = rospy.Publisher("/test_match", TurbineMatch, queue_size=5)
        self.n_tick = 0
        self.clock.on_tick(self.publish_match)

    def publish_match(self, stamp):
        self.n_tick += 1
        if self.n_tick % 10 == 0:  # with the TF (TfPublisher's every=10)
            self.match_pub.publish(TurbineMatch(accepted=True, state=TurbineMatch.TRACKING,
                                                state_name="TRACKING", evidence_stamp=stamp))

    @staticmethod
    def expected(pose, old=None, uav=None):
        turbine = tg.turbine_from_dict(rospy.get_param(NODE + "/turbine"))
        insp = tg.inspection_from_dict(rospy.get_param(NODE + "/inspection"))
        if old is None:
            return tg.transformed(tg.generate(turbine, insp), tg.pose4_to_matrix(*pose))
        return tg.replan(turbine, insp, tg.pose4_to_matrix(*pose), tg.pose4_to_matrix(*old),
                         uav, ()).trajectory

    def tearDown(self):
        self.clock.stop()

    def cb(self, msg):
        with self.cv:
            self.msgs.append(msg)
            self.cv.notify_all()

    @staticmethod
    def positions(msg):
        return np.array([[p.transforms[0].translation.x, p.transforms[0].translation.y,
                          p.transforms[0].translation.z] for p in msg.points])

    def wait_for(self, exp, what, first=0):
        """The first trajectory from index `first` on equal to `exp` (holds and intermediate
        re-plans are skipped)."""
        def found():
            return next((m for m in self.msgs[first:] if len(m.points) == len(exp.t) and
                         np.allclose(self.positions(m), exp.pos, atol=1e-6)), None)
        with self.cv:
            ok = self.cv.wait_for(lambda: found() is not None, WAIT_S)
            n = len(self.msgs)
        self.assertTrue(ok, f"no {what} within {WAIT_S} s of wall time ({n - first} other "
                        "messages)")
        return found()

    def test_survives_backward_and_forward_jumps(self):
        self.wait_for(self.expected(POSE0), "first trajectory")
        stamp0 = self.msgs[0].header.stamp.to_sec()
        self.assertGreaterEqual(stamp0, 1000.0)

        # Bag loop: time goes back by ~900 s; then the turbine TF moves.
        self.clock.jump_to(100.0)
        self.assertTrue(self.rosout.wait_for("ROS time moved backwards", WAIT_S),
                        "the node did not report the backward time jump")
        t_move = time.time()
        n = len(self.msgs)
        self.tf.poses[("world", "turbine")] = POSE1
        msg = self.wait_for(self.expected(POSE1, POSE0, self.start),
                            "trajectory after the backward jump and a TF move", n)
        rospy.loginfo("FAULT time jump back: new trajectory %.2f s (wall) after the TF moved",
                      time.time() - t_move)
        self.assertLess(msg.header.stamp.to_sec(), stamp0, "stamped with the old clock")

        # Forward jump by ~5000 s; then the turbine TF moves again.
        self.clock.jump_to(5000.0)
        time.sleep(0.5)
        t_move = time.time()
        n = len(self.msgs)
        self.tf.poses[("world", "turbine")] = POSE2
        msg = self.wait_for(self.expected(POSE2, POSE1, self.start),
                            "trajectory after the forward jump and a TF move", n)
        rospy.loginfo("FAULT time jump forward: new trajectory %.2f s (wall) after the TF moved",
                      time.time() - t_move)
        self.assertGreaterEqual(msg.header.stamp.to_sec(), 5000.0)


if __name__ == "__main__":
    rostest.rosrun("trajectory_gen", "trajectory_node_time_jump", TestTimeJump)
