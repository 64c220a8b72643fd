#!/usr/bin/env python3
"""rostest: the trigger link's rows of the fault matrix (docs/fault_matrix.md), on the running
trigger_bridge and fake_board.py (a real-time board on a pseudo-terminal that logs what it does:
BOOT / ARM / DISARM / EVT seq, with CLOCK_MONOTONIC times, to --event-log).

The test starts the board and the bridge itself (so it can kill and restart either) and publishes
the odometry, world -> turbine and an accepted TurbineMatch (UAV hovering 20 m in front of the
disc, as in test_bridge_board.py). Each row injects the fault, asserts the outcome and prints
`FAULT <row>: ...` with the measured times (wall clock, monotonic):
  1. serial unplug / replug: the board vanishes (process killed, device node gone): the bridge says
     `lost`, reports connected=0, reconnects when it is back, re-sends window and arming; every
     event the board emitted before the unplug was published; no shot counted lost.
  2. board reset (DTR reset / brown-out: SIGUSR1): the board boots disarmed, the bridge sees HELLO,
     re-arms it; a new boot_count; every event before and after published, none lost.
  3. bridge restart (SIGINT, as roslaunch stops a node): the bridge sends DISARM before it exits
     (the board logs DISARM, no EVT while no bridge runs); the new bridge reconnects and re-arms.
     (~bridge_disarms_on_exit false in faults.test asserts the old gap instead.)
  4. bridge crash (SIGKILL: no chance to disarm): the board's host-silence watchdog
     (kHostTimeoutMs, firmware/lib/trigger/config.h; fake_board.py does the same) disarms it
     within the timeout after the last host line, no EVT after that; the new bridge re-arms it.
"""
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rosparam
import rospkg
import rospy
import rostest
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Log

from camera_trigger.msg import Shot
from turbine_matching.msg import TurbineMatch

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from bridge_fixture import BoardObserver, window_is, yaw_tf  # noqa: E402
from test_bridge_board import TURBINE, UAV, WIN_CM  # noqa: E402

PERIOD_S = 1.0
BRIDGE = "/trigger_bridge"
YAML = os.path.join(rospkg.RosPack().get_path("camera_trigger"), "config", "trigger_bridge.yaml")
# the turbine the launch files load under ~turbine (turbine_description's default turbine)
TURBINE_FILE = os.path.join(rospkg.RosPack().get_path("turbine_description"), "config",
                            "turbines", "default.yaml")


def firmware_host_timeout_s():
    path = os.path.join(HERE, "..", "..", "..", "firmware", "lib", "trigger", "config.h")
    with open(path) as f:
        return int(re.search(r"kHostTimeoutMs\s*=\s*(\d+)", f.read()).group(1)) * 1e-3


def now_mono():
    return time.monotonic()


class BridgeFaults(BoardObserver, unittest.TestCase):
    clock = staticmethod(time.monotonic)  # now_mono: the board's event log is monotonic
    poll_s = 0.02

    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_bridge_faults")
        cls.tmp = tempfile.mkdtemp(prefix="camera_trigger_faults_")
        cls.pty = os.path.join(cls.tmp, "tty")
        cls.events = os.path.join(cls.tmp, "board_events.txt")
        cls.lock = threading.Lock()
        cls.shots = []  # (Shot, monotonic receive time)
        cls.diag = {}
        cls.rosout = []  # (monotonic, level, text) of the bridge
        cls.board = cls.bridge = None
        cls.stop = False
        rospy.Subscriber(BRIDGE + "/shots_out", Shot, cls.on_shot, queue_size=100)
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.on_diag, queue_size=10)
        rospy.Subscriber("/rosout", Log, cls.on_log, queue_size=100)
        cls.tf_thread = threading.Thread(target=cls.publish_world)
        cls.tf_thread.start()
        for params, ns in rosparam.load_file(YAML, default_namespace=BRIDGE):
            rosparam.upload_params(ns, params)
        for params, ns in rosparam.load_file(TURBINE_FILE, default_namespace=BRIDGE + "/turbine"):
            rosparam.upload_params(ns, params)  # as the launch files: turbine_description's file
        for k, v in (("port", cls.pty), ("reconnect_period_s", 0.5), ("status_period_s", 0.5),
                     ("turbine/rotor_tilt_deg", 0.0), ("arming/dwell_s", 1.0),
                     ("turbine_publisher", rospy.get_name()), ("ping_period_s", 0.25)):
            rospy.set_param(BRIDGE + "/" + k, v)
        cls.start_board()
        cls.start_bridge()

    @classmethod
    def tearDownClass(cls):
        cls.stop = True
        cls.tf_thread.join()
        cls.stop_bridge(signal.SIGINT)
        cls.stop_board(signal.SIGTERM)

    # ---------------------------------------------------------------- the world the bridge sees
    @classmethod
    def publish_world(cls):
        br = tf2_ros.TransformBroadcaster()
        match_pub = rospy.Publisher(BRIDGE + "/match_in", TurbineMatch, queue_size=5)
        while not cls.stop and not rospy.is_shutdown():
            now = rospy.Time.now()
            br.sendTransform([yaw_tf("world", "turbine", *TURBINE, now),
                              yaw_tf("world", "base_link", *UAV, now)])
            match_pub.publish(TurbineMatch(accepted=True, state=TurbineMatch.TRACKING,
                                           state_name="TRACKING", evidence_stamp=now))
            time.sleep(0.02)

    @classmethod
    def on_shot(cls, msg):
        with cls.lock:
            cls.shots.append((msg, now_mono()))

    @classmethod
    def on_log(cls, msg):
        if msg.name == BRIDGE:
            with cls.lock:
                cls.rosout.append((now_mono(), msg.level, msg.msg))

    # ---------------------------------------------------------------- processes
    @classmethod
    def start_board(cls):
        cls.board = subprocess.Popen(
            [sys.executable, os.path.join(HERE, "fake_board.py"), "--pty", cls.pty, "--period-s",
             str(PERIOD_S), "--distances-m", "20.0,10.0", "--event-log", cls.events])

    @classmethod
    def stop_board(cls, sig):
        if cls.board is not None and cls.board.poll() is None:
            cls.board.send_signal(sig)
            cls.board.wait(10)
        cls.board = None

    @classmethod
    def start_bridge(cls):
        cls.bridge = subprocess.Popen(["rosrun", "camera_trigger", "trigger_bridge",
                                       "__name:=" + BRIDGE.lstrip("/")])

    @classmethod
    def stop_bridge(cls, sig):
        if cls.bridge is not None and cls.bridge.poll() is None:
            cls.bridge.send_signal(sig)
            try:
                cls.bridge.wait(15)
            except subprocess.TimeoutExpired:
                cls.bridge.kill()
                cls.bridge.wait()
        cls.bridge = None

    # ---------------------------------------------------------------- observations
    def board_events(self, since=0.0):
        """[(t, kind, seq or None)] the board logged after `since` (monotonic)."""
        out = []
        with open(self.events) as f:
            for line in f:
                parts = line.split()
                t, kind = float(parts[0]), parts[1]
                if t >= since:
                    out.append((t, kind, int(parts[2]) if kind == "EVT" else None))
        return out

    def board_ready(self, d):
        return d.get("connected") == "1" and d.get("board_armed") == "1" and window_is(d, WIN_CM)

    def next_shot(self, timeout=20.0, after=None):
        """Waits for a shot received after `after` (monotonic; default now)."""
        after = now_mono() if after is None else after
        end = now_mono() + timeout
        while now_mono() < end:
            with self.lock:
                new = [s for s in self.shots if s[1] > after]
            if new:
                return new[0]
            time.sleep(0.01)
        self.fail("no shot within %.0f s" % timeout)

    def bridge_said_at(self, text, since):
        """Receive times of the bridge's /rosout messages containing `text` after `since`."""
        with self.lock:
            return [t for t, _, m in self.rosout if t >= since and text in m]

    def assert_every_event_published(self, t_from, t_to, boot_count, label):
        """Every EVT the board logged in [t_from, t_to] arrived as a Shot of `boot_count`."""
        sent = [seq for t, kind, seq in self.board_events(t_from) if kind == "EVT" and t <= t_to]
        with self.lock:
            got = {s.seq for s, _ in self.shots if s.boot_count == boot_count}
        self.assertTrue(sent, "%s: the board emitted no event to compare" % label)
        missing = sorted(set(sent) - got)
        self.assertEqual(missing, [], "%s: events the board emitted but the bridge never "
                         "published (boot_count %d)" % (label, boot_count))

    def ready_and_shooting(self):
        self.wait_for("armed with window %d-%d cm" % WIN_CM, self.board_ready, 40.0)
        self.wait_for("clock mapping", lambda d: d.get("clock_valid") == "1", 20.0)
        return self.next_shot(timeout=20.0)

    # ---------------------------------------------------------------- the rows
    def test_1_unplug_replug(self):
        t_start = now_mono()
        shot, _ = self.ready_and_shooting()
        shot, t_last = self.next_shot()  # the kill comes right after a shot: nothing in flight
        boot = shot.boot_count
        t0 = now_mono()
        self.board.kill()  # the USB device vanishes with the board's power
        self.board.wait()
        self.board = None
        if os.path.lexists(self.pty):
            os.unlink(self.pty)
        d = self.wait_for("disconnect seen", lambda d: d.get("connected") == "0", 15.0)
        t_diag = d["_t"] - t0
        said = self.bridge_said_at("lost", t0)
        self.assertTrue(said, "no 'trigger board ... lost' message")
        t_safe = said[0] - t0
        self.assert_every_event_published(t_start, t0, boot, "unplug")
        with self.lock:
            n = len(self.shots)
        time.sleep(1.5)
        with self.lock:
            self.assertEqual(len(self.shots), n, "shots while unplugged")
        t1 = now_mono()
        self.start_board()  # replug: a fresh board (it was powered off)
        self.wait_for("reconnected and re-armed", self.board_ready, 30.0)
        shot2, t_shot2 = self.next_shot(after=t1, timeout=30.0)
        self.assertGreater(shot2.boot_count, boot, "a new board session gets a new boot_count")
        self.assertLess(shot2.seq, 30)
        arm_t = [t for t, k, _ in self.board_events(t1) if k == "ARM"]
        self.assertTrue(arm_t, "the bridge never armed the replugged board")
        t_rearm = arm_t[0] - t1
        d = self.wait_for("diagnostics after the replug", lambda d: "_t" in d and d["_t"] > t_shot2)
        self.assertEqual(d["shots_lost"], "0")
        rospy.loginfo("FAULT unplug: 'lost' said %.2f s after the unplug (connected=0 on "
                      "/diagnostics after %.2f s); board re-armed %.2f s and first shot %.2f s "
                      "after the replug", t_safe, t_diag, t_rearm, t_shot2 - t1)
        self.__class__.measured["unplug"] = (t_safe, t_rearm, t_shot2 - t1)

    def test_2_board_reset(self):
        t_start = now_mono()
        shot, _ = self.ready_and_shooting()
        shot, _ = self.next_shot()
        boot = shot.boot_count
        hellos = int(self.diag["hellos"])
        t0 = now_mono()
        self.board.send_signal(signal.SIGUSR1)
        self.wait_for("HELLO after the reset", lambda d: int(d.get("hellos", 0)) > hellos, 15.0)
        boots = [t for t, k, _ in self.board_events(t0) if k == "BOOT"]
        self.assertTrue(boots, "the board did not reboot")
        t_disarmed = boots[0] - t0  # the firmware boots disarmed: safe at once
        self.assert_every_event_published(t_start, boots[0], boot, "before the reset")
        self.wait_for("re-armed after the reset", self.board_ready, 30.0)
        arms = [t for t, k, _ in self.board_events(boots[0]) if k == "ARM"]
        self.assertTrue(arms, "the bridge did not re-arm the board")
        shot2, t_shot2 = self.next_shot(after=boots[0], timeout=30.0)
        self.assertGreater(shot2.boot_count, boot)
        self.assertLess(shot2.seq, 30, "seq restarts after a reset")
        time.sleep(2.5)  # a few more shots of the new session
        self.assert_every_event_published(boots[0], now_mono() - 0.5, shot2.boot_count,
                                          "after the reset")
        d = self.wait_for("diagnostics", lambda d: d.get("_t", 0) > now_mono() - 0.1)
        self.assertEqual(d["shots_lost"], "0")
        rospy.loginfo("FAULT reset: board disarmed %.3f s after the reset (boots disarmed), "
                      "re-armed %.3f s and first shot %.2f s after it", t_disarmed, arms[0] - t0,
                      t_shot2 - t0)
        self.__class__.measured["reset"] = (t_disarmed, arms[0] - t0, t_shot2 - t0)

    def test_3_bridge_restart(self):
        self.restart_case(signal.SIGINT, "restart")  # as roslaunch stops (or respawns) the node

    def test_3b_bridge_restart_sigterm(self):
        # SIGTERM (systemd, docker stop, kill): roscpp handles only SIGINT; the bridge maps
        # SIGTERM to the same orderly shutdown (trigger_bridge_node.cpp onSigterm)
        self.restart_case(signal.SIGTERM, "restart_sigterm")

    def restart_case(self, sig, key):
        signame = signal.Signals(sig).name
        shot, _ = self.ready_and_shooting()
        shot, _ = self.next_shot()
        t0 = now_mono()
        self.stop_bridge(sig)
        t_exit = now_mono() - t0
        time.sleep(3.0)  # the bridge is away for a while: the rotor keeps turning
        down = self.board_events(t0)
        disarm = [t for t, k, _ in down if k == "DISARM"]
        fired = [seq for t, k, seq in down if k == "EVT"]
        t1 = now_mono()
        self.start_bridge()
        self.wait_for("reconnected and re-armed by the new bridge",
                      lambda d: d.get("_t", 0) > t1 and self.board_ready(d), 40.0)
        arms = [t for t, k, _ in self.board_events(t1) if k == "ARM"]
        self.assertTrue(arms, "the new bridge did not arm the board")
        t_rearm = arms[0] - t1
        shot2, t_shot2 = self.next_shot(after=t1, timeout=30.0)
        self.assertGreater(shot2.boot_count, 0)
        rospy.loginfo("FAULT bridge restart: bridge exited %.2f s after %s; board disarmed "
                      "%s; %d shot(s) fired while no bridge ran; re-armed %.2f s and first shot "
                      "%.2f s after the restart", t_exit, signame,
                      "%.2f s after %s" % (disarm[0] - t0, signame) if disarm else "NEVER",
                      len(fired), t_rearm, t_shot2 - t1)
        self.__class__.measured[key] = (disarm[0] - t0 if disarm else None, len(fired),
                                        t_rearm, t_shot2 - t1)
        if rospy.get_param("~bridge_disarms_on_exit"):
            self.assertTrue(disarm, "the board stayed armed while no bridge ran")
            # Before the bridge exited (it waits for OK DISARM), not the watchdog's much later.
            self.assertLess(disarm[0] - t0, t_exit)
            self.assertEqual([k for _, k, _ in down if k == "WATCHDOG"], [],
                             "disarmed by the board's watchdog, not by the bridge")
            self.assertEqual(fired, [], "shots fired while no bridge ran (lost: nobody stamps "
                             "or tags them)")
        else:
            # KNOWN GAP (docs/fault_matrix.md): trigger_bridge does not send DISARM when it stops,
            # so the board keeps firing with nobody recording the shots (a crash would need a
            # host-silence watchdog in the firmware). Asserted as it is, so that this fails the
            # day the bridge disarms on exit: then set bridge_disarms_on_exit:=true in
            # faults.test and the safe state is asserted instead. (rosunit's XML has no
            # "skipped": a skipTest here would be counted as a pass.)
            self.assertFalse(disarm, "the bridge now disarms on exit: set bridge_disarms_on_exit")
            self.assertTrue(fired, "no shot while no bridge ran: the board was disarmed")

    def test_4_bridge_crash(self):
        timeout_s = firmware_host_timeout_s()
        ping_s = rospy.get_param(BRIDGE + "/ping_period_s")
        status_s = rospy.get_param(BRIDGE + "/status_period_s")
        self.assertLess(max(ping_s, status_s), timeout_s / 2.0)
        shot, _ = self.ready_and_shooting()
        shot, _ = self.next_shot()
        t0 = now_mono()
        self.bridge.kill()  # SIGKILL: a crash, no chance to send DISARM
        self.bridge.wait()
        self.bridge = None
        end = t0 + timeout_s + 10.0
        wd = []
        while not wd and now_mono() < end:
            time.sleep(0.05)
            wd = [t for t, k, _ in self.board_events(t0) if k == "WATCHDOG"]
        self.assertTrue(wd, "the board stayed armed %.0f s after the bridge was killed"
                        % (timeout_s + 10.0))
        t_wd = wd[0] - t0
        # The last host line came at most one ping/status period before the kill; the watchdog
        # counts from it. Not earlier than that (it is the timeout, not something else), and
        # the board's reaction itself is one loop (5 ms): the upper bound only allows for load.
        self.assertGreater(t_wd, timeout_s - max(ping_s, status_s) - 0.1)
        self.assertLess(t_wd, timeout_s + 1.0)
        time.sleep(2.5)  # still no bridge: nothing may fire after the watchdog
        down = self.board_events(t0)
        after = [seq for t, k, seq in down if k == "EVT" and t > wd[0]]
        before = [seq for t, k, seq in down if k == "EVT" and t <= wd[0]]
        self.assertEqual(after, [], "shots after the watchdog disarmed the board")
        t1 = now_mono()
        self.start_bridge()
        self.wait_for("reconnected and re-armed by the new bridge",
                      lambda d: d.get("_t", 0) > t1 and self.board_ready(d), 40.0)
        arms = [t for t, k, _ in self.board_events(t1) if k == "ARM"]
        self.assertTrue(arms, "the new bridge did not arm the board")
        shot2, t_shot2 = self.next_shot(after=t1, timeout=30.0)
        rospy.loginfo("FAULT bridge crash: board disarmed by its watchdog %.2f s after SIGKILL "
                      "(timeout %.1f s after the last host line); %d shot(s) fired between the "
                      "kill and the watchdog (unrecorded), 0 after; re-armed %.2f s and first "
                      "shot %.2f s after the restart", t_wd, timeout_s, len(before),
                      arms[0] - t1, t_shot2 - t1)
        self.__class__.measured["crash"] = (t_wd, len(before), arms[0] - t1, t_shot2 - t1)


BridgeFaults.measured = {}

if __name__ == "__main__":
    rostest.rosrun("camera_trigger", "test_bridge_faults", BridgeFaults)
