#!/usr/bin/env python3
"""rostest: the bridge seeds the board from the rotor state; the fallback when it goes invalid.

The board is fw_pty_host (the firmware library in real time, board time = wall time mod 2^32);
its range finder replays turbine_sim's make_rangefinder_stream (15 rpm, blade 0 up at the
stream's start, the beam 12 m in front of the disc at 20 m, 3 o'clock). The truth of each passage
is the stream CSV's on-axis blade runs. The test publishes world -> turbine, world -> base_link
(the UAV at that aim point, facing the rotor), an accepted TurbineMatch and RotorState at 5 Hz:
  1. true rotor state: the board is seeded (mode P, seed=1) and every shot is predictive, leading
     its passage's centre by the 80 ms shutter lag (within SEED_LEAD_TOL_S);
  2. the rotor state goes invalid: SEED OFF, mode R, every shot reactive (inside its passage);
  3. valid again: seeded again;
  4. a rotor state 0.3 periods off: the board drops the seed (SEED dropped), the bridge stops
     seeding for its hold-off and the shots are reactive.
"""
import bisect
import math
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rospy
import rostest
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray

from camera_trigger.msg import Shot
from turbine_matching.msg import RotorState, TurbineMatch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bridge_fixture import BoardObserver, tf  # noqa: E402

RPM = 15.0
RADIAL_M, DISTANCE_M, AIM_CLOCK_DEG, TILT_DEG = 20.0, 12.0, 90.0, 5.0
HUB = (4.0, 0.0, 45.0)  # turbine frame, config/trigger_bridge.yaml's turbine (CONTRACTS 2)
TURBINE = (100.0, 50.0, 0.0, math.pi / 2)  # world pose, yawed
LAG_S = 0.080  # shutter_lag_ms in config/trigger_bridge.yaml
# The pulse leads the passage centre by the lag within this: the centre trails the blade's pitch
# axis (what a rotor state describes) by 0.2 chord, 10.5 ms here (turbine_sim's blades); the
# frame grid (4 ms), the clock mapping (< 2 ms on a pty) and the host's scheduling of the
# real-time board process take the rest.
SEED_LEAD_TOL_S = 0.035
PERIOD_S = 20.0 / RPM  # blade pass: a third of a revolution


def uav_pose_world():
    """The UAV at the aim point + 12 m along the rotor axis, facing the rotor (base +x = -x)."""
    tilt = math.radians(TILT_DEG)
    a = (math.cos(tilt), 0.0, math.sin(tilt))
    side = (0.0, 1.0, 0.0)  # 3 o'clock seen from the front
    p = [HUB[i] + RADIAL_M * side[i] + DISTANCE_M * a[i] for i in range(3)]
    x, y, z, yaw = TURBINE
    c, s = math.cos(yaw), math.sin(yaw)
    return (x + c * p[0] - s * p[1], y + s * p[0] + c * p[1], z + p[2]), yaw + math.pi


class BridgeSeedTest(BoardObserver, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_bridge_seed")
        cls.tmp = tempfile.mkdtemp(prefix="camera_trigger_seed_")
        cls.lock = threading.Lock()
        cls.shots, cls.diag, cls.rotor_mode, cls.stop = [], {}, "truth", False
        stream, csv = os.path.join(cls.tmp, "rotor.bin"), os.path.join(cls.tmp, "rotor.csv")
        rosrun = shutil.which("rosrun")
        subprocess.run([rosrun, "turbine_sim", "make_rangefinder_stream", "--distance-m",
                        str(DISTANCE_M), "--radial-m", str(RADIAL_M), "--rpm", str(RPM),
                        "--duration-s", "170", "--rate-hz", "250", "--out", stream, "--csv", csv,
                        "--seed", "3", "--aim-angle-deg", str(AIM_CLOCK_DEG)],
                       check=True, capture_output=True)
        cls.centres = cls.passage_centres(csv)  # stream seconds
        start_file = os.path.join(cls.tmp, "start")
        cls.proc = subprocess.Popen([rospy.get_param("~fw_pty_host"), "--pty",
                                     rospy.get_param("~pty"), "--uart1-in", stream,
                                     "--start-file", start_file])
        end = time.time() + 10
        while not os.path.exists(start_file) and time.time() < end:
            time.sleep(0.02)
        with open(start_file) as f:
            cls.t0 = int(f.read()) * 1e-6  # wall (= ROS) time of the stream's first frame
        cls.subs = [rospy.Subscriber("/trigger_bridge/shots_out", Shot, cls.on_shot),
                    rospy.Subscriber("/diagnostics", DiagnosticArray, cls.on_diag)]
        cls.thread = threading.Thread(target=cls.publish)
        cls.thread.start()

    @classmethod
    def tearDownClass(cls):
        cls.stop = True
        cls.thread.join()
        cls.proc.send_signal(signal.SIGTERM)
        cls.proc.wait(10)
        shutil.rmtree(cls.tmp, ignore_errors=True)

    @staticmethod
    def passage_centres(csv):
        rows = [r.split(",") for r in open(csv).read().splitlines()[1:]]
        t = [float(r[0]) for r in rows]
        present = [r[3] == "1" for r in rows]
        out, i = [], 0
        while i < len(present):
            if present[i]:
                j = i
                while j < len(present) and present[j]:
                    j += 1
                out.append(0.5 * (t[i] + t[j - 1]))
                i = j
            else:
                i += 1
        return out

    @classmethod
    def rotor_state(cls, now):
        """The simulator's rotor in RotorState terms; 'wrong': 0.3 blade periods late."""
        st = RotorState()
        st.header.stamp = now
        st.header.frame_id = "turbine"
        st.valid = cls.rotor_mode != "invalid"
        w = RPM * 2 * math.pi / 60.0  # clockwise from the front: negative about +x
        st.angular_velocity_rad_s = -w
        st.rpm = RPM
        t = now.to_sec() - cls.t0 - (0.3 * PERIOD_S if cls.rotor_mode == "wrong" else 0.0)
        st.blade_azimuth_rad = (-w * t) % (2 * math.pi / 3)  # blade 0 up at the start
        st.blade_observations = 100
        return st

    @classmethod
    def publish(cls):
        br = tf2_ros.TransformBroadcaster()
        match_pub = rospy.Publisher("/trigger_bridge/match_in", TurbineMatch, queue_size=5)
        rotor_pub = rospy.Publisher("rotor_state", RotorState, queue_size=5)
        xyz, yaw = uav_pose_world()
        rate = rospy.Rate(50)
        k = 0
        while not cls.stop and not rospy.is_shutdown():
            now = rospy.Time.now()
            br.sendTransform([tf("world", "turbine", TURBINE[:3], TURBINE[3], now),
                              tf("world", "base_link", xyz, yaw, now)])
            match_pub.publish(TurbineMatch(accepted=True, state=TurbineMatch.TRACKING,
                                           state_name="TRACKING", evidence_stamp=now))
            if k % 10 == 0:
                rotor_pub.publish(cls.rotor_state(now))
            k += 1
            rate.sleep()

    @classmethod
    def on_shot(cls, msg):
        with cls.lock:
            cls.shots.append(msg)

    def centre_board_s(self, shot):
        """(offset of the shot from the nearest passage centre, s; that centre's index)."""
        # Board time = wall time mod 2^32 us: unwrap near the stream's start.
        t0_us = int(round(self.t0 * 1e6))
        t_rel = ((shot.board_time_us - t0_us) & 0xFFFFFFFF) * 1e-6  # stream seconds
        i = bisect.bisect_left(self.centres, t_rel)
        cand = [j for j in (i - 1, i) if 0 <= j < len(self.centres)]
        j = min(cand, key=lambda j: abs(self.centres[j] - t_rel))
        return self.centres[j] - t_rel, j

    def check_seeded(self, label, n=5):
        self.wait_for(label + ": seeded (seeding=1, board_seed=1, mode P)",
                      lambda d: d.get("seeding") == "1" and d.get("board_seed") == "1"
                      and d.get("board_mode") == "P" and d.get("board_armed") == "1", 30)
        shots = self.collect_shots(n, n * PERIOD_S + 10)
        self.assertGreaterEqual(len(shots), n, "%s: %d shots" % (label, len(shots)))
        leads = [self.centre_board_s(s) for s in shots]
        modes = "".join(s.mode for s in shots)
        msg = "%s: modes %s, leads %s ms (lag %.0f ms, tol %.0f ms)" % (
            label, modes, [round(x * 1e3, 1) for x, _ in leads], LAG_S * 1e3,
            SEED_LEAD_TOL_S * 1e3)
        rospy.loginfo(msg)
        self.assertEqual(modes, "P" * len(shots), msg)
        self.assertEqual(len({j for _, j in leads}), len(shots), msg)  # one shot per passage
        for lead, _ in leads:
            self.assertLess(abs(lead - LAG_S), SEED_LEAD_TOL_S, msg)
        return leads

    def check_reactive(self, label, n=3):
        shots = self.collect_shots(n, n * PERIOD_S + 10)
        self.assertGreaterEqual(len(shots), n, "%s: %d shots" % (label, len(shots)))
        offs = [self.centre_board_s(s)[0] for s in shots]
        modes = "".join(s.mode for s in shots)
        msg = "%s: modes %s, shot before the passage centre by %s ms" % (
            label, modes, [round(x * 1e3, 1) for x in offs])
        rospy.loginfo(msg)
        self.assertEqual(modes, "R" * len(shots), msg)
        for off in offs:  # reactive: inside the passage (confirmed 2 frames after its entry)
            self.assertLess(abs(off), 0.040, msg)

    def test_seed_and_fallback(self):
        leads = self.check_seeded("1 true rotor state")
        # 2. The rotor state goes invalid: SEED OFF, back to reactive.
        self.__class__.rotor_mode = "invalid"
        d = self.wait_for("2 unseeded (seeding=0, board_seed=0, mode R)",
                          lambda d: d.get("seeding") == "0" and d.get("board_seed") == "0"
                          and d.get("board_mode") == "R", 10)
        self.assertIn("not valid", d.get("seed_reason", ""), d)
        self.check_reactive("2 rotor state invalid")
        # 3. Valid again.
        self.__class__.rotor_mode = "truth"
        self.check_seeded("3 valid again", n=3)
        # 4. A rotor state 0.3 periods off: dropped by the board at the next passage.
        self.__class__.rotor_mode = "wrong"
        d = self.wait_for("4 SEED dropped", lambda d: int(d.get("seed_drops", "0") or 0) >= 1
                          and d.get("seeding") == "0" and d.get("board_mode") == "R", 15)
        off_ms = float(d["last_seed_drop_offset_ms"])
        self.assertLess(abs(abs(off_ms) - 0.3 * PERIOD_S * 1e3), 40.0, d)
        self.assertIn("dropped", d.get("seed_reason", ""), d)
        self.check_reactive("4 after the drop")
        rospy.loginfo("seeded leads %s ms; drop offset %.1f ms",
                      [round(x * 1e3, 1) for x, _ in leads], off_ms)


if __name__ == "__main__":
    rostest.rosrun("camera_trigger", "bridge_seed", BridgeSeedTest)
