//! Test support, behind the `testkit` feature and never part of the shipped library's hot path:
//! synthetic scenes ([`scenes`]), the CPU reference of the HDAO kernel ([`reference`](mod@reference)), the
//! reference of the whole multi-layer pipeline ([`pipeline`](mod@pipeline)) and the error metrics
//! used to compare GPU output with them ([`metrics`]), and the engine path played as an engine
//! would ([`engine`]).
//!
//! Only this module is allowed to be slow; it still runs the reference on all cores because the
//! GPU tests evaluate it on full-HD images many times.

pub mod baseline;
pub mod engine;
pub mod fuzz;
pub mod gt;
pub mod gtao_ref;
pub mod metrics;
pub mod pipeline;
pub mod reference;
pub mod replay;
pub mod runner;
pub mod scenes;
pub mod ssao;
pub mod tradeoff;
pub mod xegtao;
pub mod xegtao_ref;

use crate::hdao::LayerParams;

/// The library's defaults for layer 0 (from `settings::default_desc`, the one source of
/// defaults) with `valleys` pairs (8, 16, 24 or 32).
pub fn default_params(valleys: usize) -> LayerParams {
    crate::settings::default_layer_params(valleys)
}

/// Runs `f` on every pixel of a `w` × `h` image, rows split among the machine's threads.
pub fn per_pixel<T: Copy + Default + Send>(w: usize, h: usize, f: impl Fn(usize, usize) -> T + Sync) -> Vec<T> {
    let mut out = vec![T::default(); w * h];
    if w == 0 || h == 0 {
        return out;
    }
    let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).max(1);
    let rows = h.div_ceil(threads).max(1);
    std::thread::scope(|sc| {
        for (band, chunk) in out.chunks_mut(rows * w).enumerate() {
            let f = &f;
            sc.spawn(move || {
                for (k, o) in chunk.iter_mut().enumerate() {
                    *o = f(k % w, band * rows + k / w);
                }
            });
        }
    });
    out
}
