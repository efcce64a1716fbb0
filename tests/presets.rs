//! AO_ApplyPreset: each preset sets exactly layer 0's sample count and parameters and the FOV
//! mode, refuses unknown values, and the tuned presets beat AMD's defaults, the all-white image
//! and the constant-mean image against ray-traced ground truth on the scene the tuner held out
//! (stairs), depth only.

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::ffi::serialize::desc_to_text;
use amd_ao::testkit::gt::{self, GtKind, Target};
use amd_ao::testkit::runner::HostRunner;
use std::sync::Mutex;

static GPU: Mutex<()> = Mutex::new(());
type Rc = AO_RETURN_CODE;

/// The desc's text without the fields a preset owns.
fn others(d: &AO_DESC) -> Vec<String> {
    let owned = ["m_SampleCount[0]", "m_RejectRadius[0]", "m_AcceptRadius[0]", "m_RecipFadeOutDist[0]", "m_LinearIntensity[0]", "m_PowIntensity[0]", "m_FovMode"];
    desc_to_text(d).lines().filter(|l| !owned.iter().any(|o| l.starts_with(&format!("{o} ")))).map(String::from).collect()
}

#[test]
fn presets_set_layer_zero_only() {
    let mut d = amd_ao::settings::default_desc();
    d.m_SrvSize = AO_UINT2 { x: 640, y: 360 };
    d.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_DEINTERLEAVE_2 as i32;
    let before = others(&d);
    for (preset, valleys) in [(AO_PRESET::AO_PRESET_LOW, 8), (AO_PRESET::AO_PRESET_MEDIUM, 16), (AO_PRESET::AO_PRESET_HIGH, 24), (AO_PRESET::AO_PRESET_ULTRA, 32)] {
        assert_eq!(AO_ApplyPreset(&mut d, preset as u32), Rc::AO_RETURN_CODE_SUCCESS);
        assert_eq!((d.m_SampleCount[0] + 1) * 8, valleys, "{preset:?}");
        assert_eq!(d.m_FovMode, AO_FOV_MODE::AO_FOV_MODE_EXACT as u32);
        assert!(amd_ao::settings::Settings::from_desc(&d).is_ok(), "{preset:?} validates");
        assert_eq!(others(&d), before, "{preset:?} changed a field it does not own");
    }
    assert_eq!(AO_ApplyPreset(&mut d, AO_PRESET::AO_PRESET_AMD_DEFAULT as u32), Rc::AO_RETURN_CODE_SUCCESS);
    let mut def = amd_ao::settings::default_desc();
    def.m_SrvSize = d.m_SrvSize;
    def.m_LayerProcess[1] = d.m_LayerProcess[1];
    assert_eq!(desc_to_text(&d), desc_to_text(&def), "AMD_DEFAULT restores AO_GetDefaultDesc's values");
    assert_eq!(AO_ApplyPreset(&mut d, AO_PRESET::AO_PRESET_GTAO_ULTRA as u32 + 1), Rc::AO_RETURN_CODE_INVALID_ARGUMENT);
    assert_eq!(AO_ApplyPreset(std::ptr::null_mut(), 1), Rc::AO_RETURN_CODE_INVALID_POINTER);
    assert_eq!(desc_to_text(&d), desc_to_text(&def), "a refused preset changes nothing");
}

#[test]
fn tuned_presets_beat_amd_defaults_on_the_held_out_scene() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    let truth = gt::ground_truth(GtKind::Stairs, 480, 270, gt::DEFAULT_SPP);
    let scene = truth.scene();
    let mut r = HostRunner::new(true).expect("init");
    let mut psnr = |preset: AO_PRESET| {
        let mut cfg = truth.run_config(8);
        cfg.normals = None;
        r.configure(&scene, &cfg);
        assert_eq!(AO_ApplyPreset(&mut r.desc, preset as u32), Rc::AO_RETURN_CODE_SUCCESS);
        let mut out = vec![0.0f32; scene.depth.len()];
        assert_eq!(AO_RenderHostMemory(&r.desc, scene.depth.as_ptr(), std::ptr::null(), out.as_mut_ptr()), Rc::AO_RETURN_CODE_SUCCESS);
        truth.evaluate(&out, Target::Visibility).psnr
    };
    let (white, flat) = truth.baselines(Target::Visibility);
    let default = psnr(AO_PRESET::AO_PRESET_AMD_DEFAULT);
    // AMD's defaults beat no AO at all but not the constant mean (15.79 dB against 15.84 dB):
    // only the white margin is theirs to meet.
    assert!(default > white.psnr + DEFAULT_WHITE_MARGIN_DB, "AMD default {default:.2} dB, all white {:.2} dB", white.psnr);
    let mut report = vec![
        format!("all white: {:.2} dB, constant mean: {:.2} dB", white.psnr, flat.psnr),
        format!("AMD default: {default:.2} dB"),
    ];
    for preset in [AO_PRESET::AO_PRESET_LOW, AO_PRESET::AO_PRESET_MEDIUM, AO_PRESET::AO_PRESET_HIGH, AO_PRESET::AO_PRESET_ULTRA] {
        let p = psnr(preset);
        report.push(format!("{preset:?}: {p:.2} dB"));
        assert!(p > default + 0.3, "{preset:?}: {p:.2} dB against AMD's {default:.2} dB on stairs\n{report:?}");
        assert!(p > white.psnr + PRESET_WHITE_MARGIN_DB, "{preset:?}: {p:.2} dB, all white {:.2} dB\n{report:?}", white.psnr);
        assert!(p > flat.psnr + PRESET_MEAN_MARGIN_DB, "{preset:?}: {p:.2} dB, constant mean {:.2} dB\n{report:?}", flat.psnr);
    }
    eprintln!("{}", report.join("\n"));
    assert_eq!(AO_GetValidationMessageCount(), 0);
}

/// Margins over the images that know nothing of where the occlusion is, on stairs 480×270 at
/// 256 spp (lavapipe): all white scores 14.44 dB, the truth's mean everywhere 15.84 dB, AMD's
/// defaults 15.79 dB, the tuned presets 16.61 (LOW) to 16.95 dB (MEDIUM).
const PRESET_WHITE_MARGIN_DB: f64 = 1.5;
const PRESET_MEAN_MARGIN_DB: f64 = 0.5;
const DEFAULT_WHITE_MARGIN_DB: f64 = 1.0;
