#!/usr/bin/env python3
"""rostest: the fault rows of the matcher (docs/fault_matrix.md) on the running launch/matching.launch.

One simulator bag (paper_os1_64) is played in segments, each with a fault:
  0. before the bag: two matcher nodelets with a parameter typo / a wrong type are loaded into the
     running manager: each refuses to start naming the key, the manager and the pipeline keep going;
  1. [0, 14) s, everything; after acceptance bad clouds are injected on the LiDAR topic (one stale
     cloud: a real scan re-sent 5 s late; far-past, zero and far-future stamps; all-NaN, all-inf,
     all-zero points): each is refused and counted on /diagnostics, the map is never cleared, the
     match never leaves TRACKING;
  2. [14, 20) s, odometry /tf only (the LiDAR is silent): LOST, TF withdrawn, within
     max_scan_gap_s + 1 s of the last scan (ROS time, asserted and printed);
  3. [20, 30) s, everything again: re-acquired (a new acceptance of the whole-map search);
  4. [30, end] s, the LiDAR only (odometry TF stops): every scan is refused (no TF), LOST within
     max_scan_gap_s + 1 s of the last odometry sample.
Measured times are printed as `FAULT <row>: ...` lines.
"""
import math
import os
import struct
import subprocess
import sys
import threading
import time
import unittest

import rosgraph
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from nodelet.srv import NodeletLoad
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import PointCloud2
from tf2_msgs.msg import TFMessage
from turbine_matching.msg import TurbineMatch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from sim_bags import make_bag  # noqa: E402

NS = "/turbine_matching"
POINTS = "/os_cloud_node/points"


def with_points(msg, value):
    """A copy of `msg` whose x, y, z are all `value` (NaN, inf, 0)."""
    out = PointCloud2()
    out.header.frame_id = msg.header.frame_id
    out.height, out.width, out.fields = msg.height, msg.width, msg.fields
    out.is_bigendian, out.point_step, out.row_step, out.is_dense = (
        msg.is_bigendian, msg.point_step, msg.row_step, False)
    data = bytearray(msg.data)
    off = {f.name: f.offset for f in msg.fields}
    trip = struct.pack("<fff", value, value, value)
    assert off["y"] == off["x"] + 4 and off["z"] == off["x"] + 8
    for i in range(msg.width * msg.height):
        b = i * msg.point_step + off["x"]
        data[b:b + 12] = trip
    out.data = bytes(data)
    return out


class Faults(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.matches = []  # (wall receive time, msg)
        self.tfs = []  # (wall receive time, TransformStamped world -> turbine)
        self.map_diag = {}  # newest values of the map builder's status
        self.logs = []
        self.last_bag_scan = None  # newest stamp of a bag cloud (not one of the injected ones)
        self.last_bag_cloud = None
        self.last_odom = None  # newest stamp of world -> base_link
        rospy.Subscriber(NS + "/matcher/match_out", TurbineMatch, self.on_match, queue_size=100)
        rospy.Subscriber("/tf", TFMessage, self.on_tf, queue_size=200)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diag, queue_size=20)
        for topic in ("/rosout", "/rosout_agg"):
            rospy.Subscriber(topic, Log, lambda m: self.logs.append(m.msg), queue_size=200)
        rospy.Subscriber(POINTS, PointCloud2, self.on_points, queue_size=5)
        self.pub = rospy.Publisher(POINTS, PointCloud2, queue_size=20)

    def on_match(self, m):
        with self.lock:
            self.matches.append((time.time(), m))

    def on_tf(self, msg):
        with self.lock:
            for t in msg.transforms:
                if t.header.frame_id == "world" and t.child_frame_id == "turbine":
                    self.tfs.append((time.time(), t))
                if t.header.frame_id == "world" and t.child_frame_id == "base_link":
                    self.last_odom = t.header.stamp.to_sec()

    def on_diag(self, arr):
        for s in arr.status:
            if s.name.endswith("map_builder: map"):
                with self.lock:
                    self.map_diag = {kv.key: kv.value for kv in s.values}

    def on_points(self, msg):
        if msg._connection_header.get("callerid") != rospy.get_name():  # not our injected copies
            with self.lock:
                if self.last_bag_scan is None or msg.header.stamp.to_sec() > self.last_bag_scan:
                    self.last_bag_scan = msg.header.stamp.to_sec()
                    self.last_bag_cloud = msg

    def diag(self, key):
        with self.lock:
            return float(self.map_diag.get(key, "nan"))

    def wait(self, cond, timeout, what):
        deadline = time.time() + timeout
        while time.time() < deadline:
            if cond():
                return
            time.sleep(0.05)
        self.fail(f"timeout ({timeout} s) waiting for {what}")

    def play(self, extra, wait=True):
        cmd = ["rosbag", "play", self.bag, "--clock", "-q", *extra]  # --topics takes the rest
        rospy.loginfo("playing: %s", " ".join(cmd))
        p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        if wait:
            self.finish(p)
        return p

    def finish(self, p):
        _, err = p.communicate(timeout=300)
        self.assertEqual(p.returncode, 0, err.decode()[-2000:])

    def state(self):
        with self.lock:
            return self.matches[-1][1] if self.matches else None

    def load_typo(self, name, key, value):
        """Loads a matcher with the real parameters plus `key: value` into the running manager."""
        tree = rospy.get_param(NS + "/matcher")
        node = tree
        *path, leaf = key.split("/")
        for k in path:
            node = node.setdefault(k, {})
        node[leaf] = value
        rospy.set_param(NS + "/" + name, tree)
        load = rospy.ServiceProxy(NS + "/turbine_matching_manager/load_nodelet", NodeletLoad)
        load.wait_for_service(30)
        load(name=NS + "/" + name, type="turbine_matching/Matcher", remap_source_args=[],
             remap_target_args=[], my_argv=[], bond_id="")

    def test_faults(self):
        self.bag, truth = make_bag("paper_os1_64", 1)
        S = truth["start_time"]
        gap = rospy.get_param(NS + "/matcher/states/max_scan_gap_s")
        self.wait(lambda: self.pub.get_num_connections() > 0, 30, "the map builder to subscribe")

        # 0. parameter typo / wrong type: refused, naming the key; the manager keeps running
        t0 = time.time()
        self.load_typo("typo_matcher", "acceptance/max_scroe_m2", 1.0)
        self.load_typo("wrong_type_matcher", "states/max_scan_gap_s", "2")
        self.wait(lambda: any("max_scroe_m2" in m and "NOT starting" in m for m in self.logs), 20,
                  "the typo refusal naming acceptance/max_scroe_m2 on /rosout")
        self.wait(lambda: any("states/max_scan_gap_s" in m and "wrong type" in m for m in self.logs),
                  20, "the wrong-type refusal naming states/max_scan_gap_s")
        print(f"FAULT parameter typo: refused in {time.time() - t0:.2f} s (wall), key named")
        topics = {t for t, _ in rosgraph.Master("/check_faults").getPublishedTopics("/")}
        self.assertNotIn(NS + "/typo_matcher/match_out", topics, "the matcher with a typo started")
        self.assertNotIn(NS + "/wrong_type_matcher/match_out", topics, "the mistyped matcher started")

        # 1. [0, 14) s with bad clouds injected once tracking
        p = self.play(["--delay=2", "-u", "14"], wait=False)
        self.wait(lambda: self.state() is not None and self.state().state == TurbineMatch.TRACKING,
                  120, "TRACKING in the first 14 s")
        self.wait(lambda: self.last_bag_cloud is not None, 10, "a bag cloud")
        with self.lock:
            real = self.last_bag_cloud
            n_before = len(self.matches)
        before = {k: self.diag(k) for k in ("refused_backwards_stamp", "refused_past_stamp",
                                            "refused_zero_stamp", "refused_future_stamp",
                                            "refused_no_valid_points", "time_jumps", "voxels")}
        bad = []  # (name, message, diagnostics key, stamp at publication)
        stale = with_points(real, 1.0)
        stale.data = real.data  # a real scan, re-sent 5 s late
        bad.append(("stale (5 s old)", stale, "refused_backwards_stamp",
                    lambda: real.header.stamp - rospy.Duration(5.0)))
        for name, dt, key in (("far past (60 s)", -60.0, "refused_past_stamp"),
                              ("far future (30 s)", 30.0, "refused_future_stamp")):
            m = with_points(real, 1.0)
            m.data = real.data
            bad.append((name, m, key, lambda dt=dt: rospy.Time.now() + rospy.Duration(dt)))
        zero = with_points(real, 1.0)
        zero.data = real.data
        bad.append(("zero stamp", zero, "refused_zero_stamp", lambda: rospy.Time(0)))
        for name, v in (("all NaN", float("nan")), ("all inf", float("inf")), ("all zero", 0.0)):
            bad.append((name, with_points(real, v), "refused_no_valid_points",
                        lambda: rospy.Time.now() - rospy.Duration(0.05)))
        expected = {}
        for name, m, key, stamp in bad:
            rospy.loginfo("injecting %s", name)
            for _ in range(2):
                m.header.stamp = stamp()
                self.pub.publish(m)
                time.sleep(0.15)
            expected[key] = expected.get(key, 0) + 2
        self.finish(p)
        time.sleep(1.5)  # one more diagnostics period
        for key, n in expected.items():
            got = self.diag(key) - before[key]
            self.assertGreaterEqual(got, n - 1, f"{key}: {got} counted, {n} injected "
                                    f"(the map builder subscriber queue is 2; at most one dropped)")
            print(f"FAULT bad cloud {key}: {int(got)} of {n} counted on /diagnostics")
        self.assertEqual(self.diag("time_jumps"), before["time_jumps"], "a bad stamp was taken for a time jump")
        self.assertGreaterEqual(self.diag("voxels"), before["voxels"], "the map shrank: it was cleared")
        with self.lock:
            after = [m for _, m in self.matches[n_before:]]
        self.assertTrue(after, "no evaluation after the bad clouds")
        self.assertTrue(all(m.state == TurbineMatch.TRACKING for m in after),
                        "the match left TRACKING after the bad clouds: "
                        + ", ".join(sorted({m.state_name + ' ' + m.status for m in after})))
        used = [m.scans_used for m in after]
        self.assertEqual(used, sorted(used), f"the map was cleared (scans_used went back: {used})")
        print(f"FAULT one stale cloud: map kept (scans_used {used[0]} -> {used[-1]}), still TRACKING")

        # 2. the LiDAR goes silent: odometry and the clock go on
        last_scan = self.last_bag_scan
        with self.lock:
            n_tf = len(self.tfs)
            n_m = len(self.matches)
        p = self.play(["-s", "14", "-u", "6", "--topics", "/tf", "/tf_static"], wait=False)
        self.wait(lambda: self.state().state == TurbineMatch.LOST, 60, "LOST after the LiDAR stopped")
        with self.lock:
            lost_wall, lost = next((w, m) for w, m in self.matches[n_m:] if m.state == TurbineMatch.LOST)
        self.finish(p)
        t_safe = lost.header.stamp.to_sec() - last_scan
        print(f"FAULT LiDAR stops: LOST {t_safe:.2f} s (ROS time) after the last scan "
              f"(max_scan_gap_s {gap} s); status '{lost.status}'")
        self.assertFalse(lost.accepted)
        self.assertIn("no scan", lost.status)
        self.assertLessEqual(t_safe, gap + 1.0, f"TF outlived the last scan by {t_safe:.2f} s")
        self.assertGreater(t_safe, gap - 0.5, "LOST before the gap ran out")
        with self.lock:
            late = [t for w, t in self.tfs[n_tf:] if w > lost_wall or t.header.stamp.to_sec() > last_scan + 0.2]
            tail = [m for _, m in self.matches[n_m:]]
        self.assertEqual(late, [], "a TF world -> turbine after LOST or newer than the last scan")
        self.assertFalse(any(m.accepted for m in tail if m.header.stamp.to_sec() > lost.header.stamp.to_sec()))

        # 3. the LiDAR is back: re-acquired by a new acceptance
        with self.lock:
            n_m = len(self.matches)
        self.play(["-s", "20", "-u", "10"])
        with self.lock:
            back = [m for _, m in self.matches[n_m:]]
        acc = [m for m in back if m.accepted]
        self.assertTrue(acc, "not re-acquired after the LiDAR came back: "
                        + ", ".join(m.state_name for m in back))
        self.assertNotEqual(back[0].state, TurbineMatch.TRACKING, "tracking again without a new acceptance")
        print(f"FAULT LiDAR back: re-acquired {acc[0].header.stamp.to_sec() - (S + 20):.2f} s (ROS time) "
              f"after the scans resumed")

        # 4. odometry TF stops, the LiDAR goes on
        last_odom = self.last_odom
        with self.lock:
            n_m = len(self.matches)
        no_tf_before = self.diag("refused_no_tf")
        p = self.play(["-s", "30", "--topics", POINTS], wait=False)
        self.wait(lambda: self.state().state == TurbineMatch.LOST, 60, "LOST after the odometry stopped")
        with self.lock:
            lost = next(m for _, m in self.matches[n_m:] if m.state == TurbineMatch.LOST)
        self.finish(p)
        time.sleep(1.5)
        t_safe = lost.header.stamp.to_sec() - last_odom
        print(f"FAULT odometry TF stops: LOST {t_safe:.2f} s (ROS time) after the last odometry sample; "
              f"{int(self.diag('refused_no_tf') - no_tf_before)} scans refused for no TF")
        self.assertLessEqual(t_safe, gap + 1.0)
        self.assertGreater(self.diag("refused_no_tf"), no_tf_before, "no scan counted as refused (no TF)")


if __name__ == "__main__":
    rospy.init_node("check_faults")
    rostest.rosrun("turbine_matching", "check_faults", Faults, sys.argv)
