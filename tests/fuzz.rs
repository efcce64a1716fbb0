//! A bounded fuzz run over the value fields of AO_DESC (see `amd_ao::testkit::fuzz`): no
//! panic, no code outside AO_RETURN_CODE, no FAIL, every rendered pixel finite and in [0, 1],
//! and no validation message on the embedded device (AMD_AO_VALIDATION=1 in `make test`).

use amd_ao::ffi::api::AO_GetValidationMessageCount;
use amd_ao::ffi::desc::AO_RETURN_CODE;
use amd_ao::testkit::fuzz::{self, FuzzConfig, Rng};

#[test]
fn fuzz_desc_values() {
    // 20000 iterations: 400 through AO_Resize, about 40 renders (about 2 s on lavapipe).
    let cfg = FuzzConfig::new(20_000, 0x5eed);
    let r = fuzz::run(&cfg).expect("embedded device");
    print!("{}", fuzz::format_counts(&r));
    println!("renders {} ({} SUCCESS)", r.renders, r.renders_ok);
    assert_eq!(r.problem_count, 0, "violations: {:#?}", r.problems);
    assert_eq!(
        r.counts.iter().sum::<u64>(),
        r.iterations + r.renders,
        "one code per call"
    );
    // The run reaches both sides: valid descs and refused ones, and real renders.
    let ok = r.counts[AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS as usize];
    let bad = r.counts[AO_RETURN_CODE::AO_RETURN_CODE_INVALID_ARGUMENT as usize];
    assert!(
        ok > 1000 && bad > 1000,
        "success {ok}, invalid argument {bad}"
    );
    assert!(r.renders_ok >= 10, "{} successful renders", r.renders_ok);
    assert_eq!(
        AO_GetValidationMessageCount(),
        0,
        "validation messages on the embedded device"
    );
}

#[test]
fn rng_is_deterministic() {
    let (mut a, mut b) = (Rng::new(7), Rng::new(7));
    let xs: Vec<u64> = (0..8).map(|_| a.next_u64()).collect();
    assert!(xs
        .iter()
        .zip((0..8).map(|_| b.next_u64()))
        .all(|(x, y)| *x == y));
    assert!(xs.windows(2).all(|w| w[0] != w[1]));
    let mut r = Rng::new(1);
    assert!((0..1000).all(|_| r.below(3) < 3 && (0.0..1.0).contains(&r.unit())));
}
