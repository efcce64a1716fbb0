#!/usr/bin/env bash
# Rebuilds the benchmark-only kernels (examples/bench_floor.rs: the floors, the naive kernel and
# variants of the fused AO pass) with the flags of spirv/build.sh. They include spirv/common.glsl
# (-I), so that they run the library's own kernel functions; the library embeds none of them.
set -euo pipefail
cd "$(dirname "$0")"
# each SRC [TAG:DEFINES...]: SRC plain and once with each option's defines (comma-separated),
# named after the source, the tag and the stage (bench_naive.comp with f16:F16_XY:
# bench_naive_comp.spv and bench_naive_f16_comp.spv).
each() {
  local src="$1" opt; shift
  build "$src" "" ""
  for opt in "$@"; do
    build "$src" "_${opt%%:*}" "-D${opt#*:}"
  done
}
build() { # build SRC TAG DEFINES
  local out="${1%.*}$2_${1##*.}.spv"
  glslangValidator --quiet -V --target-env vulkan1.2 -I../../spirv ${3//,/ -D} -o "$out" "$1"
  spirv-val --target-env vulkan1.2 "$out"
}
each bench_bandwidth.comp
each bench_compute.comp
each bench_naive.comp f16:F16_XY
# packed_nobarrier is for timing only (its output is wrong: taps read cells other invocations have
# not filled yet).
each bench_hdao.comp vec3:VEC3 sky:SKY_TILE image:IMAGE_LOAD packed:PACKED \
  packed_nobarrier:PACKED,NO_BARRIER z:Z_ONLY fill2d:FILL2D z_sky:Z_ONLY,SKY_TILE,FILL2D
# The tutorial hemisphere SSAO (src/testkit/ssao.rs): the AO pass and, with BLUR, its 4x4 blur.
each bench_ssao.comp blur:BLUR
# The XeGTAO-style GTAO (src/testkit/xegtao.rs): its main pass, depth pre-filter and denoiser.
each bench_xegtao.comp prefilter:PREFILTER denoise:DENOISE
