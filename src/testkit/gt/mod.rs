//! Ray-traced ground truth for AO: analytic scenes ([`scenes`], on [`geom`]) and triangle-mesh
//! scenes ([`meshscenes`], on [`mesh`]'s BVH),
//! primary rays and a Monte-Carlo AO estimator ([`trace`]), a disk cache ([`cache`]) and the
//! error metrics of an AO image against the truth ([`metrics`]).
//!
//! The usual call, from a test, a benchmark or a tuner:
//! ```ignore
//! use amd_ao::testkit::gt::{self, GtKind, Target};
//! let truth = gt::ground_truth(GtKind::Room, 320, 180, gt::DEFAULT_SPP); // cached on disk
//! let mut runner = HostRunner::new(false)?;
//! let (ao, _) = runner.run(&truth.scene(), &truth.run_config(8))?;
//! println!("{}", truth.evaluate(&ao, Target::Visibility));
//! ```
//!
//! Everything is in the library's view space (x right, y up, z forward, eye at the origin) with
//! the exact projection (`FovMode::Exact`), so the library run with `m_FovMode = EXACT` on
//! [`GroundTruth::depth`] rebuilds [`GroundTruth::positions`] up to the depth's f32 precision.
//! AO is estimated at the exact f64 hit point, not at the point rebuilt from the stored depth.

pub mod cache;
pub mod geom;
pub mod mesh;
pub mod meshscenes;
pub mod metrics;
pub mod scenes;
pub mod trace;

pub use cache::{cache_dir, Source, CACHE_VERSION};
pub use metrics::{ErrorReport, EDGE_THRESHOLD};
pub use scenes::{GtKind, GtScene};

use crate::hdao::{Camera, FovMode, NormalDecode};
use crate::testkit::runner::RunConfig;
use crate::testkit::scenes::{Scene, SceneKind};

/// Samples per pixel of the benchmark's truth (16 × 16 strata).
pub const DEFAULT_SPP: u32 = 256;

/// One rendered scene with its ground truth; row-major, row 0 = top; sky pixels have depth
/// exactly 1.0, normal and position 0, AO and obscurance 1.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundTruth {
    pub kind: GtKind,
    pub width: u32,
    pub height: u32,
    /// AO rays per pixel (0: geometry only).
    pub spp: u32,
    /// The AO radius the truth was traced with (view units).
    pub radius: f32,
    pub camera: Camera,
    /// Hardware depth (D3D convention: Q·(1 − near / z), Q = far / (far − near)), 1 = sky.
    pub depth: Vec<f32>,
    /// View-space unit geometric normals facing the camera, w = 0 (what the library's
    /// `AO_NORMAL_DECODE_SIGNED` reads).
    pub normals: Vec<[f32; 4]>,
    /// View-space hit positions.
    pub positions: Vec<[f32; 3]>,
    /// Visibility: fraction of the cosine-weighted rays that escape within the radius (1 = open).
    pub ao: Vec<f32>,
    /// Obscurance with linear falloff: mean of min(hit distance / radius, 1).
    pub obscurance: Vec<f32>,
}

/// Which ground-truth image a comparison uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    Visibility,
    Obscurance,
}

impl GroundTruth {
    pub fn is_sky(&self, i: usize) -> bool {
        self.depth[i] == 1.0
    }
    pub fn image(&self, target: Target) -> &[f32] {
        match target {
            Target::Visibility => &self.ao,
            Target::Obscurance => &self.obscurance,
        }
    }
    /// Non-sky pixels.
    pub fn valid_mask(&self) -> Vec<bool> {
        self.depth.iter().map(|&d| d != 1.0).collect()
    }
    /// Mean of `target` over non-sky pixels.
    pub fn mean(&self, target: Target) -> f64 {
        let img = self.image(target);
        let (s, n) = img
            .iter()
            .zip(&self.depth)
            .filter(|(_, &d)| d != 1.0)
            .fold((0.0, 0usize), |(s, n), (&v, _)| (s + v as f64, n + 1));
        if n == 0 {
            1.0
        } else {
            s / n as f64
        }
    }
    /// The depth and normals as a `testkit::scenes::Scene` for `HostRunner` (its `kind` is a
    /// placeholder: `SceneKind` has no variant for these scenes, and the runner reads only the
    /// size, camera, depth and normals).
    pub fn scene(&self) -> Scene {
        Scene {
            kind: SceneKind::Room,
            width: self.width,
            height: self.height,
            camera: self.camera,
            depth: self.depth.clone(),
            normals: self.normals.clone(),
        }
    }
    /// The library's defaults with `valleys` pairs, the exact projection and raw signed normals.
    pub fn run_config(&self, valleys: usize) -> RunConfig {
        let mut c = RunConfig::new(valleys, Some(NormalDecode::Signed));
        c.fov_mode = FovMode::Exact;
        c
    }
    /// The two images an AO image must beat to show it knows where the occlusion is: no AO
    /// at all (all white), and the truth's own non-sky mean everywhere (the constant image
    /// with the least RMSE). Their reports against `target`, in that order.
    pub fn baselines(&self, target: Target) -> (ErrorReport, ErrorReport) {
        let white = vec![1.0f32; self.depth.len()];
        let mean = vec![self.mean(target) as f32; self.depth.len()];
        (self.evaluate(&white, target), self.evaluate(&mean, target))
    }
    /// Every metric of `ao` (same size) against the `target` image, edges at [`EDGE_THRESHOLD`].
    pub fn evaluate(&self, ao: &[f32], target: Target) -> ErrorReport {
        let edges = metrics::depth_edges(self, EDGE_THRESHOLD);
        metrics::compare(
            ao,
            self.image(target),
            &self.valid_mask(),
            &edges,
            self.width,
            self.height,
        )
    }
}

/// Traces `kind` at `width` × `height` with `spp` rays per pixel on every core (no cache).
pub fn render(kind: GtKind, width: u32, height: u32, spp: u32) -> GroundTruth {
    trace::render_with(&GtScene::new(kind), width, height, spp, trace::default_threads())
}

/// The ground truth from the cache in [`cache_dir`], traced and stored on a miss.
pub fn ground_truth(kind: GtKind, width: u32, height: u32, spp: u32) -> GroundTruth {
    cache::load_or_render_in(&cache_dir(), kind, width, height, spp).0
}
