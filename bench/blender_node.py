"""Render Blender's Gabor Texture node headless with bpy and write a float EXR.

Role: the independent truth for `--generator blender` (docs/spec.md §11) and the Blender side
of the benchmarks (§14). Runs ONLY under the Blender venv (`make blender-venv`, then
`.venv-blender/bin/python bench/blender_node.py …`): bpy pins numpy 1.26, so it never shares a
process with the viewer. Imports nothing from `viewer`.

The scene (/work/shared/NOTES.md, "Blender as a module"): a plane in z = 0 whose object
coordinates span the region X0,Y0 … X1,Y1 exactly, under an orthographic camera looking down
-z; the node's Vector is the Object coordinate (plus (0, 0, Z) for a 3-D slice at z = Z) into
an Emission shader of strength 1; black world, 0 bounces, 1 sample, box pixel filter of width
0.01 px (each pixel samples its centre), Cycles on the CPU, view transform 'Raw', EXR float32.

Pixel (i, j) of the W×H image (row 0 = top, as image files store it) holds the node at
    x = X0 + (i + ½)·(X1 − X0)/W,   y = Y1 − (j + ½)·(Y1 − Y0)/H.
The region's aspect must equal W/H (square pixels).

Channels: `--output all` (default) writes R = Value, G = Phase, B = Intensity in one render;
`--output Value|Phase|Intensity` writes that socket to R, G and B.

Prints, as the LAST line of stdout (Blender logs before it), one JSON object: {"render_s": …, "total_s": …, "out": …, "blender": …}
(render_s = bpy.ops.render.render alone; total_s = from the script's start, bpy import
included). The caller measures the whole process (interpreter start-up included) itself.
"""

from __future__ import annotations

import time

T_START = time.perf_counter()

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402

OUTPUTS = ("Value", "Phase", "Intensity")


def parse_args(argv: list[str]) -> argparse.Namespace:
    """The harness's flags; every node parameter has the node's own default."""
    p = argparse.ArgumentParser(prog="blender_node.py", description=__doc__.splitlines()[0])
    p.add_argument("--out", help="the EXR file to write (required but with --osl-jobs)")
    p.add_argument("--dim", type=int, choices=(2, 3), default=2, help="gabor_type 2D or 3D")
    p.add_argument("--scale", type=float, default=5.0, help="the node's Scale")
    p.add_argument("--frequency", type=float, default=2.0, help="the node's Frequency")
    p.add_argument("--anisotropy", type=float, default=1.0, help="the node's Anisotropy")
    p.add_argument("--orientation", type=float, default=math.pi / 4,
                   help="Orientation 2D, radians (2-D node)")
    p.add_argument("--direction", default="1.4142135,1.4142135,0",
                   help="Orientation 3D as X,Y,Z (3-D node)")
    p.add_argument("--z", type=float, default=0.0, help="the slice z = Z of the 3-D node")
    p.add_argument("--output", choices=(*OUTPUTS, "all"), default="all")
    p.add_argument("--size", default="256", help="W or WxH pixels")
    p.add_argument("--region", default="0,0,1,1", help="X0,Y0,X1,Y1 in object space")
    p.add_argument("--threads", type=int, default=0, help="render threads (0 = all cores)")
    p.add_argument("--osl", help="an OSL shader (gabor snippet --target osl) in place of the "
                                 "node: its Coordinate from the Object coordinate, its output "
                                 "--osl-output into the Emission (Cycles' OSL shading system)")
    p.add_argument("--osl-output", default="Value", help="the OSL shader's output to draw")
    p.add_argument("--osl-jobs", help="a JSON list of {\"osl\": FILE, \"out\": EXR, "
                                      "\"region\": [X0, Y0, X1, Y1], \"output\": NAME "
                                      "(optional)}: each rendered as --osl FILE --out EXR "
                                      "--region … --osl-output NAME in one process; a job "
                                      "with \"node\": {\"dim\": …, \"scale\": …} in place "
                                      "of \"osl\" renders the node itself with those inputs "
                                      "(the flags' names) under Cycles' OSL shading system")
    args = p.parse_args(argv)
    if not args.out and not args.osl_jobs:
        p.error("--out is required")
    w, _, h = args.size.partition("x")
    args.width, args.height = int(w), int(h or w)
    args.region = tuple(float(v) for v in args.region.split(","))
    args.direction = tuple(float(v) for v in args.direction.split(","))
    if len(args.region) != 4 or len(args.direction) != 3:
        p.error("--region needs 4 numbers, --direction 3")
    if not args.osl_jobs and not square_pixels(args.region, args.width, args.height):
        p.error("--region: its aspect must equal the image's W/H")
    return args


def square_pixels(region, width: int, height: int) -> bool:
    """Whether the region's aspect is the image's W/H."""
    x0, y0, x1, y1 = region
    return abs((x1 - x0) * height - (y1 - y0) * width) <= 1e-9 * max(x1 - x0, y1 - y0)


def reset_scene(bpy):
    """An empty scene (the factory start-up has a cube, a light and a camera)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    return bpy.context.scene


def add_plane(bpy, scene, region):
    """A quad whose local (object) coordinates are the region, in z = 0."""
    x0, y0, x1, y1 = region
    mesh = bpy.data.meshes.new("region")
    mesh.from_pydata([(x0, y0, 0), (x1, y0, 0), (x1, y1, 0), (x0, y1, 0)], [], [(0, 1, 2, 3)])
    obj = bpy.data.objects.new("region", mesh)
    scene.collection.objects.link(obj)
    return obj


def add_camera(bpy, scene, region):
    """An orthographic camera over the region's centre whose frame is exactly the region."""
    x0, y0, x1, y1 = region
    cam = bpy.data.cameras.new("ortho")
    cam.type = "ORTHO"
    cam.ortho_scale = max(x1 - x0, y1 - y0)
    cam.sensor_fit = "AUTO"
    cam.clip_start, cam.clip_end = 0.01, 100.0
    obj = bpy.data.objects.new("ortho", cam)
    obj.location = ((x0 + x1) / 2, (y0 + y1) / 2, 10.0)
    scene.collection.objects.link(obj)
    scene.camera = obj


def emission_material(bpy, name):
    """An empty node material whose Emission (strength 1) is its surface: the material, its
    nodes and links, the Texture Coordinate node and the Emission's Color input."""
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    coords = nodes.new("ShaderNodeTexCoord")
    emission = nodes.new("ShaderNodeEmission")
    emission.inputs["Strength"].default_value = 1.0
    output = nodes.new("ShaderNodeOutputMaterial")
    links.new(emission.outputs["Emission"], output.inputs["Surface"])
    return mat, nodes, links, coords, emission.inputs["Color"]


def osl_material(bpy, args):
    """Object coordinate → the OSL Script node (external file) → Emission (strength 1); exits
    with Cycles' compiler message where the shader does not compile."""
    import glob
    import os

    # the wheel's oslquery, which node.update() needs: bpy/<version>/python/lib/python3.x/…
    version = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(bpy.__file__))))
    sys.path += glob.glob(os.path.join(version, "python", "lib", "python3*", "site-packages"))
    mat, nodes, links, coords, color = emission_material(bpy, "osl")
    script = nodes.new("ShaderNodeScript")
    script.mode = "EXTERNAL"
    script.filepath = os.path.abspath(args.osl)
    script.update()
    if args.osl_output not in script.outputs:
        sys.exit(f"blender_node.py: {args.osl} did not compile to a shader with the output "
                 f"{args.osl_output} (outputs: {[o.name for o in script.outputs]})")
    if "Coordinate" in script.inputs:  # gabor snippet's shaders; others use their own
        links.new(coords.outputs["Object"], script.inputs["Coordinate"])
    links.new(script.outputs[args.osl_output], color)
    return mat


def gabor_material(bpy, args):
    """Object coordinate (+ (0, 0, z)) → Gabor Texture → Emission (strength 1)."""
    mat, nodes, links, coords, color = emission_material(bpy, "gabor")
    offset = nodes.new("ShaderNodeVectorMath")
    offset.operation = "ADD"
    offset.inputs[1].default_value = (0.0, 0.0, args.z)
    gabor = nodes.new("ShaderNodeTexGabor")
    gabor.gabor_type = f"{args.dim}D"
    gabor.inputs["Scale"].default_value = args.scale
    gabor.inputs["Frequency"].default_value = args.frequency
    gabor.inputs["Anisotropy"].default_value = args.anisotropy
    by_id = {socket.identifier: socket for socket in gabor.inputs}  # both named "Orientation"
    by_id["Orientation 2D"].default_value = args.orientation
    by_id["Orientation 3D"].default_value = args.direction
    links.new(coords.outputs["Object"], offset.inputs[0])
    links.new(offset.outputs["Vector"], gabor.inputs["Vector"])
    if args.output == "all":
        combine = nodes.new("ShaderNodeCombineColor")
        for channel, name in zip(("Red", "Green", "Blue"), OUTPUTS):
            links.new(gabor.outputs[name], combine.inputs[channel])
        links.new(combine.outputs["Color"], color)
    else:
        links.new(gabor.outputs[args.output], color)
    return mat


def configure(bpy, scene, args):
    """Cycles on the CPU, one sample at each pixel centre, no light transport, float EXR."""
    scene.render.engine = "CYCLES"
    cy = scene.cycles
    cy.device = "CPU"
    cy.samples = 1
    cy.use_adaptive_sampling = False
    cy.use_denoising = False
    cy.max_bounces = 0
    cy.pixel_filter_type = "BOX"
    cy.filter_width = 0.01
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0, 0, 0, 1)
    scene.world = world
    scene.view_settings.view_transform = "Raw"
    r = scene.render
    r.resolution_x, r.resolution_y, r.resolution_percentage = args.width, args.height, 100
    r.pixel_aspect_x = r.pixel_aspect_y = 1.0
    r.film_transparent = False
    if args.threads > 0:
        r.threads_mode, r.threads = "FIXED", args.threads
    fmt = r.image_settings
    fmt.file_format = "OPEN_EXR"
    fmt.color_mode = "RGB"
    fmt.color_depth = "32"
    fmt.exr_codec = "ZIP"
    r.filepath = args.out
    r.use_file_extension = False


def main(argv: list[str]) -> int:
    args = parse_args(argv)
    if args.osl_jobs:  # several shaders, one bpy import
        with open(args.osl_jobs) as file:
            jobs = json.load(file)
        for job in jobs:
            args.osl, args.out, args.region = job.get("osl"), job["out"], tuple(job["region"])
            args.osl_output = job.get("output", args.osl_output)
            for key, value in job.get("node", {}).items():  # the node itself, these inputs
                setattr(args, key, tuple(value) if key == "direction" else value)
            if not square_pixels(args.region, args.width, args.height):
                sys.exit(f"blender_node.py: {args.osl_jobs}: the region {args.region}'s aspect "
                         "must equal the image's W/H")
            render(args)
        return 0
    render(args)
    return 0


def render(args) -> None:
    """Render one image as the parsed flags say; print the JSON line."""
    import bpy

    scene = reset_scene(bpy)
    plane = add_plane(bpy, scene, args.region)
    if args.osl:
        scene.render.engine = "CYCLES"
        scene.cycles.shading_system = True  # OSL
    plane.data.materials.append(osl_material(bpy, args) if args.osl else gabor_material(bpy, args))
    add_camera(bpy, scene, args.region)
    configure(bpy, scene, args)
    t0 = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    render_s = time.perf_counter() - t0
    print(json.dumps({"render_s": round(render_s, 4),
                      "total_s": round(time.perf_counter() - T_START, 4),
                      "out": args.out, "blender": bpy.app.version_string}))


if __name__ == "__main__":
    sys.exit(main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]))
