#version 450
// Albedo and the view-space normal, stored as n * 0.5 + 0.5: the library's default decode
// (AO_NORMAL_DECODE_AMD, n - 0.5) then displaces by half the normal, as AMD's does.

layout(location = 0) in vec3 in_view_normal;
layout(location = 1) in vec3 in_albedo;

layout(location = 0) out vec4 out_albedo;
layout(location = 1) out vec4 out_normal;

void main()
{
    out_albedo = vec4(in_albedo, 1.0);
    out_normal = vec4(normalize(in_view_normal) * 0.5 + 0.5, 0.0);
}
