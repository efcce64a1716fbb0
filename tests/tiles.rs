//! Tile classification: the AO pass runs (vkCmdDispatchIndirect) only over the 32×32
//! tiles that hold a pixel needing AO: not sky, not beyond m_ViewDistanceDiscard. The listed
//! count read back from the GPU must equal the count computed here from the depth, for the
//! fused kernel, the de-interleaved slices read from the engine's depth, and pre-processed
//! slices; the skipped tiles must still read exactly 1, and the whole output must still match
//! the CPU reference (max ≤ 2/255, mean ≤ 0.5/255 outside the tie intervals).

use amd_ao::context::Context;
use amd_ao::hdao::{FovMode, NormalDecode};
use amd_ao::testkit::metrics::compare_to_range;
use amd_ao::testkit::pipeline::{self, default_layer, LayerGeom, PipelineInput, Upsample};
use amd_ao::testkit::reference::{self, Precision, RefCamera, TapKind};
use amd_ao::testkit::runner::{HostRunner, RandomSource};
use amd_ao::testkit::scenes::{self, Scene, SceneKind};
use std::sync::Mutex;

static GPU: Mutex<()> = Mutex::new(());

/// The room with its top `sky_rows` rows turned to sky (depth 1).
fn with_sky(w: u32, h: u32, sky_rows: u32) -> Scene {
    let mut s = scenes::render(SceneKind::Room, w, h);
    for y in 0..sky_rows.min(h) {
        for x in 0..w {
            let i = (y * w + x) as usize;
            s.depth[i] = 1.0;
            s.normals[i] = [0.0; 4];
        }
    }
    s
}

/// Tiles with a pixel that needs AO, as the AO pass's early-out decides it (depth only, so z
/// is the f32 linearised depth of the source texel, as on the GPU).
fn expected_tiles(s: &Scene, g: &LayerGeom, discard: f32) -> (u32, u32) {
    let cam = RefCamera::new(&s.camera, FovMode::Amd);
    let needs = |p: [u32; 2]| {
        let [sx, sy] = g.src(p);
        let d = s.depth[(sy * s.width + sx) as usize];
        let z = cam.q_times_near / (cam.q - reference::sanitize_depth(d));
        !(reference::is_sky(d) || z > discard)
    };
    let f = g.factor;
    let fused = g.scale == 1.0 && f == 1;
    let (tw, th, slices) = if fused {
        (g.width.div_ceil(32), g.height.div_ceil(32), 1)
    } else {
        (g.slice_width.div_ceil(32), g.slice_height.div_ceil(32), f * f)
    };
    let mut listed = 0;
    for s_i in 0..slices {
        let (lx, ly) = (s_i % f, s_i / f);
        for ty in 0..th {
            for tx in 0..tw {
                let mut any = false;
                for y in 0..32 {
                    for x in 0..32 {
                        let (cx, cy) = (tx * 32 + x, ty * 32 + y);
                        let p = if fused { [cx, cy] } else { [cx * f + lx, cy * f + ly] };
                        let inside = if fused {
                            cx < g.width && cy < g.height
                        } else {
                            cx < g.slice_width && cy < g.slice_height && p[0] < g.scaled_width && p[1] < g.scaled_height
                        };
                        any |= inside && needs(p);
                    }
                }
                listed += any as u32;
            }
        }
    }
    (listed, tw * th * slices)
}

#[test]
fn only_tiles_with_work_are_dispatched() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    let mut r = HostRunner::new(true).expect("init");
    let (w, h) = (333, 197);
    let mut report = Vec::new();
    for (f, scale, blur) in [(1u32, 1.0f32, None), (4, 1.0, None), (2, 0.5, None), (8, 1.0, None), (1, 1.0, Some(4)), (4, 1.0, Some(16))] {
        for (sky_rows, discard) in [(0, 100.0f32), (99, 100.0), (180, 100.0), (197, 100.0), (0, 6.0)] {
            let scene = with_sky(w, h, sky_rows);
            let mut layer = default_layer(scale, f, 8, TapKind::Fixed, false);
            layer.blur_radius = blur;
            layer.params.view_distance_discard = discard;
            layer.params.view_distance_fade = discard * 0.5;
            let layers = vec![Some(layer), None, None];
            r.configure_pipeline(&scene, &layers, RandomSource::Cb, false, Upsample::Point);
            let (out, _) = r.run_desc(&scene).expect("frame");
            // SAFETY: m_pOpaque is the context AO_Initialize made; this test owns it.
            let ctx = unsafe { &mut *(r.desc.m_pOpaque as *mut Context) };
            let stages = ctx.read_stages().expect("stages");
            let g = LayerGeom::new(w, h, scale, f);
            let (want, total) = expected_tiles(&scene, &g, discard);
            let got = stages.tiles.first().copied().expect("one layer's tiles");
            let what = format!("F{f} scale {scale} blur {blur:?}, {sky_rows} sky rows, discard {discard}");
            report.push(format!("{what}: {} of {} tiles listed", got.1, got.2));
            if blur.is_some() {
                // The blur runs on the 16x16 blocks whose 48x48 neighbourhood holds a texel < 1.
                let ao = stages.get(amd_ao::context::StageKind::Full, 0).expect("layer 0's AO");
                let (bx, by) = (w.div_ceil(16), h.div_ceil(16));
                let mut want_blocks = 0;
                for by_i in 0..by {
                    for bx_i in 0..bx {
                        let mut any = false;
                        for y in (by_i * 16).saturating_sub(16)..((by_i + 2) * 16).min(h) {
                            for x in (bx_i * 16).saturating_sub(16)..((bx_i + 2) * 16).min(w) {
                                any |= ao[(y * w + x) as usize] < 1.0;
                            }
                        }
                        want_blocks += any as u32;
                    }
                }
                let b = stages.tiles.iter().find(|t| t.0 == 100).copied().expect("the blur's blocks");
                report.push(format!("{what}: {} of {} blur blocks listed", b.1, b.2));
                assert_eq!((b.1, b.2), (want_blocks, bx * by), "{what}: listed blur blocks");
            }
            assert_eq!((got.1, got.2), (want, total), "{what}: listed tiles");
            let reference = pipeline::pipeline(&PipelineInput {
                width: w,
                height: h,
                depth: &scene.depth,
                normals: None,
                camera: RefCamera::new(&scene.camera, FovMode::Amd),
                decode: NormalDecode::Signed,
                layers,
                upsample: Upsample::Point,
                precision: Precision::Gpu,
            });
            let st = compare_to_range(&out, &reference.output);
            assert!(st.max_abs <= 2.0 / 255.0 && st.mean_abs <= 0.5 / 255.0, "{what}: {st}");
            if sky_rows == h {
                assert!(out.iter().all(|&v| v == 1.0), "{what}: an all-sky frame is exactly 1");
            }
        }
    }
    for l in &report {
        eprintln!("{l}");
    }
    assert_eq!(amd_ao::ffi::api::AO_GetValidationMessageCount(), 0);
}
