"""The bag of the matching topics in the inspection folder (issue 18.4, CONTRACTS 8.4).

``BagRecorder`` runs ``rosbag record`` (the ROS tool, as a child process) into
``<inspection dir>/matching.bag`` from the mission's start to its report: rosbag writes
``matching.bag.active`` and renames it when it closes (SIGINT), the folder is new for every
inspection, so nothing is overwritten. ``summary()`` reads the closed bag back (rosbag API): the
topics with their types and message counts, the time span and the size, for report.json.

The LiDAR clouds are NOT recorded by default: the simulated OS1-64 cloud is ~0.7 MB per scan at
10 Hz (~6-7 MB/s, ~1.6 GB for a 4 min run); the matcher's output (TF, TurbineMatch, RotorState)
and the odometry TF are what a re-scoring or a replay of the decisions needs. A bag with the
clouds is ``make_bag``'s (turbine_sim) or a ``bag_topics`` list that names the points topic.
"""
import os
import signal
import subprocess
import time


class BagRecorder:
    def __init__(self, folder, topics, name="matching.bag", log=None):
        self.path = os.path.join(folder, name)
        self.topics = list(topics)
        self.log = log or (lambda m: None)
        self.proc = None
        self.error = None
        self.stopped = False

    def start(self):
        if os.path.exists(self.path) or os.path.exists(self.path + ".active"):
            self.error = "%s exists: not recording over it" % self.path
            self.log(self.error)
            return False
        try:
            # its own process group: roslaunch's SIGINT to the launch does not close it before
            # the mission has asked it to (the bag is closed by stop())
            self.proc = subprocess.Popen(
                ["rosbag", "record", "--lz4", "-O", self.path,
                 "__name:=matching_bag_recorder"] + self.topics,
                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
        except OSError as e:
            self.error = "rosbag record: %s" % e
            self.log(self.error)
            return False
        import atexit
        atexit.register(self.stop)  # never leave the recorder running (a crashed mission)
        return True

    def subscribed(self, topic):
        """True once the ROS master lists the recorder among the subscribers of `topic` (from
        then on the bag holds what is published there: a failure's evidence is in it)."""
        if self.proc is None or self.proc.poll() is not None:
            return False
        import rosgraph
        try:
            _, subs, _ = rosgraph.Master("/matching_bag_check").getSystemState()
        except Exception:  # master unreachable: not (yet) known
            return False
        return any(t == topic and any(n.endswith("/matching_bag_recorder") for n in nodes)
                   for t, nodes in subs)

    def stop(self, timeout_s=20.0):
        """SIGINT (rosbag closes and renames the bag), then wait; True when the bag is closed."""
        if self.proc is None:
            return False
        if self.proc.poll() is None and not self.stopped:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                self.error = "rosbag record did not stop within %.0f s (killed)" % timeout_s
        self.stopped = True
        t0 = time.time()
        while not os.path.isfile(self.path) and time.time() - t0 < 5.0:
            time.sleep(0.1)
        if not os.path.isfile(self.path):
            err = self.proc.stderr.read().decode(errors="replace")[-500:] if self.proc.stderr \
                else ""
            self.error = (self.error or "no bag written") + (": " + err if err else "")
            return False
        return True

    def summary(self, folder):
        """report.json block: file (relative), size, topics {name: {type, messages}}, span."""
        out = {"file": os.path.relpath(self.path, folder), "recorded": os.path.isfile(self.path),
               "topics_requested": self.topics, "error": self.error,
               "not_recorded": "the LiDAR clouds (~6-7 MB/s of the simulated OS1-64): the "
                               "matcher's outputs and the odometry TF suffice to re-score and "
                               "replay its decisions"}
        if not out["recorded"]:
            return out
        import rosbag
        with rosbag.Bag(self.path) as b:
            info = b.get_type_and_topic_info()
            out["topics"] = {t: {"type": v.msg_type, "messages": int(v.message_count)}
                             for t, v in sorted(info.topics.items())}
            out["start_stamp"] = round(b.get_start_time(), 3) if out["topics"] else None
            out["duration_s"] = round(b.get_end_time() - b.get_start_time(), 2) \
                if out["topics"] else 0.0
        out["size_mb"] = round(os.path.getsize(self.path) / 1e6, 2)
        return out
