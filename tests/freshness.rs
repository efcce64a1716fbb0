//! Generated and duplicated artefacts agree with their sources: the committed header with what
//! the pinned cbindgen generates now, the GLSL tap tables with src/hdao.rs, and src/shaders.rs
//! with spirv/ (the library embeds every module there and nothing from elsewhere).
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

#[test]
fn library_embeds_exactly_the_modules_in_spirv() {
    let root = env!("CARGO_MANIFEST_DIR");
    let src = std::fs::read_to_string(format!("{root}/src/shaders.rs")).expect("src/shaders.rs");
    let mut embedded: Vec<String> = src
        .split("include_bytes!(\"")
        .skip(1)
        .map(|rest| rest.split('"').next().unwrap_or("").to_string())
        .collect();
    for path in &embedded {
        assert!(path.starts_with("../spirv/") && !path[9..].contains('/'), "src/shaders.rs embeds {path}, outside spirv/");
    }
    let mut committed: Vec<String> = std::fs::read_dir(format!("{root}/spirv"))
        .expect("spirv/")
        .map(|e| e.expect("a directory entry").file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".spv"))
        .map(|name| format!("../spirv/{name}"))
        .collect();
    embedded.sort();
    committed.sort();
    assert_eq!(embedded, committed, "spirv/ holds the library's modules only, each embedded once by src/shaders.rs");
}
