//! AO_SetProjection, the conventions (m_NormalSpace, m_ImageYDirection) and AO_ScaleLengths.
//!
//! The matrices are written here as glm, DirectXMath and Vulkan-style code computes them (in
//! f32, in their memory order), independently of the library's decomposition. Each must give
//! the fields an engine would set by hand, and a depth buffer rendered with it must give back
//! the view z it was rendered at. The GPU tests render through the host path (the same passes,
//! shaders and push constants as AO_Render) on the embedded device, validation on.

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::ffi::serialize::{apply_text, desc_to_text};
use amd_ao::settings::{default_desc, Settings, LENGTH_FIELDS, RECIPROCAL_LENGTH_FIELDS};
use amd_ao::testkit::engine::validated_runner;
use amd_ao::testkit::reference::{hdao_layer, output_pass, Precision, RefCamera, RefInput, TapKind};
use amd_ao::testkit::runner::{check, default_gtao, HostRunner};
use amd_ao::testkit::scenes::{self, Scene, SceneKind};
use amd_ao::hdao::{FovMode, NormalDecode, NormalSpace};
use glam::{DMat4, DVec4};
use std::ffi::{c_char, c_void, CStr};
use std::path::Path;
use std::sync::Mutex;

type Rc = AO_RETURN_CODE;
const COL: u32 = AO_MATRIX_LAYOUT::AO_MATRIX_LAYOUT_COLUMN_MAJOR as u32;
const ROW: u32 = AO_MATRIX_LAYOUT::AO_MATRIX_LAYOUT_ROW_MAJOR as u32;
const GL: u32 = AO_MATRIX_LAYOUT::AO_MATRIX_LAYOUT_CLIP_Z_MINUS_ONE_TO_ONE as u32;

#[derive(Clone, Copy, Debug)]
struct Cam {
    fov: f32,
    aspect: f32,
    near: f32,
    far: f32,
}

const CAM: Cam = Cam { fov: std::f32::consts::FRAC_PI_3, aspect: 16.0 / 9.0, near: 0.1, far: 500.0 };

/// glm's perspectiveRH_NO / _ZO (GL / Vulkan clip z), column-major: `Result[c][r]` is m[4c + r].
fn glm_perspective(c: Cam, zero_to_one: bool) -> [f32; 16] {
    let t = (c.fov / 2.0).tan();
    let mut m = [0.0f32; 16];
    m[0] = 1.0 / (c.aspect * t);
    m[5] = 1.0 / t;
    m[11] = -1.0;
    if zero_to_one {
        m[10] = c.far / (c.near - c.far);
        m[14] = -(c.far * c.near) / (c.far - c.near);
    } else {
        m[10] = -(c.far + c.near) / (c.far - c.near);
        m[14] = -(2.0 * c.far * c.near) / (c.far - c.near);
    }
    m
}

/// glm's infinitePerspectiveRH_NO (GL): far at infinity.
fn glm_infinite(c: Cam) -> [f32; 16] {
    let mut m = glm_perspective(c, false);
    m[10] = -1.0;
    m[14] = -2.0 * c.near;
    m
}

/// glm's tweakedInfinitePerspective (GL, epsilon 2.4e-7): its far plane lies just past infinity.
fn glm_tweaked_infinite(c: Cam) -> [f32; 16] {
    let ep = 2.4e-7f32;
    let mut m = glm_perspective(c, false);
    m[10] = ep - 1.0;
    m[14] = (ep - 2.0) * c.near;
    m
}

/// The Vulkan tutorial's matrix: glm's _ZO with its y scale negated (Vulkan's NDC y is down).
fn vulkan(c: Cam) -> [f32; 16] {
    let mut m = glm_perspective(c, true);
    m[5] = -m[5];
    m
}

/// Reversed-Z in Vulkan: _ZO with near and far swapped, y flipped.
fn vulkan_reversed(c: Cam) -> [f32; 16] {
    vulkan(Cam { near: c.far, far: c.near, ..c })
}

/// Reversed-Z with an infinite far plane: depth = near / z.
fn vulkan_reversed_infinite(c: Cam) -> [f32; 16] {
    let mut m = vulkan(c);
    m[10] = 0.0;
    m[14] = c.near;
    m
}

/// DirectXMath's XMMatrixPerspectiveFovLH (row vectors, stored row by row).
fn dxm_perspective(c: Cam) -> [f32; 16] {
    let (s, co) = (c.fov * 0.5).sin_cos();
    let h = co / s;
    let range = c.far / (c.far - c.near);
    let mut m = [0.0f32; 16];
    m[0] = h / c.aspect;
    m[5] = h;
    m[10] = range;
    m[11] = 1.0;
    m[14] = -range * c.near;
    m
}

/// DirectXMath's XMMatrixOrthographicLH(width, height, near, far).
fn dxm_ortho(w: f32, h: f32, near: f32, far: f32) -> [f32; 16] {
    let range = 1.0 / (far - near);
    let mut m = [0.0f32; 16];
    m[0] = 2.0 / w;
    m[5] = 2.0 / h;
    m[10] = range;
    m[14] = -range * near;
    m[15] = 1.0;
    m
}

/// glm's orthoRH_NO(l, r, b, t, near, far) (GL).
fn glm_ortho(l: f32, r: f32, b: f32, t: f32, near: f32, far: f32) -> [f32; 16] {
    let mut m = [0.0f32; 16];
    m[0] = 2.0 / (r - l);
    m[5] = 2.0 / (t - b);
    m[10] = -2.0 / (far - near);
    m[12] = -(r + l) / (r - l);
    m[13] = -(t + b) / (t - b);
    m[14] = -(far + near) / (far - near);
    m[15] = 1.0;
    m
}

/// glm's orthoRH_ZO with near and far swapped (reversed-Z), y flipped for Vulkan.
fn vulkan_ortho_reversed(w: f32, h: f32, near: f32, far: f32) -> [f32; 16] {
    let mut m = [0.0f32; 16];
    m[0] = 2.0 / w;
    m[5] = -2.0 / h;
    m[10] = -1.0 / (near - far);
    m[14] = -far / (near - far);
    m[15] = 1.0;
    m
}

fn transpose(m: [f32; 16]) -> [f32; 16] {
    std::array::from_fn(|i| m[(i % 4) * 4 + i / 4])
}

/// The fields an engine sets by hand for each matrix.
#[derive(Clone, Copy, Debug)]
struct Want {
    fov: f32,
    aspect: f32,
    near: f32,
    far: f32,
    reversed: bool,
    ortho: bool,
    right_handed: bool,
    bottom_up: bool,
}

fn cases() -> Vec<(&'static str, [f32; 16], u32, Want)> {
    let p = |reversed, right_handed, bottom_up, far| Want {
        fov: CAM.fov, aspect: CAM.aspect, near: CAM.near, far, reversed, ortho: false, right_handed, bottom_up,
    };
    let o = |h: f32, aspect: f32, near, far, reversed, right_handed, bottom_up| Want {
        fov: h, aspect, near, far, reversed, ortho: true, right_handed, bottom_up,
    };
    vec![
        ("glm GL (RH, z in [-1, 1])", glm_perspective(CAM, false), COL | GL, p(false, true, true, CAM.far)),
        ("glm GL, row-major", transpose(glm_perspective(CAM, false)), ROW | GL, p(false, true, true, CAM.far)),
        ("glm GL infinite", glm_infinite(CAM), COL | GL, p(false, true, true, f32::INFINITY)),
        ("glm GL tweaked infinite", glm_tweaked_infinite(CAM), COL | GL, p(false, true, true, f32::INFINITY)),
        ("glm ZO (RH, z in [0, 1], y up)", glm_perspective(CAM, true), COL, p(false, true, true, CAM.far)),
        ("Vulkan (RH, z in [0, 1], y flipped)", vulkan(CAM), COL, p(false, true, false, CAM.far)),
        ("Vulkan reversed", vulkan_reversed(CAM), COL, p(true, true, false, CAM.far)),
        ("Vulkan reversed infinite", vulkan_reversed_infinite(CAM), COL, p(true, true, false, f32::INFINITY)),
        ("DirectXMath LH", dxm_perspective(CAM), COL, p(false, false, true, CAM.far)),
        ("DirectXMath LH transposed", transpose(dxm_perspective(CAM)), ROW, p(false, false, true, CAM.far)),
        ("DirectXMath LH reversed", dxm_perspective(Cam { near: CAM.far, far: CAM.near, ..CAM }), COL, p(true, false, true, CAM.far)),
        ("DirectXMath ortho LH", dxm_ortho(16.0, 9.0, 0.5, 200.0), COL, o(9.0, 16.0 / 9.0, 0.5, 200.0, false, false, true)),
        ("glm ortho GL", glm_ortho(-8.0, 8.0, -4.5, 4.5, 0.5, 200.0), COL | GL, o(9.0, 16.0 / 9.0, 0.5, 200.0, false, true, true)),
        ("Vulkan ortho reversed", vulkan_ortho_reversed(16.0, 9.0, 0.5, 200.0), COL, o(9.0, 16.0 / 9.0, 0.5, 200.0, true, true, false)),
    ]
}

fn close(got: f32, want: f32, rel: f32) -> bool {
    got == want || (got - want).abs() <= rel * want.abs()
}

/// The hardware depth the engine's depth buffer holds at forward distance z: clip = P · v in
/// f64, stored as f32.
fn depth_of(m: &[f32; 16], layout: u32, right_handed: bool, z: f64) -> f32 {
    let at = |r: usize, c: usize| if layout & ROW != 0 { m[4 * r + c] } else { m[4 * c + r] } as f64;
    let ze = if right_handed { -z } else { z };
    let (cz, cw) = (at(2, 2) * ze + at(2, 3), at(3, 2) * ze + at(3, 3));
    let ndc = cz / cw;
    (if layout & GL != 0 { ndc * 0.5 + 0.5 } else { ndc }) as f32
}

/// View z from depth as the shaders compute it (common.glsl view_z) from the library's
/// constants, in f64 of the f32 constants.
fn view_z(s: &Settings, d: f32) -> f64 {
    let k = s.camera_constants();
    let (q, qn, d) = (k.q as f64, k.q_times_near as f64, d as f64);
    if s.config.ortho {
        qn + q * d
    } else if s.config.reversed {
        qn / (q + d)
    } else {
        qn / (q - d)
    }
}

#[test]
fn each_matrix_kind_round_trips_to_the_fields_set_by_hand() {
    for (name, m, layout, w) in cases() {
        let mut d = default_desc();
        d.m_SrvSize = AO_UINT2 { x: 1280, y: 720 };
        assert_eq!(AO_SetProjection(&mut d, m.as_ptr(), layout), Rc::AO_RETURN_CODE_SUCCESS, "{name}");
        let c = d.m_Camera;
        assert!(close(c.m_Fov, w.fov, 2e-6), "{name}: fov {} want {}", c.m_Fov, w.fov);
        assert!(close(c.m_Aspect, w.aspect, 2e-6), "{name}: aspect {} want {}", c.m_Aspect, w.aspect);
        assert!(close(c.m_NearPlane, w.near, 2e-5), "{name}: near {} want {}", c.m_NearPlane, w.near);
        assert!(close(c.m_FarPlane, w.far, 5e-4), "{name}: far {} want {}", c.m_FarPlane, w.far);
        assert_eq!(c.m_FarPlane.is_infinite(), w.far.is_infinite(), "{name}: infinite far plane");
        assert_eq!(d.m_FovMode, AO_FOV_MODE::AO_FOV_MODE_EXACT as u32, "{name}");
        assert_eq!(d.m_DepthConvention, w.reversed as u32, "{name}: depth convention");
        assert_eq!(d.m_Projection, w.ortho as u32, "{name}: projection");
        assert_eq!(d.m_NormalSpace, w.right_handed as u32, "{name}: normal space");
        assert_eq!(d.m_ImageYDirection, w.bottom_up as u32, "{name}: image y");

        // The depth buffer this matrix renders gives back the view z it was rendered at.
        let s = Settings::from_desc(&d).unwrap_or_else(|e| panic!("{name}: the desc is valid: {e}"));
        let (near, far) = (w.near as f64, (w.far as f64).min(60.0 * w.near as f64));
        for t in [0.0, 0.01, 0.1, 0.3, 0.7, 1.0] {
            let z = near + (far - near) * t;
            let got = view_z(&s, depth_of(&m, layout, w.right_handed, z));
            assert!((got - z).abs() <= 1e-4 * z, "{name}: view z {got} from the depth of z = {z}");
        }
    }
}

#[test]
fn jitter_and_off_centre_frusta_set_the_projection_centre() {
    for (name, m, layout, _) in cases() {
        // The NDC where the view axis lands: the matrix applied to an axis point in front.
        let mat = if layout & ROW != 0 { DMat4::from_cols_array(&m.map(f64::from)).transpose() } else { DMat4::from_cols_array(&m.map(f64::from)) };
        let axis = |mat: DMat4| {
            let front = [-1.0, 1.0].map(|z| mat * DVec4::new(0.0, 0.0, z, 1.0)).into_iter().find(|c| c.w > 0.0).expect("a point in front");
            (front.x / front.w, front.y / front.w)
        };
        let mut centred = default_desc();
        centred.m_SrvSize = AO_UINT2 { x: 1280, y: 720 };
        assert_eq!(AO_SetProjection(&mut centred, m.as_ptr(), layout), Rc::AO_RETURN_CODE_SUCCESS);
        assert_eq!((centred.m_ProjectionCenter.x, centred.m_ProjectionCenter.y), (0.0, 0.0), "{name}: centred");
        // Halton-style jitter of (0.4, -0.3) px at 1280 x 720, then an off-centre frustum (an
        // asymmetric eye), then one whose axis is outside what m_ProjectionCenter takes.
        for (dx, dy, ok) in [(2.0 * 0.4 / 1280.0, 2.0 * -0.3 / 720.0, true), (0.2, -0.35, true), (5.0, 0.0, false)] {
            // The centre's terms: the z column for perspective, the w column for orthographic.
            let col = if mat.row(3).w != 0.0 { 3 } else { 2 };
            let (ix, iy) = if layout & ROW != 0 { (col, 4 + col) } else { (4 * col, 4 * col + 1) };
            let mut shifted = m;
            shifted[ix] += dx as f32;
            shifted[iy] += dy as f32;
            let smat = if layout & ROW != 0 { DMat4::from_cols_array(&shifted.map(f64::from)).transpose() } else { DMat4::from_cols_array(&shifted.map(f64::from)) };
            let (ax, ay) = axis(smat);
            let mut d = default_desc();
            d.m_SrvSize = centred.m_SrvSize;
            let before = desc_to_text(&d);
            let (rc, lines) = logged(&mut d, |d| AO_SetProjection(d, shifted.as_ptr(), layout));
            if !ok {
                assert_eq!(rc, Rc::AO_RETURN_CODE_INVALID_ARGUMENT, "{name}: an axis 5 NDC off");
                assert!(lines.iter().any(|l| l.contains("AO_SetProjection: ") && l.contains("m_ProjectionCenter")), "{name}: {lines:?}");
                assert_eq!(desc_to_text(&d), before, "{name}: a refusal changes nothing");
                continue;
            }
            assert_eq!(rc, Rc::AO_RETURN_CODE_SUCCESS, "{name}: shift ({dx}, {dy}): {lines:?}");
            let c = d.m_ProjectionCenter;
            assert!((c.x as f64 - ax).abs() < 1e-5 && (c.y as f64 - ay).abs() < 1e-5, "{name}: centre ({}, {}) against the axis at ({ax}, {ay})", c.x, c.y);
            // Every other field as for the centred matrix.
            d.m_ProjectionCenter = centred.m_ProjectionCenter;
            assert_eq!(desc_to_text(&d), desc_to_text(&centred), "{name}: a shift changes only the centre");
        }
    }
}

#[test]
fn an_off_centre_frustum_gives_the_ao_of_the_same_pixels_in_a_centred_view() {
    // A tile of a wider centred view is an off-centre frustum: the room at 256 x 144, and its
    // right 192 x 112 tile with m_ProjectionCenter where the wide view's axis lands in the
    // tile. Away from the tile's border (where HDAO's taps and GTAO's steps leave it) the AO
    // of both must agree: within one step for HDAO's fixed taps, within the noise for GTAO
    // (its per-pixel noise follows the tile's pixel coordinates).
    let (_g, mut r) = validated_runner();
    let scene = scenes::render(SceneKind::Room, 256, 144);
    let (w, h, ox, oy, tw, th) = (256usize, 144usize, 64usize, 16usize, 192usize, 112usize);
    let crop = |v: &[f32]| -> Vec<f32> { (0..tw * th).map(|i| v[(oy + i / tw) * w + ox + i % tw]).collect() };
    let crop_n = |v: &[[f32; 4]]| -> Vec<[f32; 4]> { (0..tw * th).map(|i| v[(oy + i / tw) * w + ox + i % tw]).collect() };
    // The tile's view: the same focal length, a narrower view, the axis moved.
    let tan_v = (scene.camera.fov as f64 * 0.5).tan() * th as f64 / h as f64;
    let fov = (2.0 * tan_v.atan()) as f32;
    let aspect = tw as f32 / th as f32;
    // The wide view's centre (w/2, h/2) in the tile's NDC.
    let cx = ((w as f64 / 2.0 - ox as f64) * 2.0 / tw as f64 - 1.0) as f32;
    let cy = ((h as f64 / 2.0 - oy as f64) * 2.0 / th as f64 - 1.0) as f32;
    for technique in ["HDAO", "GTAO"] {
        let mut wide = scene_desc(&r, &scene);
        wide.m_NormalOption = AO_NORMAL_OPTION::AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV as u32;
        wide.m_NormalDecode = AO_NORMAL_DECODE::AO_NORMAL_DECODE_SIGNED as u32;
        wide.m_WorkingPrecision = AO_WORKING_PRECISION::AO_WORKING_PRECISION_FP32 as u32;
        if technique == "GTAO" {
            gtao(&mut wide);
            // Many directions and steps, so that the noise (which follows the pixel
            // coordinates, different in the tile) is small against what a wrong centre does.
            (wide.m_SliceCount, wide.m_StepsPerSlice, wide.m_DenoisePasses) = (12, 16, 3);
        }
        let full = render(&mut r, &wide, &scene.depth, Some(&scene.normals));
        let mut tile = clone(&wide);
        tile.m_SrvSize = AO_UINT2 { x: tw as u32, y: th as u32 };
        tile.m_Camera.m_Fov = fov;
        tile.m_Camera.m_Aspect = aspect;
        tile.m_ProjectionCenter = AO_FLOAT2 { x: cx, y: cy };
        let got = render(&mut r, &tile, &crop(&scene.depth), Some(&crop_n(&scene.normals)));
        let want = crop(&full);
        // Without the centre the tile is a different view: the comparison can fail.
        tile.m_ProjectionCenter = AO_FLOAT2 { x: 0.0, y: 0.0 };
        let wrong = render(&mut r, &tile, &crop(&scene.depth), Some(&crop_n(&scene.normals)));
        let margin = 24;
        let inner = |v: &[f32]| -> Vec<f32> {
            (0..tw * th).filter(|i| { let (x, y) = (i % tw, i / tw); x >= margin && y >= margin && x < tw - margin && y < th - margin }).map(|i| v[i]).collect()
        };
        let (g, wnt, bad) = (inner(&got), inner(&want), inner(&wrong));
        let stats = |a: &[f32], b: &[f32]| {
            let d: Vec<f32> = a.iter().zip(b).map(|(x, y)| (x - y).abs()).collect();
            (d.iter().sum::<f32>() / d.len() as f32 * 255.0, d.iter().cloned().fold(0.0, f32::max) * 255.0)
        };
        let (mean, max) = stats(&g, &wnt);
        let (mean_wrong, max_wrong) = stats(&bad, &wnt);
        let over = |a: &[f32]| a.iter().zip(&wnt).filter(|(x, y)| (*x - *y).abs() > 1.0 / 255.0).count();
        let (n, n_wrong) = (over(&g), over(&bad));
        eprintln!(
            "{technique}: off-centre tile vs the wide view: mean {mean:.3}/255 max {max:.2}/255, {n} px > 1/255; centred tile {mean_wrong:.3}/255 max {max_wrong:.2}/255, {n_wrong} px"
        );
        if technique == "HDAO" {
            // Measured 0/255 (the centred tile: 401 px over 1/255, up to 25/255).
            assert!(max <= 1.0, "HDAO: max {max}/255");
        } else {
            // Measured 0.31/255 (the tile's own noise), the centred tile 1.99/255.
            assert!(mean <= 0.6, "GTAO: mean {mean}/255");
        }
        assert!(n_wrong > 2 * n.max(g.len() / 100), "the centred tile ({n_wrong} px > 1/255) is not worse than the off-centre one ({n})");
    }
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages");
}

static LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());

unsafe extern "C" fn collect(line: *const c_char, _: *mut c_void) {
    // SAFETY: the library passes a NUL-terminated line, valid during the call.
    let line = unsafe { CStr::from_ptr(line) }.to_string_lossy().into_owned();
    LOG.lock().unwrap_or_else(|e| e.into_inner()).push(line);
}

/// Runs `f` with verbose logging on `d` and the lines collected.
fn logged(d: &mut AO_DESC, f: impl FnOnce(&mut AO_DESC) -> Rc) -> (Rc, Vec<String>) {
    let _g = amd_ao::testkit::engine::gpu_lock();
    let verbose = d.m_EnableVerboseLogging;
    d.m_EnableVerboseLogging = true;
    LOG.lock().unwrap_or_else(|e| e.into_inner()).clear();
    assert_eq!(AO_SetLogCallback(Some(collect), std::ptr::null_mut()), Rc::AO_RETURN_CODE_SUCCESS);
    let rc = f(d);
    d.m_EnableVerboseLogging = verbose;
    assert_eq!(AO_SetLogCallback(None, std::ptr::null_mut()), Rc::AO_RETURN_CODE_SUCCESS);
    let lines = std::mem::take(&mut *LOG.lock().unwrap_or_else(|e| e.into_inner()));
    (rc, lines)
}

#[test]
fn what_the_library_cannot_represent_is_refused_with_a_reason() {
    let good = vulkan(CAM);
    let edit = |i: usize, v: f32| {
        let mut m = good;
        m[i] = v;
        m
    };
    let cases: Vec<(&str, [f32; 16], u32, &str)> = vec![
        ("NaN", edit(0, f32::NAN), COL, "NaN"),
        ("all zero", [0.0; 16], COL, "w row is zero"),
        ("not projective (w = z + 1)", edit(15, 1.0), COL, "not a perspective or orthographic"),
        ("skewed x (x depends on y)", edit(4, 0.3), COL, "skewed"),
        ("oblique near plane", edit(2, 0.2), COL, "oblique"),
        ("mirrored x", edit(0, -good[0]), COL, "mirrored"),
        ("zero y scale", edit(5, 0.0), COL, "singular"),
        ("depth constant", { let mut m = edit(14, 0.0); m[10] = 0.5; m }, COL, "singular"),
        ("near behind the camera", { let mut m = good; m[14] = -m[14]; m }, COL, "near plane"),
        ("x translation in a perspective", edit(12, 0.5), COL, "not a camera projection"),
        ("ortho near at 0", glm_ortho(-1.0, 1.0, -1.0, 1.0, 0.0, 10.0), COL | GL, "near plane"),
    ];
    for (name, m, layout, reason) in cases {
        let mut d = default_desc();
        let before = desc_to_text(&d);
        let (rc, lines) = logged(&mut d, |d| AO_SetProjection(d, m.as_ptr(), layout));
        assert_eq!(rc, Rc::AO_RETURN_CODE_INVALID_ARGUMENT, "{name}");
        assert_eq!(lines.len(), 1, "{name}: one line: {lines:?}");
        assert!(lines[0].contains("AO_SetProjection: ") && lines[0].contains(reason), "{name}: {lines:?}");
        assert_eq!(desc_to_text(&d), before, "{name}: a refusal changes nothing");
    }
    let mut d = default_desc();
    assert_eq!(AO_SetProjection(&mut d, good.as_ptr(), 4), Rc::AO_RETURN_CODE_INVALID_ARGUMENT, "layout 4");
    assert_eq!(AO_SetProjection(&mut d, std::ptr::null(), COL), Rc::AO_RETURN_CODE_INVALID_POINTER);
    assert_eq!(AO_SetProjection(std::ptr::null_mut(), good.as_ptr(), COL), Rc::AO_RETURN_CODE_INVALID_POINTER);
}

/// The f32 members of `name`'s struct in the header, in order.
fn header_floats(header: &str, name: &str) -> Vec<(String, bool)> {
    let end = header.find(&format!("}} {name};")).unwrap_or_else(|| panic!("{name} in the header"));
    let start = header[..end].rfind("typedef struct").expect("the struct's start");
    let body = &header[start..end];
    body.lines()
        .filter_map(|l| l.trim().strip_prefix("float ").map(|f| f.trim_end_matches(';')))
        .map(|f| match f.split_once('[') {
            Some((n, _)) => (n.to_string(), true),
            None => (f.to_string(), false),
        })
        .collect()
}

#[test]
fn every_f32_field_is_scaled_or_listed_as_unit_free() {
    // Unit-free: angles, ratios, exponents, fractions (m_Fov is a length when orthographic).
    const UNIT_FREE: &[&str] = &[
        "m_Camera.m_Fov",
        "m_Camera.m_Aspect",
        "m_LinearIntensity[]",
        "m_PowIntensity[]",
        "m_MultiResLayerScale[]",
        "m_FalloffRange",
        "m_GtaoIntensity",
        "m_GtaoPower",
    ];
    let header = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("include/AMD_AO.h")).expect("header");
    let mut fields: Vec<String> = header_floats(&header, "AO_CAMERA").into_iter().map(|(n, _)| format!("m_Camera.{n}")).collect();
    fields.extend(header_floats(&header, "AO_DESC").into_iter().map(|(n, layered)| if layered { format!("{n}[]") } else { n }));
    assert!(fields.len() >= 19, "the header's f32 fields: {fields:?}");
    for ortho in [false, true] {
        // Every f32 field a distinct power-of-two-friendly value; scaled by 4 (exact).
        let mut d = default_desc();
        d.m_Projection = ortho as u32;
        let mut text = String::new();
        for (i, f) in fields.iter().enumerate() {
            let v = 1.5 + i as f32 * 0.25;
            match f.strip_suffix("[]") {
                Some(n) => (0..AO_LAYER_COUNT).for_each(|l| text += &format!("{n}[{l}] = {v}\n")),
                None => text += &format!("{f} = {v}\n"),
            }
        }
        apply_text(&mut d, &text).expect("every header f32 field is in the desc's text form");
        let before = desc_to_text(&d);
        assert_eq!(AO_ScaleLengths(&mut d, 4.0), Rc::AO_RETURN_CODE_SUCCESS);
        let after = desc_to_text(&d);
        for f in &fields {
            let key = |l: usize| f.strip_suffix("[]").map(|n| format!("{n}[{l}] = ")).unwrap_or(format!("{f} = "));
            let value = |t: &str, l| -> f32 {
                let k = key(l);
                let line = t.lines().find(|x| x.starts_with(&k)).unwrap_or_else(|| panic!("{k} in the text"));
                line[k.len()..].parse().expect("an f32")
            };
            let lists = [LENGTH_FIELDS.contains(&f.as_str()), RECIPROCAL_LENGTH_FIELDS.contains(&f.as_str()), UNIT_FREE.contains(&f.as_str())];
            assert_eq!(lists.iter().filter(|&&x| x).count(), 1, "{f} is in exactly one list (lengths, reciprocal lengths, unit-free)");
            let layers = if f.ends_with("[]") { AO_LAYER_COUNT } else { 1 };
            for l in 0..layers {
                let ratio = value(&after, l) / value(&before, l);
                let want = if lists[0] || (ortho && f == "m_Camera.m_Fov") { 4.0 } else if lists[1] { 0.25 } else { 1.0 };
                assert_eq!(ratio, want, "{f}[{l}] (orthographic: {ortho})");
            }
        }
    }
}

#[test]
fn scale_lengths_refuses_bad_factors_and_changes_nothing() {
    for factor in [0.0, -1.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let mut d = default_desc();
        let before = desc_to_text(&d);
        assert_eq!(AO_ScaleLengths(&mut d, factor), Rc::AO_RETURN_CODE_INVALID_ARGUMENT, "factor {factor}");
        assert_eq!(desc_to_text(&d), before);
    }
    // A factor that overflows one field (far 1000 * 1e36) changes none.
    let mut d = default_desc();
    let before = desc_to_text(&d);
    assert_eq!(AO_ScaleLengths(&mut d, 1e36), Rc::AO_RETURN_CODE_INVALID_ARGUMENT);
    assert_eq!(desc_to_text(&d), before);
    assert_eq!(AO_ScaleLengths(std::ptr::null_mut(), 2.0), Rc::AO_RETURN_CODE_INVALID_POINTER);
    // An infinite far plane stays infinite; 100 then 0.01 is back within an ulp.
    let mut d = default_desc();
    d.m_Camera.m_FarPlane = f32::INFINITY;
    assert_eq!(AO_ScaleLengths(&mut d, 100.0), Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!((d.m_Camera.m_FarPlane, d.m_RejectRadius[0], d.m_RecipFadeOutDist[0]), (f32::INFINITY, 80.0, 0.06));
}

fn max_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max)
}

/// One frame of `d` through the host path.
fn render(r: &mut HostRunner, d: &AO_DESC, depth: &[f32], normals: Option<&[[f32; 4]]>) -> Vec<f32> {
    let keep = r.desc.m_pOpaque;
    r.desc = AO_DESC { m_pOpaque: keep, ..clone(d) };
    let mut out = vec![f32::NAN; depth.len()];
    let nptr = normals.map(|n| n.as_ptr() as *const f32).unwrap_or(std::ptr::null());
    check(AO_Resize(&r.desc), "AO_Resize").expect("resize");
    check(AO_RenderHostMemory(&r.desc, depth.as_ptr(), nptr, out.as_mut_ptr()), "AO_RenderHostMemory").expect("render");
    out
}

/// A bitwise copy of a desc (AO_DESC is not Clone: a copy of a live one shares its context,
/// which `render` hands the runner's back to).
fn clone(d: &AO_DESC) -> AO_DESC {
    // SAFETY: AO_DESC is plain data (handles, numbers, raw pointers); nothing is freed twice.
    unsafe { std::ptr::read(d) }
}

/// The runner's device fields on a default desc, sized and set for `scene` with the exact FOV.
fn scene_desc(r: &HostRunner, scene: &Scene) -> AO_DESC {
    let mut d = clone(&r.desc);
    d.m_SrvSize = AO_UINT2 { x: scene.width, y: scene.height };
    d.m_Camera = AO_CAMERA { m_Fov: scene.camera.fov, m_Aspect: scene.camera.aspect, m_NearPlane: scene.camera.near, m_FarPlane: scene.camera.far };
    d.m_FovMode = AO_FOV_MODE::AO_FOV_MODE_EXACT as u32;
    d
}

fn gtao(d: &mut AO_DESC) {
    amd_ao::testkit::runner::set_gtao(d, &default_gtao());
}

#[test]
fn a_centimetre_scene_after_scale_lengths_100_renders_as_the_metre_one() {
    let (_g, mut r) = validated_runner();
    // The depth buffer of a scene and of the same scene in centimetres (near and far times
    // 100) is the same: d = Q (1 - n / z) is invariant under one scale of z, n and far.
    let scene = scenes::render(SceneKind::Room, 192, 108);
    for technique in ["HDAO", "GTAO"] {
        let mut m = scene_desc(&r, &scene);
        // fp32 positions: AMD's fp16 xy rounds x and 100·x differently (100 is no power of
        // two), which moves a few taps across the accept radius (up to 5/255 here).
        m.m_WorkingPrecision = AO_WORKING_PRECISION::AO_WORKING_PRECISION_FP32 as u32;
        if technique == "GTAO" {
            gtao(&mut m);
        }
        let metres = render(&mut r, &m, &scene.depth, None);
        let mut cm = clone(&m);
        assert_eq!(AO_ScaleLengths(&mut cm, 100.0), Rc::AO_RETURN_CODE_SUCCESS);
        assert_eq!(cm.m_Camera.m_NearPlane, 10.0);
        let centimetres = render(&mut r, &cm, &scene.depth, None);
        let occluded = metres.iter().filter(|&&v| v < 0.9).count();
        assert!(occluded > metres.len() / 50, "{technique}: the scene has occlusion ({occluded} px)");
        let diff = max_diff(&metres, &centimetres);
        let over = metres.iter().zip(&centimetres).filter(|(a, b)| (*a - *b).abs() > 1.0 / 255.0).count();
        eprintln!("{technique}: metres vs centimetres: max |diff| {:.2}/255, {over} of {} px above 1/255", diff * 255.0, metres.len());
        assert!(diff <= 1.01 / 255.0, "{technique}: metres vs centimetres differ by {diff} ({over} px above 1/255)");
        // Without the call the centimetre scene is wrong, so the comparison can fail.
        let mut unscaled = clone(&cm);
        unscaled.m_RejectRadius = m.m_RejectRadius;
        unscaled.m_WorldRadius = m.m_WorldRadius;
        unscaled.m_ViewDistanceDiscard = m.m_ViewDistanceDiscard;
        unscaled.m_ViewDistanceFade = m.m_ViewDistanceFade;
        assert!(max_diff(&metres, &render(&mut r, &unscaled, &scene.depth, None)) > 0.1, "{technique}: unscaled differs");
    }
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages");
}

/// GTAO is scale invariant over x1e-3..1e3: the same depth buffer with every length of the
/// desc scaled by `AO_ScaleLengths` (near and far too, so the depth stays the same) gives the
/// same AO within 1/255 (one R8 step), at both resolutions, with normals from depth and given.
/// Measured on lavapipe: every one of the 32 cases within 1/255. f32 positions round x and k x
/// differently unless k is a power of two, so a discrete decision (the pixel a step lands on, a
/// sample exactly at the radius) could flip on another device: that is what would break this.
#[test]
fn gtao_is_scale_invariant_from_a_thousandth_to_a_thousand() {
    let (_g, mut r) = validated_runner();
    let scene = scenes::render(SceneKind::Room, 192, 108);
    let mut worst = (0.0f32, 0usize);
    for resolution in [amd_ao::settings::GtaoResolution::Full, amd_ao::settings::GtaoResolution::Half] {
        for normals in [false, true] {
            let mut m = scene_desc(&r, &scene);
            let mut g = default_gtao();
            g.resolution = resolution;
            amd_ao::testkit::runner::set_gtao(&mut m, &g);
            m.m_NormalOption = normals as u32;
            m.m_NormalDecode = AO_NORMAL_DECODE::AO_NORMAL_DECODE_SIGNED as u32;
            let n = normals.then_some(scene.normals.as_slice());
            let unit = render(&mut r, &m, &scene.depth, n);
            let occluded = unit.iter().filter(|&&v| v < 0.9).count();
            assert!(occluded > unit.len() / 50, "the scene has occlusion ({occluded} px)");
            for factor in [1e-3f32, 1e-2, 0.1, 0.37, 3.0, 10.0, 100.0, 1e3] {
                let mut k = clone(&m);
                assert_eq!(AO_ScaleLengths(&mut k, factor), Rc::AO_RETURN_CODE_SUCCESS);
                let scaled = render(&mut r, &k, &scene.depth, n);
                let diff = max_diff(&unit, &scaled);
                let over = unit.iter().zip(&scaled).filter(|(a, b)| (*a - *b).abs() > 1.0 / 255.0).count();
                eprintln!("{resolution:?}, normals {normals}, x{factor}: max |diff| {:.2}/255, {over} of {} px above 1/255", diff * 255.0, unit.len());
                assert!(diff <= 1.01 / 255.0, "x{factor}: max {:.2}/255, {over} px above 1/255", diff * 255.0);
                worst = (worst.0.max(diff), worst.1.max(over));
            }
        }
    }
    eprintln!("worst: {:.2}/255, {} px above 1/255", worst.0 * 255.0, worst.1);
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages");
}

/// The room as a right-handed (-z forward) Vulkan engine renders it with `matrix`: the depth
/// of each pixel's view z through the matrix, normals with z negated, rows flipped when the
/// matrix puts the bottom of the view at row 0.
fn engine_inputs(scene: &Scene, matrix: &[f32; 16], layout: u32, bottom_up: bool) -> (Vec<f32>, Vec<[f32; 4]>) {
    let k = RefCamera::new(&scene.camera, FovMode::Exact);
    let (w, h) = (scene.width as usize, scene.height as usize);
    let mut depth = vec![0.0; w * h];
    let mut normals = vec![[0.0; 4]; w * h];
    for y in 0..h {
        let src = if bottom_up { h - 1 - y } else { y };
        for x in 0..w {
            let (d, n) = (scene.depth[src * w + x], scene.normals[src * w + x]);
            let i = y * w + x;
            depth[i] = if d >= 1.0 { 1.0 } else { depth_of(matrix, layout, true, k.view_z(d)).min(0.999_999_94) };
            normals[i] = [n[0], n[1], -n[2], n[3]];
        }
    }
    (depth, normals)
}

#[test]
fn a_gl_style_engine_path_gives_the_left_handed_reference_scene_s_ao() {
    let (_g, mut r) = validated_runner();
    let scene = scenes::render(SceneKind::Room, 192, 108);
    let c = Cam { fov: scene.camera.fov, aspect: scene.camera.aspect, near: scene.camera.near, far: scene.camera.far };
    // The Vulkan engine: glm's _ZO matrix with y flipped, a y-down (standard) viewport, so row
    // 0 is the top; right-handed view-space normals.
    let m = vulkan(c);
    let (depth, rh_normals) = engine_inputs(&scene, &m, COL, false);
    for technique in ["HDAO", "GTAO"] {
        let mut lh = scene_desc(&r, &scene);
        lh.m_NormalOption = AO_NORMAL_OPTION::AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV as u32;
        lh.m_NormalDecode = AO_NORMAL_DECODE::AO_NORMAL_DECODE_SIGNED as u32;
        if technique == "GTAO" {
            gtao(&mut lh);
        }
        let reference = render(&mut r, &lh, &scene.depth, Some(&scene.normals));
        let mut engine = clone(&lh);
        assert_eq!(AO_SetProjection(&mut engine, m.as_ptr(), COL), Rc::AO_RETURN_CODE_SUCCESS);
        assert_eq!(engine.m_NormalSpace, AO_NORMAL_SPACE::AO_NORMAL_SPACE_RIGHT_HANDED_Z_BACKWARD as u32);
        assert_eq!(engine.m_ImageYDirection, AO_IMAGE_Y::AO_IMAGE_Y_TOP_DOWN as u32);
        let got = render(&mut r, &engine, &depth, Some(&rh_normals));
        let diff = max_diff(&reference, &got);
        assert!(diff <= 1.0 / 255.0, "{technique}: the GL-style engine path differs by {diff}");
        // The same normals read as left-handed are wrong, so the comparison can fail.
        engine.m_NormalSpace = AO_NORMAL_SPACE::AO_NORMAL_SPACE_LEFT_HANDED_Z_FORWARD as u32;
        let wrong = max_diff(&reference, &render(&mut r, &engine, &depth, Some(&rh_normals)));
        assert!(wrong > 0.05, "{technique}: right-handed normals read as left-handed differ by only {wrong}");
    }
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages");
}

#[test]
fn a_bottom_up_image_puts_every_pixel_at_its_mirrored_position() {
    // GL's window origin: glm's GL matrix (y up, row 0 at the bottom). HDAO with normals
    // against the CPU reference given the same rows with the mirrored camera (tan_v negated):
    // the positions are exact; the tap pattern stays in image space.
    let (_g, mut r) = validated_runner();
    let scene = scenes::render(SceneKind::Room, 160, 96);
    let c = Cam { fov: scene.camera.fov, aspect: scene.camera.aspect, near: scene.camera.near, far: scene.camera.far };
    let m = glm_perspective(c, false);
    let (depth, rh_normals) = engine_inputs(&scene, &m, COL | GL, true);
    let mut d = scene_desc(&r, &scene);
    d.m_NormalOption = AO_NORMAL_OPTION::AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV as u32;
    d.m_NormalDecode = AO_NORMAL_DECODE::AO_NORMAL_DECODE_SIGNED as u32;
    d.m_WorkingPrecision = AO_WORKING_PRECISION::AO_WORKING_PRECISION_FP32 as u32;
    assert_eq!(AO_SetProjection(&mut d, m.as_ptr(), COL | GL), Rc::AO_RETURN_CODE_SUCCESS);
    assert_eq!(d.m_ImageYDirection, AO_IMAGE_Y::AO_IMAGE_Y_BOTTOM_UP as u32);
    let got = render(&mut r, &d, &depth, Some(&rh_normals));
    let s = Settings::from_desc(&d).expect("valid");
    let mut camera = RefCamera::new(&s.camera, FovMode::Exact);
    camera.tan_half_fov_v = -camera.tan_half_fov_v;
    let input = RefInput {
        width: scene.width,
        height: scene.height,
        depth: &depth,
        normals: Some(&rh_normals),
        camera,
        decode: NormalDecode::Signed,
        normal_space: NormalSpace::RightHanded,
        params: s.layers[0],
        precision: Precision::GpuFp32,
        taps: TapKind::Fixed,
    };
    let want = output_pass(&hdao_layer(&input), s.layers[0].pow_intensity);
    let bad = got.iter().zip(&want).filter(|(g, w)| **g < w.lo - 1.0 / 255.0 || **g > w.hi + 1.0 / 255.0).count();
    assert_eq!(bad, 0, "pixels beyond the reference's interval ± 1/255");
    // The image is the room upside down, not an unoccluded one.
    assert!(got.iter().filter(|&&v| v < 0.9).count() > got.len() / 50);
    // GTAO: the bottom-up rows give the AO of the same rows top-down, mirrored; only the
    // per-pixel noise (a function of the row) differs, so the bound is on the mean and the
    // 99th percentile, and the image is not a white one (the radius test takes |tan_v|).
    gtao(&mut d);
    let up = render(&mut r, &d, &depth, Some(&rh_normals));
    let (w, h) = (scene.width as usize, scene.height as usize);
    let flip = |v: &[f32]| -> Vec<f32> { (0..w * h).map(|i| v[(h - 1 - i / w) * w + i % w]).collect() };
    let flip_n = |v: &[[f32; 4]]| -> Vec<[f32; 4]> { (0..w * h).map(|i| v[(h - 1 - i / w) * w + i % w]).collect() };
    d.m_ImageYDirection = AO_IMAGE_Y::AO_IMAGE_Y_TOP_DOWN as u32;
    let down = render(&mut r, &d, &flip(&depth), Some(&flip_n(&rh_normals)));
    let mut diffs: Vec<f32> = flip(&up).iter().zip(&down).map(|(a, b)| (a - b).abs()).collect();
    let mean = diffs.iter().sum::<f32>() / diffs.len() as f32;
    diffs.sort_by(f32::total_cmp);
    let p99 = diffs[diffs.len() * 99 / 100];
    // Measured at 160x96: mean 2.3/255, p99 16/255 (the noise). With the given normals, a y
    // that does not follow the rows makes them disagree with the positions.
    assert!(mean <= 3.0 / 255.0 && p99 <= 20.0 / 255.0, "GTAO bottom-up vs top-down: mean {} p99 {} (/255)", mean * 255.0, p99 * 255.0);
    let avg = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    assert!((avg(&up) - avg(&down)).abs() <= 1.0 / 255.0, "GTAO bottom-up is lighter or darker than top-down");
    assert!(up.iter().filter(|&&v| v < 0.9).count() > up.len() / 50, "GTAO bottom-up is nearly white");
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages");
}

#[test]
fn gtao_with_right_handed_normals_matches_its_cpu_reference() {
    use amd_ao::testkit::gtao_ref::{gtao as gtao_reference, GtaoInput};
    let (_g, mut r) = validated_runner();
    let scene = scenes::render(SceneKind::Room, 160, 96);
    let c = Cam { fov: scene.camera.fov, aspect: scene.camera.aspect, near: scene.camera.near, far: scene.camera.far };
    let m = vulkan(c);
    let (depth, rh_normals) = engine_inputs(&scene, &m, COL, false);
    let mut d = scene_desc(&r, &scene);
    d.m_NormalOption = AO_NORMAL_OPTION::AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV as u32;
    d.m_NormalDecode = AO_NORMAL_DECODE::AO_NORMAL_DECODE_SIGNED as u32;
    gtao(&mut d);
    assert_eq!(AO_SetProjection(&mut d, m.as_ptr(), COL), Rc::AO_RETURN_CODE_SUCCESS);
    let got = render(&mut r, &d, &depth, Some(&rh_normals));
    let s = Settings::from_desc(&d).expect("valid");
    let want = gtao_reference(&GtaoInput {
        width: scene.width,
        height: scene.height,
        depth: &depth,
        normals: Some(&rh_normals),
        decode: NormalDecode::Signed,
        normal_space: NormalSpace::RightHanded,
        camera: s.camera,
        fov_mode: s.fov_mode,
        reversed: false,
        ortho: false,
        params: s.gtao,
        fade: s.layers[0].view_distance_fade,
        discard: s.layers[0].view_distance_discard,
        center: [0.0, 0.0],
    });
    // The tolerances of tests/gtao.rs: at most 1 % of pixels beyond 2/255, mean <= 0.35/255.
    let diffs: Vec<f64> = got.iter().zip(&want).map(|(&g, &w)| (g as f64 - w).abs()).collect();
    let beyond = diffs.iter().filter(|&&x| x > 2.0 / 255.0).count();
    let mean = diffs.iter().sum::<f64>() / diffs.len() as f64;
    assert!(want.iter().filter(|&&w| w < 0.9).count() > want.len() / 50, "the reference has occlusion");
    assert!(beyond * 100 <= got.len() && mean <= 0.35 / 255.0, "{beyond} px beyond 2/255, mean {:.3}/255", mean * 255.0);
    assert_eq!(AO_GetValidationMessageCount(), 0, "validation messages");
}
