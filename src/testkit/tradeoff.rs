//! Run time against error: what `examples/tradeoff.rs` (the benchmark) and
//! `examples/tune.rs` (the parameter search) share. Configurations of the pipeline, the
//! ground-truth scenes with their masks, medians, the Pareto front, and a small PNG plotter
//! (scatter plots, image strips, a built-in 5×7 bitmap font) drawn into plain RGB buffers, so
//! no plotting or font dependency is needed; the examples encode the buffers with `image`.

use crate::ffi::desc::{AO_FOV_MODE, AO_TIMINGS};
use crate::hdao::{FovMode, LayerParams, NormalDecode};
use crate::testkit::gt::{self, metrics, ErrorReport, GroundTruth, GtKind, EDGE_THRESHOLD};
use crate::testkit::pipeline::{self, default_layer, LayerDesc, PipelineInput, Upsample};
use crate::testkit::reference::{Precision, RefCamera, TapKind};
use crate::testkit::runner::{HostRunner, RandomSource};
use crate::testkit::scenes::Scene;

/// The working precisions (m_WorkingPrecision): AMD's fp16 xy (and fp16 slices), or fp32.
pub const WORKING_PRECISIONS: [&str; 2] = ["amd-fp16", "fp32"];

/// The layer set-up of a configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Setup {
    /// One layer at scale 1, de-interleaved by this factor (1 = none).
    Single(u32),
    /// AMD v1.0: three layers at scales 1, 0.25, 0.12.
    AmdV1,
    /// AMD v2.0: full resolution plus full resolution de-interleaved 8×8.
    AmdV2,
}

impl Setup {
    pub const ALL: [Setup; 6] = [
        Setup::Single(1),
        Setup::Single(2),
        Setup::Single(4),
        Setup::Single(8),
        Setup::AmdV1,
        Setup::AmdV2,
    ];
    pub fn name(self) -> String {
        match self {
            Setup::Single(1) => "single".into(),
            Setup::Single(f) => format!("single {f}x{f}"),
            Setup::AmdV1 => "AMD v1.0".into(),
            Setup::AmdV2 => "AMD v2.0".into(),
        }
    }
    /// Index into [`Setup::ALL`] (the plots' colour).
    pub fn index(self) -> usize {
        Setup::ALL.iter().position(|&s| s == self).unwrap_or(0)
    }
}

/// One point of the benchmark's matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    pub valleys: usize,
    pub setup: Setup,
    /// `m_BilateralBlurRadius` of every active layer (None = off).
    pub blur: Option<u32>,
    /// RANDOM_CB taps instead of fixed.
    pub random: bool,
    pub normals: bool,
    /// Layer-0 parameters other than the defaults (the tuner's).
    pub params: Option<LayerParams>,
    /// m_WorkingPrecision FP32 instead of AMD's fp16.
    pub fp32: bool,
}

impl Config {
    /// AMD's defaults: one full-resolution layer, 8 valleys, fixed taps, depth only, no blur.
    pub fn amd_default() -> Config {
        Config { valleys: 8, setup: Setup::Single(1), blur: None, random: false, normals: false, params: None, fp32: false }
    }
    /// The working precision's name (the CSV's and tables' precision column).
    pub fn precision(&self) -> &'static str {
        WORKING_PRECISIONS[self.fp32 as usize]
    }
    pub fn taps(&self) -> TapKind {
        if self.random {
            TapKind::Random
        } else {
            TapKind::Fixed
        }
    }
    /// A short unique name, e.g. `16v single 4x4 +N blur4 rnd`.
    pub fn label(&self) -> String {
        let mut s = format!("{}v {}", self.valleys, self.setup.name());
        if self.normals {
            s.push_str(" +N");
        }
        if let Some(r) = self.blur {
            s.push_str(&format!(" blur{r}"));
        }
        if self.random {
            s.push_str(" rnd");
        }
        if self.params.is_some() {
            s.push_str(" tuned");
        }
        if self.fp32 {
            s.push_str(" fp32");
        }
        s
    }
    pub fn layers(&self) -> Vec<Option<LayerDesc>> {
        let (v, t, n) = (self.valleys, self.taps(), self.normals);
        let mut layers = match self.setup {
            Setup::Single(f) => vec![Some(default_layer(1.0, f, v, t, n)), None, None],
            Setup::AmdV1 => pipeline::amd_v1_layers(v, t, n),
            Setup::AmdV2 => pipeline::amd_v2_layers(v, t, n),
        };
        for l in layers.iter_mut().flatten() {
            l.blur_radius = self.blur;
        }
        if let (Some(p), Some(Some(l0))) = (self.params, layers.get_mut(0)) {
            l0.params = LayerParams { valleys: v, ..p };
        }
        layers
    }
}

/// The benchmark's matrix, pruned (4 × 6 × 2 × 2 × 2 × 2 = 384 points, most of them
/// predictable): the core is every valley count × set-up × normal option with fixed taps and no
/// blur (48); the blur and the random taps, which matter for the noise of de-interleaved and
/// random layers, are added at 8, 16 and 32 valleys with normals on, for every set-up:
/// blur 4, random taps, random taps + blur 4 (54); and the FP32 working precision at 8 and 16
/// valleys for every set-up and normal option (24); and the four tuned presets (4). 130 in all.
pub fn matrix() -> Vec<Config> {
    let mut out = Vec::new();
    for setup in Setup::ALL {
        for valleys in [8, 16, 24, 32] {
            for normals in [false, true] {
                out.push(Config { valleys, setup, blur: None, random: false, normals, params: None, fp32: false });
            }
        }
        for valleys in [8, 16, 32] {
            for (blur, random) in [(Some(4), false), (None, true), (Some(4), true)] {
                out.push(Config { valleys, setup, blur, random, normals: true, params: None, fp32: false });
            }
        }
        for valleys in [8, 16] {
            for normals in [false, true] {
                out.push(Config { valleys, setup, blur: None, random: false, normals, params: None, fp32: true });
            }
        }
    }
    // AO_ApplyPreset's LOW / MEDIUM / HIGH / ULTRA: the tuned parameters on one
    // full-resolution layer, depth only, as the tuner ran them ("tuned" in the label).
    for valleys in [8, 16, 24, 32] {
        out.push(Config { params: preset_params(valleys), ..Config { valleys, ..Config::amd_default() } });
    }
    out
}

/// The layer parameters of the preset with `valleys` (crate::presets), on AMD's other defaults.
pub fn preset_params(valleys: usize) -> Option<LayerParams> {
    let [reject_radius, accept_radius, recip_fade_out_dist, linear_intensity, pow_intensity] =
        crate::presets::tuned_values(valleys as u32)?;
    Some(LayerParams {
        reject_radius,
        accept_radius,
        recip_fade_out_dist,
        linear_intensity,
        pow_intensity,
        ..crate::testkit::default_params(valleys)
    })
}

/// The scenes every tuner holds out (reported, never searched on): the one place to change
/// when the scene set changes (real-mesh scenes bring their own held-out list).
pub const HELD_OUT: [GtKind; 2] = [GtKind::Stairs, GtKind::Terrain];

/// The scenes the tuners search on: every ground-truth scene not in [`HELD_OUT`].
pub fn tuning_scenes() -> Vec<GtKind> {
    GtKind::all().into_iter().filter(|k| !HELD_OUT.contains(k)).collect()
}

/// The scenes the GTAO tuner holds out: HDAO's two analytic ones and the mesh scenes' own
/// held-out list (an atrium camera and the cliffs).
pub fn gtao_held_out() -> Vec<GtKind> {
    HELD_OUT.iter().copied().chain(GtKind::held_out().iter().copied()).collect()
}

/// The scenes the GTAO tuner searches on: the analytic and the mesh scenes not held out.
pub fn gtao_tuning_scenes() -> Vec<GtKind> {
    let held = gtao_held_out();
    GtKind::every().into_iter().filter(|k| !held.contains(k)).collect()
}

/// The denoiser pass counts (m_DenoisePasses) GTAO is swept over.
pub const DENOISE_PASSES: [u32; 3] = [0, 1, 2];

/// One GTAO point of the benchmark: slices × steps per slice × thickness × denoiser passes,
/// the scene's radius as m_WorldRadius and the scene's normals; the other GTAO fields at the
/// library's defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GtaoConfig {
    pub slices: u32,
    pub steps: u32,
    /// m_Thickness as a fraction of m_WorldRadius (how the GTAO presets store it).
    pub thickness: f32,
    pub denoise: u32,
    /// m_GtaoResolution.
    pub resolution: crate::settings::GtaoResolution,
}

impl GtaoConfig {
    /// The library's GTAO defaults (thickness as the defaults' ratio to their radius).
    pub fn library_default() -> GtaoConfig {
        let g = crate::testkit::runner::default_gtao();
        GtaoConfig { slices: g.slices, steps: g.steps, thickness: g.thickness / g.radius, denoise: g.denoise, resolution: g.resolution }
    }
    /// A GTAO preset's configuration (crate::presets::GTAO_TUNED, LOW = 0).
    pub fn preset(i: usize) -> Option<GtaoConfig> {
        crate::presets::GTAO_TUNED.get(i).map(|&(slices, steps, thickness, denoise, resolution)| GtaoConfig { slices, steps, thickness, denoise, resolution })
    }
    /// e.g. `GTAO 4x8 t0.31R`, ` dn2` with denoiser passes, ` half` / ` auto` unless full
    /// resolution.
    pub fn label(&self) -> String {
        let mut s = format!("GTAO {}x{} t{}R", self.slices, self.steps, self.thickness);
        if self.denoise > 0 {
            s.push_str(&format!(" dn{}", self.denoise));
        }
        match self.resolution {
            crate::settings::GtaoResolution::Full => {}
            crate::settings::GtaoResolution::Half => s.push_str(" half"),
            crate::settings::GtaoResolution::Auto => s.push_str(" auto"),
        }
        s
    }
    /// The GTAO fields for a scene of AO radius `radius`.
    pub fn params(&self, radius: f32) -> crate::settings::GtaoParams {
        let mut g = crate::testkit::runner::default_gtao();
        g.radius = radius;
        g.slices = self.slices;
        g.steps = self.steps;
        g.thickness = self.thickness * radius;
        g.denoise = self.denoise;
        g.resolution = self.resolution;
        g
    }
}

/// The cheap end of GTAO's front for `make tradeoff` (not the tuner, whose presets stay at 2
/// denoiser passes): one slice of 2 to 4 steps at half resolution with 0 or 1 denoiser passes,
/// GTAO's least GPU time, to set against HDAO's cheapest configurations.
pub fn gtao_cheap_end() -> Vec<GtaoConfig> {
    let mut out = Vec::new();
    for denoise in [0, 1] {
        for steps in [2, 3, 4] {
            out.push(GtaoConfig { slices: 1, steps, thickness: 0.0, denoise, resolution: crate::settings::GtaoResolution::Half });
        }
    }
    out
}

/// The GTAO sweep: both resolutions × slices × steps × thickness (× [`DENOISE_PASSES`]), plus the library's
/// default and the presets; `quick`: a coarser grid. The full grid (100 points a denoiser
/// count) is sized for a kernel near HDAO's time: at 1080p on llvmpipe, GTAO's kernel before its
/// MIP chain takes seconds a frame, and the full `make tradeoff` hours.
pub fn gtao_matrix(quick: bool) -> Vec<GtaoConfig> {
    use crate::settings::GtaoResolution::{Full, Half};
    let (slices, steps, thick, denoise): (&[u32], &[u32], &[f32], &[u32]) = if quick {
        (&[1, 2, 3], &[2, 3, 4, 6, 8, 12, 16], &[0.0], &[2])
    } else {
        (&[2, 3, 4, 6, 8], &[2, 4, 6, 8, 12, 16], &[0.0, 0.15625, 0.3125, 0.625], &DENOISE_PASSES)
    };
    let mut out = Vec::new();
    for resolution in [Half, Full] {
        for &denoise in denoise {
            for &thickness in thick {
                for &sl in slices {
                    for &st in steps {
                        out.push(GtaoConfig { slices: sl, steps: st, thickness, denoise, resolution });
                    }
                }
            }
        }
    }
    let extra = std::iter::once(GtaoConfig::library_default()).chain((0..crate::presets::GTAO_TUNED.len()).filter_map(GtaoConfig::preset));
    for c in extra {
        if !out.contains(&c) {
            out.push(c);
        }
    }
    out
}

/// Fills `runner`'s desc for GTAO `cfg` on `sd` (signed normals, the exact projection, the
/// truth's radius). The fields are read per frame: switching configurations needs no Resize.
pub fn configure_gtao(runner: &mut HostRunner, sd: &SceneData, cfg: &GtaoConfig) {
    runner.configure(&sd.scene, &sd.truth.run_config(8));
    runner.configure_gtao(&cfg.params(sd.truth.radius));
}

/// GTAO `configs` on `sd` through one context: a warm-up round (new slice and step counts
/// compile at first dispatch on llvmpipe), then `reps` rounds with the configurations
/// interleaved. Per configuration: the median timings (GPU timestamps) and the last output.
pub fn run_gtao(runner: &mut HostRunner, sd: &SceneData, configs: &[GtaoConfig], reps: usize) -> Result<Vec<(PassTimes, Vec<f32>)>, String> {
    let mut stamps: Vec<Vec<AO_TIMINGS>> = vec![Vec::new(); configs.len()];
    let mut outputs: Vec<Vec<f32>> = vec![Vec::new(); configs.len()];
    for round in 0..reps.max(1) + 1 {
        for (ci, cfg) in configs.iter().enumerate() {
            configure_gtao(runner, sd, cfg);
            let (ao, t) = runner.run_desc(&sd.scene)?;
            if round > 0 {
                stamps[ci].push(t);
                outputs[ci] = ao;
            }
        }
    }
    Ok(stamps.iter().zip(outputs).map(|(t, o)| (PassTimes::median_of(t), o)).collect())
}

/// A ground-truth scene with what every comparison needs, computed once.
pub struct SceneData {
    pub truth: GroundTruth,
    pub scene: Scene,
    pub mask: Vec<bool>,
    pub edges: Vec<bool>,
}

impl SceneData {
    pub fn load(kind: GtKind, width: u32, height: u32) -> SceneData {
        let truth = gt::ground_truth(kind, width, height, gt::DEFAULT_SPP);
        let scene = truth.scene();
        let mask = truth.valid_mask();
        let edges = metrics::depth_edges(&truth, EDGE_THRESHOLD);
        SceneData { truth, scene, mask, edges }
    }
    pub fn name(&self) -> &'static str {
        self.truth.kind.name()
    }
    /// Every metric of `ao` against the ray-traced visibility.
    pub fn vs_truth(&self, ao: &[f32]) -> ErrorReport {
        self.vs(ao, &self.truth.ao)
    }
    /// Every metric of `ao` against another image, over the same pixels.
    pub fn vs(&self, ao: &[f32], other: &[f32]) -> ErrorReport {
        metrics::compare(ao, other, &self.mask, &self.edges, self.truth.width, self.truth.height)
    }
    /// Mean squared error against the truth over the non-sky pixels (NaN counts as 1).
    pub fn mse(&self, ao: &[f32]) -> f64 {
        let (mut s, mut n) = (0.0f64, 0usize);
        for ((&a, &t), &m) in ao.iter().zip(&self.truth.ao).zip(&self.mask) {
            if m {
                let e = (a - t) as f64;
                s += if e.is_finite() { e * e } else { 1.0 };
                n += 1;
            }
        }
        if n == 0 {
            0.0
        } else {
            s / n as f64
        }
    }
    /// The CPU reference of `cfg` at full precision (f64 positions), the output pass's values.
    pub fn reference_f64(&self, cfg: &Config) -> Vec<f32> {
        let s = &self.scene;
        let out = pipeline::pipeline(&PipelineInput {
            width: s.width,
            height: s.height,
            depth: &s.depth,
            normals: cfg.normals.then_some(&s.normals[..]),
            camera: RefCamera::new(&s.camera, FovMode::Exact),
            decode: NormalDecode::Signed,
            layers: cfg.layers(),
            upsample: Upsample::Point,
            precision: Precision::F64,
        });
        out.output.iter().map(|r| r.value).collect()
    }
}

/// Fills `runner`'s desc for `cfg` on `sd` (random layers read RANDOM_CB; signed normals; the
/// exact projection the truth was traced with).
pub fn configure(runner: &mut HostRunner, sd: &SceneData, cfg: &Config) {
    runner.configure_pipeline(&sd.scene, &cfg.layers(), RandomSource::Cb, cfg.normals, Upsample::Point);
    runner.desc.m_FovMode = AO_FOV_MODE::AO_FOV_MODE_EXACT as u32;
    runner.desc.m_WorkingPrecision = cfg.fp32 as u32;
}

pub fn median(v: &[f64]) -> f64 {
    let mut v: Vec<f64> = v.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => v[n / 2],
        _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// Per-pass medians of a run's timings (ms).
#[derive(Clone, Copy, Debug, Default)]
pub struct PassTimes {
    pub pre: f64,
    pub ao: f64,
    pub upsample: f64,
    pub blur: f64,
    pub combine: f64,
    pub output: f64,
    pub total: f64,
}

impl PassTimes {
    pub fn median_of(t: &[AO_TIMINGS]) -> PassTimes {
        let m = |f: fn(&AO_TIMINGS) -> f32| median(&t.iter().map(|x| f(x) as f64).collect::<Vec<_>>());
        PassTimes {
            pre: m(|t| t.m_PreprocessMs),
            ao: m(|t| t.m_AoPassMs),
            upsample: m(|t| t.m_UpsampleMs),
            blur: m(|t| t.m_BlurMs),
            combine: m(|t| t.m_CombineMs),
            output: m(|t| t.m_OutputPassMs),
            total: m(|t| t.m_TotalMs),
        }
    }
}

/// Indices of the points on the Pareto front of (cost, quality): no other point is at most as
/// costly and at least as good with one of the two strictly. Sorted by cost.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len()).filter(|&i| points[i].0.is_finite() && !points[i].1.is_nan()).collect();
    idx.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0).then(points[b].1.total_cmp(&points[a].1)));
    let mut front = Vec::new();
    let mut best = f64::NEG_INFINITY;
    for i in idx {
        if points[i].1 > best {
            best = points[i].1;
            front.push(i);
        }
    }
    front
}

/// The front of [`pareto_front`] with the measurement's noise as ties: a point is off it when
/// another costs at most `cost_tol` (a fraction) more and is better, or costs less and is at most
/// `quality_tol` worse. So timings that differ by their noise do not decide between two points
/// whose quality differs by decibels, and a point bought at a multiple of the cost for a
/// difference within the quality's noise is not a step of the front. Sorted by cost.
pub fn pareto_front_within(points: &[(f64, f64)], cost_tol: f64, quality_tol: f64) -> Vec<usize> {
    let ok = |i: usize| points[i].0.is_finite() && !points[i].1.is_nan();
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&i| ok(i))
        .filter(|&i| {
            let (ti, qi) = points[i];
            !(0..points.len()).any(|j| {
                j != i && ok(j) && {
                    let (tj, qj) = points[j];
                    (tj <= ti * (1.0 + cost_tol) && qj > qi) || (tj < ti && qj >= qi - quality_tol) || (tj == ti && qj == qi && j < i)
                }
            })
        })
        .collect();
    front.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    front
}

// ---- Drawing ----------------------------------------------------------------------------------

pub type Rgb = [u8; 3];

/// An RGB8 image, row-major, row 0 at the top.
#[derive(Clone, Debug)]
pub struct Canvas {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<u8>,
}

/// 5×7 glyphs, one per line: the character, then seven rows of five cells (`#` = ink).
/// Lower case is drawn as upper case.
const FONT: &str = "\
0 .###. #...# #..## #.#.# ##..# #...# .###.
1 ..#.. .##.. ..#.. ..#.. ..#.. ..#.. .###.
2 .###. #...# ....# ...#. ..#.. .#... #####
3 ##### ...#. ..#.. ...#. ....# #...# .###.
4 ...#. ..##. .#.#. #..#. ##### ...#. ...#.
5 ##### #.... ####. ....# ....# #...# .###.
6 ..##. .#... #.... ####. #...# #...# .###.
7 ##### ....# ...#. ..#.. .#... .#... .#...
8 .###. #...# #...# .###. #...# #...# .###.
9 .###. #...# #...# .#### ....# ...#. .##..
A .###. #...# #...# ##### #...# #...# #...#
B ####. #...# #...# ####. #...# #...# ####.
C .###. #...# #.... #.... #.... #...# .###.
D ###.. #..#. #...# #...# #...# #..#. ###..
E ##### #.... #.... ####. #.... #.... #####
F ##### #.... #.... ####. #.... #.... #....
G .###. #...# #.... #.### #...# #...# .####
H #...# #...# #...# ##### #...# #...# #...#
I .###. ..#.. ..#.. ..#.. ..#.. ..#.. .###.
J ..### ...#. ...#. ...#. ...#. #..#. .##..
K #...# #..#. #.#.. ##... #.#.. #..#. #...#
L #.... #.... #.... #.... #.... #.... #####
M #...# ##.## #.#.# #.#.# #...# #...# #...#
N #...# #...# ##..# #.#.# #..## #...# #...#
O .###. #...# #...# #...# #...# #...# .###.
P ####. #...# #...# ####. #.... #.... #....
Q .###. #...# #...# #...# #.#.# #..#. .##.#
R ####. #...# #...# ####. #.#.. #..#. #...#
S .#### #.... #.... .###. ....# ....# ####.
T ##### ..#.. ..#.. ..#.. ..#.. ..#.. ..#..
U #...# #...# #...# #...# #...# #...# .###.
V #...# #...# #...# #...# #...# .#.#. ..#..
W #...# #...# #...# #.#.# #.#.# #.#.# .#.#.
X #...# #...# .#.#. ..#.. .#.#. #...# #...#
Y #...# #...# .#.#. ..#.. ..#.. ..#.. ..#..
Z ##### ....# ...#. ..#.. .#... #.... #####
. ..... ..... ..... ..... ..... .##.. .##..
, ..... ..... ..... ..... .##.. ..#.. .#...
- ..... ..... ..... ##### ..... ..... .....
+ ..... ..#.. ..#.. ##### ..#.. ..#.. .....
: ..... .##.. .##.. ..... .##.. .##.. .....
/ ..... ....# ...#. ..#.. .#... #.... .....
( ...#. ..#.. .#... .#... .#... ..#.. ...#.
) .#... ..#.. ...#. ...#. ...#. ..#.. .#...
% ##... ##..# ...#. ..#.. .#... #..## ...##
= ..... ..... ##### ..... ##### ..... .....
_ ..... ..... ..... ..... ..... ..... #####
> .#... ..#.. ...#. ....# ...#. ..#.. .#...
< ...#. ..#.. .#... #.... .#... ..#.. ...#.
' ..#.. ..#.. .#... ..... ..... ..... .....
* ..... ..#.. #.#.# .###. #.#.# ..#.. .....
# .#.#. .#.#. ##### .#.#. ##### .#.#. .#.#.
| ..#.. ..#.. ..#.. ..#.. ..#.. ..#.. ..#..
[ .###. .#... .#... .#... .#... .#... .###.
] .###. ...#. ...#. ...#. ...#. ...#. .###.
? .###. #...# ....# ...#. ..#.. ..... ..#..
";

/// The 7 row bit masks (bit 4 = leftmost cell) of `c`; unknown characters are blank.
fn glyph(c: char) -> [u8; 7] {
    let c = c.to_ascii_uppercase();
    for line in FONT.lines() {
        let mut it = line.chars();
        if it.next() != Some(c) {
            continue;
        }
        let mut rows = [0u8; 7];
        for (r, tok) in line[1..].split_whitespace().take(7).enumerate() {
            rows[r] = tok.chars().fold(0u8, |m, ch| (m << 1) | (ch == '#') as u8);
        }
        return rows;
    }
    [0; 7]
}

impl Canvas {
    pub fn new(width: u32, height: u32, bg: Rgb) -> Canvas {
        let mut pixels = Vec::with_capacity(width as usize * height as usize * 3);
        for _ in 0..width as usize * height as usize {
            pixels.extend_from_slice(&bg);
        }
        Canvas { width, height, pixels }
    }
    pub fn put(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as u32) < self.width && (y as u32) < self.height {
            let i = (y as usize * self.width as usize + x as usize) * 3;
            self.pixels[i..i + 3].copy_from_slice(&c);
        }
    }
    pub fn fill_rect(&mut self, x0: i64, y0: i64, w: i64, h: i64, c: Rgb) {
        for y in y0..y0 + h {
            for x in x0..x0 + w {
                self.put(x, y, c);
            }
        }
    }
    /// A line `thick` pixels wide (Bresenham, a square brush).
    pub fn line(&mut self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), thick: i64, c: Rgb) {
        let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as i64).max(1);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let (x, y) = ((x0 + (x1 - x0) * t).round() as i64, (y0 + (y1 - y0) * t).round() as i64);
            self.fill_rect(x - thick / 2, y - thick / 2, thick, thick, c);
        }
    }
    /// A disk (`ring` > 0: only the outer `ring` pixels).
    pub fn disk(&mut self, cx: f64, cy: f64, r: f64, ring: f64, c: Rgb) {
        let ri = r.ceil() as i64 + 1;
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                let d = ((dx * dx + dy * dy) as f64).sqrt();
                if d <= r && (ring <= 0.0 || d > r - ring) {
                    self.put(cx.round() as i64 + dx, cy.round() as i64 + dy, c);
                }
            }
        }
    }
    /// Text with its top-left corner at (x, y), each font cell `scale` pixels.
    pub fn text(&mut self, x: i64, y: i64, s: &str, scale: i64, c: Rgb) {
        for (k, ch) in s.chars().enumerate() {
            let g = glyph(ch);
            let gx = x + k as i64 * 6 * scale;
            for (r, bits) in g.iter().enumerate() {
                for col in 0..5 {
                    if bits & (0x10 >> col) != 0 {
                        self.fill_rect(gx + col * scale, y + r as i64 * scale, scale, scale, c);
                    }
                }
            }
        }
    }
    pub fn text_width(s: &str, scale: i64) -> i64 {
        s.chars().count() as i64 * 6 * scale - scale
    }
    /// Text rotated by 90° counter-clockwise (reading bottom to top), its bottom-left at (x, y).
    pub fn text_vertical(&mut self, x: i64, y: i64, s: &str, scale: i64, c: Rgb) {
        for (k, ch) in s.chars().enumerate() {
            let g = glyph(ch);
            let gy = y - k as i64 * 6 * scale;
            for (r, bits) in g.iter().enumerate() {
                for col in 0..5 {
                    if bits & (0x10 >> col) != 0 {
                        self.fill_rect(x + r as i64 * scale, gy - (col + 1) * scale, scale, scale, c);
                    }
                }
            }
        }
    }
    /// Copies `other` with its top-left corner at (x, y).
    pub fn blit(&mut self, other: &Canvas, x: i64, y: i64) {
        for oy in 0..other.height as i64 {
            for ox in 0..other.width as i64 {
                let i = (oy as usize * other.width as usize + ox as usize) * 3;
                self.put(x + ox, y + oy, [other.pixels[i], other.pixels[i + 1], other.pixels[i + 2]]);
            }
        }
    }
}

/// One colour per [`Setup`] (index order), readable on white.
pub const SETUP_COLOURS: [Rgb; 6] = [[31, 119, 180], [44, 160, 44], [255, 127, 14], [214, 39, 40], [148, 103, 189], [140, 86, 75]];

/// One point of a scatter plot.
#[derive(Clone, Debug)]
pub struct PlotPoint {
    pub x: f64,
    pub y: f64,
    pub colour: Rgb,
    /// Drawn as a ring instead of a disk.
    pub hollow: bool,
    /// On the Pareto front: circled in black, joined by the front's line, numbered.
    pub front: Option<usize>,
}

/// "Nice" tick values covering [lo, hi] (about `n` of them).
fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let raw = (hi - lo) / n as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0].iter().map(|m| m * mag).find(|&s| s >= raw).unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * step {
        out.push(t);
        t += step;
    }
    out
}

/// A tick label with as many decimals as the tick step needs.
fn fmt_tick(v: f64, step: f64) -> String {
    let d = if step >= 1.0 { 0 } else { (-step.log10()).ceil() as usize };
    format!("{v:.d$}")
}

/// A scatter plot with a log-scale x axis (time) and a linear y axis, the Pareto front drawn as
/// a black step line through circled, numbered points; `legend`: (colour, hollow, text).
pub fn scatter_plot(
    title: &str,
    subtitle: &str,
    xlabel: &str,
    ylabel: &str,
    points: &[PlotPoint],
    legend: &[(Rgb, bool, String)],
) -> Canvas {
    let (w, h) = (1100i64, 720i64);
    let (left, right, top, bottom) = (90i64, 250i64, 70i64, 70i64);
    let mut c = Canvas::new(w as u32, h as u32, [255, 255, 255]);
    let finite: Vec<&PlotPoint> = points.iter().filter(|p| p.x.is_finite() && p.x > 0.0 && p.y.is_finite()).collect();
    let (mut x0, mut x1) = finite.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.x), b.max(p.x)));
    let (mut y0, mut y1) = finite.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.y), b.max(p.y)));
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (1.0, 10.0, 0.0, 1.0);
    }
    let (lx0, lx1) = ((x0.log10() - 0.05), (x1.log10() + 0.05).max(x0.log10() + 0.2));
    let pad = ((y1 - y0) * 0.06).max(0.1);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let (pw, ph) = ((w - left - right) as f64, (h - top - bottom) as f64);
    let px = |x: f64| left as f64 + (x.log10() - lx0) / (lx1 - lx0) * pw;
    let py = |y: f64| top as f64 + (y1 - y) / (y1 - y0) * ph;
    let grid = [225, 225, 225];
    let ink = [40, 40, 40];
    // Grid and ticks: y linear; x at 1-2-5 steps per decade.
    let yt = ticks(y0, y1, 8);
    let ystep = if yt.len() > 1 { yt[1] - yt[0] } else { 1.0 };
    for &t in &yt {
        let y = py(t);
        c.line((left as f64, y), ((w - right) as f64, y), 1, grid);
        let s = fmt_tick(t, ystep * 0.999);
        c.text(left - 8 - Canvas::text_width(&s, 2), y as i64 - 7, &s, 2, ink);
    }
    // x: a grid line at every 1..9 × 10^k, labels at 1, 2, 3, 5 × 10^k.
    let mut dec = 10f64.powf(lx0.floor());
    while dec <= 10f64.powf(lx1) {
        for m in 1..10 {
            let v = dec * m as f64;
            if v.log10() < lx0 || v.log10() > lx1 {
                continue;
            }
            let x = px(v);
            c.line((x, top as f64), (x, (h - bottom) as f64), 1, grid);
            if [1, 2, 3, 5].contains(&m) {
                let s = fmt_tick(v, dec * 0.999);
                c.text(x as i64 - Canvas::text_width(&s, 2) / 2, h - bottom + 10, &s, 2, ink);
            }
        }
        dec *= 10.0;
    }
    // Axes box.
    let (l, r, t, b) = (left as f64, (w - right) as f64, top as f64, (h - bottom) as f64);
    c.line((l, t), (r, t), 1, ink);
    c.line((l, b), (r, b), 1, ink);
    c.line((l, t), (l, b), 1, ink);
    c.line((r, t), (r, b), 1, ink);
    // Points, then the front on top.
    for p in &finite {
        let (x, y) = (px(p.x), py(p.y));
        if p.hollow {
            c.disk(x, y, 5.0, 2.0, p.colour);
        } else {
            c.disk(x, y, 4.5, 0.0, p.colour);
        }
    }
    let mut front: Vec<&&PlotPoint> = finite.iter().filter(|p| p.front.is_some()).collect();
    front.sort_by(|a, b| a.x.total_cmp(&b.x));
    for pair in front.windows(2) {
        let (a, bq) = (pair[0], pair[1]);
        c.line((px(a.x), py(a.y)), (px(bq.x), py(a.y)), 2, [0, 0, 0]);
        c.line((px(bq.x), py(a.y)), (px(bq.x), py(bq.y)), 2, [0, 0, 0]);
    }
    for p in &front {
        let (x, y) = (px(p.x), py(p.y));
        c.disk(x, y, 8.0, 2.0, [0, 0, 0]);
        let s = format!("{}", p.front.unwrap_or(0));
        c.text(x as i64 - Canvas::text_width(&s, 1) / 2 - 10, y as i64 - 18, &s, 2, [0, 0, 0]);
    }
    // Titles and labels.
    c.text(left, 14, title, 2, ink);
    c.text(left, 40, subtitle, 1, [90, 90, 90]);
    c.text(left + (pw as i64 - Canvas::text_width(xlabel, 2)) / 2, h - 28, xlabel, 2, ink);
    c.text_vertical(16, top + (ph as i64 + Canvas::text_width(ylabel, 2)) / 2, ylabel, 2, ink);
    // Legend.
    let mut ly = top + 10;
    for (col, hollow, s) in legend {
        let (lx, cy) = ((w - right + 20) as f64, ly as f64 + 7.0);
        if *hollow {
            c.disk(lx, cy, 5.0, 2.0, *col);
        } else {
            c.disk(lx, cy, 4.5, 0.0, *col);
        }
        c.text(w - right + 34, ly, s, 2, ink);
        ly += 24;
    }
    ly += 8;
    c.disk((w - right + 20) as f64, ly as f64 + 7.0, 8.0, 2.0, [0, 0, 0]);
    c.text(w - right + 34, ly, "PARETO FRONT", 2, ink);
    c
}

/// A grey image of values in [0, 1] (NaN red).
pub fn grey_panel(values: &[f32], width: u32, height: u32) -> Canvas {
    let mut c = Canvas::new(width, height, [0, 0, 0]);
    for (i, &v) in values.iter().enumerate() {
        let px = if v.is_nan() { [255, 0, 0] } else { [(v.clamp(0.0, 1.0) * 255.0).round() as u8; 3] };
        c.pixels[i * 3..i * 3 + 3].copy_from_slice(&px);
    }
    c
}

/// Depth as 1/z normalised over the non-sky pixels (near = white), sky light blue.
pub fn depth_panel(truth: &GroundTruth) -> Canvas {
    let inv: Vec<f32> = truth.positions.iter().map(|p| if p[2] > 0.0 { 1.0 / p[2] } else { 0.0 }).collect();
    let (lo, hi) = inv
        .iter()
        .enumerate()
        .filter(|&(i, _)| !truth.is_sky(i))
        .fold((f32::INFINITY, 0.0f32), |(a, b), (_, &v)| (a.min(v), b.max(v)));
    let mut c = Canvas::new(truth.width, truth.height, [0, 0, 0]);
    for (i, &v) in inv.iter().enumerate() {
        let px = if truth.is_sky(i) {
            [170, 200, 235]
        } else {
            [(((v - lo) / (hi - lo).max(1e-12)).sqrt() * 255.0) as u8; 3]
        };
        c.pixels[i * 3..i * 3 + 3].copy_from_slice(&px);
    }
    c
}

/// Signed error ao − truth: blue where the AO is too dark, red where too light, white = 0,
/// full colour at ±`range`; sky grey.
pub fn error_panel(ao: &[f32], truth: &GroundTruth, range: f32) -> Canvas {
    let mut c = Canvas::new(truth.width, truth.height, [0, 0, 0]);
    for i in 0..ao.len() {
        let px = if truth.is_sky(i) {
            [128, 128, 128]
        } else {
            let e = ((ao[i] - truth.ao[i]) / range).clamp(-1.0, 1.0);
            let k = (255.0 * (1.0 - e.abs())) as u8;
            if e.is_nan() {
                [0, 0, 0]
            } else if e >= 0.0 {
                [255, k, k]
            } else {
                [k, k, 255]
            }
        };
        c.pixels[i * 3..i * 3 + 3].copy_from_slice(&px);
    }
    c
}

/// Panels side by side, each with a caption bar above it.
pub fn strip(panels: &[(String, Canvas)], title: &str) -> Canvas {
    let gap = 6i64;
    let cap = 26i64;
    let head = 30i64;
    let w: i64 = panels.iter().map(|(_, p)| p.width as i64 + gap).sum::<i64>() + gap;
    let h: i64 = panels.iter().map(|(_, p)| p.height as i64).max().unwrap_or(0) + cap + head + gap;
    let mut c = Canvas::new(w as u32, h as u32, [255, 255, 255]);
    c.text(gap, 8, title, 2, [40, 40, 40]);
    let mut x = gap;
    for (name, p) in panels {
        // Shorten captions that do not fit (the font is 6 px a character at scale 1).
        let scale = if Canvas::text_width(name, 2) <= p.width as i64 { 2 } else { 1 };
        c.text(x, head + 4, name, scale, [40, 40, 40]);
        c.blit(p, x, head + cap);
        x += p.width as i64 + gap;
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_front_keeps_only_undominated_points() {
        // (time, PSNR): 2 is dominated by 1 (slower, worse); 3 ties 1's time but is worse;
        // 4 is slower and better; NaN time is ignored.
        let pts = [(1.0, 10.0), (2.0, 12.0), (3.0, 11.0), (2.0, 11.5), (4.0, 13.0), (f64::NAN, 99.0)];
        assert_eq!(pareto_front(&pts), vec![0, 1, 4]);
        assert_eq!(pareto_front(&[]), Vec::<usize>::new());
        // Within 5 % of time and 0.05 of quality: 1 (2 % slower, 1.0 better) takes 0's place; 3
        // (twice 2's time for 0.03 more) is no step; 4 stays (10 % slower than 2, 0.5 better).
        let pts = [(100.0, 20.0), (102.0, 21.0), (200.0, 23.0), (400.0, 23.03), (220.0, 23.5), (f64::NAN, 99.0)];
        assert_eq!(pareto_front_within(&pts, 0.05, 0.05), vec![1, 2, 4]);
        assert_eq!(pareto_front_within(&pts, 0.0, 0.0), pareto_front(&pts), "no tolerance: the plain front");
        assert_eq!(pareto_front_within(&[(1.0, 1.0), (1.0, 1.0)], 0.05, 0.05), vec![0], "one of equal points");
    }

    #[test]
    fn the_gtao_sweep_and_the_scene_lists() {
        for quick in [true, false] {
            let m = gtao_matrix(quick);
            let grid = 2 * if quick { 3 * 7 } else { 5 * 6 * 4 * DENOISE_PASSES.len() };
            assert!(m.len() >= grid && m.len() <= grid + 5, "the grid plus the default and the presets not in it: {}", m.len());
            assert!(m.iter().enumerate().all(|(i, c)| !m[..i].contains(c)), "no duplicates");
            assert!(m.contains(&GtaoConfig::library_default()));
            assert!((0..4).all(|i| GtaoConfig::preset(i).is_some_and(|p| m.contains(&p))));
        }
        let c = GtaoConfig { slices: 3, steps: 5, thickness: 0.5, denoise: 0, resolution: crate::settings::GtaoResolution::Full };
        let g = c.params(2.0);
        assert_eq!((g.radius, g.slices, g.steps, g.thickness, g.resolution), (2.0, 3, 5, 1.0, c.resolution));
        assert_eq!(c.label(), "GTAO 3x5 t0.5R");
        let h = GtaoConfig { resolution: crate::settings::GtaoResolution::Half, denoise: 2, ..c };
        assert_eq!(h.label(), "GTAO 3x5 t0.5R dn2 half");
        let def = crate::testkit::runner::default_gtao();
        let d = GtaoConfig::library_default().params(def.radius);
        assert!((d.thickness - def.thickness).abs() <= 1e-6, "the default's thickness round-trips through its ratio");
        assert_eq!(crate::settings::GtaoParams { thickness: def.thickness, ..d }, def);
        let tune = tuning_scenes();
        assert_eq!(tune.len() + HELD_OUT.len(), GtKind::all().len());
        assert!(tune.iter().all(|k| !HELD_OUT.contains(k)) && GtKind::all().iter().all(|k| tune.contains(k) || HELD_OUT.contains(k)));
    }

    #[test]
    fn the_font_is_well_formed() {
        for line in FONT.lines() {
            let rows: Vec<&str> = line[1..].split_whitespace().collect();
            assert_eq!(rows.len(), 7, "{line}");
            assert!(rows.iter().all(|r| r.len() == 5 && r.chars().all(|c| c == '#' || c == '.')), "{line}");
        }
        assert_eq!(glyph('a'), glyph('A'));
        assert_ne!(glyph('0'), glyph('O'));
        assert_eq!(glyph(' '), [0; 7]);
        // '1': the stem in the middle column of every row but the serifed last.
        assert!(glyph('1').iter().all(|&r| r & 0b00100 != 0));
    }

    #[test]
    fn configurations_map_to_layers() {
        assert_eq!(matrix().len(), 130);
        assert_eq!(matrix().iter().filter(|c| c.fp32).count(), 24);
        // The presets: single full-resolution layer, depth only, the tuned values of presets.rs.
        let presets: Vec<Config> = matrix().into_iter().filter(|c| c.params.is_some()).collect();
        assert_eq!(presets.iter().map(|c| c.valleys).collect::<Vec<_>>(), [8, 16, 24, 32]);
        let medium = presets[1].params.expect("tuned");
        assert_eq!(Some([medium.reject_radius, medium.accept_radius, medium.recip_fade_out_dist, medium.linear_intensity, medium.pow_intensity]),
                   crate::presets::tuned_values(16));
        assert_eq!(presets[1].label(), "16v single tuned");
        let c = Config { valleys: 16, setup: Setup::AmdV1, blur: Some(4), random: true, normals: true, params: None, fp32: false };
        let l = c.layers();
        assert_eq!(l.iter().flatten().count(), 3);
        assert!(l.iter().flatten().all(|d| d.blur_radius == Some(4) && d.taps == TapKind::Random && d.normals && d.valleys == 16));
        let mut p = crate::testkit::default_params(8);
        p.reject_radius = 0.3;
        let t = Config { params: Some(p), ..Config::amd_default() }.layers();
        assert_eq!(t[0].map(|d| (d.params.reject_radius, d.factor, d.scale)), Some((0.3, 1, 1.0)));
        assert!(t[1].is_none() && t[2].is_none());
        assert_eq!(Config::amd_default().label(), "8v single");
    }
}
