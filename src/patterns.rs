//! AMD's random tap patterns (`hdao-reference.md` §2.5): 64 rotations of 32 valley offsets,
//! generated on the CPU the way AOFX's `cbInitialize` does, with MSVC's `rand`.
//!
//! The GPU reads the same table either from a storage buffer of `ivec2`
//! ([`random_patterns_ivec2`], AMD's RANDOM_CB) or from an R8G8_SINT texel buffer
//! ([`random_patterns_i8`], AMD's RANDOM_SRV); both hold identical offsets. Pure Rust, no GPU.

/// Number of pattern rotations.
pub const ROTATIONS: usize = 64;
/// Taps per rotation (a layer uses the first `valleys` of them).
pub const PATTERN_TAPS: usize = 32;

/// The slot each generated tap `i` is stored at (AMD's `address_map`).
pub const ADDRESS_MAP: [usize; 32] = [
    24, 16, 25, 26, 8, 9, 17, 27, 0, 1, 10, 18, 2, 3, 11, 19, 4, 5, 12, 20, 6, 7, 13, 21, 14, 15,
    22, 28, 29, 23, 30, 31,
];

/// MSVC's C runtime `rand` (RAND_MAX = 0x7FFF), which AMD's pattern generator depends on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MsvcRand {
    state: u32,
}

impl MsvcRand {
    /// A generator seeded with `seed` (what `srand(seed)` leaves).
    pub fn new(seed: u32) -> Self {
        MsvcRand { state: seed }
    }

    /// `srand(seed)`.
    pub fn srand(&mut self, seed: u32) {
        self.state = seed;
    }

    /// `rand()`: the next value in [0, 0x7FFF].
    pub fn rand(&mut self) -> u32 {
        self.state = self.state.wrapping_mul(214013).wrapping_add(2531011);
        (self.state >> 16) & 0x7FFF
    }
}

/// AMD's integer hash noise (`float noise(uint seed)` of AMD's helper library), in [-1, 1].
///
/// The integer part is 32-bit arithmetic with two's-complement wrap-around (signed or unsigned
/// give the same bits). The end is AMD's float expression `1.0f - v / 1073741824.0f` with plain
/// C float semantics: `v` is converted to float first (`as f32` rounds to nearest even, like
/// x64's `cvtsi2ss`), the division by 2^30 is exact, and the subtraction rounds once in float.
/// AMD's helper library is built with /fp:fast, which on x64 SSE2 keeps float arithmetic in
/// float and cannot change this result (`/ 2^30` as `* 2^-30` is exact, and so is a fused
/// `1 - v·2^-30`, whose product is exact). Evaluating it in f64 and rounding once gives other
/// bits for about half of all seeds, noise(0xdeadbeaf) among them, and with it every seed of
/// the pattern chain.
pub fn noise(x: i32) -> f32 {
    let x = (x << 13) ^ x;
    let v = x
        .wrapping_mul(x.wrapping_mul(x).wrapping_mul(15731).wrapping_add(789221))
        .wrapping_add(1376312589)
        & 0x7fff_ffff;
    1.0f32 - (v as f32) / 1073741824.0f32
}

/// The 64 × 32 offsets, indexed `[rotation][slot]`, in the layer's (slice) texels.
pub fn random_patterns() -> [[[i32; 2]; PATTERN_TAPS]; ROTATIONS] {
    let mut out = [[[-1i32; 2]; PATTERN_TAPS]; ROTATIONS];
    let mut rng = MsvcRand::new(0);
    let mut f = noise(0xdead_beafu32 as i32);
    for rotation in out.iter_mut() {
        let seed = noise(f.to_bits() as i32);
        rng.srand(seed.to_bits());
        f = seed;
        for i in 0..PATTERN_TAPS {
            let cell_x = (i % 4) as f32;
            let cell_y = (i / 4) as f32 - 4.0;
            // x's rand first, then y's (C leaves the order of two calls in one expression open;
            // AMD's code draws them in separate statements).
            let jx = (rng.rand() & 0xFFFF) as f32 / 65535.0 * 4.0;
            let jy = (rng.rand() & 0xFFFF) as f32 / 65535.0 * 4.0;
            // `as` truncates toward zero, like C's (int) cast.
            rotation[ADDRESS_MAP[i]] = [(cell_x * 4.0 + jx) as i32, (cell_y * 4.0 + jy) as i32];
        }
        assert!(
            rotation.iter().all(|o| *o != [-1, -1]),
            "a pattern slot was left unfilled"
        );
    }
    out
}

/// The table rotation-major (`rotation * 32 + slot`) as signed bytes, for the R8G8_SINT texel
/// buffer (AMD's RANDOM_SRV).
pub fn random_patterns_i8() -> Vec<[i8; 2]> {
    random_patterns()
        .iter()
        .flatten()
        // Offsets lie in [-16, 16] by construction (a unit test checks it); the clamp only keeps
        // this library path free of panics.
        .map(|o| [o[0].clamp(-128, 127) as i8, o[1].clamp(-128, 127) as i8])
        .collect()
}

/// The table rotation-major (`rotation * 32 + slot`) as `ivec2`, for the std430 storage buffer
/// (AMD's RANDOM_CB).
pub fn random_patterns_ivec2() -> Vec<[i32; 2]> {
    random_patterns().iter().flatten().copied().collect()
}

/// Which rotation a pixel uses. `pixel` is the layer's scaled-resolution pixel.
/// Not de-interleaved (`factor` 1): `(x · y) mod 64` with a wrapping u32 multiply.
/// De-interleaved: the slice index mod 64, so every slice uses one pattern.
pub fn rotation(pixel: [u32; 2], factor: u32, slice: u32) -> usize {
    if factor <= 1 {
        (pixel[0].wrapping_mul(pixel[1]) % ROTATIONS as u32) as usize
    } else {
        (slice % ROTATIONS as u32) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn msvc_rand_known_values() {
        let mut r = MsvcRand::new(12345);
        r.srand(1);
        assert_eq!([r.rand(), r.rand(), r.rand()], [41, 18467, 6334]);
        let mut r0 = MsvcRand::new(0);
        assert_eq!(r0.rand(), 38); // 2531011 >> 16
    }

    #[test]
    fn noise_is_in_range_with_known_values() {
        for x in [0, 1, -1, 12345, i32::MIN, i32::MAX, 0xdead_beafu32 as i32] {
            let n = noise(x);
            assert!((-1.0..=1.0).contains(&n), "noise({x}) = {n}");
        }
        // noise(0): v = 1376312589 → (float)v = 1376312576 (0x4ea411ba) → / 2^30 = 1.2817910
        // → 1 − that = −0.28179097 = 0xbe9046e8 (the f64 form happens to agree here).
        assert_eq!(noise(0).to_bits(), 0xbe90_46e8);
        // The head of the seed chain, computed by hand from AMD's formula in float (each
        // operation rounded to f32, as C's float arithmetic does):
        //   x = 0xdeadbeaf, x << 13 = 0xb7d5e000, x' = (x << 13) ^ x = 0x69785eaf
        //   x'·x' = 0x7514fba1, ·15731 = 0x98626653, +789221 = 0x986e7138
        //   x'·(…) = 0xcb51f548, +1376312589 = 0x1d5ad255, & 0x7fffffff: v = 492491349
        //   (float)v = 492491360 (0x4dead693: the int→float conversion rounds by +11)
        //   / 2^30 = 0.45866832 (0x3eead693, exact), 1.0f − that = 0.54133165 = 0x3f0a94b6
        // (in f64 and rounded once: 0x3f0a94b7, one ulp up.)
        assert_eq!(noise(0xdead_beafu32 as i32).to_bits(), 0x3f0a_94b6);
        //   x = 0x3f0a94b6: x' = 0x6d9c54b6, v = 0x184579a3 = 407206307, (float)v = 407206304
        //   (−3), / 2^30 = 0.37924042 (0x3ec22bcd), 1 − that = 0.62075961 = 0x3f1eea1a (f64: …19)
        assert_eq!(noise(0x3f0a_94b6).to_bits(), 0x3f1e_ea1a);
        //   x = 0x3f1eea1a: x' = 0xe25daa1a, v = 0x1a5691c7 = 441881031, (float)v = 441881024
        //   (−7), / 2^30 = 0.41153377 (0x3ed2b48e), 1 − that = 0.58846623 = 0x3f16a5b9
        assert_eq!(noise(0x3f1e_ea1a).to_bits(), 0x3f16_a5b9);
        //   x = 0x3f16a5b9: x' = 0xeba185b9, v = 0x0507e435 = 84403253, (float)v = 84403256
        //   (+3), / 2^30 = 0.078606658 (0x3da0fc87), 1 − that = 0.92139333 = 0x3f6be06f
        assert_eq!(noise(0x3f16_a5b9).to_bits(), 0x3f6b_e06f);
    }

    /// The 64 `srand` seeds of `cbInitialize`'s chain (`f = noise(0xdeadbeaf)`, then for each
    /// rotation `seed = noise(bits of f)`, `srand(bits of seed)`, `f = seed`), from the same
    /// float evaluation as above carried on by a script.
    const SEED_BITS: [u32; ROTATIONS] = [
        0x3f1eea1a, 0x3f16a5b9, 0x3f6be06f, 0xbe50e470, 0xbf2fb394, 0xbf6fcb28, 0xbea609b0, 0x3f2f9822,
        0x3f6fdae2, 0x3e91cd7e, 0x3f6e172b, 0x3f5e20a6, 0xbf452644, 0xbee83d04, 0x3e8529cc, 0x3ec52d1a,
        0x3e89f79a, 0x3ead9126, 0xbeb0b3ac, 0x3e0e23fc, 0xbf56e522, 0xbf13b8f2, 0x3f09ee8c, 0xbeec1744,
        0xbe9f4e2c, 0xbee558e4, 0xbf4ae650, 0xbf05b9ca, 0xbe102930, 0xbed01528, 0x3e9fe0c2, 0x3f42dcab,
        0x3f5f5602, 0xbeca8124, 0xbe110f90, 0xbf1f0064, 0xbe86550c, 0xbf1a3c04, 0xbee8028c, 0x3ebfa79c,
        0x3f3ea47c, 0xbea3f018, 0x3f2b34ae, 0x3e493b04, 0xbef276e4, 0xbe1aa4a0, 0xbdb67c00, 0x3e9311b8,
        0xbdb7ae10, 0x3edc84f6, 0xbf0bdbd0, 0x3f5475c8, 0xbefd62f8, 0xbdac1de0, 0x3e363298, 0xbf3f97c4,
        0x3f480e00, 0xbf09258c, 0x3e034748, 0xbf76709a, 0x3eb2681e, 0xbf32e014, 0x3f41687d, 0x3db21978,
    ];

    #[test]
    fn the_seed_chain_is_amds() {
        let mut f = noise(0xdead_beafu32 as i32);
        for (r, &want) in SEED_BITS.iter().enumerate() {
            let seed = noise(f.to_bits() as i32);
            assert_eq!(seed.to_bits(), want, "rotation {r}: seed {:#010x}", seed.to_bits());
            f = seed;
        }
    }

    #[test]
    fn offsets_stay_in_the_apron() {
        let p = random_patterns();
        for (r, rot) in p.iter().enumerate() {
            for o in rot {
                assert!((0..14).contains(&o[0]), "rotation {r}: {o:?}");
                assert!((-16..=13).contains(&o[1]), "rotation {r}: {o:?}");
                assert!(o[0].abs() <= 16 && o[1].abs() <= 16);
            }
        }
    }

    #[test]
    fn table_starts_with_known_values() {
        // Computed by hand from AMD's formulas in float. Rotation 0: srand(0x3f1eea1a =
        // 1058990618); MSVC rand gives 14150, then 240. Tap 0 (cell (0, −4)): x = 14150 / 65535
        // · 4 = 0.86366063 → (int)(0 · 4 + x) = 0; y = 240 / 65535 · 4 = 0.014648661 →
        // (int)(−16 + y) = (int)(−15.985351) = −15 (truncation toward zero); it is stored at
        // slot ADDRESS_MAP[0] = 24. Each later tap draws the next two rands the same way.
        let p = random_patterns();
        assert_eq!(p[0][24], [0, -15]);
        // Rotations 0 and 1 in full. Rotation 1: srand(0x3f16a5b9 = 1058448825); rand 14354,
        // 19554: x = 0.87611198 → 0, y = 1.1934997 → (int)(−14.8065) = −14, slot 24.
        #[rustfmt::skip]
        let first_two: [[[i32; 2]; 32]; 2] = [
            [
                [1, -7], [5, -6], [0, -3], [4, -2], [0, 0], [5, 1], [1, 4], [5, 5],
                [0, -10], [5, -10], [9, -6], [8, -2], [9, 1], [9, 5], [0, 9], [5, 9],
                [5, -14], [9, -11], [12, -7], [12, -2], [13, 1], [13, 5], [9, 9], [5, 13],
                [0, -15], [9, -14], [12, -14], [12, -10], [12, 9], [0, 12], [8, 12], [13, 13],
            ],
            [
                [0, -6], [4, -6], [1, -2], [4, -2], [1, 0], [4, 1], [1, 5], [5, 4],
                [0, -11], [4, -10], [9, -6], [8, -2], [9, 1], [9, 4], [1, 8], [4, 9],
                [5, -14], [8, -10], [13, -6], [13, -3], [12, 0], [12, 5], [8, 9], [4, 13],
                [0, -14], [8, -15], [12, -15], [12, -11], [12, 8], [0, 13], [9, 13], [13, 13],
            ],
        ];
        assert_eq!(p[..2], first_two);
        // Rotation 63: srand(0x3db21978 = 1035082104); rand 25148, 28131: x = 1.5349355 → 1,
        // y = 1.7170062 → −14, slot 24.
        let head = |r: usize| p[r][..8].to_vec();
        assert_eq!(head(63), [[1, -7], [4, -6], [0, -3], [5, -3], [0, 0], [5, 0], [0, 4], [4, 5]]);
        assert_eq!(p[63][24], [1, -14]);
        // Rotations are drawn from different seeds, so most differ.
        let distinct: std::collections::HashSet<_> = p.iter().collect();
        assert!(distinct.len() > ROTATIONS / 2, "{} distinct rotations", distinct.len());
    }

    #[test]
    fn each_rotation_draws_from_its_seed() {
        // The generator after the noise: MSVC rand from the seed's bits, two draws a tap.
        let p = random_patterns();
        for (r, &seed) in SEED_BITS.iter().enumerate() {
            let mut rng = MsvcRand::new(seed);
            for i in 0..PATTERN_TAPS {
                let jx = (rng.rand() & 0xFFFF) as f32 / 65535.0 * 4.0;
                let jy = (rng.rand() & 0xFFFF) as f32 / 65535.0 * 4.0;
                let want = [((i % 4) as f32 * 4.0 + jx) as i32, (((i / 4) as f32 - 4.0) * 4.0 + jy) as i32];
                assert_eq!(p[r][ADDRESS_MAP[i]], want, "rotation {r}, tap {i}");
            }
        }
    }

    #[test]
    fn buffers_hold_the_same_table() {
        let p = random_patterns();
        let b8 = random_patterns_i8();
        let b32 = random_patterns_ivec2();
        assert_eq!(b8.len(), ROTATIONS * PATTERN_TAPS);
        assert_eq!(b32.len(), ROTATIONS * PATTERN_TAPS);
        for (i, o) in p.iter().flatten().enumerate() {
            assert_eq!(b32[i], *o);
            assert_eq!([b8[i][0] as i32, b8[i][1] as i32], *o);
        }
    }

    #[test]
    fn slot_cells() {
        // Tap i lands in the 4×4 cell (i mod 4, i/4 − 4); the jitter is below 2 (RAND_MAX 0x7FFF).
        let p = random_patterns();
        for rot in &p {
            for i in 0..PATTERN_TAPS {
                let o = rot[ADDRESS_MAP[i]];
                let cx = (i % 4) as i32 * 4;
                let cy = (i as i32 / 4 - 4) * 4;
                assert!(o[0] >= cx && o[0] < cx + 2, "{i}: {o:?}");
                // Truncation toward zero moves negative y up by one.
                assert!(o[1] >= cy && o[1] <= cy + 2, "{i}: {o:?}");
            }
        }
        let mut slots = ADDRESS_MAP.to_vec();
        slots.sort_unstable();
        assert_eq!(slots, (0..32).collect::<Vec<_>>());
    }

    #[test]
    fn rotation_rule() {
        assert_eq!(rotation([3, 5], 1, 9), 15);
        assert_eq!(rotation([8, 8], 1, 0), 0);
        assert_eq!(rotation([9, 9], 1, 0), 81 % 64);
        assert_eq!(
            rotation([u32::MAX, 2], 1, 0),
            (u32::MAX.wrapping_mul(2) % 64) as usize
        );
        assert_eq!(rotation([100, 7], 2, 3), 3);
        assert_eq!(rotation([100, 7], 8, 63), 63);
        assert_eq!(rotation([100, 7], 8, 64), 0);
    }
}
