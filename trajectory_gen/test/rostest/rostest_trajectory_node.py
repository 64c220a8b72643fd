#!/usr/bin/env python3
"""rostest: trajectory_node against the core, its service, a TF move (re-planned from the UAV's
position) and the guards of docs/CONTRACTS.md 8.2: stale evidence and an unaccepted match give a
hold (measured), a second world -> turbine publisher is refused.

matcher_fixture.py (its own process) is the trusted `turbine_publisher` (see the .test): the
TurbineMatch on /test_match, world -> turbine stamped with the evidence stamp, world -> base_link
(the UAV); this test steers it.
"""
import json
import os
import subprocess
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from nav_msgs.msg import Path
from std_msgs.msg import String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory
from turbine_matching.msg import TurbineMatch
from visualization_msgs.msg import MarkerArray

import trajectory_gen as tg
from trajectory_gen import csv_io
from trajectory_gen.geometry import TurbineGeometry

NODE = "/trajectory_node"
POSE0 = (10.0, -5.0, 0.5, 0.3)
POSE1 = (14.0, -2.0, 0.5, 0.5)
WAIT_S = 60.0


class Fixture:
    """Controls matcher_fixture.py (the trusted publisher, its own process)."""

    def __init__(self):
        self.pub = rospy.Publisher("/matcher_fixture/control_in", String, queue_size=10,
                                   latch=True)
        self.match = None
        self.sub = rospy.Subscriber("/test_match", TurbineMatch, self.on_match)

    def on_match(self, msg):
        self.match = msg

    def set(self, **kw):
        self.pub.publish(String(json.dumps({k: list(v) if isinstance(v, (tuple, np.ndarray))
                                            else v for k, v in kw.items()})))


class Collector:
    def __init__(self, topic, mtype):
        self.msgs = []  # (message, receipt ROS time s)
        self.cv = threading.Condition()
        self.sub = rospy.Subscriber(topic, mtype, self.cb)

    def cb(self, msg):
        with self.cv:
            self.msgs.append((msg, rospy.Time.now().to_sec()))
            self.cv.notify_all()

    def wait_for(self, n, what, timeout=WAIT_S):
        with self.cv:
            ok = self.cv.wait_for(lambda: len(self.msgs) >= n or rospy.is_shutdown(), timeout)
        assert ok and len(self.msgs) >= n, f"no {what} message #{n} within {timeout} s"
        return self.msgs[n - 1][0]

    def count(self):
        with self.cv:
            return len(self.msgs)


def params():
    return (tg.turbine_from_dict(rospy.get_param(NODE + "/turbine")),
            tg.inspection_from_dict(rospy.get_param(NODE + "/inspection")))


def expected(pose):
    return tg.transformed(tg.generate(*params()), tg.pose4_to_matrix(*pose))


def expected_replan(pose_new, pose_old, uav, done=()):
    r = tg.replan(*params(), tg.pose4_to_matrix(*pose_new), tg.pose4_to_matrix(*pose_old),
                  np.array(uav), done)
    return r.trajectory


def positions(msg):
    return np.array([[p.transforms[0].translation.x, p.transforms[0].translation.y,
                      p.transforms[0].translation.z] for p in msg.points])


class TestTrajectoryNode(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_trajectory_node")
        cls.max_age = rospy.get_param(NODE + "/max_turbine_age_s")
        cls.traj = Collector("/tracker/input_trajectory", MultiDOFJointTrajectory)
        cls.path = Collector(NODE + "/path_out", Path)
        cls.markers = Collector(NODE + "/markers_out", MarkerArray)
        # the UAV waits at the first point of the plan
        cls.start = expected(POSE0).pos[0]
        cls.fx = Fixture()
        cls.fx.set(uav=tuple(cls.start))

    def check_positions(self, msg, exp):
        self.assertEqual(msg.header.frame_id, "world")
        self.assertEqual(msg.joint_names, ["base_link"])
        self.assertEqual(len(msg.points), len(exp.t))
        np.testing.assert_allclose(positions(msg), exp.pos, atol=1e-6)
        t = np.array([p.time_from_start.to_sec() for p in msg.points])
        np.testing.assert_allclose(t, exp.t, atol=1e-6)

    def check_against_core(self, msg, pose):
        exp = expected(pose)
        self.check_positions(msg, exp)
        q = np.array([[p.transforms[0].rotation.x, p.transforms[0].rotation.y,
                       p.transforms[0].rotation.z, p.transforms[0].rotation.w]
                      for p in msg.points])
        # same rotation: q and -q are equal
        dots = np.abs(np.sum(q * exp.quat, axis=1))
        np.testing.assert_allclose(dots, 1.0, atol=1e-6)
        v = np.array([[p.velocities[0].linear.x, p.velocities[0].linear.y,
                       p.velocities[0].linear.z] for p in msg.points])
        np.testing.assert_allclose(v, exp.vel, atol=1e-6)

    def check_hold(self, msg, uav):
        self.assertEqual(len(msg.points), 1, "a hold is one point")
        np.testing.assert_allclose(positions(msg)[0], uav, atol=1e-6)
        v = msg.points[0].velocities[0].linear
        self.assertEqual((v.x, v.y, v.z), (0.0, 0.0, 0.0))

    def no_new_trajectory(self, n, seconds):
        time.sleep(seconds)
        self.assertEqual(self.traj.count(), n, "a trajectory was published while refused")

    def test_1_published_matches_core(self):
        msg = self.traj.wait_for(1, "trajectory")
        self.check_against_core(msg, POSE0)
        path = self.path.wait_for(1, "path")
        self.assertEqual(path.header.frame_id, "world")
        self.assertEqual(len(path.poses), len(msg.points))
        markers = self.markers.wait_for(1, "markers")
        ns = {m.ns for m in markers.markers}
        self.assertTrue({"stations", "gimbal", "model", "keep_out"} <= ns, ns)
        n_gimbal = sum(1 for m in markers.markers if m.ns == "gimbal")
        self.assertEqual(n_gimbal, len(expected(POSE0).stations))
        # the disc marker sits on the hub in world, its z axis along the tilted rotor axis
        turbine = params()[0]
        g = TurbineGeometry(turbine)
        T = tg.pose4_to_matrix(*POSE0)
        disc = [m for m in markers.markers if m.ns == "model" and m.type == m.CYLINDER][0]
        p = disc.pose.position
        np.testing.assert_allclose([p.x, p.y, p.z], T[:3, :3] @ g.hub_centre + T[:3, 3], atol=1e-6)
        o = disc.pose.orientation
        np.testing.assert_allclose(tg.quat_to_matrix(o.x, o.y, o.z, o.w)[:, 2], T[:3, :3] @ g.axis,
                                   atol=1e-6)
        self.assertAlmostEqual(disc.scale.x, 2 * turbine.rotor_radius)
        self.assertAlmostEqual(disc.scale.z, turbine.rotor_width)
        csv = os.path.join(rospy.get_param(NODE + "/output_dir"), "trajectory_world.csv")
        self.assertTrue(os.path.exists(csv))
        cols = csv_io.read_csv(csv)
        np.testing.assert_allclose(np.stack([cols["t_x"], cols["t_y"], cols["t_z"]], axis=1),
                                   positions(msg), atol=1e-3)

    def test_2_regenerate_service_replans_from_the_uav(self):
        self.traj.wait_for(1, "trajectory")
        n = self.traj.count()
        rospy.wait_for_service(NODE + "/regenerate", WAIT_S)
        resp = rospy.ServiceProxy(NODE + "/regenerate", Trigger)()
        self.assertTrue(resp.success, resp.message)
        self.assertIn("re-planned from the UAV", resp.message)
        msg = self.traj.wait_for(n + 1, "regenerated trajectory")
        self.check_positions(msg, expected_replan(POSE0, POSE0, self.start))

    def test_3_tf_move_replans_from_the_uav(self):
        self.traj.wait_for(1, "trajectory")
        n = self.traj.count()
        self.fx.set(pose=POSE1)
        msg = self.traj.wait_for(n + 1, "trajectory after the TF move")
        # from where the UAV is, not from the first point of the plan at the new pose
        self.check_positions(msg, expected_replan(POSE1, POSE0, self.start))
        self.assertGreater(np.linalg.norm(positions(msg)[0] - expected(POSE1).pos[0]), 1.0)

    def test_4_regenerate_rejects_infeasible_parameters(self):
        self.traj.wait_for(1, "trajectory")
        n = self.traj.count()
        key = NODE + "/inspection/min_altitude"
        old = rospy.get_param(key)
        rospy.set_param(key, 40.0)  # the lower line (z = 26.3 m) is then below min_altitude
        try:
            resp = rospy.ServiceProxy(NODE + "/regenerate", Trigger)()
        finally:
            rospy.set_param(key, old)
        self.assertFalse(resp.success)
        self.assertIn("lower inspection line", resp.message)
        self.assertEqual(self.traj.count(), n, "a trajectory was published after a rejection")
        # and the node still works with the restored parameters
        self.assertTrue(rospy.ServiceProxy(NODE + "/regenerate", Trigger)().success)
        self.check_positions(self.traj.wait_for(n + 1, "trajectory after restore"),
                             expected_replan(POSE1, POSE1, self.start))

    def test_5_stale_evidence_holds_then_resumes_from_the_uav(self):
        self.traj.wait_for(1, "trajectory")
        uav = self.start + np.array([0.0, 0.0, 2.0])  # the UAV has moved a little
        self.fx.set(uav=tuple(uav))
        time.sleep(0.5)
        n = self.traj.count()
        self.fx.set(frozen=True)  # the LiDAR stops: STALE, evidence ageing, no new TF
        msg = self.traj.wait_for(n + 1, "hold after stale evidence")
        t_hold = self.traj.msgs[n][1]
        self.check_hold(msg, uav)
        frozen = self.fx.match.evidence_stamp  # the last evidence, repeated since the freeze
        self.assertEqual(self.fx.match.state, TurbineMatch.STALE)
        age_at_hold = t_hold - frozen.to_sec()
        print(f"FAULT stale: hold {age_at_hold:.3f} s after the last evidence "
              f"(max_turbine_age_s {self.max_age} s): {age_at_hold - self.max_age:.3f} s after "
              "the limit")
        self.assertGreaterEqual(age_at_hold, self.max_age - 0.05, "held before the limit")
        self.no_new_trajectory(n + 1, 1.0)
        # fresh evidence again: re-planned from where the UAV is
        self.fx.set(frozen=False)
        msg = self.traj.wait_for(n + 2, "trajectory after fresh evidence")
        self.check_positions(msg, expected_replan(POSE1, POSE1, uav))

    def test_6_not_accepted_holds_and_publishes_no_trajectory(self):
        self.traj.wait_for(1, "trajectory")
        uav = self.start + np.array([1.0, 0.0, 2.0])
        self.fx.set(uav=tuple(uav))
        time.sleep(0.5)
        n = self.traj.count()
        t0 = rospy.Time.now().to_sec()
        self.fx.set(accepted=False)  # LOST: the TF is withdrawn
        msg = self.traj.wait_for(n + 1, "hold after LOST")
        print(f"FAULT not accepted: hold {self.traj.msgs[n][1] - t0:.3f} s after the first "
              "unaccepted TurbineMatch was due")
        self.check_hold(msg, uav)
        self.fx.set(pose=POSE0)  # it moves while not accepted: still nothing
        self.no_new_trajectory(n + 1, 2.0)
        self.fx.set(accepted=True)
        msg = self.traj.wait_for(n + 2, "trajectory after acceptance")
        self.check_positions(msg, expected_replan(POSE0, POSE1, uav))

    def test_7_second_publisher_is_refused(self):
        self.traj.wait_for(1, "trajectory")
        uav = self.start + np.array([2.0, 0.0, 2.0])
        self.fx.set(uav=tuple(uav))
        time.sleep(0.5)
        n = self.traj.count()
        t0 = rospy.Time.now().to_sec()
        rogue = subprocess.Popen(["rosrun", "trajectory_gen", "static_tf_publisher.py", "50", "0",
                                  "0", "1.0", "world", "turbine", "__name:=rogue_turbine_tf"])
        try:
            msg = self.traj.wait_for(n + 1, "hold after a second publisher")
            print(f"FAULT second publisher: hold {self.traj.msgs[n][1] - t0:.3f} s after "
                  "starting it (incl. its start-up)")
            self.check_hold(msg, uav)
            self.fx.set(pose=POSE1)  # the trusted publisher moves: still refused
            self.no_new_trajectory(n + 1, 2.0)
        finally:
            rogue.terminate()
            rogue.wait(10)


if __name__ == "__main__":
    rostest.rosrun("trajectory_gen", "trajectory_node", TestTrajectoryNode)
