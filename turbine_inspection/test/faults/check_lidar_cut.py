#!/usr/bin/env python3
"""rostest (lidar_cut.test): the LiDAR of the LIVE simulator stops mid-flight.

1. Waits for an accepted TurbineMatch, world -> turbine on /tf from the matcher's manager, and
   the trajectory node's first trajectory (more than one point on tracker/input_trajectory).
2. Cuts the LiDAR (turbine_sim's ~set_lidar_enabled false: no cloud published; the odometry /tf
   and the simulator's clock go on).
3. Asserts, against the stamp of the last cloud the simulator published (ROS time = wall time
   here):
   - the matcher's TurbineMatch says LOST (not accepted), and no world -> turbine transform is
     broadcast after last cloud + max_scan_gap_s + 1 s (watched for another 4 s);
   - the trajectory node holds: a one-point trajectory on tracker/input_trajectory and its
     /diagnostics "turbine guard" status says HOLDING with the reason (the match not accepted /
     LOST or too old).
Measured times are printed as `LIDAR CUT: ...`.

With the matcher's gap handling off (lidar_cut.test max_scan_gap_s:=60, the most it accepts)
the matcher keeps the track (no evaluation without scans, nothing says LOST) and the LOST
assertion fails (measured: the last TurbineMatch stays TRACKING; the trajectory node still holds,
on its own evidence-age guard, 5 s later).
"""
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import PointCloud2
from std_srvs.srv import SetBool
from tf2_msgs.msg import TFMessage
from trajectory_msgs.msg import MultiDOFJointTrajectory
from turbine_matching.msg import TurbineMatch

MANAGER = "/turbine_matching/turbine_matching_manager"


class LidarCut(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.last_cloud_stamp = None
        self.tf_turbine = []  # (wall receipt, stamp) of world -> turbine from the manager
        self.matches = []  # (wall, accepted, state_name)
        self.trajs = []  # (wall, n points)
        self.guard = []  # (wall, message)
        rospy.Subscriber("/os_cloud_node/points", PointCloud2, self.on_cloud, queue_size=2)
        rospy.Subscriber("/tf", TFMessage, self.on_tf, queue_size=200)
        rospy.Subscriber("/turbine_matching/matcher/match_out", TurbineMatch, self.on_match,
                         queue_size=20)
        rospy.Subscriber("/tracker/input_trajectory", MultiDOFJointTrajectory, self.on_traj,
                         queue_size=5)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diag, queue_size=50)

    def on_cloud(self, msg):
        with self.lock:
            self.last_cloud_stamp = msg.header.stamp.to_sec()

    def on_tf(self, msg):
        caller = msg._connection_header.get("callerid", "") if msg._connection_header else ""
        for t in msg.transforms:
            if t.child_frame_id == "turbine" and t.header.frame_id == "world":
                with self.lock:
                    self.tf_turbine.append((time.time(), t.header.stamp.to_sec(), caller))

    def on_match(self, msg):
        with self.lock:
            self.matches.append((time.time(), bool(msg.accepted), msg.state_name))

    def on_traj(self, msg):
        with self.lock:
            self.trajs.append((time.time(), len(msg.points)))

    def on_diag(self, msg):
        for st in msg.status:
            if st.name.endswith("turbine guard") and "trajectory" in st.name:
                with self.lock:
                    self.guard.append((time.time(), st.message))

    def wait(self, what, cond, timeout_s):
        t0 = time.time()
        while time.time() - t0 < timeout_s and not rospy.is_shutdown():
            with self.lock:
                if cond():
                    return time.time() - t0
            time.sleep(0.1)
        with self.lock:
            self.fail("%s not within %.0f s (matches %s, trajectories %s, guard %s)" % (
                what, timeout_s, self.matches[-3:], self.trajs[-3:], self.guard[-2:]))

    def test_lidar_cut(self):
        gap = rospy.get_param("~max_scan_gap_s")
        self.wait("an accepted match", lambda: self.matches and self.matches[-1][1], 180)
        self.wait("world -> turbine from %s" % MANAGER,
                  lambda: any(c == MANAGER for _, _, c in self.tf_turbine), 30)
        self.wait("the trajectory node's first trajectory",
                  lambda: any(n > 1 for _, n in self.trajs), 120)
        srv = rospy.ServiceProxy("/turbine_sim/set_lidar_enabled", SetBool)
        srv.wait_for_service(10.0)
        r = srv(False)
        self.assertTrue(r.success, r.message)
        t_cut = time.time()
        time.sleep(0.5)  # a cloud already in flight
        with self.lock:
            last = self.last_cloud_stamp
            n_traj = len(self.trajs)
        deadline = last + gap + 1.0
        # LOST, no longer accepted
        self.wait("TurbineMatch LOST after the cut",
                  lambda: self.matches[-1][0] > t_cut and not self.matches[-1][1]
                  and self.matches[-1][2] == "LOST", gap + 10.0)
        with self.lock:
            t_lost = next(w for w, a, s in self.matches if w > t_cut and s == "LOST")
        time.sleep(max(0.0, deadline - time.time()) + 4.0)  # watch for a late TF
        with self.lock:
            tf_after = [(w, s) for w, s, c in self.tf_turbine if w > t_cut]
            late = [(w, s) for w, s in tf_after if w > deadline]
            holds = [(w, n) for w, n in self.trajs[n_traj:] if n == 1]
            guard = [(w, m) for w, m in self.guard if w > t_cut]
        with self.lock:
            last_tf = max([w for w, _, c in self.tf_turbine if c == MANAGER], default=None)
        print("LIDAR CUT: last cloud stamp %.3f, LOST after %.2f s, last world -> turbine "
              "received %s s after the last cloud (%d after the cut, %d after the deadline: gap "
              "%.1f + 1 s); "
              "trajectory node holds: %d" % (
                  last, t_lost - last, "%+.2f" % (last_tf - last) if last_tf else "never",
                  len(tf_after), len(late), gap, len(holds)))
        self.assertLessEqual(t_lost, deadline + 0.5,
                             "LOST %.2f s after the last cloud (> max_scan_gap_s %.1f + 1 s)"
                             % (t_lost - last, gap))
        self.assertEqual(late, [], "world -> turbine still broadcast %.2f s after the last "
                         "cloud (%d messages after max_scan_gap_s + 1 s)" % (
                             (late[-1][0] - last) if late else 0.0, len(late)))
        # the trajectory node: a one-point hold, and it says why
        self.wait("a one-point hold on tracker/input_trajectory",
                  lambda: any(n == 1 for _, n in self.trajs[n_traj:]), 10.0)
        self.wait("the trajectory node's guard saying HOLDING",
                  lambda: any(m.startswith("HOLDING") for w, m in self.guard if w > t_cut), 10.0)
        with self.lock:
            msg = next(m for w, m in self.guard if w > t_cut and m.startswith("HOLDING"))
        print("LIDAR CUT: trajectory node: %s" % msg)
        self.assertTrue("not accepted" in msg or "LOST" in msg or "old" in msg, msg)


if __name__ == "__main__":
    rospy.init_node("check_lidar_cut")
    rostest.rosrun("turbine_inspection", "lidar_cut_live", LidarCut)
