// The tile list of an AO pass (set 1, binding TILE_LIST_BINDING, which the including file
// defines: the only thing that differs between the passes that use it): the
// vkCmdDispatchIndirect arguments, then one entry per tile that holds a pixel needing AO:
// x | y << 10 | slice << 20 (in 32x32 tiles), then (from index N = the classification's group
// count) one flag per tile, zeroed every frame, then (from index 2N) the tiled output pass's
// vkCmdDrawIndirect arguments (its instance count).

#ifndef AMD_AO_TILE_LIST_GLSL
#define AMD_AO_TILE_LIST_GLSL

layout(set = 1, binding = TILE_LIST_BINDING, std430) buffer Tiles { uint u_groups[4]; uint u_tiles[]; };

// The tile the AO pass's group `index` works on: (x, y, slice).
uvec3 listed_tile(uint index) {
    return uvec3(u_tiles[index] & 1023u, (u_tiles[index] >> 10) & 1023u, u_tiles[index] >> 20);
}

// The classification (one group a tile, `group` of `groups`): called by threads of the group,
// appends the tile to the list once when any of them needs AO. No barrier and no shared memory:
// the first thread to set the tile's flag appends it (on llvmpipe a group with a barrier runs as
// coroutines, about 6 us a group: 13 ms at 1080p for a pass that reads the depth in 0.5 ms).
// Tiles left out keep the 1 the AO image was cleared to.
void classify_tile(bool need, uvec2 tile, uint slice, uvec2 group, uvec2 groups) {
    if (need) {
        uint n = groups.x * groups.y;
        uint flag = n + group.y * groups.x + group.x;
        if (atomicOr(u_tiles[flag], 1u) == 0u) {
            uint i = atomicAdd(u_groups[0], 1u);
            u_tiles[i] = tile.x | (tile.y << 10) | (slice << 20);
            atomicAdd(u_tiles[2u * n + 1u], 1u); // the tiled output's instance count
        }
    }
}

// The slice texels thread `thread` of an 8x8 classification group tests (of its 32x32 tile):
// texel k of 16 is thread + 8 * (k % 4, k / 4).
ivec2 classified_texel(uvec2 tile, uvec2 thread, int k) {
    return ivec2(tile * 32u) + ivec2(thread) + ivec2(8 * (k & 3), 8 * (k >> 2));
}

#endif
