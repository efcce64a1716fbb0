//! The trade-off benchmark's tutorial SSAO baseline (src/testkit/ssao.rs,
//! benches/shaders/bench_ssao.comp) against its CPU f64 reference and closed forms, on lavapipe
//! with the validation layer: a plane facing the camera is exactly 1 everywhere; the floor of a
//! 90° corner is open away from the wall and darker in the crease, no darker than the kernel's
//! closed form at the crease allows; the GPU time is positive.

use amd_ao::testkit::scenes::{self, Scene, SceneKind};
use amd_ao::testkit::ssao::{self, SsaoRunner};
use amd_ao::vk::device::{ENV_VALIDATION, VALIDATION_MESSAGES};

const W: u32 = 320;
const H: u32 = 180;
/// The hemisphere radius (view units): the corner's wall is 7 to 9 units away.
const R: f32 = 0.5;

fn run(scene: &Scene) -> (Vec<f32>, f64) {
    std::env::set_var(ENV_VALIDATION, "1");
    let mut r = SsaoRunner::new(W, H).expect("SSAO runner");
    r.load(scene, R).expect("load");
    r.render().expect("render")
}

/// The view-space position of pixel i (the exact projection the scenes are rendered with).
fn pos(scene: &Scene, i: usize) -> [f64; 3] {
    let c = amd_ao::hdao::CameraConstants::new(&scene.camera, amd_ao::hdao::FovMode::Exact);
    let z = c.view_z(scene.depth[i]);
    let (x, y) = ((i % W as usize) as f64, (i / W as usize) as f64);
    let ndc = [(x + 0.5) * 2.0 / W as f64 - 1.0, (y + 0.5) * 2.0 / H as f64 - 1.0];
    [ndc[0] * c.tan_half_fov_h as f64 * z, -ndc[1] * c.tan_half_fov_v as f64 * z, z]
}

#[test]
fn ssao_matches_its_reference_and_the_closed_forms() {
    // A facing plane: every sample lies in front of it, nothing occludes: exactly 1.
    let wall = scenes::render(SceneKind::FlatWall, W, H);
    let (ao, ms) = run(&wall);
    assert!(ao.iter().all(|&v| v == 1.0), "flat wall: min {}", ao.iter().copied().fold(1.0f32, f32::min));
    assert!(ms > 0.0 && ms.is_finite(), "GPU time {ms} ms");

    let corner = scenes::render(SceneKind::Corner, W, H);
    let (ao, _) = run(&corner);
    // Against the f64 reference: the only differences are samples whose projection or depth
    // comparison lands within fp32 rounding of a pixel edge or of the bias (1/64 each, spread
    // over 16 pixels by the blur).
    let reference = ssao::reference(&corner, R);
    let diffs: Vec<f32> = ao.iter().zip(&reference).map(|(a, b)| (a - b).abs()).collect();
    let max = diffs.iter().copied().fold(0.0f32, f32::max);
    let mean = diffs.iter().sum::<f32>() / diffs.len() as f32;
    let off = diffs.iter().filter(|&&d| d > 1e-4).count();
    assert!(max <= 2.0 / 64.0 && mean <= 1e-3 && off * 100 <= diffs.len(), "GPU vs f64: max {max}, mean {mean}, {off} pixels off");

    // The floor (normal +y) by its distance from the wall (z = 8): away from it (and from the
    // blur's reach), open; in the crease, darker.
    let floor: Vec<(usize, f64)> = (0..ao.len())
        .filter(|&i| corner.depth[i] < 1.0 && corner.normals[i][1] > 0.9)
        .map(|i| (i, 8.0 - pos(&corner, i)[2]))
        .collect();
    let mean_of = |sel: &dyn Fn(f64) -> bool| {
        let v: Vec<f32> = floor.iter().filter(|(_, d)| sel(*d)).map(|&(i, _)| ao[i]).collect();
        assert!(v.len() >= W as usize, "{} pixels", v.len());
        v.iter().sum::<f32>() / v.len() as f32
    };
    let open = mean_of(&|d| d > 2.0 * R as f64 && d < 4.0);
    // The floor row next to the wall (rows are 0.3 apart in z there at this size).
    let crease = mean_of(&|d| d < 0.4 * R as f64);
    // Closed form at the crease itself (distance 0, before the blur): with the floor's normal
    // +y and the noise in view xy, Gram-Schmidt leaves the tangent at ±x, so the wall-ward axis
    // is ∓ the kernel's y; a sample is inside the wall and counted when that component times R
    // exceeds the bias. The darkest a floor pixel near the crease can be is one minus the larger
    // of the two fractions (each sample's range weight is 1 there).
    let (samples, _) = ssao::kernel();
    let frac = |sign: f32| samples.iter().filter(|k| sign * k[1] * R >= ssao::BIAS_PER_RADIUS * R).count() as f32 / ssao::SAMPLES as f32;
    let darkest = 1.0 - frac(1.0).max(frac(-1.0));
    eprintln!("corner floor: open {open:.4}, crease {crease:.4}, darkest raw at the crease {darkest:.4}");
    assert!(open >= 0.97, "open floor {open}");
    assert!(crease >= darkest - 0.02 && crease <= 0.95, "crease {crease} outside [{darkest} - 0.02, 0.95]");
    assert!(open - crease >= 0.05, "crease {crease} not darker than the floor {open}");
    assert_eq!(VALIDATION_MESSAGES.load(std::sync::atomic::Ordering::SeqCst), 0, "validation messages");
}
