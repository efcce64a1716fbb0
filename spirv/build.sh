#!/usr/bin/env bash
# Rebuilds spirv/*.spv from the GLSL sources with glslangValidator (Vulkan 1.2 SPIR-V: no LocalSizeId, which would need maintenance4) and
# checks every module with spirv-val. CI runs it and fails when the committed .spv differ.
set -euo pipefail
cd "$(dirname "$0")"
for src in hdao.comp output.vert output.frag; do
  out="${src//./_}.spv"
  glslangValidator --quiet -V --target-env vulkan1.2 -o "$out" "$src"
  spirv-val --target-env vulkan1.2 "$out"
done
