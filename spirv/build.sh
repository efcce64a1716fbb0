#!/usr/bin/env bash
# Rebuilds spirv/*.spv from the GLSL sources with glslangValidator (Vulkan 1.2 SPIR-V: no
# LocalSizeId, which would need maintenance4) and checks every module with spirv-val. CI runs
# it and fails when the committed .spv differ. One program per entry file; variants that change
# bindings (random taps, the slices' direct source, the pre-process's output formats) are
# separate modules built with -D; everything else is a specialization constant. These are the
# modules the library embeds (src/shaders.rs); the benchmark's are in benches/shaders.
set -euo pipefail
cd "$(dirname "$0")"
compile() { # compile OUT SRC [DEFINES...]
  local out="$1" src="$2"; shift 2
  glslangValidator --quiet -V --target-env vulkan1.2 "$@" -o "$out" "$src"
  spirv-val --target-env vulkan1.2 "$out"
}
# variants SRC [TAG:DEFINE...]: SRC built once for each subset of the defines, each module named
# after the source, the subset's tags and the stage (hdao_slices.comp with direct:DIRECT and
# random:RANDOM_TAPS: hdao_slices_comp.spv ... hdao_slices_direct_random_comp.spv).
variants() {
  local src="$1"; shift
  subsets "$src" "" "" "$@"
}
subsets() { # subsets SRC TAGS DEFINES [TAG:DEFINE...]: TAGS and DEFINES so far, then the rest
  local src="$1" tags="$2" defines="$3"; shift 3
  if (($# == 0)); then
    # shellcheck disable=SC2086 # the defines are separate words
    compile "${src%.*}${tags}_${src##*.}.spv" "$src" $defines
    return
  fi
  local opt="$1"; shift
  subsets "$src" "$tags" "$defines" "$@"
  subsets "$src" "${tags}_${opt%%:*}" "$defines -D${opt#*:}" "$@"
}
variants hdao.comp random:RANDOM_TAPS
variants hdao_slices.comp direct:DIRECT random:RANDOM_TAPS
variants hdao_classify.comp
variants hdao_slices_classify.comp
# Named as the classify pass of hdao_slices_direct, not as a variant of hdao_slices_classify.
compile hdao_slices_direct_classify_comp.spv hdao_slices_classify.comp -DDIRECT
variants preprocess.comp normals:NORMALS fp32:FP32
for src in upsample.comp combine.comp blur.comp blur_flags.comp blur_list.comp capture.comp gtao.comp gtao_viewz.comp gtao_denoise.comp gtao_upsample.comp \
  output.vert output_tiles.vert output.frag; do
  variants "$src"
done
