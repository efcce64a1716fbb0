//! Error metrics between a GPU result and the CPU reference.

use super::reference::AoRange;
use std::fmt;

/// Per-image error summary, in AO units (1.0 = full range).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stats {
    /// Largest per-pixel error (infinity where the GPU wrote NaN).
    pub max_abs: f64,
    /// Mean per-pixel error.
    pub mean_abs: f64,
    /// Index of the first pixel with the largest error (0 for an empty image).
    pub worst_index: usize,
    /// Pixels whose reference is an interval (lo ≠ hi).
    pub ambiguous: usize,
    /// Pixels compared.
    pub count: usize,
}

/// Error = distance from the GPU value to the reference interval [lo, hi] (0 inside it).
pub fn compare_to_range(gpu: &[f32], reference: &[AoRange]) -> Stats {
    compare(gpu, reference, |g, r| {
        let (lo, hi) = (r.lo as f64, r.hi as f64);
        if g < lo {
            lo - g
        } else if g > hi {
            g - hi
        } else {
            0.0
        }
    })
}

/// Error = |gpu − value|, ignoring the interval.
pub fn compare_to_value(gpu: &[f32], reference: &[AoRange]) -> Stats {
    compare(gpu, reference, |g, r| (g - r.value as f64).abs())
}

fn compare(gpu: &[f32], reference: &[AoRange], err: impl Fn(f64, &AoRange) -> f64) -> Stats {
    assert_eq!(gpu.len(), reference.len(), "GPU and reference sizes differ");
    let mut s = Stats {
        max_abs: 0.0,
        mean_abs: 0.0,
        worst_index: 0,
        ambiguous: 0,
        count: gpu.len(),
    };
    let mut sum = 0.0;
    for (i, (&g, r)) in gpu.iter().zip(reference).enumerate() {
        let e = if g.is_nan() {
            f64::INFINITY
        } else {
            err(g as f64, r)
        };
        sum += e;
        if e > s.max_abs {
            s.max_abs = e;
            s.worst_index = i;
        }
        if r.lo != r.hi {
            s.ambiguous += 1;
        }
    }
    if s.count > 0 {
        s.mean_abs = sum / s.count as f64;
    }
    s
}

impl fmt::Display for Stats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "max {:.2}/255 mean {:.2}/255 (ambiguous {} of {})",
            self.max_abs * 255.0,
            self.mean_abs * 255.0,
            self.ambiguous,
            self.count
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(lo: f32, hi: f32, value: f32) -> AoRange {
        AoRange { lo, hi, value }
    }

    #[test]
    fn range_and_value_errors() {
        let reference = [
            r(0.5, 0.5, 0.5),
            r(0.2, 0.6, 0.6),
            r(0.2, 0.6, 0.2),
            r(1.0, 1.0, 1.0),
        ];
        let gpu = [0.5, 0.4, 0.7, 0.75];
        let s = compare_to_range(&gpu, &reference);
        assert_eq!((s.count, s.ambiguous, s.worst_index), (4, 2, 3));
        assert!((s.max_abs - 0.25).abs() < 1e-6);
        assert!((s.mean_abs - 0.35 / 4.0).abs() < 1e-6);
        let v = compare_to_value(&gpu, &reference);
        assert_eq!(v.worst_index, 2);
        assert!((v.max_abs - 0.5).abs() < 1e-6);
        assert!((v.mean_abs - (0.0 + 0.2 + 0.5 + 0.25) / 4.0).abs() < 1e-6);
    }

    #[test]
    fn nan_is_infinite_error() {
        let s = compare_to_range(&[0.5, f32::NAN], &[r(0.5, 0.5, 0.5), r(0.0, 1.0, 0.5)]);
        assert_eq!(s.max_abs, f64::INFINITY);
        assert_eq!(s.worst_index, 1);
        assert_eq!(
            compare_to_value(&[f32::NAN], &[r(0.0, 1.0, 0.5)]).max_abs,
            f64::INFINITY
        );
    }

    #[test]
    fn empty_and_display() {
        let s = compare_to_value(&[], &[]);
        assert_eq!((s.max_abs, s.mean_abs, s.count), (0.0, 0.0, 0));
        let s = Stats {
            max_abs: 1.23 / 255.0,
            mean_abs: 0.04 / 255.0,
            worst_index: 7,
            ambiguous: 12,
            count: 2073600,
        };
        assert_eq!(
            s.to_string(),
            "max 1.23/255 mean 0.04/255 (ambiguous 12 of 2073600)"
        );
    }
}
