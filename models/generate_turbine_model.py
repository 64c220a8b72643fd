#!/usr/bin/env python3
"""Builds the turbine model (tower + rotor disc + optional nacelle) in Blender and exports OBJ.

Run headless with Blender's own Python (Debian's `blender` 3.4):

    blender -b --factory-startup --python-exit-code 1 -P models/generate_turbine_model.py -- \
        --hub-height 45 --rotor-radius 30 --rotor-width 2 --out FILE.obj [options]

Geometry and frame follow docs/CONTRACTS.md sections 1-2 exactly, and are the same as
buildTurbineMesh() in turbine_matching/src/turbine_model.cpp:
  * turbine frame: origin on the tower axis at the foot, z up, +x along the rotor axis out of the
    front face; the hub centre is at (+rotor_overhang, 0, hub_height);
  * "tower": open tapered tube from z = 0 (tower_diameter_foot) to the nacelle bottom
    z = hub_height - nacelle_height/2 (tower_diameter_top);
  * "rotor_disc": closed cylinder of radius rotor_radius and thickness rotor_width centred on the
    hub, its axis (cos tilt, 0, sin tilt);
  * "nacelle": box x in [overhang - 1.5 - nacelle_length, overhang - 1.5], |y| <= width/2,
    |z - hub_height| <= height/2.
The OBJ is written with forward_axis='Y', up_axis='Z': Blender's own axes, which are the turbine
frame's axes (no Y-up flip). One OBJ object per part, named as above, so loadObj() sets the parts.

Exit status: 0 on success; 2 with "generate_turbine_model: error: ..." on stderr for bad input
(inconsistent dimensions, unwritable --out); 1 if Blender itself fails.
"""
import argparse
import math
import os
import sys



def _import_turbine_description():
    """turbine_description's Python module (the stack's one dimensions type and validator).
    Blender's Python does not read PYTHONPATH, so its entries are added here, after the source
    tree's copy beside this script (models/ -> ../turbine_description/src)."""
    here = os.path.dirname(os.path.abspath(__file__))
    for path in [os.path.join(here, "..", "turbine_description", "src")] + \
            os.environ.get("PYTHONPATH", "").split(os.pathsep):
        if path and os.path.isdir(path) and path not in sys.path:
            sys.path.append(path)
    import turbine_description
    return turbine_description


td = _import_turbine_description()

def parse_args(argv):
    ap = argparse.ArgumentParser(
        prog="generate_turbine_model",
        description="Turbine model (tower + rotor disc + nacelle) in the turbine frame, as OBJ.")
    req = ap.add_argument_group("required")
    req.add_argument("--hub-height", type=float, required=True, help="m, ground to hub centre")
    req.add_argument("--rotor-radius", type=float, required=True, help="m, hub centre to blade tip")
    req.add_argument("--rotor-width", type=float, required=True,
                     help="m, thickness of the disc along the rotor axis")
    req.add_argument("--out", required=True, help="output .obj path")
    ap.add_argument("--rotor-overhang", type=float, default=4.0,
                    help="m, tower axis to hub centre along +x (default 4.0)")
    ap.add_argument("--rotor-tilt-deg", type=float, default=5.0,
                    help="deg, upward tilt of the rotor axis (default 5.0)")
    ap.add_argument("--tower-diameter-foot", type=float, default=4.0, help="m (default 4.0)")
    ap.add_argument("--tower-diameter-top", type=float, default=2.5, help="m (default 2.5)")
    ap.add_argument("--nacelle-length", type=float, default=10.0, help="m, along x (default 10.0)")
    ap.add_argument("--nacelle-width", type=float, default=3.5, help="m, along y (default 3.5)")
    ap.add_argument("--nacelle-height", type=float, default=3.5,
                    help="m, along z, centred on the hub (default 3.5); the tower ends at its "
                         "bottom even with --no-nacelle")
    ap.add_argument("--no-nacelle", action="store_true", help="leave the nacelle box out")
    ap.add_argument("--segments", type=int, default=64,
                    help="facets around the tower and the disc, 8..4096 (default 64)")
    ap.add_argument("--render", metavar="PNG", help="also render a picture (Cycles, CPU)")
    ap.add_argument("--render-samples", type=int, default=32, help="Cycles samples (default 32)")
    ap.add_argument("--render-size", type=int, nargs=2, default=[800, 600], metavar=("W", "H"),
                    help="picture size in pixels (default 800 600)")
    return ap.parse_args(argv)


def validate(a):
    """The dimensions by turbine_description's one validator (its ranges, tilt [0, 15] deg, its
    rules and messages), then the script's own arguments. Returns the errors."""
    dims = {f.name: getattr(a, f.name) for f in td.FIELDS if hasattr(a, f.name)}
    errors = td.problems(td.TurbineDimensions(**dims))  # the rest: the contract defaults
    if not 8 <= a.segments <= 4096:
        errors.append(f"segments ({a.segments}) must be in [8, 4096]")
    out_dir = os.path.dirname(os.path.abspath(a.out))
    if os.path.isdir(a.out):
        errors.append(f"--out '{a.out}' is a directory")
    elif not os.path.isdir(out_dir):
        errors.append(f"cannot write --out '{a.out}': directory '{out_dir}' does not exist")
    elif not os.access(out_dir, os.W_OK) or (os.path.exists(a.out)
                                             and not os.access(a.out, os.W_OK)):
        errors.append(f"cannot write --out '{a.out}': permission denied")
    return errors


def build_model(bpy, a):
    """Creates the three objects in an empty scene. Returns them."""
    z_top = a.hub_height - 0.5 * a.nacelle_height
    bpy.ops.mesh.primitive_cone_add(
        vertices=a.segments, radius1=0.5 * a.tower_diameter_foot,
        radius2=0.5 * a.tower_diameter_top, depth=z_top, end_fill_type='NOTHING',
        location=(0.0, 0.0, 0.5 * z_top))
    tower = bpy.context.active_object
    # Blender's cylinder axis is local z; rotating by (90 deg - tilt) about y maps it to
    # (cos tilt, 0, sin tilt): the tilted rotor axis pointing out of the front face (+x).
    bpy.ops.mesh.primitive_cylinder_add(
        vertices=a.segments, radius=a.rotor_radius, depth=a.rotor_width, end_fill_type='TRIFAN',
        location=(a.rotor_overhang, 0.0, a.hub_height),
        rotation=(0.0, math.radians(90.0 - a.rotor_tilt_deg), 0.0))
    disc = bpy.context.active_object
    objects = [(tower, "tower"), (disc, "rotor_disc")]
    if not a.no_nacelle:
        x1 = a.rotor_overhang - td.NACELLE_GAP_M
        bpy.ops.mesh.primitive_cube_add(
            size=1.0, location=(x1 - 0.5 * a.nacelle_length, 0.0, a.hub_height),
            scale=(a.nacelle_length, a.nacelle_width, a.nacelle_height))
        objects.append((bpy.context.active_object, "nacelle"))
    for obj, name in objects:
        obj.name = name
        obj.data.name = name
    return [o for o, _ in objects]


def render(bpy, a, objects):
    """Cycles CPU render from the front-left, with a ground plane, sun and sky colour."""
    scene = bpy.context.scene
    mat = bpy.data.materials.new("turbine_white")
    mat.diffuse_color = (0.85, 0.85, 0.85, 1.0)
    mat_disc = bpy.data.materials.new("disc_translucent")
    mat_disc.use_nodes = True
    bsdf = mat_disc.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (0.2, 0.45, 0.9, 1.0)
    bsdf.inputs["Alpha"].default_value = 0.55
    mat_disc.blend_method = 'BLEND'
    for obj in objects:
        obj.data.materials.append(mat_disc if obj.name == "rotor_disc" else mat)
    bpy.ops.mesh.primitive_plane_add(size=4000.0, location=(0.0, 0.0, 0.0))
    ground = bpy.context.active_object
    mat_ground = bpy.data.materials.new("ground")
    mat_ground.use_nodes = True
    mat_ground.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (
        0.25, 0.4, 0.2, 1.0)
    ground.data.materials.append(mat_ground)
    top = a.hub_height + a.rotor_radius
    target = (0.0, 0.0, 0.5 * top)
    dist = 2.4 * top  # 50 mm lens, 4:3: the whole turbine fits with a margin
    cam_loc = (dist * 0.55, -dist * 0.83, 0.5 * top + 0.1 * dist)
    bpy.ops.object.camera_add(location=cam_loc)
    cam = bpy.context.active_object
    cam.data.lens = 50.0
    bpy.ops.object.empty_add(location=target)
    track = cam.constraints.new(type='TRACK_TO')
    track.target = bpy.context.active_object
    track.track_axis = 'TRACK_NEGATIVE_Z'
    track.up_axis = 'UP_Y'
    scene.camera = cam
    bpy.ops.object.light_add(type='SUN', rotation=(math.radians(40), math.radians(20),
                                                   math.radians(-30)))
    bpy.context.active_object.data.energy = 3.0
    world = scene.world or bpy.data.worlds.new("world")
    scene.world = world
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.55, 0.7, 0.9, 1.0)
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = a.render_samples
    scene.cycles.use_denoising = False  # Debian's Blender is built without OpenImageDenoise
    scene.render.resolution_x, scene.render.resolution_y = a.render_size
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'
    scene.render.filepath = os.path.abspath(a.render)
    bpy.ops.render.render(write_still=True)


def main():
    try:
        import bpy
    except ImportError:  # plain python3: validate the arguments, then say how to run it
        bpy = None
    if bpy is None:
        argv = sys.argv[1:]
    else:  # Blender's own arguments come first; ours follow "--"
        argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    a = parse_args(argv)
    errors = validate(a)
    if errors:
        for e in errors:
            print(f"generate_turbine_model: error: {e}", file=sys.stderr)
        sys.stderr.flush()
        sys.exit(2)
    if bpy is None:
        print("generate_turbine_model: error: run me inside Blender: blender -b --factory-startup "
              "--python-exit-code 1 -P generate_turbine_model.py -- ARGS "
              "(install it with: sudo apt-get install blender)", file=sys.stderr)
        sys.exit(2)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    objects = build_model(bpy, a)
    if os.path.exists(a.out):
        os.remove(a.out)
    # Blender is z-up like the turbine frame: forward Y / up Z keeps the axes (no Y-up flip).
    bpy.ops.wm.obj_export(filepath=os.path.abspath(a.out), forward_axis='Y', up_axis='Z',
                          export_selected_objects=False, export_materials=False,
                          export_uv=False, export_normals=False, export_triangulated_mesh=False,
                          apply_modifiers=True)
    if not os.path.isfile(a.out) or os.path.getsize(a.out) == 0:
        print(f"generate_turbine_model: error: Blender did not write '{a.out}'", file=sys.stderr)
        sys.exit(2)
    print(f"generate_turbine_model: wrote {a.out} ({', '.join(o.name for o in objects)}; "
          f"hub_height={a.hub_height:g} m rotor_radius={a.rotor_radius:g} m "
          f"rotor_width={a.rotor_width:g} m rotor_overhang={a.rotor_overhang:g} m "
          f"rotor_tilt_deg={a.rotor_tilt_deg:g} segments={a.segments})")
    if a.render:
        render(bpy, a, objects)
        print(f"generate_turbine_model: rendered {a.render}")


if __name__ == "__main__":
    main()
