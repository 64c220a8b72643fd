"""The stack's one rospy timer that survives ROS time jumps and callback errors (issue 11).

    from param_loader.ros_timer import GuardedTimer, ContinuousClock
    self.timer = GuardedTimer(0.1, self.on_timer, "executive", on_jump_back=self.on_jump_back)

rospy.Timer's thread dies with ROSTimeMovedBackwardsException when /clock goes back (a bag loop,
`launch/replay.launch loop:=true`, a simulator restart) and on any exception of its callback; the
node then silently stops working. GuardedTimer runs rospy's Timer with `reset=True` (its Rate
restarts from the new time instead of raising) and wraps the callback: a backward jump is logged
once and handed to `on_jump_back(jump_s)` before the next tick; a forward jump larger than
`forward_jump_s` (default 10 s + 2 periods) is logged and handed to `on_jump_forward(jump_s)`;
an exception of the callback is logged with its traceback (throttled) and the timer goes on.

ContinuousClock is what a node whose state machine holds time stamps (dwell, settle, a simulated
tracker) feeds to its core instead of ROS time: ROS time plus an offset that absorbs every jump,
so the core's clock neither goes back nor leaps forward; ages of stamped messages are still
measured on ROS time.

It lives in the param_loader package (a sibling of the loader module, not in it) because every
Python node of the stack already depends on param_loader, and both are the same kind of thing:
the shared node plumbing of docs/CONTRACTS.md 8.1 that no package may copy.
"""
import threading
import traceback

__all__ = ["GuardedTimer", "ContinuousClock"]


class GuardedTimer:
    def __init__(self, period_s, callback, name, on_jump_back=None, on_jump_forward=None,
                 forward_jump_s=None, logger_name=None, timer_factory=None):
        import rospy  # only here: the module imports without a ROS installation

        self.period_s = float(period_s)
        self.callback = callback
        self.name = name
        self.on_jump_back = on_jump_back
        self.on_jump_forward = on_jump_forward
        self.forward_jump_s = (10.0 + 2 * self.period_s if forward_jump_s is None
                               else float(forward_jump_s))
        self.logger_name = logger_name
        self.errors = 0
        self.jumps_back = 0
        self.jumps_forward = 0
        self._last = None
        self._rospy = rospy
        make = timer_factory or (lambda d, cb: rospy.Timer(d, cb, reset=True))
        self._timer = make(rospy.Duration.from_sec(self.period_s), self._tick)

    def _log(self, fn, *args):
        if self.logger_name:
            fn(*args, logger_name=self.logger_name)
        else:
            fn(*args)

    def _tick(self, event):
        rospy = self._rospy
        try:
            now = rospy.Time.now()
            if self._last is not None and now < self._last:
                self.jumps_back += 1
                jump_s = (self._last - now).to_sec()
                self._log(rospy.logwarn, "%s: ROS time moved backwards by %.3f s (bag loop or "
                          "simulator restart): timer restarted from the new time", self.name,
                          jump_s)
                self._last = now
                if self.on_jump_back is not None:
                    self.on_jump_back(jump_s)
            elif self._last is not None and (now - self._last).to_sec() > self.forward_jump_s:
                self.jumps_forward += 1
                jump_s = (now - self._last).to_sec()
                self._log(rospy.loginfo, "%s: ROS time jumped forward by %.3f s", self.name,
                          jump_s)
                self._last = now
                if self.on_jump_forward is not None:
                    self.on_jump_forward(jump_s)
            self._last = now
            self.callback(event)
        except Exception:  # noqa: BLE001 - the timer must survive anything the callback raises
            self.errors += 1
            self._log(rospy.logerr_throttle, 5.0, "%s: timer callback failed (%d so far), the "
                      "timer keeps running:\n%s" % (self.name, self.errors,
                                                    traceback.format_exc()))

    def shutdown(self):
        self._timer.shutdown()


class ContinuousClock:
    """ROS time (s) + an offset absorbing time jumps: `now_s()` never goes back and never leaps
    by more than the jump threshold of the timer that reports the jumps. Thread-safe."""

    def __init__(self, get_time_s=None):
        if get_time_s is None:
            import rospy

            get_time_s = rospy.get_time
        self._get = get_time_s
        self._offset_s = 0.0
        self._latest_s = None
        self._lock = threading.Lock()

    def jumped_back(self, jump_s):
        with self._lock:
            self._offset_s += float(jump_s)

    def jumped_forward(self, jump_s):
        with self._lock:
            self._offset_s -= float(jump_s)

    @property
    def offset_s(self):
        with self._lock:
            return self._offset_s

    def now_s(self):
        """Never less than an earlier answer (also between a jump and its report)."""
        with self._lock:
            t = self._get() + self._offset_s
            if self._latest_s is not None and t < self._latest_s:
                t = self._latest_s
            self._latest_s = t
            return t
