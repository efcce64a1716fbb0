//! The ray-traced ground truth (`amd_ao::testkit::gt`): the estimator against closed forms,
//! the scenes' depth / normals / positions against the library's camera model, determinism and
//! the disk cache, the metrics on known inputs, and the GPU's HDAO against the truth.

use amd_ao::hdao::{CameraConstants, FovMode};
use amd_ao::testkit::gt::geom::{Geometry, Prim, Rigid};
use amd_ao::testkit::gt::mesh::Mesh;
use amd_ao::testkit::gt::trace::{ambient, pixel_ray, render_with};
use amd_ao::testkit::gt::{self, cache, metrics, GtKind, GtScene, Source, Target};
use glam::{dvec3, DVec3};
use std::f64::consts::PI;

/// Mean (visibility, obscurance) at `p` over `keys` pixels' worth of `spp` rays each.
fn estimate(geom: &Geometry, p: DVec3, n: DVec3, radius: f64, spp: u32, keys: u64) -> (f64, f64) {
    let (mut v, mut o) = (0.0, 0.0);
    for k in 0..keys {
        let (a, b) = ambient(geom, p, n, radius, spp, k);
        v += a;
        o += b;
    }
    (v / keys as f64, o / keys as f64)
}

/// 4 standard errors of a mean of `n` independent samples of a [0, 1] variable with mean `p`
/// (variance ≤ p(1 − p) for visibility; ≤ 1/4 for obscurance, pass p = 0.5). Stratification
/// only lowers the variance, so this is conservative.
fn tol(p: f64, n: f64) -> f64 {
    4.0 * (p * (1.0 - p) / n).sqrt() + 1e-9
}

const UP: DVec3 = dvec3(0.0, 1.0, 0.0);

#[test]
fn open_plane_is_exactly_unoccluded() {
    let g = Geometry::from_prims(vec![Prim::plane(dvec3(0.0, 0.0, 0.0), UP)]);
    for k in 0..16 {
        let (v, o) = ambient(&g, dvec3(0.3, 0.0, 0.7), UP, 1.0, 256, k);
        assert_eq!((v, o), (1.0, 1.0), "key {k}");
    }
    // Also with a tilted plane and a huge radius.
    let n = dvec3(0.3, 0.9, -0.2).normalize();
    let g = Geometry::from_prims(vec![Prim::plane(dvec3(1.0, 2.0, 3.0), n)]);
    assert_eq!(ambient(&g, dvec3(1.0, 2.0, 3.0), n, 1e6, 1024, 7), (1.0, 1.0));
}

#[test]
fn floor_next_to_a_wall_matches_the_circular_segment() {
    // A point on the floor (normal +y) at distance h from the wall x = h: in Malley's mapping the
    // ray's x is the disk point's x, so the ray hits within R iff x > a = h/R. Visibility =
    // 1 − (acos a − a√(1−a²))/π; obscurance = 1 − (acos a + a√(1−a²) − 2a·ln((1+√(1−a²))/a))/π.
    let (spp, keys) = (1024, 32);
    let n = (spp as u64 * keys) as f64;
    for (h, r) in [(0.1, 1.0), (0.3, 1.0), (0.6, 1.0), (0.45, 0.5)] {
        let g = Geometry::from_prims(vec![
            Prim::plane(dvec3(0.0, 0.0, 0.0), UP),
            Prim::plane(dvec3(h, 0.0, 0.0), dvec3(-1.0, 0.0, 0.0)),
        ]);
        let a: f64 = h / r;
        let s = (1.0 - a * a).sqrt();
        let vis = 1.0 - (a.acos() - a * s) / PI;
        let obs = 1.0 - (a.acos() + a * s - 2.0 * a * ((1.0 + s) / a).ln()) / PI;
        let (v, o) = estimate(&g, dvec3(0.0, 0.0, 0.0), UP, r, spp, keys);
        println!("wall at a = {a:.2}: visibility {v:.5} (exact {vis:.5}), obscurance {o:.5} (exact {obs:.5})");
        assert!((v - vis).abs() <= tol(vis, n), "a = {a}: visibility {v} vs {vis}");
        assert!((o - obs).abs() <= tol(0.5, n), "a = {a}: obscurance {o} vs {obs}");
    }
    // Without a radius bound the wall hides exactly half of the cosine-weighted hemisphere.
    let g = Geometry::from_prims(vec![
        Prim::plane(dvec3(0.0, 0.0, 0.0), UP),
        Prim::plane(dvec3(0.2, 0.0, 0.0), dvec3(-1.0, 0.0, 0.0)),
    ]);
    let (v, _) = estimate(&g, dvec3(0.0, 0.0, 0.0), UP, 1e9, spp, keys);
    assert!((v - 0.5).abs() <= tol(0.5, n), "infinite radius: {v}");
}

#[test]
fn floor_under_a_ceiling_and_inside_a_sphere() {
    let (spp, keys) = (1024, 32);
    let n = (spp as u64 * keys) as f64;
    // Ceiling at height H: hit within R iff cos θ > a = H/R, P = 1 − a² (cos²θ is uniform).
    // Visibility a², obscurance a² + 2a(1 − a).
    for a in [0.25, 0.5, 0.8] {
        let g = Geometry::from_prims(vec![
            Prim::plane(dvec3(0.0, 0.0, 0.0), UP),
            Prim::plane(dvec3(0.0, a, 0.0), -UP),
        ]);
        let (v, o) = estimate(&g, dvec3(0.5, 0.0, -0.5), UP, 1.0, spp, keys);
        let (vis, obs) = (a * a, a * a + 2.0 * a * (1.0 - a));
        assert!((v - vis).abs() <= tol(vis, n), "ceiling {a}: visibility {v} vs {vis}");
        assert!((o - obs).abs() <= tol(0.5, n), "ceiling {a}: obscurance {o} vs {obs}");
    }
    // The bottom of a spherical cavity of radius r: chord 2r·cos θ. With c = R/(2r) < 1:
    // visibility 1 − c², obscurance 1 − c²/3; with R ≥ 2r visibility is exactly 0 and the
    // obscurance (2r/R)·2/3.
    let r = 0.7;
    let g = Geometry::from_prims(vec![Prim::sphere(dvec3(0.0, 0.0, 0.0), r)]);
    let bottom = dvec3(0.0, -r, 0.0);
    for c in [0.3, 0.6, 0.9] {
        let (v, o) = estimate(&g, bottom, UP, 2.0 * r * c, spp, keys);
        let (vis, obs) = (1.0 - c * c, 1.0 - c * c / 3.0);
        assert!(
            (v - vis).abs() <= tol(vis, n),
            "cavity c = {c}: visibility {v} vs {vis}"
        );
        assert!(
            (o - obs).abs() <= tol(0.5, n),
            "cavity c = {c}: obscurance {o} vs {obs}"
        );
    }
    let (v, o) = estimate(&g, bottom, UP, 4.0 * r, spp, 4);
    assert_eq!(v, 0.0);
    assert!(
        (o - 1.0 / 3.0).abs() <= tol(0.5, 4.0 * spp as f64),
        "closed cavity obscurance {o}"
    );
}

#[test]
fn scenes_match_the_library_camera() {
    let (w, h) = (96u32, 54u32);
    for kind in GtKind::every() {
        let t = render_with(&GtScene::new(kind), w, h, 0, 2);
        let k = CameraConstants::new(&t.camera, FovMode::Exact);
        let mut geometry = 0;
        for py in 0..h {
            for px in 0..w {
                let i = (py * w + px) as usize;
                if t.is_sky(i) {
                    assert_eq!((t.normals[i], t.ao[i]), ([0.0; 4], 1.0), "{kind:?} ({px},{py})");
                    continue;
                }
                geometry += 1;
                let p = t.positions[i];
                // The library's reconstruction (FovMode::Exact) lands on the traced point.
                let z = k.view_z(t.depth[i]);
                let ndc_x = (px as f64 + 0.5) * 2.0 / w as f64 - 1.0;
                let ndc_y = (py as f64 + 0.5) * 2.0 / h as f64 - 1.0;
                let x = ndc_x * k.tan_half_fov_h as f64 * z;
                let y = -ndc_y * k.tan_half_fov_v as f64 * z;
                let tol = 2e-4 * p[2] as f64;
                assert!(
                    (z - p[2] as f64).abs() <= tol && (x - p[0] as f64).abs() <= tol && (y - p[1] as f64).abs() <= tol,
                    "{kind:?} ({px},{py}): traced {p:?}, rebuilt ({x}, {y}, {z})"
                );
                let n = t.normals[i];
                let len = ((n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) as f64).sqrt();
                assert!((len - 1.0).abs() < 1e-6 && n[3] == 0.0, "{kind:?} ({px},{py}) {n:?}");
                let facing = n[0] as f64 * p[0] as f64 + n[1] as f64 * p[1] as f64 + n[2] as f64 * p[2] as f64;
                assert!(facing < 0.0, "{kind:?} ({px},{py}) normal {n:?} faces away");
            }
        }
        let sky = (w * h) as usize - geometry;
        match kind {
            GtKind::Room
            | GtKind::Stairs
            | GtKind::CornerNear
            | GtKind::BunnyRoom
            | GtKind::AtriumFloor
            | GtKind::AtriumGallery
            | GtKind::AtriumBalcony => assert_eq!(sky, 0, "{kind:?}"),
            GtKind::Fence | GtKind::Terrain | GtKind::Pile | GtKind::Cliffs => {
                assert!(sky > 0 && geometry > sky, "{kind:?}: {sky} sky")
            }
            GtKind::HalfSky => {
                // The upper half is exactly sky, the bottom row is floor.
                assert!(t.depth[..(w * h / 2) as usize].iter().all(|&d| d == 1.0));
                assert!(t.depth[((h - 1) * w) as usize..].iter().all(|&d| d < 1.0));
            }
        }
        // corner_near really is near: its nearest point is within 0.5 units.
        if kind == GtKind::CornerNear {
            let zmin = t.positions.iter().map(|p| p[2]).fold(f32::INFINITY, f32::min);
            assert!(zmin < 0.5 && zmin > t.camera.near, "nearest z {zmin}");
        }
    }
}

#[test]
fn tracing_is_deterministic_and_the_cache_round_trips() {
    let scene = GtScene::new(GtKind::Fence);
    let a = render_with(&scene, 64, 36, 16, 1);
    let b = render_with(&scene, 64, 36, 16, 3);
    let bits = |g: &gt::GroundTruth| -> Vec<u32> {
        g.depth
            .iter()
            .chain(g.normals.iter().flatten())
            .chain(g.positions.iter().flatten())
            .chain(&g.ao)
            .chain(&g.obscurance)
            .map(|v| v.to_bits())
            .collect()
    };
    assert_eq!(bits(&a), bits(&b), "1 thread vs 3 threads");
    assert!(a.ao.iter().any(|&v| v < 0.9), "the fence occludes something");

    let dir = std::env::temp_dir().join(format!("amd_ao_gt_test_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let path = cache::store(&dir, &a).expect("store");
    let back = cache::load(&dir, GtKind::Fence, 64, 36, 16).expect("load");
    assert_eq!(bits(&back), bits(&a));
    assert_eq!((back.camera, back.radius), (a.camera, a.radius));
    // Another key is a miss, not a wrong image.
    assert!(cache::load(&dir, GtKind::Fence, 64, 36, 64).is_none());
    assert!(cache::decode(&std::fs::read(&path).unwrap(), GtKind::Room, 64, 36, 16).is_none());
    // A flipped payload byte or a truncated file is rejected and traced again.
    let mut bytes = std::fs::read(&path).unwrap();
    let last = bytes.len() - 5;
    bytes[last] ^= 0x40;
    std::fs::write(&path, &bytes).unwrap();
    assert!(cache::load(&dir, GtKind::Fence, 64, 36, 16).is_none());
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    assert!(cache::load(&dir, GtKind::Fence, 64, 36, 16).is_none());
    let (c, src) = cache::load_or_render_in(&dir, GtKind::Fence, 64, 36, 16);
    assert_eq!(src, Source::Traced);
    assert_eq!(bits(&c), bits(&a));
    let (_, src) = cache::load_or_render_in(&dir, GtKind::Fence, 64, 36, 16);
    assert_eq!(src, Source::Cache);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn metrics_on_known_images() {
    let (w, h) = (40u32, 30u32);
    let n = (w * h) as usize;
    let reference: Vec<f32> = (0..n).map(|i| 0.3 + 0.5 * ((i % 7) as f32 / 6.0)).collect();
    let valid = vec![true; n];
    let none = vec![false; n];
    let same = metrics::compare(&reference, &reference, &valid, &none, w, h);
    assert_eq!(
        (same.rmse, same.mean_signed, same.max_abs, same.edge_count),
        (0.0, 0.0, 0.0, 0)
    );
    assert!(same.psnr.is_infinite() && (same.ssim - 1.0).abs() < 1e-12 && (same.correlation - 1.0).abs() < 1e-9);
    // A uniform offset: RMSE = max = |bias| = 0.1, PSNR 20 dB; SSIM's structure terms stay 1,
    // so SSIM is the mean of the luminance term (2·μa·μb + C1)/(μa² + μb² + C1) < 1.
    let darker: Vec<f32> = reference.iter().map(|&v| v - 0.1).collect();
    let r = metrics::compare(&darker, &reference, &valid, &valid, w, h);
    assert!((r.rmse - 0.1).abs() < 1e-6 && (r.max_abs - 0.1).abs() < 1e-6 && (r.mean_signed + 0.1).abs() < 1e-6);
    assert!((r.psnr - 20.0).abs() < 1e-4 && (r.edge_rmse - 0.1).abs() < 1e-6 && r.edge_count == n);
    assert!(r.ssim < 0.99 && r.ssim > 0.9, "ssim {}", r.ssim);
    // Sky (invalid) pixels do not count, however wrong.
    let mut sky_wrong = reference.clone();
    let mut valid2 = valid.clone();
    for i in 0..100 {
        sky_wrong[i] = 0.0;
        valid2[i] = false;
    }
    let r = metrics::compare(&sky_wrong, &reference, &valid2, &none, w, h);
    assert_eq!((r.count, r.rmse, r.max_abs), (n - 100, 0.0, 0.0));
    assert!((r.ssim - 1.0).abs() < 1e-12);
    // A NaN is an error of 1 and an infinite max.
    let mut nan = reference.clone();
    nan[500] = f32::NAN;
    assert!(metrics::compare(&nan, &reference, &valid, &none, w, h)
        .max_abs
        .is_infinite());
}

#[test]
fn depth_edges_are_silhouettes_not_planes_or_creases() {
    // corner_near: three planes and a cube in the corner meet only in creases and convex edges,
    // with no depth discontinuity: no edge pixel at all.
    let t = render_with(&GtScene::new(GtKind::CornerNear), 160, 90, 0, 2);
    let e = metrics::depth_edges(&t, gt::EDGE_THRESHOLD);
    assert_eq!(e.iter().filter(|&&b| b).count(), 0, "corner_near has no silhouette");
    // The room: the table, spheres, lamp and furniture outlines are edges, a small fraction.
    let t = render_with(&GtScene::new(GtKind::Room), 160, 90, 0, 2);
    let count = metrics::depth_edges(&t, gt::EDGE_THRESHOLD)
        .iter()
        .filter(|&&b| b)
        .count();
    println!("room 160x90: {count} edge pixels");
    assert!(count > 100 && count < 160 * 90 / 10, "{count} edge pixels");
    // half_sky: every geometry pixel next to the sky is an edge.
    let t = render_with(&GtScene::new(GtKind::HalfSky), 160, 90, 0, 2);
    let e = metrics::depth_edges(&t, gt::EDGE_THRESHOLD);
    for y in 1..89usize {
        for x in 1..159usize {
            let i = y * 160 + x;
            if !t.is_sky(i) && t.is_sky(i - 160) {
                assert!(e[i], "({x},{y})");
            }
        }
    }
}

/// The library's HDAO (host path, embedded device, default parameters with the exact
/// projection) against the truth of the room at 320×180: the two agree on where AO is.
#[test]
fn gpu_hdao_correlates_with_the_ground_truth() {
    use amd_ao::ffi::api::AO_GetValidationMessageCount;
    use amd_ao::testkit::runner::{HostRunner, RunConfig};
    let (w, h) = (320, 180);
    let truth = gt::ground_truth(GtKind::Room, w, h, gt::DEFAULT_SPP);
    let scene = GtScene::new(GtKind::Room);

    // The truth alone: the floor–wall creases are darker than the open floor.
    let (mut crease, mut open) = (Vec::new(), Vec::new());
    for i in 0..truth.ao.len() {
        if truth.is_sky(i) || truth.normals[i][1] < 0.0 {
            continue;
        }
        let p = scene.to_world(truth.positions[i]);
        if p.y.abs() > 1e-3 {
            continue; // not the floor
        }
        // Within 0.4 of the back or the right wall, away from the furniture.
        if (p.z > 4.6 && p.x > -2.0 && p.x < 2.0) || (p.x > 4.6 && p.z > 0.0 && p.z < 2.8) {
            crease.push(i);
        } else if p.x > -1.5 && p.x < 0.0 && p.z > -2.5 && p.z < -0.8 {
            open.push(i);
        }
    }
    assert!(
        crease.len() > 20 && open.len() > 200,
        "{} crease, {} open pixels",
        crease.len(),
        open.len()
    );
    let mean = |img: &[f32], px: &[usize]| px.iter().map(|&i| img[i] as f64).sum::<f64>() / px.len() as f64;
    let (gc, go) = (mean(&truth.ao, &crease), mean(&truth.ao, &open));
    println!("truth: crease {gc:.3}, open floor {go:.3}");
    assert!(go > 0.99 && gc < go - 0.2, "crease {gc} vs open {go}");

    let mut runner = HostRunner::new(true).expect("AO_Initialize on the embedded device");
    let mut cfg = RunConfig::new(8, None);
    cfg.fov_mode = FovMode::Exact;
    let (ao, _) = runner.run(&truth.scene(), &cfg).expect("render");
    let with_normals = runner
        .run(&truth.scene(), &truth.run_config(8))
        .expect("render with normals")
        .0;
    // AMD's default desc: its constructor's three layers (1, 0.5, 0.25), reported, not asserted.
    use amd_ao::ffi::desc::AO_LAYER_PROCESS;
    runner.desc.m_LayerProcess = [AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_NONE as i32; 3];
    let (three, _) = runner.run(&truth.scene(), &cfg).expect("render three layers");
    runner.desc.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_NONE as i32;
    runner.desc.m_LayerProcess[2] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_NONE as i32;
    println!("HDAO default desc (three layers) vs visibility: {}", truth.evaluate(&three, Target::Visibility));
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages");
    let rep = truth.evaluate(&ao, Target::Visibility);
    let rep_n = truth.evaluate(&with_normals, Target::Visibility);
    let rep_o = truth.evaluate(&ao, Target::Obscurance);
    println!("HDAO layer 0 (defaults) vs visibility: {rep}");
    println!("HDAO + normals vs visibility: {rep_n}");
    println!("HDAO defaults vs obscurance:  {rep_o}");
    // HDAO misses the far floor–wall creases at this size (its 9-pixel taps reach past the
    // reject radius along the grazing floor), so compare where the truth is dark anywhere.
    println!(
        "HDAO: crease {:.3}, open floor {:.3}",
        mean(&ao, &crease),
        mean(&ao, &open)
    );
    let dark: Vec<usize> = (0..ao.len())
        .filter(|&i| !truth.is_sky(i) && truth.ao[i] < 0.7)
        .collect();
    let lit: Vec<usize> = (0..ao.len())
        .filter(|&i| !truth.is_sky(i) && truth.ao[i] > 0.99)
        .collect();
    let (hd, hl) = (mean(&ao, &dark), mean(&ao, &lit));
    println!(
        "HDAO where the truth is < 0.7: {hd:.3} ({} px); where it is > 0.99: {hl:.3} ({} px)",
        dark.len(),
        lit.len()
    );
    // …and it knows where the occlusion is better than the two images that know nothing of it:
    // "no AO at all" (all white) and the truth's own mean everywhere. Against white it wins on
    // every error measure and by a PSNR margin. Against the constant mean it does not win on
    // RMSE / PSNR (AMD's defaults leave it too light, bias +0.08: 15.71 dB and 16.20 dB with
    // normals against the mean's 16.31 dB, nor on edge RMSE), so what is required there is what
    // holds: more structure (SSIM) by a margin, and a correlation the constant cannot have
    // (its r is 0).
    let (white, flat) = truth.baselines(Target::Visibility);
    println!("all white vs visibility:      {white}");
    println!("constant mean vs visibility:  {flat}");
    for r in [&rep, &rep_n] {
        assert!(
            r.rmse < white.rmse && r.edge_rmse < white.edge_rmse && r.ssim > white.ssim,
            "{r} vs white {white}"
        );
        assert!(r.psnr > white.psnr + WHITE_MARGIN_DB, "{r} vs white {white}");
        assert!(r.ssim > flat.ssim + SSIM_MARGIN_OVER_MEAN, "{r} vs the constant mean {flat}");
        assert!(r.correlation > flat.correlation + CORRELATION_FLOOR, "{r} vs the constant mean {flat}");
    }
    assert!(
        hd < hl - DARK_GAP,
        "HDAO {hd} where the truth is dark vs {hl} where it is open"
    );
    assert!(rep.psnr > PSNR_FLOOR && rep.correlation > CORRELATION_FLOOR, "{rep}");
    assert!(
        rep_n.psnr > PSNR_FLOOR && rep_n.correlation > CORRELATION_FLOOR,
        "{rep_n}"
    );
}

/// Floors under what was measured on lavapipe (room 320×180, 256 spp): PSNR 15.71 dB (16.20
/// with normals), correlation 0.50 (0.56), SSIM 0.771 (0.784); HDAO's mean where the truth is
/// < 0.7 lies 0.034 under its mean where the truth is > 0.99. The all-white image scores
/// 15.13 dB, SSIM 0.739, r = 0; the constant mean 16.31 dB, SSIM 0.739, r = 0.
const PSNR_FLOOR: f64 = 15.3;
const CORRELATION_FLOOR: f64 = 0.35;
const DARK_GAP: f64 = 0.02;
/// PSNR over the all-white image (measured: 0.58 dB, 1.07 dB with normals).
const WHITE_MARGIN_DB: f64 = 0.4;
/// SSIM over the constant-mean image (measured: 0.032, 0.045 with normals).
const SSIM_MARGIN_OVER_MEAN: f64 = 0.02;

// ---- GTAO against the truth ----------------------------------------------------------------

/// GTAO's size for the truth comparisons (the trade-off's quick size).
const GTAO_SIZE: (u32, u32) = (480, 270);

/// GTAO's default (with normals, m_WorldRadius = the scene's R) beats HDAO 16 valleys + normals
/// and the constant image of the true mean on every ground-truth scene at 480×270, with a mean
/// bias within ±0.1. Margins from what was measured on lavapipe (docs/quality.md, GTAO).
#[test]
fn gtao_default_beats_hdao_and_the_constant_mean_on_every_scene() {
    use amd_ao::ffi::api::AO_GetValidationMessageCount;
    let mut runner = amd_ao::testkit::runner::HostRunner::new(true).expect("AO_Initialize");
    let mut check = |kind: GtKind, (w, h): (u32, u32), spp: u32, m: &GtaoMargins, thin: bool, half: bool| {
        let truth = gt::ground_truth(kind, w, h, spp);
        // Thin occluders in front of a background (the fence): the bitmask, as documented.
        let edit = |g: &mut amd_ao::settings::GtaoParams| {
            if thin {
                g.thickness = 0.25;
            }
            if half {
                g.resolution = amd_ao::settings::GtaoResolution::Half;
            }
        };
        let g = truth.evaluate(&runner.gtao_of(&truth, true, edit).expect("GTAO render"), Target::Visibility);
        let hd = truth.evaluate(&runner.hdao16_of(&truth).expect("HDAO render"), Target::Visibility);
        let (_, flat) = truth.baselines(Target::Visibility);
        println!("{}{}: GTAO {g}\n  HDAO-16+n {hd}\n  mean {flat}", kind.name(), if half { " (half resolution)" } else { "" });
        assert!(g.psnr > hd.psnr + m.over_hdao, "{}: GTAO {g} vs HDAO {hd}", kind.name());
        assert!(g.psnr > flat.psnr + m.over_mean, "{}: GTAO {g} vs the constant mean {flat}", kind.name());
        assert!(g.mean_signed.abs() < m.bias, "{}: GTAO bias {g}", kind.name());
    };
    for kind in GtKind::all() {
        check(kind, GTAO_SIZE, gt::DEFAULT_SPP, &ANALYTIC_MARGINS, kind == GtKind::Fence, false);
    }
    for kind in GtKind::meshes() {
        check(kind, MESH_SIZE, MESH_SPP, &MESH_MARGINS, false, false);
        // At 320x180 AUTO is full resolution: the half-resolution grid (160x90 here, below
        // where AUTO picks it, 480x270) on the same truths.
        check(kind, MESH_SIZE, MESH_SPP, &MESH_HALF_MARGINS, false, true);
    }
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages");
}

/// PSNR margins of GTAO's default over HDAO-16 + normals and over the constant mean, and its
/// largest |bias|, below the worst measured (docs/quality.md#gtao).
struct GtaoMargins {
    over_hdao: f64,
    over_mean: f64,
    bias: f64,
}

/// The six analytic scenes at 480x270 (AUTO: half resolution there), the fence with the bitmask
/// (thickness 0.25): worst measured +4.2 dB over HDAO (fence), +3.28 dB over the mean
/// (corner_near), bias +0.087 (corner_near, where the walls' occlusion from off screen is out of
/// reach of a screen-space method).
const ANALYTIC_MARGINS: GtaoMargins = GtaoMargins { over_hdao: 2.5, over_mean: 2.5, bias: 0.1 };

/// The six mesh scenes at 320x180 and 64 spp (seconds to trace on a fresh machine): worst
/// measured +4.1 dB over HDAO and +3.4 dB over the mean (atrium_balcony), |bias| 0.013.
const MESH_MARGINS: GtaoMargins = GtaoMargins { over_hdao: 3.5, over_mean: 3.0, bias: 0.03 };
/// The same at half resolution (a 160x90 grid): worst measured +3.4 dB over HDAO and +2.7 dB
/// over the mean (atrium_balcony), |bias| 0.012.
const MESH_HALF_MARGINS: GtaoMargins = GtaoMargins { over_hdao: 2.8, over_mean: 2.2, bias: 0.03 };
const MESH_SIZE: (u32, u32) = (320, 180);
const MESH_SPP: u32 = 64;

// ---- the triangle-mesh scenes --------------------------------------------------------------

/// The scene's one mesh and the map from view space into the mesh's (world) space.
fn mesh_of(scene: &GtScene) -> (&Mesh, Rigid) {
    let prims: Vec<&Prim> = scene.geometry.objects.iter().flat_map(|o| &o.prims).collect();
    match prims[..] {
        [Prim::Mesh(m, local)] => (m, *local),
        _ => panic!("{:?} is not one mesh", scene.kind),
    }
}

/// The exact (f64) view-space hit of pixel (px, py) and its normal facing the camera, as the
/// renderer computes them.
fn primary(scene: &GtScene, truth: &gt::GroundTruth, px: u32, py: u32) -> Option<(DVec3, DVec3)> {
    let d = pixel_ray(&truth.camera, truth.width, truth.height, px, py);
    let h = scene.geometry.hit(DVec3::ZERO, d, f64::INFINITY)?;
    let p = d * h.t;
    (p.z < truth.camera.far as f64).then(|| (p, if h.n.dot(d) > 0.0 { -h.n } else { h.n }))
}

/// Distance from `p` to the triangle (a, b, c): the closest point by its Voronoi region
/// (vertex, edge or face), as in Ericson, "Real-Time Collision Detection", 5.1.5.
fn triangle_distance(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (p - (a + ab * (d1 / (d1 - d3)))).length();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (p - (a + ac * (d2 / (d2 - d6)))).length();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).length();
    }
    let den = 1.0 / (va + vb + vc);
    (p - (a + ab * (vb * den) + ac * (vc * den))).length()
}

/// No triangle can block a ray of length ≤ `radius` leaving `p` (mesh space) into the
/// hemisphere about `n`: each one is farther than `radius` or lies entirely on or below the
/// tangent plane (triangles of zero area, which no ray hits, do not count). Computed without
/// the BVH and without rays.
fn clear_of_every_triangle(mesh: &Mesh, p: DVec3, n: DVec3, radius: f64) -> bool {
    let tol = 1e-9 * (1.0 + p.length());
    mesh.triangles.iter().all(|t| {
        let v = t.map(|i| mesh.vertices[i as usize]);
        (v[1] - v[0]).cross(v[2] - v[0]).length() == 0.0
            || v.iter().all(|&q| n.dot(q - p) <= tol) || triangle_distance(p, v[0], v[1], v[2]) >= radius
    })
}

/// The BVH finds exactly the brute-force hits on every mesh scene (primary rays and AO rays
/// from the hit points), and the truth's AO at sampled pixels is what the estimator gives on
/// the brute-force geometry, bit for bit.
#[test]
fn mesh_scenes_bvh_matches_brute_force() {
    let (w, h, spp) = (64u32, 36u32, 16u32);
    for kind in GtKind::meshes() {
        let scene = GtScene::new(kind);
        let brute = scene.brute_force();
        let truth = render_with(&scene, w, h, spp, 2);
        let (mut hits, mut checked) = (0, 0);
        for (k, (px, py)) in [(3, 4), (17, 30), (32, 18), (45, 7), (60, 33), (8, 20), (51, 26), (25, 11)]
            .into_iter()
            .enumerate()
        {
            let d = pixel_ray(&truth.camera, w, h, px, py);
            let a = scene.geometry.hit(DVec3::ZERO, d, f64::INFINITY);
            let b = brute.geometry.hit(DVec3::ZERO, d, f64::INFINITY);
            assert_eq!(a.map(|h| h.t), b.map(|h| h.t), "{kind:?} primary ({px},{py})");
            let Some((p, n)) = primary(&scene, &truth, px, py) else { continue };
            // AO rays in every direction of the hemisphere, some reaching far past the radius.
            for j in 0..24u64 {
                let u = dvec3(
                    gt::trace::uniform(k as u64, 3 * j) - 0.5,
                    gt::trace::uniform(k as u64, 3 * j + 1) - 0.5,
                    gt::trace::uniform(k as u64, 3 * j + 2) - 0.5,
                )
                .normalize();
                let dir = if u.dot(n) < 0.0 { -u } else { u };
                let o = p + n * gt::trace::ray_offset(p);
                let tmax = if j % 2 == 0 { scene.radius } else { f64::INFINITY };
                let (a, b) = (scene.geometry.hit(o, dir, tmax), brute.geometry.hit(o, dir, tmax));
                assert_eq!(a.map(|h| h.t), b.map(|h| h.t), "{kind:?} AO ray {j} from ({px},{py})");
                hits += a.is_some() as usize;
            }
            let i = (py * w + px) as usize;
            let key = py as u64 * w as u64 + px as u64;
            let (v, o) = ambient(&brute.geometry, p, n, scene.radius, spp, key);
            assert_eq!((truth.ao[i], truth.obscurance[i]), (v as f32, o as f32), "{kind:?} ({px},{py})");
            checked += 1;
        }
        assert!(checked >= 4 && hits > 0, "{kind:?}: {checked} pixels, {hits} AO hits");
    }
}

/// A world-space probe: point, normal, and what its visibility must be.
enum Expect {
    /// Exactly (no ray can hit anything).
    Exactly(f64),
    /// A closed form, within 4 standard errors.
    Near(f64),
    Below(f64),
    Above(f64),
}

/// Visibility on a floor at distance h = a·R from one wall (a circular segment of Malley's
/// disk is blocked) and in the corner of two perpendicular walls each at h (the union of two
/// segments; their overlap is the disk's part with x ≥ a and z ≥ a), a < 1/√2.
fn one_wall(a: f64) -> f64 {
    1.0 - (a.acos() - a * (1.0 - a * a).sqrt()) / PI
}
fn two_walls(a: f64) -> f64 {
    let seg = a.acos() - a * (1.0 - a * a).sqrt();
    let g = |x: f64| 0.5 * (x * (1.0 - x * x).sqrt() + x.asin());
    let c = (1.0 - a * a).sqrt();
    let both = g(c) - g(a) - a * (c - a);
    1.0 - (2.0 * seg - both) / PI
}

/// The world point where a world ray first meets the scene, with its normal facing the ray.
fn cast(scene: &GtScene, o: DVec3, d: DVec3) -> (DVec3, DVec3) {
    let (ov, dv) = (scene.view.point(o), scene.view.vector(d.normalize()));
    let h = scene.geometry.hit(ov, dv, f64::INFINITY).expect("the probe ray hits");
    let n = if h.n.dot(dv) > 0.0 { -h.n } else { h.n };
    (scene.to_world((ov + dv * h.t).as_vec3().to_array()), scene.view.unvector(n))
}

fn probes(kind: GtKind, scene: &GtScene) -> Vec<(&'static str, DVec3, DVec3, Expect)> {
    let up = DVec3::Y;
    match kind {
        GtKind::BunnyRoom => vec![
            ("open floor", dvec3(-0.8, 0.0, -1.2), up, Expect::Exactly(1.0)),
            ("floor 0.2 from the left wall", dvec3(-2.3, 0.0, -1.0), up, Expect::Near(one_wall(0.4))),
            ("floor in the front right corner", dvec3(2.3, 0.0, -2.3), up, Expect::Near(two_walls(0.4))),
            ("floor in the 5 cm slot behind the box", dvec3(2.475, 0.0, 0.7), up, Expect::Below(0.45)),
        ],
        GtKind::AtriumFloor | GtKind::AtriumGallery | GtKind::AtriumBalcony => vec![
            ("open courtyard floor", dvec3(-2.5, 0.0, 5.0), up, Expect::Exactly(1.0)),
            ("gallery floor 0.3 from the end wall", dvec3(-12.7, 0.0, 0.5), up, Expect::Near(one_wall(0.3))),
            ("gallery floor in the outer corner", dvec3(-12.7, 0.0, -9.7), up, Expect::Near(two_walls(0.3))),
            ("floor by a column's plinth", dvec3(-7.5, 0.0, -6.6), up, Expect::Below(0.85)),
        ],
        GtKind::Pile => vec![
            ("ground far from the pile", dvec3(9.0, 0.0, 8.0), up, Expect::Exactly(1.0)),
            ("ground among the pile (measured 0.69)", dvec3(0.4, 0.0, -0.3), up, Expect::Below(0.85)),
        ],
        GtKind::Cliffs => {
            let (shelter, sn) = cast(scene, dvec3(1.0, 1.6, 3.0), dvec3(1.0, -0.2, 0.0));
            let (plateau, pn) = cast(scene, dvec3(25.0, 40.0, 0.0), DVec3::NEG_Y);
            vec![
                ("back of the rock shelter (measured 0.84)", shelter, sn, Expect::Below(0.9)),
                ("open plateau", plateau, pn, Expect::Above(0.95)),
            ]
        }
        _ => unreachable!(),
    }
}

/// Per mesh scene: probes at known places against closed forms and bounds (open floor exactly
/// 1, a floor–wall crease and a two-wall corner against the disk-segment formulas, concave
/// places darker), and on a small truth image every pixel that no triangle can occlude
/// (checked triangle by triangle, without rays) has visibility and obscurance exactly 1.
#[test]
fn mesh_scenes_probes_and_unoccludable_pixels() {
    let (spp, keys) = (1024u32, 4u64);
    let n = (spp as u64 * keys) as f64;
    for kind in GtKind::meshes() {
        let scene = GtScene::new(kind);
        for (what, pw, nw, expect) in probes(kind, &scene) {
            let (p, nv) = (scene.view.point(pw), scene.view.vector(nw));
            let (v, _) = estimate(&scene.geometry, p, nv, scene.radius, spp, keys);
            println!("{}: {what} at {:.3?}: visibility {v:.4}", kind.name(), pw.to_array());
            match expect {
                Expect::Exactly(x) => assert_eq!(v, x, "{kind:?} {what}"),
                Expect::Near(x) => assert!((v - x).abs() <= tol(x, n), "{kind:?} {what}: {v} vs {x}"),
                Expect::Below(x) => assert!(v < x, "{kind:?} {what}: {v}"),
                Expect::Above(x) => assert!(v > x, "{kind:?} {what}: {v}"),
            }
        }
        // Unoccludable pixels of a small truth.
        let (w, h) = (80u32, 45u32);
        let truth = render_with(&scene, w, h, 16, 2);
        let (mesh, local) = mesh_of(&scene);
        let mut clear = 0;
        for py in (0..h).step_by(3) {
            for px in (0..w).step_by(3) {
                let Some((p, nv)) = primary(&scene, &truth, px, py) else { continue };
                if clear_of_every_triangle(mesh, local.point(p), local.vector(nv), scene.radius) {
                    let i = (py * w + px) as usize;
                    assert_eq!((truth.ao[i], truth.obscurance[i]), (1.0, 1.0), "{kind:?} ({px},{py})");
                    clear += 1;
                }
            }
        }
        let mean = truth.mean(Target::Visibility);
        println!("{}: {clear} unoccludable sampled pixels, mean visibility {mean:.4}", kind.name());
        // Every camera sees some open floor or ground; every scene is darker than open ground.
        assert!(clear >= 5, "{kind:?}: {clear} unoccludable pixels");
        assert!(mean > 0.7 && mean < 0.97, "{kind:?}: mean {mean}");
    }
}

/// The held-out list is part of the mesh set, and `all()` stays the six analytic scenes.
#[test]
fn scene_sets() {
    assert_eq!(GtKind::all().len(), 6);
    assert!(GtKind::all().iter().all(|k| !GtKind::meshes().contains(k)));
    assert_eq!(GtKind::every().len(), 12);
    assert!(GtKind::held_out().len() >= 2 && GtKind::held_out().iter().all(|k| GtKind::meshes().contains(k)));
    for k in GtKind::every() {
        assert_eq!(GtKind::from_name(k.name()), Some(k));
    }
    // Real-mesh complexity: the procedural scenes are 100k–300k triangles.
    for k in [GtKind::AtriumFloor, GtKind::Pile, GtKind::Cliffs] {
        let t = GtScene::new(k).triangle_count();
        assert!((100_000..=300_000).contains(&t), "{k:?}: {t} triangles");
    }
}
