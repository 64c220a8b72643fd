"""param_loader.ros_timer: GuardedTimer's jump detection and error guard, ContinuousClock, on a
fake clock and a fake timer (no master). The running nodes are tested by rostests:
trajectory_gen/test/rostest/time_jump.test, camera_trigger/test/tagger/time_jump.test and
turbine_inspection/test/executive/executive_timejump.test."""
import rospy

from param_loader.ros_timer import ContinuousClock, GuardedTimer


class FakeTimer:
    def __init__(self, duration, cb):
        self.duration, self.cb, self.stopped = duration, cb, False

    def shutdown(self):
        self.stopped = True


def make(monkeypatch, period_s=0.1, fail_at=(), **kw):
    clock = {"t": 100.0}
    monkeypatch.setattr(rospy.Time, "now", staticmethod(lambda: rospy.Time.from_sec(clock["t"])))
    seen, jumps = [], []

    def cb(_e):
        seen.append(clock["t"])
        if clock["t"] in fail_at:
            raise RuntimeError("boom at %.1f" % clock["t"])

    holder = {}

    def factory(d, tick):
        holder["t"] = FakeTimer(d, tick)
        return holder["t"]

    g = GuardedTimer(period_s, cb, "test", on_jump_back=lambda j: jumps.append(("back", j)),
                     on_jump_forward=lambda j: jumps.append(("fwd", j)), timer_factory=factory,
                     **kw)
    return g, holder["t"], clock, seen, jumps


def test_backward_jump_is_reported_once_and_the_timer_goes_on(monkeypatch):
    g, t, clock, seen, jumps = make(monkeypatch)
    assert abs(t.duration.to_sec() - 0.1) < 1e-9
    for now in (100.0, 100.1, 40.0, 40.1, 40.2):
        clock["t"] = now
        t.cb(None)
    assert seen == [100.0, 100.1, 40.0, 40.1, 40.2]
    assert g.jumps_back == 1 and len(jumps) == 1 and jumps[0][0] == "back"
    assert abs(jumps[0][1] - 60.1) < 1e-6, jumps


def test_forward_jump_beyond_the_threshold_is_reported(monkeypatch):
    g, t, clock, seen, jumps = make(monkeypatch)
    for now in (100.0, 105.0, 5000.0, 5000.1):
        clock["t"] = now
        t.cb(None)
    # 5 s is below the default 10 s + 2 periods: not a jump
    assert g.jumps_forward == 1 and jumps == [("fwd", 4895.0)], jumps
    assert seen == [100.0, 105.0, 5000.0, 5000.1]


def test_a_failing_callback_is_counted_and_the_timer_goes_on(monkeypatch):
    g, t, clock, seen, _ = make(monkeypatch, fail_at=(100.1,))
    for now in (100.0, 100.1, 100.2):
        clock["t"] = now
        t.cb(None)  # must not raise: rospy.Timer's thread would die
    assert g.errors == 1 and seen == [100.0, 100.1, 100.2]
    g.shutdown()
    assert t.stopped


def test_the_real_timer_is_built_with_reset(monkeypatch):
    made = {}

    class Spy:
        def __init__(self, d, cb, reset=False):
            made.update(d=d, reset=reset)

        def shutdown(self):
            pass

    monkeypatch.setattr(rospy, "Timer", Spy)
    GuardedTimer(0.25, lambda e: None, "spy")
    assert made["reset"] is True and abs(made["d"].to_sec() - 0.25) < 1e-9


def test_continuous_clock_absorbs_jumps(monkeypatch):
    g, t, clock, _, _ = make(monkeypatch)
    cc = ContinuousClock(lambda: clock["t"])
    g.on_jump_back, g.on_jump_forward = cc.jumped_back, cc.jumped_forward
    out = []
    for now in (100.0, 100.1, 40.0, 40.1, 9000.0, 9000.1):
        clock["t"] = now
        t.cb(None)
        out.append(cc.now_s())
    assert all(b >= a for a, b in zip(out, out[1:])), out
    assert abs(out[-1] - 100.3) < 1e-6, out  # each jump costs at most one period
