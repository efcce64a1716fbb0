//! Re-runs captures written with m_EnableCapture (src/capture.rs, through src/testkit/replay.rs): each folder's desc.txt,
//! depth.f32 (and normals.f32) go through AO_RenderHostMemory on a fresh embedded device, and
//! the AO is compared with the captured ao.f32. Exit status 1 when any pixel differs by more
//! than 1.5/255 (the engine path against the host path, as the C harness allows).
//! `cargo run --release --features testkit --example replay -- <capture folder>...`

fn main() {
    let dirs: Vec<String> = std::env::args().skip(1).collect();
    if dirs.is_empty() {
        eprintln!("usage: replay <capture folder>...");
        std::process::exit(2);
    }
    let mut bad = false;
    for dir in &dirs {
        match amd_ao::testkit::replay::replay(std::path::Path::new(dir)) {
            Ok(r) => {
                let ok = r.max_abs <= 1.5 / 255.0;
                bad |= !ok;
                println!(
                    "{} {dir}: {}x{}, max |delta| {:.2}/255, {} pixel(s) over 1/255",
                    if ok { "ok  " } else { "FAIL" },
                    r.width,
                    r.height,
                    r.max_abs * 255.0,
                    r.over_one_step
                );
            }
            Err(e) => {
                bad = true;
                println!("FAIL {dir}: {e}");
            }
        }
    }
    std::process::exit(bad as i32);
}
