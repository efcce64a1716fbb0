//! The benchmark's XeGTAO-style baseline (src/testkit/xegtao.rs,
//! benches/shaders/bench_xegtao.comp) against its CPU f64 reference (src/testkit/xegtao_ref.rs)
//! and closed forms, on lavapipe with the validation layer: a plane facing the camera is open
//! (every horizon is the plane's own, so the visible arc is the whole hemisphere); on the 90°
//! corner and on a real mesh the GPU matches the reference pixel for pixel within the rounding
//! of fp32 against f64 at XeGTAO's discrete choices (whole-pixel offsets, the level, 8 bits);
//! the GPU times are positive.

use amd_ao::testkit::scenes::{self, Scene, SceneKind};
use amd_ao::testkit::xegtao::XeGtaoRunner;
use amd_ao::testkit::xegtao_ref;
use amd_ao::vk::device::{ENV_VALIDATION, VALIDATION_MESSAGES};

const W: u32 = 320;
const H: u32 = 180;
/// The radius (view units): the corner's wall is 7 to 9 units away.
const R: f32 = 0.5;

fn run(scene: &Scene, radius: f32) -> (Vec<f32>, [f64; 3]) {
    std::env::set_var(ENV_VALIDATION, "1");
    let mut r = XeGtaoRunner::new(scene.width, scene.height).expect("XeGTAO runner");
    r.load(scene, radius).expect("load");
    let (ao, _) = r.render().expect("render");
    (ao, r.time().expect("time"))
}

/// GPU against the f64 reference over the non-sky pixels: (max, mean, share over 1/255).
fn compare(scene: &Scene, gpu: &[f32], reference: &[f32]) -> (f32, f32, f64) {
    let diffs: Vec<f32> = (0..gpu.len()).filter(|&i| scene.depth[i] < 1.0).map(|i| (gpu[i] - reference[i]).abs()).collect();
    let max = diffs.iter().copied().fold(0.0f32, f32::max);
    let mean = diffs.iter().sum::<f32>() / diffs.len() as f32;
    let over = diffs.iter().filter(|&&d| d > 1.5 / 255.0).count() as f64 / diffs.len() as f64;
    (max, mean, over)
}

#[test]
fn xegtao_baseline_matches_its_reference_and_the_closed_forms() {
    let wall = scenes::render(SceneKind::FlatWall, W, H);
    let (ao, t) = run(&wall, R);
    // Away from the image's border (where the clamped reads repeat the edge pixels), open, but
    // for XeGTAO's fast acos (up to 0.007 rad off, then raised to the power 2.2): within 5 %.
    let inner = |i: usize| wall.depth[i] < 1.0 && (16..W as usize - 16).contains(&(i % W as usize)) && (16..H as usize - 16).contains(&(i / W as usize));
    let min = (0..ao.len()).filter(|&i| inner(i)).map(|i| ao[i]).fold(1.0f32, f32::min);
    let mean = ao.iter().sum::<f32>() / ao.len() as f32;
    eprintln!("flat wall: min {min:.4} inside, mean {mean:.4}; times {t:?} ms");
    assert!(min >= 0.95 && mean >= 0.98, "flat wall: min {min} inside, mean {mean}");
    assert!(t.iter().all(|&ms| ms >= 0.0 && ms.is_finite()) && t.iter().sum::<f64>() > 0.0, "GPU times {t:?} ms");

    for (name, scene, radius) in [
        ("corner", scenes::render(SceneKind::Corner, W, H), R),
        ("room", scenes::render(SceneKind::Room, W, H), 1.0),
    ] {
        let (ao, _) = run(&scene, radius);
        let reference = xegtao_ref::reference(&scene, radius);
        let (max, mean, over) = compare(&scene, &ao, &reference);
        eprintln!("{name}: GPU vs f64 max {:.2}/255, mean {:.4}/255, {:.3} % over 1.5/255", max * 255.0, mean * 255.0, over * 100.0);
        // Where fp32 and f64 round a sample to different pixels or levels, or a value to the other
        // side of an 8-bit step, a pixel moves; elsewhere the two agree to the last step.
        assert!(mean <= 0.05 / 255.0 && over <= 0.005, "{name}: GPU vs f64: max {max}, mean {mean}, {over} over 1.5/255");
    }
    assert_eq!(VALIDATION_MESSAGES.load(std::sync::atomic::Ordering::SeqCst), 0, "validation messages");
}
