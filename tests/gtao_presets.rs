//! AO_ApplyPreset's GTAO presets: each switches to GTAO with its table row (thickness relative
//! to the desc's radius), validates, leaves every other field (HDAO's, the radius, the frame
//! index) as it is, refuses a desc without a usable radius without writing; the HDAO presets
//! still set what they set before and leave the technique alone. On the GPU, on the scenes the
//! tuner holds out, every GTAO preset beats the all-white and constant-mean images.

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::ffi::serialize::desc_to_text;
use amd_ao::presets::GTAO_TUNED;
use amd_ao::testkit::gt::{self, Target};
use amd_ao::testkit::runner::HostRunner;
use amd_ao::testkit::tradeoff::HELD_OUT;

type Rc = AO_RETURN_CODE;
const GTAO_PRESETS: [AO_PRESET; 4] =
    [AO_PRESET::AO_PRESET_GTAO_LOW, AO_PRESET::AO_PRESET_GTAO_MEDIUM, AO_PRESET::AO_PRESET_GTAO_HIGH, AO_PRESET::AO_PRESET_GTAO_ULTRA];

/// The desc's text without the lines whose field name starts with one of `owned`.
fn others(d: &AO_DESC, owned: &[&str]) -> Vec<String> {
    desc_to_text(d).lines().filter(|l| !owned.iter().any(|o| l.starts_with(&format!("{o} ")))).map(String::from).collect()
}

const GTAO_OWNED: [&str; 9] = [
    "m_Technique",
    "m_SliceCount",
    "m_StepsPerSlice",
    "m_Thickness",
    "m_FalloffRange",
    "m_GtaoIntensity",
    "m_GtaoPower",
    "m_DenoisePasses",
    "m_GtaoResolution",
];

#[test]
fn gtao_presets_set_the_gtao_fields_only() {
    let def = amd_ao::settings::default_desc();
    let mut d = amd_ao::settings::default_desc();
    d.m_SrvSize = AO_UINT2 { x: 640, y: 360 };
    d.m_WorldRadius = 2.5;
    d.m_FrameIndex = 7;
    d.m_FalloffRange = 0.4;
    d.m_GtaoPower = 3.0;
    d.m_RejectRadius[0] = 0.123;
    let before = others(&d, &GTAO_OWNED);
    for (preset, &(slices, steps, thickness, denoise, resolution)) in GTAO_PRESETS.iter().zip(&GTAO_TUNED) {
        assert_eq!(AO_ApplyPreset(&mut d, *preset as u32), Rc::AO_RETURN_CODE_SUCCESS);
        assert_eq!(d.m_Technique, AO_TECHNIQUE::AO_TECHNIQUE_GTAO as u32, "{preset:?}");
        assert_eq!((d.m_SliceCount, d.m_StepsPerSlice, d.m_DenoisePasses), (slices, steps, denoise), "{preset:?}");
        assert_eq!(d.m_Thickness, thickness * 2.5, "{preset:?}: thickness relative to the radius");
        assert_eq!(d.m_GtaoResolution, resolution.raw(), "{preset:?}");
        assert_eq!((d.m_FalloffRange, d.m_GtaoIntensity, d.m_GtaoPower), (def.m_FalloffRange, def.m_GtaoIntensity, def.m_GtaoPower));
        let s = amd_ao::settings::Settings::from_desc(&d).unwrap_or_else(|e| panic!("{preset:?} does not validate: {e}"));
        assert!(s.config.gtao);
        assert_eq!(others(&d, &GTAO_OWNED), before, "{preset:?} changed a field it does not own");
    }
    // Cheaper presets first: slices × steps grows.
    assert!(GTAO_TUNED.windows(2).all(|w| w[0].0 * w[0].1 <= w[1].0 * w[1].1), "{GTAO_TUNED:?}");
    // Without a usable radius the thickness cannot be set: refused, nothing written.
    for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        let mut e = amd_ao::settings::default_desc();
        e.m_WorldRadius = bad;
        let text = desc_to_text(&e);
        assert_eq!(AO_ApplyPreset(&mut e, AO_PRESET::AO_PRESET_GTAO_LOW as u32), Rc::AO_RETURN_CODE_INVALID_ARGUMENT, "radius {bad}");
        assert_eq!(desc_to_text(&e), text, "radius {bad}");
    }
    assert_eq!(AO_ApplyPreset(&mut d, AO_PRESET::AO_PRESET_GTAO_ULTRA as u32 + 1), Rc::AO_RETURN_CODE_INVALID_ARGUMENT);
}

#[test]
fn hdao_presets_are_unchanged_and_keep_the_technique() {
    for (preset, valleys) in [(AO_PRESET::AO_PRESET_LOW, 8u32), (AO_PRESET::AO_PRESET_MEDIUM, 16), (AO_PRESET::AO_PRESET_HIGH, 24), (AO_PRESET::AO_PRESET_ULTRA, 32)] {
        let mut d = amd_ao::settings::default_desc();
        assert_eq!(AO_ApplyPreset(&mut d, AO_PRESET::AO_PRESET_GTAO_HIGH as u32), Rc::AO_RETURN_CODE_SUCCESS);
        let gtao = others(&d, &["m_SampleCount[0]", "m_RejectRadius[0]", "m_AcceptRadius[0]", "m_RecipFadeOutDist[0]", "m_LinearIntensity[0]", "m_PowIntensity[0]", "m_FovMode"]);
        assert_eq!(AO_ApplyPreset(&mut d, preset as u32), Rc::AO_RETURN_CODE_SUCCESS);
        let t = amd_ao::presets::tuned_values(valleys).expect("an HDAO preset");
        assert_eq!((d.m_SampleCount[0] + 1) * 8, valleys);
        assert_eq!([d.m_RejectRadius[0], d.m_AcceptRadius[0], d.m_RecipFadeOutDist[0], d.m_LinearIntensity[0], d.m_PowIntensity[0]], t, "{preset:?}");
        assert_eq!(d.m_Technique, AO_TECHNIQUE::AO_TECHNIQUE_GTAO as u32, "{preset:?} left the technique as it was");
        assert_eq!(others(&d, &["m_SampleCount[0]", "m_RejectRadius[0]", "m_AcceptRadius[0]", "m_RecipFadeOutDist[0]", "m_LinearIntensity[0]", "m_PowIntensity[0]", "m_FovMode"]), gtao);
    }
    // The HDAO table as it was before the GTAO presets (src/presets.rs at their addition).
    assert_eq!(amd_ao::presets::tuned_values(16), Some([1.4254379, 1e-5, 0.75, 0.73443216, 2.0885475]));
}

#[test]
fn gtao_presets_beat_the_baselines_on_the_held_out_scenes() {
    let mut r = HostRunner::new(true).expect("init");
    let mut report = Vec::new();
    for &kind in HELD_OUT.iter() {
        let truth = gt::ground_truth(kind, 480, 270, gt::DEFAULT_SPP);
        let (white, mean) = truth.baselines(Target::Visibility);
        for preset in GTAO_PRESETS {
            let ao = r
                .gtao_of(&truth, true, |g| {
                    let mut d = amd_ao::settings::default_desc();
                    d.m_WorldRadius = g.radius;
                    assert_eq!(AO_ApplyPreset(&mut d, preset as u32), Rc::AO_RETURN_CODE_SUCCESS);
                    *g = amd_ao::settings::GtaoParams::from_desc(&d).expect("valid");
                })
                .expect("GTAO frame");
            let p = truth.evaluate(&ao, Target::Visibility).psnr;
            report.push(format!("{} {preset:?}: {p:.2} dB (white {:.2}, mean {:.2})", kind.name(), white.psnr, mean.psnr));
            assert!(p > white.psnr + 1.0 && p > mean.psnr + 1.0, "{report:#?}");
        }
    }
    eprintln!("{}", report.join("\n"));
    assert_eq!(AO_GetValidationMessageCount(), 0);
}
