#version 330 core
// The mesh view's first pass (docs/spec.md §13): each vertex at its camera position, or with
// u_uvSpace at its texture coordinate (the UV bake); the noise-space position and the normal
// are interpolated for mesh_raster.frag.
in vec3 in_position;   // mesh units
in vec3 in_normal;     // unit
in vec2 in_uv;         // texture coordinates, (0, 0) bottom left
uniform mat4 u_viewProj;
uniform float u_meshScale;  // noise px per mesh unit
uniform int u_uvSpace;      // 1: rasterise in UV space (the bake), 0: through the camera
out vec3 v_position;   // noise px
out vec3 v_normal;
void main() {
    v_position = in_position * u_meshScale;
    v_normal = in_normal;
    gl_Position = u_uvSpace == 1 ? vec4(in_uv * 2.0 - 1.0, 0.0, 1.0)
                                 : u_viewProj * vec4(in_position, 1.0);
}
