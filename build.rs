// Generates the C header from src/ffi with the pinned cbindgen into OUT_DIR (tests/header.rs
// compares it with the committed include/AMD_AO.h; `make header` copies it there), and gives
// the shared library its soname.
use std::path::PathBuf;

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-env-changed=AMD_AO_WRITE_HEADER");
    for f in ["src/ffi/desc.rs", "src/ffi/api.rs", "cbindgen.toml", "build.rs"] {
        println!("cargo:rerun-if-changed={f}");
    }
    let config = cbindgen::Config::from_file(root.join("cbindgen.toml")).expect("cbindgen.toml parses");
    let header = cbindgen::Builder::new()
        .with_config(config)
        .with_src(root.join("src/ffi/desc.rs"))
        .with_src(root.join("src/ffi/api.rs"))
        .generate()
        .expect("cbindgen generates the header");
    header.write_to_file(out.join("AMD_AO.h"));
    if std::env::var("AMD_AO_WRITE_HEADER").is_ok_and(|v| v == "1") {
        header.write_to_file(root.join("include/AMD_AO.h"));
    }
    let major = std::env::var("CARGO_PKG_VERSION_MAJOR").unwrap_or_else(|_| "0".into());
    println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libamd_ao.so.{major}");
}
