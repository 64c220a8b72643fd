"""What the trigger bridge's rostests share (test_bridge_board, test_bridge_faults,
rostest_bridge_seed): a TF builder and a mixin that watches the bridge's "trigger board" diagnostics
and its Shot topic. The test class holds the state as class attributes: `lock`, `diag` (the last
board status as a dict) and `shots`."""
import math
import time

from geometry_msgs.msg import TransformStamped

BOARD_STATUS = "trigger board"  # the bridge's DiagnosticStatus name ends with this


def tf(parent, child, xyz, yaw, stamp, pitch=0.0):
    """A TransformStamped: translation `xyz`, yaw about z, then pitch about the new y (+pitch turns
    x down)."""
    t = TransformStamped()
    t.header.stamp = stamp
    t.header.frame_id = parent
    t.child_frame_id = child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = xyz
    cy, sy, cp, sp = math.cos(yaw / 2), math.sin(yaw / 2), math.cos(pitch / 2), math.sin(pitch / 2)
    t.transform.rotation.w = cy * cp
    t.transform.rotation.x = -sy * sp
    t.transform.rotation.y = cy * sp
    t.transform.rotation.z = sy * cp
    return t


def yaw_tf(parent, child, x, y, z, yaw, stamp):
    return tf(parent, child, (x, y, z), yaw, stamp)


def window_is(d, win_cm):
    """The board status `d` reports the detection window `win_cm` (lo, hi), to 1 cm."""
    try:
        lo, hi = (int(v) for v in d.get("board_win_cm", "").split("-"))
    except ValueError:
        return False
    return abs(lo - win_cm[0]) <= 1 and abs(hi - win_cm[1]) <= 1


class BoardObserver:
    """Mixin for a unittest.TestCase: `on_diag` is the /diagnostics callback; `wait_for` polls the
    last board status; `collect_shots` waits for shots. `clock` is what stamps `diag["_t"]` and
    bounds the waits (time.time; a test may use time.monotonic)."""

    clock = staticmethod(time.time)
    poll_s = 0.05

    @classmethod
    def on_diag(cls, msg):
        for st in msg.status:
            if st.name.endswith(BOARD_STATUS):
                with cls.lock:
                    cls.diag = {kv.key: kv.value for kv in st.values}
                    cls.diag["_t"] = cls.clock()

    def wait_for(self, what, pred, timeout=30.0):
        """The first board status for which `pred` holds; fails naming `what` and the last status."""
        import rospy  # here, so the module imports without a ROS environment
        end = self.clock() + timeout
        while self.clock() < end and not rospy.is_shutdown():
            with self.lock:
                d = dict(self.diag)
            if pred(d):
                return d
            time.sleep(self.poll_s)
        with self.lock:
            self.fail("timed out after %.0f s waiting for %s; last diagnostics %s"
                      % (timeout, what, self.diag))

    def collect_shots(self, count, timeout):
        """Clears the shots, then waits up to `timeout` for `count` (fw_sim on a loaded machine runs
        slower than wall-clock time); returns what arrived."""
        with self.lock:
            self.shots.clear()
        end = self.clock() + timeout
        while self.clock() < end:
            with self.lock:
                if len(self.shots) >= count:
                    break
            time.sleep(self.poll_s)
        with self.lock:
            return list(self.shots)
