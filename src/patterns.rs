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

/// AMD's integer hash noise, in [-1, 1].
///
/// The integer part is `int` arithmetic with two's-complement wrap-around. The final
/// `1 − v / 1073741824` is computed in double and rounded to float once: an assumption, since
/// AMD's source (where the expression's types decide it) was not at hand. The difference to an
/// all-float evaluation is at most one float ulp of the seed, which only changes which MSVC
/// sequence a rotation draws.
pub fn noise(x: i32) -> f32 {
    let x = (x << 13) ^ x;
    let v = x
        .wrapping_mul(x.wrapping_mul(x).wrapping_mul(15731).wrapping_add(789221))
        .wrapping_add(1376312589)
        & 0x7fff_ffff;
    (1.0f64 - v as f64 / 1073741824.0f64) as f32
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
        // noise(0) = 1 − 1376312589 / 2^30.
        assert_eq!(noise(0), (1.0f64 - 1376312589.0 / 1073741824.0) as f32);
        // The head of the seed chain (f = noise(0xdeadbeaf)), from an independent evaluation
        // of hdao-reference.md §2.5's formula with 32-bit wrap-around.
        assert_eq!(noise(0xdead_beafu32 as i32).to_bits(), 1057658039);
        assert_eq!(noise(1057658039).to_bits(), 1057797564);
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
        // Slots 0..8 of rotations 0, 1 and 63, from an independent evaluation of §2.5 (seed
        // chain, MSVC rand, f32 jitter, truncation toward zero, address_map): a change in the
        // generator's arithmetic or order of draws moves at least one of them.
        let p = random_patterns();
        let head = |r: usize| p[r][..8].to_vec();
        assert_eq!(head(0), [[0, -7], [5, -7], [0, -2], [5, -2], [1, 0], [4, 0], [1, 4], [5, 4]]);
        assert_eq!(head(1), [[0, -6], [4, -6], [1, -3], [4, -2], [1, 1], [4, 0], [0, 5], [4, 4]]);
        assert_eq!(head(63), [[1, -7], [5, -7], [1, -2], [4, -2], [1, 0], [4, 0], [0, 4], [5, 5]]);
        // Rotations are drawn from different seeds, so most differ.
        let distinct: std::collections::HashSet<_> = p.iter().collect();
        assert!(distinct.len() > ROTATIONS / 2, "{} distinct rotations", distinct.len());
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
