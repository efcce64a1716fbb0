// The valley test's radii and intensity, and the distance fade, as members: the AO passes' push
// blocks and hdao_tile.glsl's AoParams list them in this order (AoParams and DistanceFade in
// src/passes/hdao.rs, whose test checks the push blocks' offsets against the Rust structs).

#ifndef AMD_AO_AO_PARAMS_GLSL
#define AMD_AO_AO_PARAMS_GLSL

#define AO_RADII_MEMBERS \
    float reject_radius; \
    float accept_radius; \
    float recip_fade_out_dist; \
    float linear_intensity;

#define AO_FADE_MEMBERS \
    float view_distance_fade; \
    float view_distance_discard; \
    float fade_interval_length; /* discard - fade */

#endif
