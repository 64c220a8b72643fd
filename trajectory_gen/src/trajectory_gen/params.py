"""Parameter structs of the trajectory generator, validated at the edge.

Names and units follow docs/CONTRACTS.md sections 1-2 (turbine dimensions). Every length is in
metres, every angle whose name ends in ``_deg`` in degrees, speeds in m/s, accelerations in m/s^2,
times in seconds.
"""
import math
from dataclasses import MISSING, asdict, dataclass, fields

from turbine_description import TurbineDimensions, problems as turbine_problems


class InfeasibleParameters(ValueError):
    """Raised when parameters are nonsense or make a safe inspection impossible.

    ``problems`` holds one human-readable sentence per violated rule.
    """

    def __init__(self, problems):
        self.problems = list(problems)
        super().__init__("infeasible trajectory parameters:\n  - " + "\n  - ".join(self.problems))


# The turbine is the stack's one definition (package turbine_description, docs/CONTRACTS.md
# section 2): its ranges, rules and messages are those of every package. The name stays for callers.
TurbineParams = TurbineDimensions

# The dimensions the planner and the safety check use: the CLI's turbine flags and the node's
# `turbine/` parameters (the others keep the contract defaults).
TURBINE_KEYS = ("hub_height", "rotor_radius", "rotor_width", "rotor_overhang", "rotor_tilt_deg",
                "tower_diameter_foot", "tower_diameter_top", "nacelle_length", "nacelle_width",
                "nacelle_height", "hub_diameter")


@dataclass
class InspectionParams:
    """How the UAV inspects: distances, camera, dynamics, dwell, checks. No defaults here: they
    live once, in config/trajectory.yaml `inspection:` (the loaders read every key from it:
    params.load_params for the nodes, cli.default_inspection for the CLI and the tests)."""

    safe_distance: float  # m, required clearance from rotor slab, hub, tower, nacelle
    margin: float  # m, planning buffer on top of safe_distance (the check needs safe_distance)
    camera_hfov_deg: float  # deg, horizontal field of view (along the inspected line)
    camera_vfov_deg: float  # deg, vertical field of view (across the blade chord)
    overlap: float  # fraction in [0, 1) of the footprint shared by neighbouring stations
    gimbal_angle_deg: float  # deg, |pitch| on the above/below levels
    level_offset: float  # m, vertical offset of above/below lines; 0: derived from gimbal
    v_max: float  # m/s, speed limit
    a_max: float  # m/s^2, acceleration limit (tangential and centripetal together)
    dwell_s: float  # s, hold at each station; 0: derived from min_rpm and dwell_factor
    dwell_factor: float  # dwell = dwell_factor * one blade passage at min_rpm (at least)
    min_rpm: float  # rpm, lowest expected rotor speed
    blades: int  # number of blades (passage period 60 / (blades * rpm) s)
    min_altitude: float  # m, lowest allowed height above the ground (turbine z = 0)
    approach_distance: float  # m, start this far out in front of the first station
    sample_step: float  # m, safety-check sampling step, (0, 0.1]
    output_dt: float  # s, time step of the emitted samples (LARICS tracker runs at 100 Hz)

    def passage_period_s(self):
        """Time between two blades crossing the inspected line at min_rpm."""
        return 60.0 / (self.blades * self.min_rpm)

    def effective_dwell_s(self):
        return self.dwell_s if self.dwell_s > 0.0 else self.dwell_factor * self.passage_period_s()

    def problems(self):
        out = []
        for f in fields(self):
            v = getattr(self, f.name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                out.append(f"{f.name} must be a finite number, got {v!r}")
        if out:
            return out
        positive = ["safe_distance", "v_max", "a_max", "min_rpm", "min_altitude", "sample_step",
                    "output_dt", "dwell_factor"]
        for name in positive:
            if getattr(self, name) <= 0.0:
                out.append(f"{name} must be > 0, got {getattr(self, name)}")
        for name in ["margin", "dwell_s", "level_offset", "approach_distance"]:
            if getattr(self, name) < 0.0:
                out.append(f"{name} must be >= 0, got {getattr(self, name)}")
        if self.blades < 1 or int(self.blades) != self.blades:
            out.append(f"blades must be a positive integer, got {self.blades}")
        for name in ["camera_hfov_deg", "camera_vfov_deg"]:
            v = getattr(self, name)
            if not 0.0 < v < 180.0:
                out.append(f"{name} must be in (0, 180) deg, got {v}")
        if not 0.0 <= self.overlap < 1.0:
            out.append(f"overlap must be in [0, 1), got {self.overlap}")
        if not 0.0 < self.gimbal_angle_deg < 90.0:
            out.append(f"gimbal_angle_deg must be in (0, 90) deg, got {self.gimbal_angle_deg}")
        if self.sample_step > 0.1:
            out.append(f"sample_step must be <= 0.1 m (safety-check resolution), got "
                       f"{self.sample_step}")
        if self.dwell_factor < 1.0:
            out.append(f"dwell_factor must be >= 1 (a dwell must cover one blade passage), got "
                       f"{self.dwell_factor}")
        if 0.0 < self.dwell_s and self.min_rpm > 0 and self.blades >= 1 \
                and self.dwell_s < self.dwell_factor * self.passage_period_s():
            out.append(
                f"dwell_s ({self.dwell_s} s) is shorter than dwell_factor x one blade passage at "
                f"min_rpm ({self.dwell_factor} x {self.passage_period_s():.3f} s)")
        return out


def validate(turbine, inspection):
    """Raise InfeasibleParameters listing every problem; geometric feasibility included."""
    problems = turbine_problems(turbine) + inspection.problems()
    w, sd = turbine.rotor_width, inspection.safe_distance
    if all(isinstance(v, (int, float)) and math.isfinite(v) for v in (w, sd)) and sd < w / 2:
        problems.append(
            f"safe_distance ({sd} m) is smaller than the disc half width rotor_width/2 "
            f"({w / 2} m)")
    if problems:
        raise InfeasibleParameters(problems)


def _from_dict(cls, values, what):
    known = {f.name: f for f in fields(cls)}
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise InfeasibleParameters([f"unknown {what} parameter(s): {', '.join(unknown)}"])
    missing = [f.name for f in fields(cls) if f.name not in values
               and f.default is MISSING and f.default_factory is MISSING]
    if missing:
        raise InfeasibleParameters([f"missing {what} parameter(s): {', '.join(missing)}"])
    kwargs = {}
    bad = []
    for k, v in values.items():
        try:
            kwargs[k] = int(v) if known[k].type in (int, "int") else float(v)
        except (TypeError, ValueError):
            bad.append(f"{k} must be a number, got {v!r}")
    if bad:
        raise InfeasibleParameters(bad)
    return cls(**kwargs)


def turbine_from_dict(values):
    return _from_dict(TurbineParams, values, "turbine")


def inspection_from_dict(values):
    return _from_dict(InspectionParams, values, "inspection")


def load_params(p, prefix="", ignore_rest=False):
    """The turbine and the inspection from a param_loader.StrictLoader, every key required and
    typed: `prefix + "turbine/*"` (every dimension, turbine_description's validator) and
    `prefix + "inspection/*"` (every InspectionParams field). The one reader of the trajectory
    node, the executive and the mission. Returns (TurbineDimensions or None, InspectionParams or
    None); None when a key was missing or bad (the problems are the loader's). ignore_rest: the
    other keys under `prefix` (trajectory_gen's YAML loaded whole: the trajectory node's frames,
    output_dir ...) are not this reader's and are ignored by name."""
    if ignore_rest:
        group = p.tree
        for part in prefix.strip("/").split("/"):
            group = group.get(part, {}) if isinstance(group, dict) and part else group
        for k in (group if isinstance(group, dict) else {}):
            if k not in ("turbine", "inspection"):
                p.ignore(prefix + k)
    turbine = p.turbine(prefix + "turbine")
    insp = {f.name: (p.int if f.type in (int, "int") else p.float)(prefix + "inspection/" + f.name)
            for f in fields(InspectionParams)}
    inspection = None
    if all(v is not None for v in insp.values()):
        try:
            inspection = inspection_from_dict(insp)
        except InfeasibleParameters as e:
            for msg in e.problems:
                p.check(False, prefix + "inspection: " + msg)
    return turbine, inspection


def as_dict(params):
    return asdict(params)
