//! The committed SPIR-V (`spirv/*.spv`, built by `spirv/build.sh`).

pub const HDAO_COMP: &[u8] = include_bytes!("../spirv/hdao_comp.spv");
pub const OUTPUT_VERT: &[u8] = include_bytes!("../spirv/output_vert.spv");
pub const OUTPUT_FRAG: &[u8] = include_bytes!("../spirv/output_frag.spv");
