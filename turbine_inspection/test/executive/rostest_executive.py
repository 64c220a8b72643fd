#!/usr/bin/env python3
"""rostest of the running executive_node flying the TOPP tracker emulator (uav_sim_node, gusts
on). The test is the matcher (TurbineMatch at 10 Hz: accepted / not accepted / stale evidence,
its pose) and the trigger bridge (trigger_bridge/arm, /disarm, a shot every 0.3 s while armed).
One case per .test file (argument): replan, pause, abort, gating, timejump (use_sim_time: the test
drives /clock and sends it back mid-dwell). Waits are on states, never on durations (the machine
is loaded); the time limits are generous. The test's own periodic publishers run on wall-clock
threads, so a time jump cannot stop them."""
import math
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger, TriggerResponse
from trajectory_msgs.msg import MultiDOFJointTrajectory

from camera_trigger.msg import Shot
from turbine_matching.msg import TurbineMatch
from turbine_inspection.msg import ExecutiveState

from trajectory_gen.params import inspection_from_dict, turbine_from_dict
from turbine_inspection.flight_plan import FlightPlan

POSE = [10.0, -5.0, 0.0, 0.5]
EX = "/executive"
WAIT_S = 240.0
CASE = "replan"
CASES = ("replan", "pause", "abort", "gating", "timejump")
CLOCK_START_S = 1000.0  # timejump: /clock starts here ...
JUMP_BACK_S = 500.0  # ... and goes back this far mid-dwell (a bag loop)


def every(period_s, fn):
    """fn() every period_s of wall time on a daemon thread (rospy.Timer would follow /clock)."""
    def loop():
        while not rospy.is_shutdown():
            try:
                fn(None)
            except rospy.ROSException:  # publishing during shutdown
                return
            time.sleep(period_s)
    threading.Thread(target=loop, daemon=True).start()


class SimClock:
    """timejump case: /clock advancing 10 ms per 10 ms of wall time; jump_back() sends it back."""

    def __init__(self):
        self.lock = threading.Lock()
        self.t = CLOCK_START_S
        self.pub = rospy.Publisher("/clock", Clock, queue_size=10)
        threading.Thread(target=self.run, daemon=True).start()

    def run(self):
        while not rospy.is_shutdown():
            with self.lock:
                self.t += 0.01
                t = self.t
            try:
                self.pub.publish(Clock(clock=rospy.Time.from_sec(t)))
            except rospy.ROSException:  # publishing during shutdown
                return
            time.sleep(0.01)

    def jump_back(self, s):
        with self.lock:
            before = self.t
            self.t -= s
            return before, self.t


class World:
    """The fake matcher and trigger, and what the test observes."""

    def __init__(self):
        self.lock = threading.Condition()
        # the gating case starts without an accepted match (no leg may ever have been sent)
        first = "not_accepted" if CASE == "gating" else "ok"
        self.mode, self.pose = first, list(POSE)
        self.mode_log = [(time.time(), first)]
        self.states, self.trajs, self.odoms = [], [], []
        self.armed, self.arm_calls = False, []
        self.match_pub = rospy.Publisher("/turbine_matching/matcher/match_out", TurbineMatch,
                                         queue_size=5)
        self.shot_pub = rospy.Publisher("/trigger_bridge/shots_out", Shot, queue_size=10)
        self.init_pub = rospy.Publisher("/initial_pose", PoseStamped, queue_size=1, latch=True)
        rospy.Service("/trigger_bridge/arm", Trigger, lambda r: self.on_arm(True))
        rospy.Service("/trigger_bridge/disarm", Trigger, lambda r: self.on_arm(False))
        rospy.Subscriber(EX + "/state", ExecutiveState, self.on_state)
        rospy.Subscriber("/tracker/input_trajectory", MultiDOFJointTrajectory, self.on_traj)
        rospy.Subscriber("/odometry", Odometry, self.on_odom)
        every(0.1, self.publish_match)
        every(0.3, self.publish_shot)
        turbine = turbine_from_dict(rospy.get_param(EX + "/trajectory/turbine"))
        insp = inspection_from_dict(rospy.get_param(EX + "/trajectory/inspection"))
        self.turbine, self.insp = turbine, insp
        self.plan = FlightPlan(turbine, insp, POSE)
        # the UAV takes over 3 m above the start of the planned route
        self.start = self.plan.traj.pos[0] + np.array([0.0, 0.0, 3.0])
        ps = PoseStamped()
        ps.header.frame_id = "world"
        ps.header.stamp = rospy.Time.now()
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = self.start.tolist()
        ps.pose.orientation.w = 1.0
        self.init_pub.publish(ps)

    def set_mode(self, mode, pose=None):
        with self.lock:
            self.mode = mode
            if pose is not None:
                self.pose = list(pose)
            self.mode_log.append((time.time(), mode))

    def mode_at(self, t):
        m = self.mode_log[0][1]
        for tt, mm in self.mode_log:
            if tt <= t:
                m = mm
        return m

    def publish_match(self, _e):
        with self.lock:
            mode, pose = self.mode, self.pose
        m = TurbineMatch()
        m.header.frame_id = "world"
        m.header.stamp = rospy.Time.now() - rospy.Duration(8.0 if mode == "stale" else 0.1)
        m.x_m, m.y_m, m.z_m, m.yaw_rad = pose
        m.pose.position.x, m.pose.position.y, m.pose.position.z = pose[:3]
        m.pose.orientation.z, m.pose.orientation.w = math.sin(pose[3] / 2), math.cos(pose[3] / 2)
        m.accepted = mode != "not_accepted"
        m.status = "fixture: " + mode
        self.match_pub.publish(m)

    def publish_shot(self, _e):
        if self.armed:
            s = Shot()
            s.header.stamp = rospy.Time.now()
            self.shot_pub.publish(s)

    def on_arm(self, on):
        with self.lock:
            self.armed = on
            self.arm_calls.append((time.time(), on, self.mode))
        return TriggerResponse(True, "armed" if on else "disarmed")

    def on_state(self, m):
        with self.lock:
            self.states.append((time.time(), m))
            self.lock.notify_all()

    def on_traj(self, m):
        with self.lock:
            self.trajs.append((time.time(), m))
            self.lock.notify_all()

    def on_odom(self, m):
        p, v = m.pose.pose.position, m.twist.twist.linear
        with self.lock:
            self.odoms.append((time.time(), np.array([p.x, p.y, p.z]),
                               math.sqrt(v.x ** 2 + v.y ** 2 + v.z ** 2),
                               m.header.stamp.to_sec()))
            self.lock.notify_all()

    def wait(self, pred, what, timeout=WAIT_S):
        with self.lock:
            ok = self.lock.wait_for(lambda: pred() or rospy.is_shutdown(), timeout)
        assert ok and not rospy.is_shutdown(), "timed out waiting for %s; last state: %s" % (
            what, self.last_state_text())

    def last_state(self):
        return self.states[-1][1] if self.states else None

    def last_state_text(self):
        s = self.last_state()
        return "-" if s is None else "%s (%s) station %d done %d" % (s.name, s.reason,
                                                                    s.station_index,
                                                                    s.stations_done)

    def in_state(self, name, station_index=None, done=None):
        s = self.last_state()
        return s is not None and s.name == name and (
            station_index is None or s.station_index == station_index) and (
            done is None or s.stations_done >= done)

    def call(self, what):
        rospy.wait_for_service(EX + "/" + what, 30.0)
        return rospy.ServiceProxy(EX + "/" + what, Trigger)()

    def flown(self):
        with self.lock:
            return np.array([o[1] for o in self.odoms])


def traj_end(msg):
    t = msg.points[-1].transforms[0].translation
    return np.array([t.x, t.y, t.z])


class TestExecutive(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_executive")
        cls.clock = SimClock() if CASE == "timejump" else None
        if cls.clock is not None:
            while rospy.Time.now().to_sec() < CLOCK_START_S and not rospy.is_shutdown():
                time.sleep(0.05)  # the test's own ROS time has started
        cls.w = World()

    def test_case(self):
        getattr(self, "case_" + CASE)()

    # -------------------------------------------------------------------------------------
    def case_replan(self):
        """A re-plan after two stations continues at the third, not the first."""
        w = self.w
        w.wait(lambda: w.in_state("TRANSFER", 2, done=2), "TRANSFER to station index 2")
        n_before = len(w.trajs)
        moved = [POSE[0] + 0.8, POSE[1] + 0.3, POSE[2], POSE[3] + math.radians(1.0)]
        t_move = time.time()
        w.set_mode("ok", moved)
        w.wait(lambda: len(w.trajs) > n_before, "the re-planned leg")
        w.wait(lambda: w.in_state("DWELL", 2) or w.in_state("TRANSFER", 3), "station 2 reached")
        after = [s for t, s in w.states if t >= t_move]
        self.assertTrue(after)
        for s in after:
            if s.name in ("TRANSFER", "DWELL"):
                self.assertGreaterEqual(s.station_index, 2, "flew back to station %d after "
                                        "the re-plan" % s.station_index)
        # a leg sent after the move ends at station index 2 of the NEW plan (not necessarily the
        # first one after t_move: a leg of the old plan may leave before the executive has seen
        # the moved match, which is the race that made this check flaky)
        new_plan = FlightPlan(w.turbine, w.insp, moved)
        new2, old2 = new_plan.stations[2].position, w.plan.stations[2].position
        self.assertGreater(np.linalg.norm(new2 - old2), 0.3)
        ends = [traj_end(t[1]) for t in w.trajs[n_before:]]
        self.assertTrue(any(np.linalg.norm(e - new2) < 1e-3 for e in ends),
                        "no leg to the new plan's station 2: ends %s" % ends)
        w.wait(lambda: w.last_state().stations_done >= 3, "station 2 done after the re-plan")
        self.assertFalse(any(s.station_index in (0, 1) and s.name == "DWELL" for t, s in
                             w.states if t >= t_move))

    def case_pause(self):
        """Pause holds (disarmed, no new leg, the UAV stops), resume continues the station."""
        w = self.w
        w.wait(lambda: w.in_state("TRANSFER", 1), "TRANSFER to station index 1")
        self.assertTrue(w.call("pause").success)
        w.wait(lambda: w.in_state("PAUSED"), "PAUSED")
        n_traj, n_arm = len(w.trajs), len(w.arm_calls)
        w.wait(lambda: w.odoms and w.odoms[-1][2] < 0.3, "the UAV stopped")
        p0 = w.flown()[-1]
        t0 = time.time()
        w.wait(lambda: w.odoms and w.odoms[-1][0] > t0 + 3.0, "3 s of odometry while paused")
        drift = np.linalg.norm(w.flown()[-1] - p0)
        self.assertLess(drift, 1.5, "moved %.2f m while paused" % drift)
        self.assertEqual(len(w.trajs), n_traj, "a leg was sent while paused")
        self.assertFalse([c for c in w.arm_calls[n_arm:] if c[1]], "armed while paused")
        self.assertTrue(w.in_state("PAUSED"))
        self.assertTrue(w.call("resume").success)
        w.wait(lambda: w.in_state("TRANSFER", 1), "TRANSFER to station index 1 again")
        w.wait(lambda: w.last_state().stations_done >= 2, "station index 1 done after resume")

    def case_abort(self):
        """Abort flies a clearance-checked path back to the start point and disarms."""
        w = self.w
        w.wait(lambda: w.in_state("DWELL", 1), "DWELL at station index 1")
        self.assertTrue(w.call("abort").success)
        w.wait(lambda: w.in_state("ABORT"), "ABORT")
        w.wait(lambda: w.in_state("ABORTED"), "ABORTED", timeout=WAIT_S)
        self.assertFalse(w.armed, "still armed after the abort")
        end = w.flown()[-1]
        self.assertLess(np.linalg.norm(end - w.start), 1.0 + 0.5)
        flown = w.flown()
        c = w.plan.clearance_along(flown)
        self.assertGreaterEqual(c, w.insp.safe_distance, "clearance flown %.2f m" % c)

    def case_gating(self):
        """No leg while the match is not accepted or its evidence is stale; hold when it goes
        stale in flight; continue once fresh."""
        w = self.w
        w.set_mode("not_accepted")
        w.wait(lambda: w.in_state("WAIT_MATCH") and "not accepted" in w.last_state().reason,
               "WAIT_MATCH (not accepted)")
        t0 = time.time()
        w.wait(lambda: w.odoms and w.odoms[-1][0] > t0 + 3.0, "3 s of odometry")
        self.assertEqual(len(w.trajs), 0, "a leg was sent without an accepted match")
        w.set_mode("stale")
        w.wait(lambda: w.in_state("WAIT_MATCH") and "stale" in w.last_state().reason,
               "WAIT_MATCH (stale)")
        t0 = time.time()
        w.wait(lambda: w.odoms and w.odoms[-1][0] > t0 + 3.0, "3 s of odometry")
        self.assertEqual(len(w.trajs), 0, "a leg was sent on a stale match")
        w.set_mode("ok")
        w.wait(lambda: len(w.trajs) >= 1, "the first leg once the match is fresh")
        w.wait(lambda: w.in_state("TRANSFER", 1), "TRANSFER to station index 1")
        w.set_mode("stale")
        w.wait(lambda: w.in_state("HOLD"), "HOLD on a stale match")
        n = len(w.trajs)
        t0 = time.time()
        w.wait(lambda: w.odoms and w.odoms[-1][0] > t0 + 3.0, "3 s of odometry in HOLD")
        self.assertEqual(len(w.trajs), n, "a leg was sent in HOLD")
        self.assertFalse(w.armed)
        w.set_mode("ok")
        w.wait(lambda: w.in_state("TRANSFER", 1), "TRANSFER again once fresh")
        w.wait(lambda: w.last_state().stations_done >= 2, "station index 1 done")
        for t, _m in w.trajs:  # (a leg may follow the last fresh match by one tick)
            self.assertTrue(w.mode_at(t) == "ok" or w.mode_at(t - 0.3) == "ok",
                            "a leg at %.1f while %s" % (t, w.mode_at(t)))
        for t, on, mode in w.arm_calls:
            if on:
                self.assertEqual(mode, "ok")

    def case_timejump(self):
        """ROS time goes back 500 s mid-dwell (a bag loop): the executive and the UAV emulator
        keep working (rospy's plain Timer thread dies with ROSTimeMovedBackwardsException), and
        on a clock continuous across the jump (a dwell, a settle, the tracker emulator's popping
        carry on: without it they wait until ROS time is back where it was, 500 s later)."""
        w = self.w
        w.wait(lambda: w.in_state("DWELL", 1), "DWELL at station index 1")
        done_before = w.last_state().stations_done
        t_before, t_after = self.clock.jump_back(JUMP_BACK_S)

        def after(stamp_s):  # stamped on the new timeline: [t_after, CLOCK_START_S)
            return t_after - 0.5 <= stamp_s < CLOCK_START_S

        def odom_after():
            return [o for o in w.odoms if after(o[3])]

        def states_after():
            return [s for _t, s in w.states if after(s.header.stamp.to_sec())]

        w.wait(lambda: odom_after(), "odometry stamped after the jump (uav_sim's timer alive)")
        first_odom = odom_after()[0][3] - t_after
        w.wait(lambda: states_after(), "an executive state stamped after the jump")
        w.wait(lambda: any(s.stations_done > done_before for s in states_after()),
               "the station of the jump done after it")
        done_1 = next(s for s in states_after() if s.stations_done > done_before)
        done_1_s = done_1.header.stamp.to_sec() - t_after
        # a whole leg flown and a whole station done on the new timeline
        w.wait(lambda: any(s.stations_done > done_before + 1 for s in states_after()),
               "the next station done after the jump")
        moved = np.linalg.norm(odom_after()[-1][1] - odom_after()[0][1])
        print("timejump: jump back %.0f s at ROS %.1f s: first odometry %.2f s, the dwell's "
              "station done %.2f s (ROS time) after the jump; flown %.1f m since" % (
                  JUMP_BACK_S, t_before, first_odom, done_1_s, moved))
        self.assertLess(first_odom, 20.0, "the first odometry after the jump came %.1f s (ROS) "
                        "after it: the UAV emulator waited for its old clock" % first_odom)
        self.assertLess(done_1_s, 100.0, "the dwell of the jump ended %.1f s (ROS) after it: "
                        "the executive waited for its old clock" % done_1_s)
        self.assertGreater(moved, 1.0, "the UAV moved %.2f m after the jump" % moved)
        self.assertFalse([s for s in states_after() if s.name in ("FAILED", "HOLD")],
                         "FAILED/HOLD after the jump: %s" % [
                             (s.name, s.reason) for s in states_after()
                             if s.name in ("FAILED", "HOLD")])


if __name__ == "__main__":
    cases = [a for a in sys.argv[1:] if a in CASES]
    if len(cases) != 1:
        sys.exit("usage: rostest_executive.py %s (got %s)" % ("|".join(CASES), sys.argv))
    CASE = cases[0]
    sys.argv = [a for a in sys.argv if a != CASE]
    rostest.rosrun("turbine_inspection", "executive_" + CASE, TestExecutive, sys.argv)
