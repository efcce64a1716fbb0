//! Generated and duplicated artefacts agree with their sources: the committed header with what
//! the pinned cbindgen generates now, and the GLSL tap tables with src/hdao.rs.
//! (The SPIR-V freshness and spirv-val checks run in `make check-spirv`, since they need
//! glslangValidator.)

use amd_ao::hdao::{TAPS, TAPS_LOW};

#[test]
fn committed_header_matches_cbindgen() {
    let generated = include_str!(concat!(env!("OUT_DIR"), "/AMD_AO.h"));
    let committed = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/include/AMD_AO.h"))
        .expect("include/AMD_AO.h is committed");
    assert!(
        committed == generated,
        "include/AMD_AO.h differs from what cbindgen generates from src/ffi; run `make header` and commit it"
    );
}

fn glsl_table(src: &str, name: &str) -> Vec<[i32; 2]> {
    let start = src.find(&format!("const ivec2 {name}[")).unwrap_or_else(|| panic!("{name} in common.glsl"));
    let body = &src[start..];
    let end = body.find(");").expect("table end");
    body[..end]
        .split("ivec2(")
        .skip(1) // the declaration up to the first tap
        .map(|t| {
            let nums: Vec<i32> =
                t.split(')').next().unwrap_or("").split(',').map(|n| n.trim().parse().expect("integer tap")).collect();
            [nums[0], nums[1]]
        })
        .collect()
}

#[test]
fn glsl_tap_tables_match_rust() {
    let src = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/spirv/common.glsl")).expect("common.glsl");
    assert_eq!(glsl_table(&src, "TAPS_LOW"), TAPS_LOW.to_vec());
    assert_eq!(glsl_table(&src, "TAPS"), TAPS.to_vec());
}
