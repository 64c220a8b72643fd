"""The tracker interfaces the executive speaks, by their relative names (resolved in the UAV's
namespace, e.g. /red/tracker/status), read from the LARICS uav_ros_tracker TOPP tracker
(scripts/topp_tracker.py: it runs in the UAV namespace and uses these names unremapped). One
place: the executive node, the demo's tracker emulator and the launch tests use them."""

TOPP = {
    "input_trajectory": "tracker/input_trajectory",  # trajectory_msgs/MultiDOFJointTrajectory, in
    "input_pose": "tracker/input_pose",  # geometry_msgs/PoseStamped, in
    "status": "tracker/status",  # std_msgs/String OFF | ACCEPT | WAIT | ACTIVE, out
    "enable": "tracker/enable",  # std_srvs/SetBool, permission (request_permission)
    "reset": "tracker/reset",  # std_srvs/Empty, clears the trajectory (hold the reference)
}
POSE = {"input_pose": TOPP["input_pose"]}
STATUS_VALUES = ("OFF", "ACCEPT", "WAIT", "ACTIVE")
