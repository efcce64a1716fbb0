#version 450
// The engine's composite: colour = albedo * ao, texel for texel (all images share one size).

layout(set = 0, binding = 0) uniform sampler2D albedo_image;
layout(set = 0, binding = 1) uniform sampler2D ao_image;

layout(location = 0) out vec4 out_colour;

void main()
{
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 albedo = texelFetch(albedo_image, p, 0).rgb;
    float ao = texelFetch(ao_image, p, 0).r;
    out_colour = vec4(albedo * ao, 1.0);
}
