"""The engines ``gabor snippet`` writes for (docs/spec.md §5): their names and what each
target is. Imports nothing, so the CLI's parser names them without loading the generator
(viewer.engines.glsl) on every command's start (docs/spec.md §14).
"""

TARGETS = ("glsl330", "gles300", "vulkan", "shadertoy", "hlsl", "msl", "wgsl", "osl", "materialx",
           "godot", "unity", "unreal")
DESCRIPTIONS = {
    "glsl330": "a desktop OpenGL 3.3 fragment shader",
    "gles300": "an OpenGL ES 3.0 / WebGL2 fragment shader",
    "vulkan": "a Vulkan GLSL 450 fragment shader (uniform block, explicit locations, "
              "the parameters as specialization constants)",
    "shadertoy": "a Shadertoy Image tab, the parameters as #defines",
    "hlsl": "HLSL shader model 5.0 (vulkan → SPIR-V → spirv-cross)",
    "msl": "Metal Shading Language 2.0 (vulkan → SPIR-V → spirv-cross)",
    "wgsl": "a WebGPU WGSL module (shaders/lib/gabor.wgsl, gabor3.wgsl, gabor_table.wgsl; "
            "the parameters and --zoom as override constants); the l09 2-D noise (every mode, "
            "--filter too) and solid 3-D noise, and Blender's node",
    "osl": "an Open Shading Language shader (shaders/lib/gabor.osl, gabor3.osl, "
           "blender_gabor.osl) for Cycles and other OSL renderers; the l09 2-D noise (filtered "
           "from Dx/Dy), its solid 3-D noise and Blender's node",
    "materialx": "a folder: a MaterialX node library (nodedefs ND_gabor_noise2d_float, "
                 "ND_phasor_noise2d_float, ND_gabor_noise3d_float; genglsl, genosl, genmsl "
                 "implementations); --out FOLDER",
    "godot": "a folder for res://addons/gabor: .gdshaderinc, an example .gdshader and a "
             "visual shader node script; --out FOLDER",
    "unity": "a folder: a UPM package with the Shader Graph Custom Function file (HLSL, "
             "_float and _half); --out FOLDER",
    "unreal": "a folder: Gabor.ush for the Custom material expression and a README of its "
              "inputs; --out FOLDER",
}
# a target with its own port: the noise models it covers
PORTS = {"osl": ("l09-2d", "l09-3d", "blender-2d", "blender-3d"),
         "materialx": ("l09-2d", "l09-3d"),
         "godot": ("l09-2d",), "unity": ("l09-2d",), "unreal": ("l09-2d",),
         "wgsl": ("l09-2d", "l09-3d", "blender-2d", "blender-3d")}
FOLDERS = ("materialx", "godot", "unity", "unreal")  # they write a folder (--out FOLDER)
