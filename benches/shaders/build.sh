#!/usr/bin/env bash
# Rebuilds the benchmark-only kernels (examples/bench_floor.rs: the floors, the naive kernel and
# variants of the fused AO pass) with the flags of spirv/build.sh. They include spirv/common.glsl
# (-I), so that they run the library's own kernel functions; the library embeds none of them.
set -euo pipefail
cd "$(dirname "$0")"
build() { # build OUT SRC [DEFINES...]
  local out="$1" src="$2"; shift 2
  glslangValidator --quiet -V --target-env vulkan1.2 -I../../spirv "$@" -o "$out" "$src"
  spirv-val --target-env vulkan1.2 "$out"
}
build bench_bandwidth_comp.spv bench_bandwidth.comp
build bench_compute_comp.spv bench_compute.comp
build bench_naive_comp.spv bench_naive.comp
build bench_naive_f16_comp.spv bench_naive.comp -DF16_XY
build bench_hdao_comp.spv bench_hdao.comp
build bench_hdao_vec3_comp.spv bench_hdao.comp -DVEC3
build bench_hdao_sky_comp.spv bench_hdao.comp -DSKY_TILE
build bench_hdao_image_comp.spv bench_hdao.comp -DIMAGE_LOAD
build bench_hdao_packed_comp.spv bench_hdao.comp -DPACKED
# Timing only (its output is wrong: taps read cells other invocations have not filled yet).
build bench_hdao_packed_nobarrier_comp.spv bench_hdao.comp -DPACKED -DNO_BARRIER
build bench_hdao_z_comp.spv bench_hdao.comp -DZ_ONLY
build bench_hdao_fill2d_comp.spv bench_hdao.comp -DFILL2D
build bench_hdao_z_sky_comp.spv bench_hdao.comp -DZ_ONLY -DSKY_TILE -DFILL2D
