//! Fuzzes the value fields of AO_DESC (`amd_ao::testkit::fuzz` says how) on an embedded device
//! and prints the codes seen per AO_RETURN_CODE and the number of renders.
//!
//! `cargo run --release --features testkit --example fuzz -- [--iterations N] [--seed S]
//! [--full-every K]` (defaults: 100000 iterations, seed 1, every 100th iteration through
//! AO_Resize, the others through the Rust validation). Exits 1 on any violation.

use amd_ao::testkit::fuzz::{self, FuzzConfig};
use std::time::Instant;

fn main() {
    let mut cfg = FuzzConfig::new(100_000, 1);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let value = args.next().and_then(|v| v.parse::<u64>().ok());
        match (a.as_str(), value) {
            ("--iterations", Some(v)) => cfg.iterations = v,
            ("--seed", Some(v)) => cfg.seed = v,
            ("--full-every", Some(v)) => cfg.full_every = v,
            _ => {
                eprintln!("usage: fuzz [--iterations N] [--seed S] [--full-every K]");
                std::process::exit(2);
            }
        }
    }
    let start = Instant::now();
    let report = match fuzz::run(&cfg) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("fuzz: {e}");
            std::process::exit(2);
        }
    };
    let secs = start.elapsed().as_secs_f64();
    println!(
        "iterations {} (seed {}), through AO_Resize {}, renders {} ({} SUCCESS), {:.1} s",
        report.iterations, cfg.seed, report.abi_calls, report.renders, report.renders_ok, secs
    );
    print!("{}", fuzz::format_counts(&report));
    let messages = amd_ao::ffi::api::AO_GetValidationMessageCount();
    println!("validation messages {messages}");
    println!("violations {}", report.problem_count);
    for p in &report.problems {
        println!("  {p}");
    }
    if report.problem_count > 0 || messages > 0 {
        std::process::exit(1);
    }
}
