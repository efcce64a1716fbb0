#!/usr/bin/env bash
# Rebuilds spirv/*.spv from the GLSL sources with glslangValidator (Vulkan 1.2 SPIR-V: no
# LocalSizeId, which would need maintenance4) and checks every module with spirv-val. CI runs
# it and fails when the committed .spv differ. One program per entry file; variants that change
# bindings (random taps, the slices' direct source, the pre-process's output formats) are
# separate modules built with -D; everything else is a specialization constant. These are the
# modules the library embeds (src/shaders.rs); the benchmark's are in benches/shaders.
set -euo pipefail
cd "$(dirname "$0")"
build() { # build OUT SRC [DEFINES...]
  local out="$1" src="$2"; shift 2
  glslangValidator --quiet -V --target-env vulkan1.2 "$@" -o "$out" "$src"
  spirv-val --target-env vulkan1.2 "$out"
}
build hdao_comp.spv hdao.comp
build hdao_random_comp.spv hdao.comp -DRANDOM_TAPS
build hdao_slices_comp.spv hdao_slices.comp
build hdao_slices_random_comp.spv hdao_slices.comp -DRANDOM_TAPS
build hdao_slices_direct_comp.spv hdao_slices.comp -DDIRECT
build hdao_slices_direct_random_comp.spv hdao_slices.comp -DDIRECT -DRANDOM_TAPS
build hdao_classify_comp.spv hdao_classify.comp
build hdao_slices_classify_comp.spv hdao_slices_classify.comp
build hdao_slices_direct_classify_comp.spv hdao_slices_classify.comp -DDIRECT
build preprocess_comp.spv preprocess.comp
build preprocess_normals_comp.spv preprocess.comp -DNORMALS
build preprocess_fp32_comp.spv preprocess.comp -DFP32
build preprocess_normals_fp32_comp.spv preprocess.comp -DNORMALS -DFP32
build upsample_comp.spv upsample.comp
build combine_comp.spv combine.comp
build blur_comp.spv blur.comp
build blur_flags_comp.spv blur_flags.comp
build blur_list_comp.spv blur_list.comp
build capture_comp.spv capture.comp
build gtao_comp.spv gtao.comp
build output_vert.spv output.vert
build output_tiles_vert.spv output_tiles.vert
build output_frag.spv output.frag
