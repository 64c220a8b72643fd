"""`generate_trajectory`: writes the checked inspection trajectory as CSV, no ROS needed."""
import argparse
import math
import os
import sys
from dataclasses import fields

import turbine_description as td
from param_loader import cli

from .csv_io import write_csv
from .params import (TURBINE_KEYS, InfeasibleParameters, InspectionParams, TurbineParams,
                     inspection_from_dict)
from .safety import SafetyViolation
from .trajectory import generate, pose4_to_matrix, transformed

HELP = {
    "hub_height": "m, ground to hub centre", "rotor_radius": "m, hub centre to blade tip",
    "rotor_width": "m, disc thickness along the rotor axis",
    "rotor_overhang": "m, tower axis to the disc plane", "rotor_tilt_deg": "deg, rotor axis tilt",
    "tower_diameter_foot": "m", "tower_diameter_top": "m", "nacelle_length": "m, along x",
    "nacelle_width": "m, along y", "nacelle_height": "m, along z", "hub_diameter": "m, spinner",
    "safe_distance": "m, required clearance from rotor slab, hub, tower and nacelle",
    "margin": "m, planning buffer added to safe_distance (the check requires safe_distance)",
    "camera_hfov_deg": "deg, camera field of view along the inspected line",
    "camera_vfov_deg": "deg, camera field of view across the blade",
    "overlap": "fraction [0,1) of the footprint shared by neighbouring stations",
    "gimbal_angle_deg": "deg, |gimbal pitch| on the above/below levels",
    "level_offset": "m, vertical offset of the above/below lines; 0 = from the gimbal angle",
    "v_max": "m/s, speed limit", "a_max": "m/s^2, acceleration limit",
    "dwell_s": "s, hold per station; 0 = dwell_factor x one blade passage at min_rpm",
    "dwell_factor": "safety factor on one blade passage", "min_rpm": "rpm, lowest rotor speed",
    "blades": "number of blades", "min_altitude": "m, lowest allowed height",
    "approach_distance": "m, start this far in front of the first line",
    "sample_step": "m, safety-check sampling step (<= 0.1)",
    "output_dt": "s, time step of the CSV rows",
}


# Strict numbers and writable outputs: the stack's one implementation (param_loader.cli,
# docs/CONTRACTS.md 8.1): the whole text parsed, finite; a refusal is one line, exit status 2.
finite_float = cli.number()
strict_int = cli.integer()
cannot_write = cli.cannot_write


def config_file(package, module_file, *rel):
    """A package's config file: beside the sources (source tree, devel space: the module is in
    PKG/src/PKG/) or in the package's installed share/ folder (found with rospkg)."""
    here = os.path.join(os.path.dirname(os.path.abspath(module_file)), "..", "..", *rel)
    if os.path.isfile(here):
        return os.path.normpath(here)
    try:
        import rospkg
        return os.path.join(rospkg.RosPack().get_path(package), *rel)
    except Exception:  # noqa: BLE001 - no ROS: the source-tree path, named in the refusal
        return os.path.normpath(here)


def default_turbine_file():
    return config_file("turbine_description", td.__file__, "config", "turbines", "default.yaml")


def defaults(turbine_file):
    """The flags' defaults, once, from the files the nodes load: the turbine file (every
    dimension, turbine_description's strict reader and validator) and trajectory_gen's
    config/trajectory.yaml `inspection:` (every InspectionParams key, no other)."""
    turbine = td.load_yaml(turbine_file)
    return {**td.to_dict(turbine), **_values(default_inspection())}


def default_inspection():
    """InspectionParams from trajectory_gen's config/trajectory.yaml `inspection:` (every key,
    no other): the one place its defaults live (the CLI's flags, the tests)."""
    import yaml
    path = config_file("trajectory_gen", __file__, "config", "trajectory.yaml")
    with open(path) as f:
        insp = (yaml.safe_load(f) or {}).get("inspection")
    names = {f.name for f in fields(InspectionParams)}
    if not isinstance(insp, dict) or set(insp) != names:
        raise InfeasibleParameters([f"{path}: inspection must hold exactly the keys "
                                    f"{', '.join(sorted(names))}"])
    return inspection_from_dict(insp)


def _values(params):
    return {f.name: getattr(params, f.name) for f in fields(params)}


def build_parser(argv=None):
    """The parser; its defaults come from --turbine-file (default turbine_description's
    default turbine) and trajectory_gen's YAML. A file that cannot be read or holds a bad value:
    one line, exit 2."""
    pre = cli.ArgumentParser(prog="generate_trajectory", add_help=False)
    pre.add_argument("--turbine-file", default=default_turbine_file())
    known, _ = pre.parse_known_args(argv)
    try:
        d = defaults(known.turbine_file)
    except (OSError, ValueError) as e:  # td.InvalidDimensions and InfeasibleParameters too
        cli.refuse("generate_trajectory", f"bad defaults: {e}")
    ap = cli.ArgumentParser(
        prog="generate_trajectory",
        description="Generate the wind-turbine inspection trajectory (turbine frame unless "
        "--turbine-pose is given), check its safety and write it as CSV.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--turbine-file", default=known.turbine_file,
                    help="turbine_description turbine file (every dimension); the flags below "
                    "override its values")
    turbine_fields = [f for f in fields(TurbineParams) if f.name in TURBINE_KEYS]
    for group, flds in (("turbine (docs/CONTRACTS.md)", turbine_fields),
                        ("inspection (defaults: trajectory_gen's config/trajectory.yaml)",
                         fields(InspectionParams))):
        g = ap.add_argument_group(group)
        for f in flds:
            g.add_argument("--" + f.name.replace("_", "-"), dest=f.name, default=d[f.name],
                           type=strict_int if f.type in (int, "int") else finite_float,
                           help=HELP[f.name])
    ap.set_defaults(file_dimensions=d)
    ap.add_argument("--turbine-pose", nargs=4, type=finite_float, metavar=("X", "Y", "Z", "YAW"),
                    help="write in world: the turbine pose [m, m, m, rad] (default: turbine frame)")
    ap.add_argument("--out", required=True, help="output CSV file")
    ap.add_argument("--plot", help="also render the trajectory around the model to this PNG")
    return ap


def summary(traj):
    lines = [f"trajectory: {len(traj.t)} samples, {len(traj.stations)} stations, "
             f"duration {traj.duration:.1f} s, path length {traj.path_length():.1f} m"]
    for (side, level), ln in traj.lines.items():
        lines.append(
            f"  {side:5s}/{level:5s}: range {ln.range_m:.2f} m, pitch "
            f"{math.degrees(ln.gimbal_pitch):+.1f} deg, footprint {ln.footprint_m:.2f} x "
            f"{ln.footprint_v_m:.2f} m, "
            f"{len(ln.stations)} stations, radial coverage {ln.coverage[0]:.2f}-"
            f"{ln.coverage[1]:.2f} m (UAV line from {ln.s_min:.2f} m)")
    rep = traj.safety
    lines.append(f"  safety: {rep.n_checked} check points <= {rep.max_spacing_m:.3f} m apart, "
                 "minimum clearance " + ", ".join(f"{k} {v:.2f} m"
                                                  for k, v in rep.min_clearance_m.items()))
    return "\n".join(lines)


def main(argv=None):
    ap = build_parser(argv)
    args = ap.parse_args(argv)  # a bad value: one line on stderr and exit status 2
    for flag, path in (("--out", args.out), ("--plot", args.plot)):
        why = cannot_write(path) if path is not None else None
        if why:
            print(f"generate_trajectory: cannot write {flag} {path!r}: {why}", file=sys.stderr)
            return 2
    # the file's dimensions, the flags over them
    turbine = TurbineParams(**{f.name: getattr(args, f.name, args.file_dimensions[f.name])
                               for f in fields(TurbineParams)})
    insp = InspectionParams(**{f.name: getattr(args, f.name) for f in fields(InspectionParams)})
    try:
        traj = generate(turbine, insp)
    except InfeasibleParameters as e:
        print(f"generate_trajectory: {e}", file=sys.stderr)
        return 2
    except SafetyViolation as e:
        print(f"generate_trajectory: refusing to write the trajectory: {e}", file=sys.stderr)
        return 3
    out = traj
    if args.turbine_pose is not None:
        out = transformed(traj, pose4_to_matrix(*args.turbine_pose))
    try:
        write_csv(args.out, out)
    except OSError as e:
        print(f"generate_trajectory: cannot write --out {args.out!r}: {e.strerror or e}",
              file=sys.stderr)
        return 2
    print(summary(traj))
    print(f"wrote {args.out} ({out.frame} frame)")
    if args.plot:
        from .plot import render
        try:
            render(turbine, traj, args.plot)
        except OSError as e:
            print(f"generate_trajectory: cannot write --plot {args.plot!r}: {e.strerror or e}",
                  file=sys.stderr)
            return 2
        print(f"wrote {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
