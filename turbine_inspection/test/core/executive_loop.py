"""What the executive node does with the executive's actions, against the simulated UAV (the TOPP
tracker emulator + the multirotor model of turbine_inspection.uav_sim): shared by the flights of
test_executive and test_yaw_reaction, so both test the executive against the same node."""
import os
from dataclasses import fields

import yaml

from turbine_inspection.executive import ExecutiveConfig
from turbine_inspection.flight_plan import resample_by_time

SHOT_PERIOD_S = 0.3  # s, the simulated trigger fires this often while armed
EXECUTIVE_YAML = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config",
                              "executive.yaml")


def executive_config(**kw):
    """config/executive.yaml's values (the file executive_node loads: ExecutiveConfig has no
    defaults of its own), the TOPP tracker's (it needs idle before a new leg), then `kw`."""
    with open(EXECUTIVE_YAML) as f:
        y = yaml.safe_load(f)
    d = {f.name: y[f.name] for f in fields(ExecutiveConfig) if f.name in y}
    d["tracker_needs_idle"] = True
    d.update(kw)
    return ExecutiveConfig(**d)


def shots_since_arm(flight):
    """Shots counted since the last arm (flight.armed_t, None = disarmed) at flight.now."""
    return 0 if flight.armed_t is None else int((flight.now - flight.armed_t) / SHOT_PERIOD_S)


def execute(flight, actions, check_leg=None):
    """Executes the actions of one tick as the node does: a leg goes to the tracker (resampled
    at its 100 Hz, recorded in flight.legs with the time), hold resets the tracker, arm/disarm
    set flight.armed_t. check_leg(leg), when given, is called before a leg is sent."""
    for a in actions:
        if a.kind == "send_leg":
            if check_leg is not None:
                check_leg(a.leg)
            flight.legs.append((flight.now, a.leg))
            flight.uav.tracker.input_trajectory(*resample_by_time(a.leg, 0.01))
        elif a.kind == "hold":
            flight.uav.tracker.reset()
        elif a.kind == "arm":
            flight.armed_t = flight.now
        elif a.kind == "disarm":
            flight.armed_t = None
    return actions
