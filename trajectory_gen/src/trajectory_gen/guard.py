"""When may the node act on the turbine TF (docs/CONTRACTS.md 8.2, issue 12.2). ROS-free.

The node feeds in every ``TurbineMatch`` (``on_match``) and every ``world -> turbine`` transform
seen on ``/tf`` or ``/tf_static`` with the publisher's name (``on_transform``); ``evaluate(now)``
says whether the newest transform may be used and, if not, why. The same rules as camera_trigger's
C++ ``TurbineGuard``:

* the newest ``TurbineMatch`` must say ``accepted`` (states TRACKING or STALE);
* its ``evidence_stamp`` and the stamp of the newest transform from the expected publisher must
  both be younger than ``max_turbine_age_s`` (against the node's clock; a stamp more than
  ``max_turbine_age_s`` in the future is refused too: a clock mismatch);
* only transforms published by ``turbine_publisher`` (the matcher's node name on the master; for a
  nodelet, its manager) are used. A ``world -> turbine`` transform from anyone else is refused and
  blocks everything (the frame is ambiguous for every TF user) while it is fresh: for
  ``max_turbine_age_s`` after the last one on ``/tf``, for good after one on ``/tf_static`` (a
  static transform never expires in a TF buffer).
"""
import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

STATE_NAMES = {0: "SEARCHING", 1: "CANDIDATE", 2: "TRACKING", 3: "STALE", 4: "LOST"}


@dataclass
class MatchInfo:
    """The fields of turbine_matching/TurbineMatch the guard uses."""

    accepted: bool
    state: int
    state_name: str
    evidence_stamp_s: float  # s, ROS time of the newest supporting scan
    status: str = ""


@dataclass
class Decision:
    ok: bool
    reason: str  # why not (or "turbine TF accepted, evidence X s old")
    T_world_turbine: Optional[np.ndarray] = None  # the transform to use when ok
    stamp_s: float = math.nan  # its stamp
    evidence_age_s: float = math.nan


class TurbineGuard:
    def __init__(self, max_turbine_age_s, turbine_publisher):
        if not max_turbine_age_s > 0 or not math.isfinite(max_turbine_age_s):
            raise ValueError(f"max_turbine_age_s must be > 0, got {max_turbine_age_s}")
        if not turbine_publisher:
            raise ValueError("turbine_publisher must not be empty")
        self.max_age = float(max_turbine_age_s)
        self.publisher = turbine_publisher
        self.match = None
        self.T = None
        self.T_stamp = None
        self.foreign = {}  # callerid -> (receipt time s, is_static)
        self.refused_count = 0

    def on_match(self, match):
        self.match = match

    def on_transform(self, callerid, stamp_s, T_world_turbine, is_static, now_s):
        """A world -> turbine transform: "taken", "refused" or "refused_new" (refused, the first
        one from this publisher)."""
        if callerid != self.publisher:
            new = callerid not in self.foreign
            was_static = self.foreign.get(callerid, (0.0, False))[1]
            self.foreign[callerid] = (now_s, bool(is_static or was_static))
            self.refused_count += 1
            return "refused_new" if new else "refused"
        if is_static:
            stamp_s = now_s  # a static transform is valid at any time
        if self.T_stamp is None or stamp_s >= self.T_stamp or stamp_s < self.T_stamp - 1.0:
            # newest wins (a jump back by more than 1 s is a time jump: restart from it)
            self.T, self.T_stamp = np.asarray(T_world_turbine, dtype=float), float(stamp_s)
        return "taken"

    def active_foreign(self, now_s):
        # (a receipt time more than 1 s in the future is from before a backward time jump)
        return sorted(c for c, (t, static) in self.foreign.items()
                      if static or -1.0 <= now_s - t < self.max_age)

    def restart_time(self):
        """After a backward jump of ROS time: forget the match, the transform and the
        dynamic second publishers (their stamps belong to the old timeline); a static second
        publisher stays refused."""
        self.match, self.T, self.T_stamp = None, None, None
        self.foreign = {c: v for c, v in self.foreign.items() if v[1]}

    def evaluate(self, now_s):
        foreign = self.active_foreign(now_s)
        if foreign:
            return Decision(False, f"refusing world -> turbine: a second publisher "
                                   f"{', '.join(foreign)} (only {self.publisher} is trusted)")
        m = self.match
        if m is None:
            return Decision(False, "no TurbineMatch received yet")
        name = m.state_name or STATE_NAMES.get(m.state, str(m.state))
        if not m.accepted:
            return Decision(False, f"turbine match not accepted (state {name}"
                                   + (f": {m.status}" if m.status else "") + ")")
        if not m.evidence_stamp_s > 0:
            return Decision(False, f"TurbineMatch (state {name}) carries no evidence_stamp")
        age = now_s - m.evidence_stamp_s
        if age > self.max_age:
            return Decision(False, f"turbine evidence {age:.2f} s old > max_turbine_age_s "
                                   f"{self.max_age:.2f} s (state {name})", evidence_age_s=age)
        if age < -self.max_age:
            return Decision(False, f"turbine evidence stamp {-age:.2f} s in the future "
                                   f"(clock mismatch?)", evidence_age_s=age)
        if self.T is None:
            return Decision(False, f"no world -> turbine transform from {self.publisher} yet",
                            evidence_age_s=age)
        tf_age = now_s - self.T_stamp
        if tf_age > self.max_age or tf_age < -self.max_age:
            return Decision(False, f"turbine TF {tf_age:.2f} s old (max_turbine_age_s "
                                   f"{self.max_age:.2f} s)", evidence_age_s=age)
        return Decision(True, f"turbine TF accepted (state {name}, evidence {age:.2f} s old)",
                        self.T, self.T_stamp, age)


class StationProgress:
    """Which stations the UAV has done: held within ``radius_m`` of a station's position for at
    least its dwell (the shots of a station are taken during its hold)."""

    def __init__(self, radius_m):
        if not radius_m > 0:
            raise ValueError(f"station_done_radius_m must be > 0, got {radius_m}")
        self.radius = float(radius_m)
        self.done = set()
        self.stations = []  # (id, world position, dwell_s) of the trajectory being flown
        self.inside = None  # (station id, since s)

    def set_stations(self, stations):
        """The stations of the newly published trajectory (world positions)."""
        self.stations = [(s.station_id, np.asarray(s.position, dtype=float), s.dwell_s)
                         for s in stations]
        self.inside = None

    def update(self, t_s, p_world):
        """One UAV position; returns the id of a station that just became done, else None."""
        p = np.asarray(p_world, dtype=float)
        near = [(sid, dwell) for sid, pos, dwell in self.stations
                if sid not in self.done and np.linalg.norm(p - pos) <= self.radius]
        if not near:
            self.inside = None
            return None
        sid, dwell = near[0]
        if self.inside is None or self.inside[0] != sid or t_s < self.inside[1]:
            self.inside = (sid, t_s)
        if t_s - self.inside[1] >= dwell:
            self.done.add(sid)
            self.inside = None
            return sid
        return None
