#!/usr/bin/env python3
"""Test fixture standing in for the matcher and the UAV's odometry (its own process, so that the
test's computations never delay it): publishes ~match_out (turbine_matching/TurbineMatch) and
TF world -> turbine stamped with the evidence stamp at 10 Hz (once per stamp, only while
accepted, as the matcher does), and TF world -> base_link at 20 Hz. Controlled by JSON on
~control_in (std_msgs/String): {"pose": [x, y, z, yaw], "accepted": bool, "frozen": bool
(evidence no longer renewed: STALE, no new TF), "uav": [x, y, z] or [x, y, z, yaw]}."""
import json
import math
import threading

import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped
from std_msgs.msg import String
from turbine_matching.msg import TurbineMatch


def yaw_tf(parent, child, x, y, z, yaw, stamp):
    t = TransformStamped()
    t.header.stamp = stamp
    t.header.frame_id, t.child_frame_id = parent, child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = x, y, z
    t.transform.rotation.z, t.transform.rotation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return t


def main():
    rospy.init_node("matcher_fixture")
    lock = threading.Lock()
    st = {"pose": [10.0, -5.0, 0.5, 0.3], "accepted": True, "frozen": False,
          "uav": [0.0, 0.0, 45.0], "frozen_stamp": None, "last_evidence": rospy.Time(0)}

    def on_control(msg):
        c = json.loads(msg.data)
        with lock:
            if c.get("frozen") and not st["frozen"]:
                st["frozen_stamp"] = st["last_evidence"]
            st.update({k: v for k, v in c.items() if k in ("pose", "accepted", "frozen", "uav")})

    br = tf2_ros.TransformBroadcaster()
    pub = rospy.Publisher("~match_out", TurbineMatch, queue_size=5)
    rospy.Subscriber("~control_in", String, on_control, queue_size=10)

    def uav_loop():
        rate = rospy.Rate(20)
        while not rospy.is_shutdown():
            with lock:
                uav = list(st["uav"]) + [0.0] * (4 - len(st["uav"]))
            br.sendTransform(yaw_tf("world", "base_link", *uav, rospy.Time.now()))
            rate.sleep()

    threading.Thread(target=uav_loop, daemon=True).start()
    rate = rospy.Rate(10)
    while not rospy.is_shutdown():
        now = rospy.Time.now()
        with lock:
            accepted, frozen, pose = st["accepted"], st["frozen"], list(st["pose"])
            evidence = st["frozen_stamp"] if frozen else now
            if not frozen:
                st["last_evidence"] = now
        state = (TurbineMatch.LOST if not accepted else
                 TurbineMatch.STALE if frozen else TurbineMatch.TRACKING)
        pub.publish(TurbineMatch(accepted=accepted, state=state,
                                 state_name={2: "TRACKING", 3: "STALE", 4: "LOST"}[state],
                                 evidence_stamp=evidence if accepted else rospy.Time(),
                                 status="fixture"))
        if accepted and not frozen:
            br.sendTransform(yaw_tf("world", "turbine", *pose, evidence))
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break


if __name__ == "__main__":
    main()
