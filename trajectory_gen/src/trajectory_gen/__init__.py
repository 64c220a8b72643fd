"""ROS-free generator of the wind-turbine inspection trajectory (see the package README)."""
from .params import (TURBINE_KEYS, InfeasibleParameters, InspectionParams, TurbineParams,
                     validate, turbine_from_dict, inspection_from_dict, load_params)
from .safety import SafetyViolation
from .trajectory import Trajectory, generate, transformed, pose4_to_matrix, quat_to_matrix
from .replan import Replan, ReplanError, replan
from .guard import MatchInfo, StationProgress, TurbineGuard

__all__ = [
    "TURBINE_KEYS", "InfeasibleParameters", "InspectionParams", "TurbineParams", "validate", "turbine_from_dict",
    "inspection_from_dict", "load_params", "SafetyViolation", "Trajectory", "generate", "transformed",
    "pose4_to_matrix", "quat_to_matrix", "Replan", "ReplanError", "replan", "MatchInfo",
    "StationProgress", "TurbineGuard",
]
