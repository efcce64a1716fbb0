#version 450
// The engine's scene pass: world-space vertices to clip space, with the view-space normal
// (x right, y up, z forward) for the normal target.

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec3 in_albedo;

layout(push_constant) uniform Camera {
    mat4 clip_from_world;
    mat4 view_from_world; // rotation and translation only: normals use its upper 3x3
} cam;

layout(location = 0) out vec3 out_view_normal;
layout(location = 1) out vec3 out_albedo;

void main()
{
    gl_Position = cam.clip_from_world * vec4(in_position, 1.0);
    out_view_normal = mat3(cam.view_from_world) * in_normal;
    out_albedo = in_albedo;
}
