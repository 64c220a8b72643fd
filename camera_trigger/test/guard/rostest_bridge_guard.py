#!/usr/bin/env python3
"""rostest: trigger_bridge arms only on a fresh accepted turbine TF from turbine_publisher.

Measured: the time from the last evidence to the DISARM (against max_turbine_age_s), from an
unaccepted TurbineMatch and from a second world -> turbine publisher to the DISARM, taken from the
stamps of the bridge's own /rosout lines.
"""
import json
import math
import os
import subprocess
import sys
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Log
from std_msgs.msg import String
from turbine_matching.msg import TurbineMatch

HERE = os.path.dirname(os.path.abspath(__file__))
# As test_bridge_board.py: turbine at world (100, 50, 0) yawed 90 deg; the UAV 20 m in front of
# the disc, 10 m above the hub, facing it (world -y).
TURBINE = [100.0, 50.0, 0.0, math.pi / 2]
UAV = [100.0, 74.0, 55.0, -math.pi / 2]
WAIT_S = 40.0


class BridgeGuardTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_bridge_guard")
        cls.max_age = rospy.get_param("/trigger_bridge/max_turbine_age_s")
        cls.lock = threading.Lock()
        cls.diag = {}
        cls.logs = []  # (stamp s, text) of the bridge's /rosout lines
        cls.match = None
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.on_diag)
        rospy.Subscriber("/rosout", Log, cls.on_log, queue_size=100)
        rospy.Subscriber("/test_match", TurbineMatch, cls.on_match)
        cls.control = rospy.Publisher("/matcher_fixture/control_in", String, queue_size=10,
                                      latch=True)
        cls.board = subprocess.Popen([sys.executable, os.path.join(HERE, "..", "bridge",
                                                                   "fake_board.py"),
                                      "--pty", rospy.get_param("~pty"), "--period-s", "1.0",
                                      "--distances-m", "20.0,10.0"])
        cls.set(pose=TURBINE, uav=UAV, accepted=True, frozen=False)

    @classmethod
    def tearDownClass(cls):
        cls.board.terminate()
        cls.board.wait(10)

    @classmethod
    def set(cls, **kw):
        cls.control.publish(String(json.dumps(kw)))

    @classmethod
    def on_diag(cls, msg):
        for st in msg.status:
            if st.name.endswith("trigger board"):
                with cls.lock:
                    cls.diag = {kv.key: kv.value for kv in st.values}

    @classmethod
    def on_log(cls, msg):
        if msg.name.endswith("trigger_bridge"):
            with cls.lock:
                cls.logs.append((msg.header.stamp.to_sec(), msg.msg))

    @classmethod
    def on_match(cls, msg):
        cls.match = msg

    def wait_diag(self, what, pred, timeout=WAIT_S):
        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            with self.lock:
                d = dict(self.diag)
            if pred(d):
                return d
            time.sleep(0.05)
        self.fail(f"timed out after {timeout} s waiting for {what}; last diagnostics {self.diag}")

    def wait_log(self, start, *parts, timeout=WAIT_S):
        """The first bridge log line after index `start` containing every part: (stamp, text)."""
        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            with self.lock:
                for stamp, text in self.logs[start:]:
                    if all(p in text for p in parts):
                        return stamp, text
            time.sleep(0.05)
        with self.lock:
            tail = [t for _, t in self.logs[-5:]]
        self.fail(f"no bridge log with {parts} within {timeout} s; last: {tail}")

    def armed(self):
        d = self.wait_diag("policy armed, board armed",
                           lambda d: d.get("policy_armed") == "1" and d.get("board_armed") == "1"
                           and d.get("turbine_guard_ok") == "1")
        self.assertIn("accepted", d["turbine_guard_reason"])

    def n_logs(self):
        with self.lock:
            return len(self.logs)

    def test_1_arms_on_a_fresh_accepted_match(self):
        self.armed()

    def test_2_stale_evidence_disarms(self):
        self.armed()
        n = self.n_logs()
        self.set(frozen=True)
        stamp, text = self.wait_log(n, "DISARM", "turbine guard", "turbine evidence")
        frozen = self.match.evidence_stamp.to_sec()
        self.assertEqual(self.match.state, TurbineMatch.STALE)
        age = stamp - frozen
        print(f"FAULT stale turbine evidence: DISARM {age:.3f} s after the last evidence "
              f"(max_turbine_age_s {self.max_age} s, {age - self.max_age:.3f} s after the limit)")
        self.assertGreaterEqual(age, self.max_age - 0.05, "disarmed before the limit: " + text)
        self.wait_diag("board disarmed", lambda d: d.get("board_armed") == "0")
        self.set(frozen=False)
        self.armed()

    def test_3_unaccepted_match_disarms(self):
        self.armed()
        n = self.n_logs()
        t0 = rospy.Time.now().to_sec()
        self.set(accepted=False)
        stamp, text = self.wait_log(n, "DISARM", "not accepted (state LOST")
        print(f"FAULT unaccepted TurbineMatch: DISARM {stamp - t0:.3f} s after the switch")
        self.wait_diag("board disarmed", lambda d: d.get("board_armed") == "0")
        time.sleep(2.0)  # the UAV hovers on the disc: it must stay disarmed
        self.assertEqual(self.diag.get("policy_armed"), "0")
        self.set(accepted=True)
        self.armed()

    def test_4_second_publisher_is_refused(self):
        self.armed()
        n = self.n_logs()
        t0 = rospy.Time.now().to_sec()
        rogue = subprocess.Popen(["rosrun", "trajectory_gen", "static_tf_publisher.py", "0", "0",
                                  "0", "0", "world", "turbine", "__name:=rogue_turbine_tf"])
        try:
            self.wait_log(n, "REFUSED", "rogue_turbine_tf")
            stamp, text = self.wait_log(n, "DISARM", "second publisher")
            print(f"FAULT second world -> turbine publisher: DISARM {stamp - t0:.3f} s after "
                  "starting it (incl. its start-up)")
            d = self.wait_diag("board disarmed", lambda d: d.get("board_armed") == "0")
            self.assertNotEqual(d.get("turbine_tf_refused"), "0")
            time.sleep(2.0)
            self.assertEqual(self.diag.get("policy_armed"), "0")
        finally:
            rogue.terminate()
            rogue.wait(10)


if __name__ == "__main__":
    rostest.rosrun("camera_trigger", "bridge_guard", BridgeGuardTest)
