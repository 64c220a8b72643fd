#!/usr/bin/env python3
"""rostest: trigger_bridge against a board on a pseudo-terminal, through termios.

The board is the real firmware ELF in simavr (fw_sim --pty, paced to wall-clock time) or, with
board:=fake, fake_board.py. UART1 gets one rotor cycle per second, looped: a blade pass at 20 m
and one at 10 m. The test publishes odometry (UAV hovering 20 m in front of the disc of a yawed
turbine, 10 m above the hub, gimbal level) and checks:
  1. the bridge arms the board and sets the window 17-23 m (read back from the board's STATUS via
     /diagnostics);
  2. Shot messages: only the 20 m passes (the window excludes 10 m), seq consecutive, stamps one
     rotor period apart (clock mapping), each stamp shortly before its message arrived;
  3. ~disarm stops the shots and the board reports armed=0; ~auto re-arms;
  4. a board reset (SIGUSR1, the DTR reset) is seen as HELLO and shots flow again;
  5. killing the board (unplug) and starting it again: the bridge reconnects, re-sends window and
     arming, and shots flow again;
  6. the gimbal pitched up off the disc (~gimbal_pitch_in) disarms, level re-arms; flying at 2 m/s
     disarms (transit).
"""
import math
import os
import signal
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
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from camera_trigger.msg import Shot
from turbine_matching.msg import TurbineMatch

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import blade_stream  # noqa: E402
from bridge_fixture import BoardObserver, window_is, yaw_tf  # noqa: E402,F401  (yaw_tf: also for test_bridge_faults)

# Turbine at world (100, 50, 0) yawed 90 deg; UAV at turbine (24, 0, 55), i.e. world (100, 74, 55),
# facing turbine -x (world -y): the disc plane x = 4 is 20 m ahead, 10 m above the hub.
TURBINE = (100.0, 50.0, 0.0, math.pi / 2)
UAV = (100.0, 74.0, 55.0, -math.pi / 2)
WIN_CM = (1700, 2300)
PERIOD_S = 1.0


class BridgeBoardTest(BoardObserver, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_bridge_board")
        cls.board_kind = rospy.get_param("~board", "fw_sim")
        cls.fw_sim = rospy.get_param("~fw_sim")
        cls.elf = rospy.get_param("~elf")
        cls.pty = rospy.get_param("~pty")
        cls.tmp = tempfile.mkdtemp(prefix="camera_trigger_bridge_")
        cls.stream = os.path.join(cls.tmp, "passes.bin")
        with open(cls.stream, "wb") as f:
            f.write(blade_stream.cycle(250.0, PERIOD_S, [(0.2, 20.0), (0.7, 10.0)], 0.06))
        cls.lock = threading.Lock()
        cls.shots = []
        cls.diag = {}
        cls.proc = None
        cls.last_shot = Shot()
        cls.uav_speed_y = 0.0
        cls.pitch_pub = rospy.Publisher("/trigger_bridge/gimbal_pitch_in", Float64, queue_size=1,
                                        latch=True)
        cls.sub_shots = rospy.Subscriber("/trigger_bridge/shots_out", Shot, cls.on_shot)
        cls.sub_diag = rospy.Subscriber("/diagnostics", DiagnosticArray, cls.on_diag)
        cls.stop = False
        cls.tf_thread = threading.Thread(target=cls.publish_tf)
        cls.tf_thread.start()

    @classmethod
    def tearDownClass(cls):
        cls.stop = True
        cls.tf_thread.join()
        cls.stop_board()

    @classmethod
    def publish_tf(cls):
        br = tf2_ros.TransformBroadcaster()
        # The bridge acts on world -> turbine only with a fresh accepted TurbineMatch from the
        # trusted publisher (this node: turbine_publisher in bridge_board.test).
        match_pub = rospy.Publisher("/trigger_bridge/match_in", TurbineMatch, queue_size=5)
        rate = rospy.Rate(50)
        x, y, z, yaw = UAV
        last = rospy.Time.now()
        while not cls.stop and not rospy.is_shutdown():
            now = rospy.Time.now()
            y += cls.uav_speed_y * (now - last).to_sec()  # the UAV flies along world y when asked
            last = now
            br.sendTransform([yaw_tf("world", "turbine", *TURBINE, now),
                              yaw_tf("world", "base_link", x, y, z, yaw, now)])
            match_pub.publish(TurbineMatch(accepted=True, state=TurbineMatch.TRACKING,
                                           state_name="TRACKING", evidence_stamp=now))
            rate.sleep()

    @classmethod
    def on_shot(cls, msg):
        with cls.lock:
            cls.shots.append((msg, rospy.Time.now()))

    @classmethod
    def start_board(cls):
        if cls.board_kind == "fw_sim":
            for path in (cls.fw_sim, cls.elf):
                if not os.path.exists(path):
                    raise AssertionError("fw_sim test needs %s (make -C firmware elf sim)" % path)
            cmd = [cls.fw_sim, "--elf", cls.elf, "--uart1-in", cls.stream, "--uart1-loop",
                   "--pty", cls.pty, "--duration-s", "0", "--quiet"]
        else:
            cmd = [sys.executable, os.path.join(HERE, "fake_board.py"), "--pty", cls.pty,
                   "--period-s", str(PERIOD_S), "--distances-m", "20.0,10.0"]
        rospy.loginfo("starting board: %s", " ".join(cmd))
        cls.proc = subprocess.Popen(cmd)

    @classmethod
    def stop_board(cls):
        if cls.proc is not None and cls.proc.poll() is None:
            cls.proc.send_signal(signal.SIGTERM)
            try:
                cls.proc.wait(10)
            except subprocess.TimeoutExpired:
                cls.proc.kill()
                cls.proc.wait()
        cls.proc = None

    def board_ready(self, d):
        return d.get("connected") == "1" and d.get("board_armed") == "1" and window_is(d, WIN_CM)

    def collect(self, seconds):
        with self.lock:
            self.shots.clear()
        time.sleep(seconds)
        with self.lock:
            return list(self.shots)

    def check_shots(self, shots, label):
        self.assertGreaterEqual(len(shots), 3, "%s: too few shots: %d" % (label, len(shots)))
        for (a, _), (b, _) in zip(shots, shots[1:]):
            self.assertEqual(b.seq, a.seq + 1, label)
            self.assertEqual(b.boot_count, a.boot_count, label)
            # The firmware's own timing: one shot per rotor cycle of the stream, in board time.
            board_dt = ((b.board_time_us - a.board_time_us) & 0xFFFFFFFF) * 1e-6
            self.assertAlmostEqual(board_dt, PERIOD_S, delta=0.005, msg=label)
        # Board seconds per host second over the run: 1 for a real board and the fake one. fw_sim
        # is paced to wall-clock time but on a loaded machine falls behind and catches up (x0.6 to
        # x1.3 measured within one run), so its clock is not an affine function of host time: the
        # stamps' accuracy is asserted against the fake board (20 ms), against fw_sim only loosely.
        first, last = shots[0][0], shots[-1][0]
        board_span = ((last.board_time_us - first.board_time_us) & 0xFFFFFFFF) * 1e-6
        speed = board_span / (shots[-1][1] - shots[0][1]).to_sec()
        strict = self.board_kind == "fake"
        max_lag, dt_tol = (0.25, 0.02) if strict else (1.5, 0.5)
        errors = []
        for msg, recv in shots:
            self.assertAlmostEqual(msg.distance_m, 20.0, delta=0.05, msg=label)  # never the 10 m
            self.assertEqual(msg.mode, Shot.MODE_REACTIVE)
            lag = (recv - msg.header.stamp).to_sec()
            self.assertTrue(0.0 <= lag < max_lag, "%s: shot %d stamped %.4f s before arrival "
                            "(board x%.3f)" % (label, msg.seq, lag, speed))
        for (a, ra), (b, rb) in zip(shots, shots[1:]):
            dt = (b.header.stamp - a.header.stamp).to_sec()
            expected = PERIOD_S if strict else (rb - ra).to_sec()
            errors.append(dt - expected)
            self.assertAlmostEqual(dt, expected, delta=dt_tol,
                                   msg="%s: stamps %d->%d %.4f s apart, expected %.4f (x%.3f)"
                                   % (label, a.seq, b.seq, dt, expected, speed))
        rospy.loginfo("%s: %d shots, board x%.3f of host time, stamp interval errors %s ms", label,
                      len(shots), speed, " ".join("%+.1f" % (e * 1e3) for e in errors))

    def test_1_arms_and_sets_window(self):
        self.start_board()
        d = self.wait_for("armed with window %d-%d cm" % WIN_CM, self.board_ready, 30.0)
        self.assertEqual(d["policy_armed"], "1")
        self.assertAlmostEqual(float(d["expected_distance_m"]), 20.0, delta=1e-3)

    def test_2_shots_stamped_in_ros_time(self):
        self.wait_for("clock mapping", lambda d: d.get("clock_valid") == "1", 10.0)
        shots = self.collect_shots(5, 20.0)
        if shots:
            type(self).last_shot = shots[-1][0]
        self.check_shots(shots, "steady")

    def test_3_manual_disarm_and_auto(self):
        disarm = rospy.ServiceProxy("/trigger_bridge/disarm", Trigger)
        auto = rospy.ServiceProxy("/trigger_bridge/auto", Trigger)
        self.assertTrue(disarm().success)
        self.wait_for("board disarmed", lambda d: d.get("board_armed") == "0", 5.0)
        self.assertEqual(len(self.collect(2.5)), 0, "shots while disarmed")
        self.assertTrue(auto().success)
        self.wait_for("re-armed", self.board_ready, 10.0)

    def test_4_board_reset(self):
        if not rospy.get_param("~test_reset", True):
            self.skipTest("board reset disabled (test_reset:=false)")
        hellos = int(self.wait_for("diagnostics", lambda d: "hellos" in d, 5.0)["hellos"])
        self.proc.send_signal(signal.SIGUSR1)
        self.wait_for("HELLO after reset", lambda d: int(d.get("hellos", 0)) > hellos, 10.0)
        self.wait_for("re-armed after reset", self.board_ready, 15.0)
        self.wait_for("clock mapping", lambda d: d.get("clock_valid") == "1", 10.0)
        shots = self.collect_shots(5, 20.0)
        self.assertTrue(shots, "no shots after the reset")
        self.assertGreater(shots[0][0].boot_count, self.last_shot.boot_count)
        self.assertLess(shots[0][0].seq, 30, "seq should restart after a reset")
        type(self).last_shot = shots[-1][0]
        self.check_shots(shots, "after reset")

    def test_5_disconnect_and_reconnect(self):
        connections = int(self.diag["connections"])
        self.stop_board()
        self.wait_for("disconnect seen", lambda d: d.get("connected") == "0", 10.0)
        self.assertEqual(len(self.collect(1.5)), 0)
        self.start_board()
        self.wait_for("reconnected", lambda d: int(d.get("connections", 0)) > connections, 15.0)
        self.wait_for("re-armed after reconnect", self.board_ready, 15.0)
        self.wait_for("clock mapping", lambda d: d.get("clock_valid") == "1", 10.0)
        shots = self.collect_shots(5, 20.0)
        self.assertTrue(shots, "no shots after the reconnect")
        self.assertLess(shots[0][0].seq, 30, "a new board process starts counting from 0")
        # A new process is a new board session.
        self.assertGreater(shots[0][0].boot_count, self.last_shot.boot_count)
        self.check_shots(shots, "after reconnect")

    def test_6_gimbal_off_the_disc_and_transit_disarm(self):
        self.wait_for("armed", self.board_ready, 15.0)
        # Gimbal 0.9 rad up: the ray meets the disc plane 25 m above the hub, outside the rotor.
        self.pitch_pub.publish(Float64(0.9))
        d = self.wait_for("disarmed, ray off the disc", lambda d: d.get("board_armed") == "0", 10.0)
        self.assertIn("misses the disc", d["policy_reason"])
        self.pitch_pub.publish(Float64(0.0))
        self.wait_for("re-armed, ray on the disc", self.board_ready, 10.0)
        # Transit: 2 m/s along world +y (away from the disc), above disarm_speed_mps.
        type(self).uav_speed_y = 2.0
        d = self.wait_for("disarmed in transit", lambda d: d.get("board_armed") == "0", 10.0)
        self.assertEqual(d["policy_reason"].split(" (")[0], "in transit")
        # Still in transit while collecting: a hover (speed 0) would re-arm after dwell_s (1 s),
        # inside the 2 s window when the disarm was seen late (diagnostics at 1 Hz).
        shots = self.collect(2.0)
        type(self).uav_speed_y = 0.0
        self.assertEqual(len(shots), 0, "shots in transit")


if __name__ == "__main__":
    rostest.rosrun("camera_trigger", "test_bridge_board", BridgeBoardTest)
