//! The committed SPIR-V (`spirv/*.spv`, built by `spirv/build.sh`).

pub const HDAO_COMP: &[u8] = include_bytes!("../spirv/hdao_comp.spv");
pub const HDAO_RANDOM_COMP: &[u8] = include_bytes!("../spirv/hdao_random_comp.spv");
pub const HDAO_SLICES_COMP: &[u8] = include_bytes!("../spirv/hdao_slices_comp.spv");
pub const HDAO_SLICES_RANDOM_COMP: &[u8] = include_bytes!("../spirv/hdao_slices_random_comp.spv");
pub const HDAO_SLICES_DIRECT_COMP: &[u8] = include_bytes!("../spirv/hdao_slices_direct_comp.spv");
pub const HDAO_SLICES_DIRECT_RANDOM_COMP: &[u8] = include_bytes!("../spirv/hdao_slices_direct_random_comp.spv");
pub const HDAO_CLASSIFY_COMP: &[u8] = include_bytes!("../spirv/hdao_classify_comp.spv");
pub const HDAO_SLICES_CLASSIFY_COMP: &[u8] = include_bytes!("../spirv/hdao_slices_classify_comp.spv");
pub const HDAO_SLICES_DIRECT_CLASSIFY_COMP: &[u8] = include_bytes!("../spirv/hdao_slices_direct_classify_comp.spv");
pub const PREPROCESS_COMP: &[u8] = include_bytes!("../spirv/preprocess_comp.spv");
pub const PREPROCESS_FP32_COMP: &[u8] = include_bytes!("../spirv/preprocess_fp32_comp.spv");
pub const PREPROCESS_NORMALS_FP32_COMP: &[u8] = include_bytes!("../spirv/preprocess_normals_fp32_comp.spv");
pub const PREPROCESS_NORMALS_COMP: &[u8] = include_bytes!("../spirv/preprocess_normals_comp.spv");
pub const UPSAMPLE_COMP: &[u8] = include_bytes!("../spirv/upsample_comp.spv");
pub const COMBINE_COMP: &[u8] = include_bytes!("../spirv/combine_comp.spv");
pub const CAPTURE_COMP: &[u8] = include_bytes!("../spirv/capture_comp.spv");
pub const BLUR_FLAGS_COMP: &[u8] = include_bytes!("../spirv/blur_flags_comp.spv");
pub const BLUR_LIST_COMP: &[u8] = include_bytes!("../spirv/blur_list_comp.spv");
pub const BLUR_COMP: &[u8] = include_bytes!("../spirv/blur_comp.spv");
pub const OUTPUT_VERT: &[u8] = include_bytes!("../spirv/output_vert.spv");
pub const OUTPUT_TILES_VERT: &[u8] = include_bytes!("../spirv/output_tiles_vert.spv");
pub const OUTPUT_FRAG: &[u8] = include_bytes!("../spirv/output_frag.spv");
pub const GTAO_COMP: &[u8] = include_bytes!("../spirv/gtao_comp.spv");
pub const GTAO_VIEWZ_COMP: &[u8] = include_bytes!("../spirv/gtao_viewz_comp.spv");
pub const GTAO_DENOISE_COMP: &[u8] = include_bytes!("../spirv/gtao_denoise_comp.spv");
pub const GTAO_UPSAMPLE_COMP: &[u8] = include_bytes!("../spirv/gtao_upsample_comp.spv");
