//! The numerical stress matrix (the part that needs no new desc field): extreme
//! cameras, every special depth value, broken normals and degenerate sizes. Invariant: every
//! call either succeeds with every output pixel finite and in [0, 1], or is refused with
//! INVALID_ARGUMENT (a value the README's table refuses); never a crash, a panic, a NaN or a
//! validation message. Where the closed form is known it is checked too: sky is exactly 1.

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::testkit::engine;
use amd_ao::testkit::runner::{HostRunner, RunConfig};
use amd_ao::testkit::scenes::{self, SceneKind};

type Rc = AO_RETURN_CODE;

fn check_output(what: &str, out: &[f32]) {
    let bad = out.iter().filter(|v| !(v.is_finite() && (0.0..=1.0).contains(*v))).count();
    assert_eq!(bad, 0, "{what}: {bad} pixels outside [0, 1] or not finite");
}

/// Renders `depth` (w×h) with `normals` (None: depth only) through the host path.
fn render(r: &mut HostRunner, w: u32, h: u32, depth: &[f32], normals: Option<&[f32]>) -> (Rc, Vec<f32>) {
    r.desc.m_SrvSize = AO_UINT2 { x: w, y: h };
    r.desc.m_NormalOption = normals.is_some() as u32;
    let mut out = vec![f32::NAN; (w * h) as usize];
    let n = normals.map(|n| n.as_ptr()).unwrap_or(std::ptr::null());
    let rc = AO_RenderHostMemory(&r.desc, depth.as_ptr(), n, out.as_mut_ptr());
    (rc, out)
}

#[test]
fn special_depth_values_and_normals() {
    let (_g, mut r, scene) = engine::rendered(SceneKind::Room, 96, 64, 16);
    let specials = [0.0f32, -0.0, 1.0, 0.99999994, f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -1.0, 2.0, 1e-45, f32::MIN_POSITIVE, 0.5];
    // Every special value in a stripe pattern over the room, and each alone over a whole frame.
    let mut depth = scene.depth.clone();
    for (i, d) in depth.iter_mut().enumerate() {
        if (i / 7) % 3 == 0 {
            *d = specials[i % specials.len()];
        }
    }
    let (rc, out) = render(&mut r, 96, 64, &depth, None);
    assert_eq!(rc, Rc::AO_RETURN_CODE_SUCCESS);
    check_output("stripes of special depths", &out);
    for &v in &specials {
        let (rc, out) = render(&mut r, 96, 64, &vec![v; 96 * 64], None);
        assert_eq!(rc, Rc::AO_RETURN_CODE_SUCCESS);
        check_output(&format!("a frame of depth {v:e}"), &out);
        // One depth everywhere is a plane facing the camera (or sky): nothing occludes.
        assert!(out.iter().all(|&a| a == 1.0), "a frame of depth {v:e} must be unoccluded");
    }
    // Normals: zero length, NaN, Inf, unnormalised, in both encodings.
    let n = 96 * 64;
    let specials_n = [[0.0f32, 0.0, 0.0, 0.0], [f32::NAN; 4], [f32::INFINITY, 0.0, -1.0, 0.0], [3.0, -4.0, 12.0, 0.0], [1e30, 1e30, 1e30, 1.0]];
    for decode in [AO_NORMAL_DECODE::AO_NORMAL_DECODE_AMD, AO_NORMAL_DECODE::AO_NORMAL_DECODE_UNORM, AO_NORMAL_DECODE::AO_NORMAL_DECODE_SIGNED] {
        r.desc.m_NormalDecode = decode as u32;
        let mut normals: Vec<f32> = scene.normals.iter().flatten().copied().collect();
        for i in 0..n {
            if i % 5 == 0 {
                normals[i * 4..i * 4 + 4].copy_from_slice(&specials_n[(i / 5) % specials_n.len()]);
            }
        }
        let (rc, out) = render(&mut r, 96, 64, &scene.depth, Some(&normals));
        assert_eq!(rc, Rc::AO_RETURN_CODE_SUCCESS, "{decode:?}");
        check_output(&format!("broken normals, {decode:?}"), &out);
    }
    assert_eq!(AO_GetValidationMessageCount(), 0);
}

#[test]
fn extreme_cameras_are_finite_or_refused() {
    let (_g, mut r, scene) = engine::rendered(SceneKind::Stairs, 80, 48, 8);
    let mut rendered = 0;
    let mut refused = 0;
    for near in [1e-4f32, 1e-2, 1.0, 10.0] {
        for far in [10.0f32, 1e3, 1e5, 1e7] {
            for fov_deg in [1.0f32, 45.0, 120.0, 170.0] {
                for aspect in [0.1f32, 1.0, 10.0] {
                    for mode in [AO_FOV_MODE::AO_FOV_MODE_AMD, AO_FOV_MODE::AO_FOV_MODE_EXACT] {
                        let c = &mut r.desc.m_Camera;
                        (c.m_NearPlane, c.m_FarPlane, c.m_Fov, c.m_Aspect) = (near, far, fov_deg.to_radians(), aspect);
                        r.desc.m_FovMode = mode as u32;
                        let what = format!("near {near} far {far} fov {fov_deg}° aspect {aspect} {mode:?}");
                        let (rc, out) = render(&mut r, 80, 48, &scene.depth, None);
                        match rc {
                            Rc::AO_RETURN_CODE_SUCCESS => {
                                check_output(&what, &out);
                                for (o, d) in out.iter().zip(&scene.depth) {
                                    assert!(*d < 1.0 || *o == 1.0, "{what}: sky must be 1");
                                }
                                rendered += 1;
                            }
                            // near >= far, or AMD's tan(fov/2 * aspect) past 90 degrees.
                            Rc::AO_RETURN_CODE_INVALID_ARGUMENT => {
                                assert!(near >= far || (mode == AO_FOV_MODE::AO_FOV_MODE_AMD && fov_deg.to_radians() * 0.5 * aspect >= std::f32::consts::FRAC_PI_2),
                                    "{what}: refused");
                                refused += 1;
                            }
                            other => panic!("{what}: {other:?}"),
                        }
                    }
                }
            }
        }
    }
    eprintln!("{rendered} cameras rendered, {refused} refused");
    assert!(rendered > 250 && refused > 0);
    assert_eq!(AO_GetValidationMessageCount(), 0);
}

#[test]
fn degenerate_sizes() {
    let (_g, mut r, scene) = engine::rendered(SceneKind::Corner, 64, 64, 16);
    for (w, h) in [(1u32, 1u32), (1, 4096), (4096, 1), (33, 17), (4097, 3), (2, 2)] {
        let s = scenes::render(SceneKind::Corner, w, h);
        for process in [AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_NONE, AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_8] {
            r.desc.m_LayerProcess[0] = process as i32;
            let (rc, out) = render(&mut r, w, h, &s.depth, None);
            assert_eq!(rc, Rc::AO_RETURN_CODE_SUCCESS, "{w}x{h} {process:?}");
            check_output(&format!("{w}x{h} {process:?}"), &out);
        }
        // With a scaled layer whose size rounds to 1 texel.
        r.desc.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_2 as i32;
        r.desc.m_MultiResLayerScale[1] = 0.01;
        let (rc, out) = render(&mut r, w, h, &s.depth, None);
        assert_eq!(rc, Rc::AO_RETURN_CODE_SUCCESS, "{w}x{h} with a 0.01 layer");
        check_output(&format!("{w}x{h} with a 0.01 layer"), &out);
        r.desc.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_NONE as i32;
    }
    // Larger than the device allows: a clear code, and the context still works.
    r.desc.m_SrvSize = AO_UINT2 { x: 1 << 20, y: 2 };
    assert_eq!(AO_Resize(&r.desc), Rc::AO_RETURN_CODE_INVALID_ARGUMENT);
    let (rc, out) = render(&mut r, 64, 64, &scene.depth, None);
    assert_eq!(rc, Rc::AO_RETURN_CODE_SUCCESS);
    check_output("64x64 after the refused size", &out);
    assert_eq!(AO_GetValidationMessageCount(), 0);
}

/// m_DepthConvention and infinite far planes: the same view-space scene given as standard
/// depth, reversed depth, and both with an infinite far plane, gives the same AO within 2/255
/// (the AO depends on the positions only; what differs is the f32 rounding of depth), with
/// sky exactly 1 in each. Also through the de-interleaved and scaled paths and with a blur.
#[test]
fn reversed_and_infinite_depth_match_standard() {
    let (_g, mut r) = engine::validated_runner();
    let (w, h) = (160u32, 96u32);
    let scene = scenes::render(SceneKind::Room, w, h);
    let cam = scene.camera;
    let (n, f) = (cam.near as f64, cam.far as f64);
    let q = f / (f - n);
    // View z of each texel (inf for sky), from the standard depth.
    let z: Vec<f64> = scene.depth.iter().map(|&d| if d < 1.0 { q * n / (q - d as f64) } else { f64::INFINITY }).collect();
    let conv = |g: &dyn Fn(f64) -> f64, sky: f32| -> Vec<f32> {
        z.iter().map(|&z| if z.is_finite() { g(z) as f32 } else { sky }).collect()
    };
    let reversed = conv(&|z| q * n / z - (q - 1.0), 0.0);
    let infinite = conv(&|z| 1.0 - n / z, 1.0);
    let infinite_reversed = conv(&|z| n / z, 0.0);
    r.run(&scene, &RunConfig::new(16, None)).expect("configure");
    let layer_setups: [(&str, i32, f32, i32); 4] = [
        ("one layer", AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_NONE as i32, 1.0, -1),
        ("4x4", AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_4 as i32, 1.0, -1),
        ("scale 0.5, 2x2", AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_2 as i32, 0.5, -1),
        ("one layer, blur 8", AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_NONE as i32, 1.0, AO_BILATERAL_BLUR_RADIUS::AO_BILATERAL_BLUR_RADIUS_8 as i32),
    ];
    for (name, process, scale, blur) in layer_setups {
        r.desc.m_LayerProcess[0] = process;
        r.desc.m_MultiResLayerScale[0] = scale;
        r.desc.m_BilateralBlurRadius[0] = blur;
        r.desc.m_DepthConvention = AO_DEPTH_CONVENTION::AO_DEPTH_CONVENTION_STANDARD as u32;
        r.desc.m_Camera.m_FarPlane = cam.far;
        let (rc, standard) = render(&mut r, w, h, &scene.depth, None);
        assert_eq!(rc, Rc::AO_RETURN_CODE_SUCCESS, "{name}");
        let occluded = standard.iter().filter(|&&v| v < 0.99).count();
        assert!(occluded > 50, "{name}: the scene must have occlusion to compare ({occluded})");
        for (what, conv, depth, far) in [
            ("reversed", AO_DEPTH_CONVENTION::AO_DEPTH_CONVENTION_REVERSED, &reversed, cam.far),
            ("standard, infinite far", AO_DEPTH_CONVENTION::AO_DEPTH_CONVENTION_STANDARD, &infinite, f32::INFINITY),
            ("reversed, infinite far", AO_DEPTH_CONVENTION::AO_DEPTH_CONVENTION_REVERSED, &infinite_reversed, f32::INFINITY),
        ] {
            r.desc.m_DepthConvention = conv as u32;
            r.desc.m_Camera.m_FarPlane = far;
            let (rc, out) = render(&mut r, w, h, depth, None);
            assert_eq!(rc, Rc::AO_RETURN_CODE_SUCCESS, "{name}, {what}");
            check_output(&format!("{name}, {what}"), &out);
            let worst = out.iter().zip(&standard).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
            eprintln!("{name}, {what}: max |delta| {:.2}/255 against standard depth", worst * 255.0);
            assert!(worst <= 2.0 / 255.0 + 1e-6, "{name}, {what}: max |delta| {:.2}/255 against standard depth", worst * 255.0);
            for (o, zz) in out.iter().zip(&z) {
                assert!(zz.is_finite() || *o == 1.0, "{name}, {what}: sky must be 1");
            }
        }
    }
    r.desc.m_DepthConvention = AO_DEPTH_CONVENTION::AO_DEPTH_CONVENTION_STANDARD as u32;
    r.desc.m_Camera.m_FarPlane = cam.far;
    assert_eq!(AO_GetValidationMessageCount(), 0);
}

/// m_Projection ORTHOGRAPHIC (m_Fov = the view height): depth linear between the planes, xy
/// from the pixel alone. Closed forms on analytic ortho depth: a plane facing the camera and a
/// tilted plane are unoccluded (≥ 254/255), a concave V crease is occluded at its fold and
/// near it on both sides, nearly symmetrically, sky is 1; reversed depth gives the same AO (within 2/255).
#[test]
fn orthographic_projection_closed_forms() {
    let (_g, mut r, _scene) = engine::rendered(SceneKind::Room, 64, 64, 16);
    let (w, h) = (192u32, 96u32);
    let (near, far, height) = (0.1f64, 100.0f64, 4.0f64);
    let aspect = w as f64 / h as f64;
    r.desc.m_Projection = AO_PROJECTION::AO_PROJECTION_ORTHOGRAPHIC as u32;
    r.desc.m_Camera.m_Fov = height as f32;
    r.desc.m_Camera.m_Aspect = aspect as f32;
    r.desc.m_Camera.m_NearPlane = near as f32;
    r.desc.m_Camera.m_FarPlane = far as f32;
    // View x of a pixel column; three regions side by side: a plane facing the camera (z = 5),
    // a tilted plane (z = 5 + 0.5 x), a concave V crease folded at its centre (z = 6 − 1.5|x − xc|);
    // the top 8 rows are sky.
    let xv = |px: u32| ((px as f64 + 0.5) * 2.0 / w as f64 - 1.0) * height * 0.5 * aspect;
    let third = w / 3;
    let xc = xv(2 * third + third / 2);
    let z_of = |px: u32| -> f64 {
        match px / third {
            0 => 5.0,
            1 => 5.0 + 0.5 * xv(px),
            _ => 6.0 - 1.5 * (xv(px) - xc).abs(),
        }
    };
    let mut standard = vec![1.0f32; (w * h) as usize];
    let mut reversed = vec![0.0f32; (w * h) as usize];
    for y in 8..h {
        for x in 0..w {
            let z = z_of(x);
            standard[(y * w + x) as usize] = ((z - near) / (far - near)) as f32;
            reversed[(y * w + x) as usize] = ((far - z) / (far - near)) as f32;
        }
    }
    let (rc, out) = render(&mut r, w, h, &standard, None);
    assert_eq!(rc, Rc::AO_RETURN_CODE_SUCCESS);
    check_output("orthographic", &out);
    let at = |x: u32, y: u32| out[(y * w + x) as usize];
    for y in 0..8 {
        for x in 0..w {
            assert_eq!(at(x, y), 1.0, "sky at ({x}, {y})");
        }
    }
    // Away from the region borders (the taps reach ~14 pixels).
    for y in 30..h - 20 {
        for x in 20..third - 20 {
            assert!(at(x, y) >= 254.0 / 255.0, "the facing plane at ({x}, {y}): {}", at(x, y));
        }
        for x in third + 20..2 * third - 20 {
            assert!(at(x, y) >= 254.0 / 255.0, "the tilted plane at ({x}, {y}): {}", at(x, y));
        }
    }
    let fold = 2 * third + third / 2;
    let y = h / 2 + 10;
    assert!(at(fold, y) < 0.9, "the crease's fold is occluded: {}", at(fold, y));
    // Nearly symmetric: AMD's tap set is mirror-symmetric in x but for one pair, (9, 6).
    for d in 1..12u32 {
        let (a, b) = (at(fold - d, y), at(fold + d, y));
        assert!((a - b).abs() <= 16.0 / 255.0, "the crease is symmetric: {a} at -{d}, {b} at +{d}");
        if d <= 2 {
            assert!(a < 0.9 && b < 0.9, "the crease is occluded next to its fold: {a} at -{d}, {b} at +{d}");
        }
    }
    r.desc.m_DepthConvention = AO_DEPTH_CONVENTION::AO_DEPTH_CONVENTION_REVERSED as u32;
    let (rc, rev) = render(&mut r, w, h, &reversed, None);
    assert_eq!(rc, Rc::AO_RETURN_CODE_SUCCESS);
    let worst = rev.iter().zip(&out).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    eprintln!("orthographic: fold {:.3}, reversed against standard max |delta| {:.2}/255", at(fold, y), worst * 255.0);
    assert!(worst <= 2.0 / 255.0 + 1e-6, "reversed orthographic depth: {:.2}/255", worst * 255.0);
    r.desc.m_DepthConvention = AO_DEPTH_CONVENTION::AO_DEPTH_CONVENTION_STANDARD as u32;
    r.desc.m_Projection = AO_PROJECTION::AO_PROJECTION_PERSPECTIVE as u32;
    assert_eq!(AO_GetValidationMessageCount(), 0);
}

/// Renders `depth` through one fused layer with `precision` and the given camera scale and
/// parameters (every length times `s`).
#[allow(clippy::too_many_arguments)]
fn render_scaled(r: &mut HostRunner, w: u32, h: u32, depth: &[f32], cam: &amd_ao::hdao::Camera, s: f32, fp32: bool) -> Vec<f32> {
    let d = &mut r.desc;
    d.m_WorkingPrecision = if fp32 { AO_WORKING_PRECISION::AO_WORKING_PRECISION_FP32 } else { AO_WORKING_PRECISION::AO_WORKING_PRECISION_AMD_FP16 } as u32;
    d.m_Camera.m_NearPlane = cam.near * s;
    d.m_Camera.m_FarPlane = cam.far * s;
    let def = amd_ao::settings::default_desc();
    d.m_RejectRadius[0] = def.m_RejectRadius[0] * s;
    d.m_AcceptRadius[0] = def.m_AcceptRadius[0] * s;
    d.m_RecipFadeOutDist[0] = def.m_RecipFadeOutDist[0] / s;
    d.m_ViewDistanceFade[0] = def.m_ViewDistanceFade[0] * s;
    d.m_ViewDistanceDiscard[0] = def.m_ViewDistanceDiscard[0] * s;
    let (rc, out) = render(r, w, h, depth, None);
    assert_eq!(rc, Rc::AO_RETURN_CODE_SUCCESS, "scale {s}");
    out
}

/// AMD's fp16 positions lose the accept radius far from the camera; FP32 does not. Two concave
/// creases seen by an orthographic camera, so that pushing them back by D changes only their
/// view z, through a half-resolution layer, whose pre-processed slices hold z in fp16 in AMD's
/// precision (its step is about z 2^-11: 2 view units at z = 4000, against creases whose z
/// changes 0.06 a pixel). AMD's output departs from FP32's more and more with D, while FP32
/// gives the same AO at D = 1000 and D = 4000 (where length(P) ≈ z, so exact AO is the same).
#[test]
fn fp16_error_grows_with_distance_and_fp32_removes_it() {
    let (_g, mut r, _scene) = engine::rendered(SceneKind::Room, 64, 64, 16);
    let (w, h) = (192u32, 96u32);
    let (near, height) = (0.1f64, 4.0f64);
    let aspect = w as f64 / h as f64;
    let xv = |px: u32| ((px as f64 + 0.5) * 2.0 / w as f64 - 1.0) * height * 0.5 * aspect;
    let d = &mut r.desc;
    d.m_Projection = AO_PROJECTION::AO_PROJECTION_ORTHOGRAPHIC as u32;
    d.m_MultiResLayerScale[0] = 0.5;
    d.m_ViewDistanceFade[0] = 1e7;
    d.m_ViewDistanceDiscard[0] = 2e7;
    let mut outs = Vec::new();
    for push in [0.0f64, 100.0, 1000.0, 4000.0] {
        let far = push + 100.0;
        r.desc.m_Camera = AO_CAMERA { m_Fov: height as f32, m_Aspect: aspect as f32, m_NearPlane: near as f32, m_FarPlane: far as f32 };
        // Two concave creases across the image (view z = push + 6 - 1.5 |x - x_i|).
        let depth: Vec<f32> = (0..w * h)
            .map(|i| {
                let x = xv(i % w);
                let fold = (x + 1.5).abs().min((x - 1.5).abs());
                ((push + 6.0 - 1.5 * fold - near) / (far - near)) as f32
            })
            .collect();
        let mut run = |fp32: bool| {
            r.desc.m_WorkingPrecision = if fp32 { AO_WORKING_PRECISION::AO_WORKING_PRECISION_FP32 } else { AO_WORKING_PRECISION::AO_WORKING_PRECISION_AMD_FP16 } as u32;
            let (rc, out) = render(&mut r, w, h, &depth, None);
            assert_eq!(rc, Rc::AO_RETURN_CODE_SUCCESS);
            check_output(&format!("pushed back {push}"), &out);
            out
        };
        let (amd, fp32) = (run(false), run(true));
        let diff = amd.iter().zip(&fp32).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        let occluded = fp32.iter().filter(|&&v| v < 0.9).count();
        eprintln!("pushed back {push:>5}: {occluded} occluded pixels (FP32), max |AMD fp16 - FP32| {:.1}/255", diff * 255.0);
        assert!(occluded > 100, "the creases must be occluded at +{push}");
        outs.push((push, diff, fp32));
    }
    assert!(outs[0].1 <= 4.0 / 255.0, "up close AMD's precision and FP32 agree: {:.1}/255", outs[0].1 * 255.0);
    assert!(outs[3].1 >= 20.0 / 255.0 && outs[3].1 > 4.0 * outs[0].1, "far away AMD's fp16 z departs: {:.1}/255", outs[3].1 * 255.0);
    let same = outs[2].2.iter().zip(&outs[3].2).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    assert!(same <= 2.0 / 255.0 + 1e-6, "FP32 at +1000 and +4000: {:.1}/255", same * 255.0);
    let def = amd_ao::settings::default_desc();
    let d = &mut r.desc;
    d.m_WorkingPrecision = def.m_WorkingPrecision;
    d.m_Projection = def.m_Projection;
    d.m_MultiResLayerScale[0] = 1.0;
    d.m_ViewDistanceFade[0] = def.m_ViewDistanceFade[0];
    d.m_ViewDistanceDiscard[0] = def.m_ViewDistanceDiscard[0];
    d.m_Camera = def.m_Camera;
    assert_eq!(AO_GetValidationMessageCount(), 0);
}

/// In FP32, scaling the scene, near, far and every length parameter by 1e-3 … 1e3 changes the
/// AO by at most 2/255 (the hardware depth is the same for every scale: only the camera and the
/// parameters change).
#[test]
fn fp32_is_scale_invariant() {
    let (_g, mut r, scene) = engine::rendered(SceneKind::Stairs, 240, 135, 16);
    let (w, h) = (scene.width, scene.height);
    let base = render_scaled(&mut r, w, h, &scene.depth, &scene.camera, 1.0, true);
    assert!(base.iter().filter(|&&v| v < 0.9).count() > 100, "the scene must have occlusion");
    for s in [1e-3f32, 1e-2, 0.1, 10.0, 100.0, 1e3] {
        let out = render_scaled(&mut r, w, h, &scene.depth, &scene.camera, s, true);
        let worst = out.iter().zip(&base).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        let amd = render_scaled(&mut r, w, h, &scene.depth, &scene.camera, s, false);
        let amd_worst = amd.iter().zip(&base).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        eprintln!("scale {s:e}: FP32 max |delta| {:.2}/255 (AMD fp16: {:.2}/255)", worst * 255.0, amd_worst * 255.0);
        assert!(worst <= 2.0 / 255.0 + 1e-6, "scale {s}: FP32 changed the AO by {:.2}/255", worst * 255.0);
    }
    r.desc.m_WorkingPrecision = AO_WORKING_PRECISION::AO_WORKING_PRECISION_AMD_FP16 as u32;
    assert_eq!(AO_GetValidationMessageCount(), 0);
}
