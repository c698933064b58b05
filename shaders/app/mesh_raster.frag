#version 330 core
// The mesh view's G-buffer (docs/spec.md §13): what the noise pass (mesh_eval.frag) and its
// numpy twin need of each pixel, in four RGBA32F targets.
in vec3 v_position;
in vec3 v_normal;
uniform vec3 u_light;   // unit, towards the light (viewer/core/surface/orbit.py)
uniform vec3 u_eye;     // the camera, mesh units × u_meshScale (noise px)
uniform int u_uvSpace;
layout(location = 0) out vec4 outPosition;  // xyz noise px; w 1 where the mesh is
layout(location = 1) out vec4 outNormal;    // xyz unit normal facing the camera; w its Lambert shade
layout(location = 2) out vec4 outDx;        // xyz d(position)/d(output x), noise px per px
layout(location = 3) out vec4 outDy;        // xyz d(position)/d(output y)
void main() {
    vec3 n = normalize(v_normal);
    if (u_uvSpace == 0 && dot(n, u_eye - v_position) < 0.0) n = -n;  // two-sided
    float shade = 0.15 + 0.85 * max(dot(n, u_light), 0.0);        // orbit.AMBIENT
    outPosition = vec4(v_position, 1.0);
    outNormal = vec4(n, shade);
    outDx = vec4(dFdx(v_position), 0.0);
    outDy = vec4(dFdy(v_position), 0.0);
}
