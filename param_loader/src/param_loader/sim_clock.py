"""Test fixture for the time-jump rostests of rospy nodes that use `ros_timer` (trajectory_gen's
trajectory_node, camera_trigger's image_tagger, ...): a /clock publisher (1x wall speed) that can jump, and a /tf publisher stamped with
it, for time-jump tests of rospy nodes under /use_sim_time (a bag loop = a jump backwards)."""
import math
import threading
import time

import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped
from rosgraph_msgs.msg import Clock


class SimClock:
    """Publishes /clock every `period_s` of wall time, advancing at 1x; `jump_to` sets it."""

    def __init__(self, start_s, period_s=0.01):
        self._t = float(start_s)
        self._period = period_s
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self._listeners = []
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        while not self._stop.is_set():
            with self._lock:
                self._t += self._period
                stamp = rospy.Time.from_sec(self._t)
            self._pub.publish(Clock(clock=stamp))
            for fn in list(self._listeners):
                fn(stamp)
            time.sleep(self._period)

    def now(self):
        with self._lock:
            return rospy.Time.from_sec(self._t)

    def jump_to(self, t_s):
        with self._lock:
            self._t = float(t_s)

    def on_tick(self, fn):
        self._listeners.append(fn)

    def stop(self):
        self._stop.set()
        self._thread.join()


class TfPublisher:
    """Broadcasts `parent -> child` (x, y, z, yaw) transforms on /tf every `every` clock ticks,
    stamped with the clock's current time. `poses[(parent, child)]` may be changed at any time."""

    def __init__(self, clock, poses, every=10):
        self.poses = dict(poses)
        self._br = tf2_ros.TransformBroadcaster()
        self._n, self._every = 0, every
        clock.on_tick(self._tick)

    def _tick(self, stamp):
        self._n += 1
        if self._n % self._every:
            return
        msgs = []
        for (parent, child), (x, y, z, yaw) in list(self.poses.items()):
            t = TransformStamped()
            t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, parent, child
            t.transform.translation.x, t.transform.translation.y = x, y
            t.transform.translation.z = z
            t.transform.rotation.z, t.transform.rotation.w = math.sin(yaw / 2), math.cos(yaw / 2)
            msgs.append(t)
        self._br.sendTransform(msgs)


class RosoutWatcher:
    """Collects /rosout messages of one node (to assert on the message a fault produces)."""

    def __init__(self, node_name):
        from rosgraph_msgs.msg import Log

        self.node = node_name
        self.msgs = []
        self._lock = threading.Lock()
        self._sub = rospy.Subscriber("/rosout", Log, self._cb, queue_size=100)

    def _cb(self, msg):
        if msg.name == self.node:
            with self._lock:
                self.msgs.append(msg.msg)

    def wait_for(self, text, timeout_s):
        deadline = time.time() + timeout_s
        while time.time() < deadline:
            with self._lock:
                hits = [m for m in self.msgs if text in m]
            if hits:
                return hits
            time.sleep(0.05)
        return []
