#!/usr/bin/env bash
# Builds the engine test's shaders (ctest/engine.c) into OUTDIR (default: this folder) with
# glslangValidator and checks each module with spirv-val. `make -C ctest check-shaders` builds
# them into a scratch folder and fails when the committed .spv differ.
set -euo pipefail
src="$(cd "$(dirname "$0")" && pwd)"
out="${1:-$src}"
mkdir -p "$out"
for s in scene.vert scene.frag composite.vert composite.frag; do
  spv="$out/${s%.*}_${s##*.}.spv"
  glslangValidator --quiet --target-env vulkan1.3 -V -o "$spv" "$src/$s"
  spirv-val --target-env vulkan1.3 "$spv"
done
