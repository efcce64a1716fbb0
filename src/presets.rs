//! AO_ApplyPreset's parameter sets. AMD_DEFAULT is the one source of defaults
//! (`settings::default_desc`); LOW..ULTRA were found by `examples/tune.rs` (XeGTAO's narrowing
//! grid search of layer 0's reject radius, accept radius, recip fade-out distance, linear
//! intensity and pow intensity, minimising the mean MSE against the ray-traced visibility of
//! five scenes at 480x270 with a sixth held out; docs/tradeoff/tune.md has the before/after PSNR
//! of every scene). They set the exact FOV (the positions the tuning saw) and leave layers 1
//! and 2, the size, the camera, the normal option, the technique and every handle as they are.
//! GTAO_LOW..GTAO_ULTRA switch to GTAO with the slice and step counts and the thickness (relative
//! to the radius) of points on the time-vs-PSNR front of `examples/tune.rs --gtao`, which prints
//! [`GTAO_TUNED`] in this form.

use crate::error::{AoError, AoResult};
use crate::ffi::desc::*;
use crate::settings::GtaoResolution;

/// (valleys, reject radius, accept radius, recip fade-out distance, linear intensity, pow).
const TUNED: [(u32, f32, f32, f32, f32, f32); 4] = [
    (8, 1.6232725, 1e-5, 1.2254366, 0.5582053, 1.8077143),
    (16, 1.4254379, 1e-5, 0.75, 0.73443216, 2.0885475),
    (24, 1.9869726, 1e-5, 0.89190537, 0.48314708, 2.0885475),
    (32, 1.7959392, 1e-5, 3.779763, 0.574562, 1.7562522),
];

/// GTAO_LOW..GTAO_ULTRA: (slices, steps per slice, m_Thickness / m_WorldRadius, denoise
/// passes, m_GtaoResolution), the tuning set's time-vs-PSNR front at 1920x1080 (8 analytic and
/// mesh scenes): `examples/tune.rs --gtao --quick --reps 3 --size 1920x1080`
/// (docs/tradeoff/tune_gtao.md; `make tune-gtao` reruns it and prints this table). LOW to HIGH
/// are on the held-out scenes' front too; ULTRA (full resolution) is on it at 1280x720
/// (docs/tradeoff/tune_gtao_720p.md), while at 1920x1080 it ties HIGH's PSNR there.
pub const GTAO_TUNED: [(u32, u32, f32, u32, GtaoResolution); 4] = [
    (1, 4, 0.0, 2, GtaoResolution::Half),
    (2, 12, 0.0, 2, GtaoResolution::Half),
    (2, 16, 0.0, 2, GtaoResolution::Half),
    (2, 16, 0.0, 2, GtaoResolution::Full),
];

/// The first GTAO preset's AO_PRESET value.
const FIRST_GTAO: u32 = AO_PRESET::AO_PRESET_GTAO_LOW as u32;

/// The tuned (reject radius, accept radius, recip fade-out distance, linear intensity, pow) of
/// the preset with `valleys` (LOW 8, MEDIUM 16, HIGH 24, ULTRA 32), for the benchmarks.
pub fn tuned_values(valleys: u32) -> Option<[f32; 5]> {
    TUNED.iter().find(|t| t.0 == valleys).map(|t| [t.1, t.2, t.3, t.4, t.5])
}

/// Applies preset `raw` to `d`: an HDAO preset to layer 0, a GTAO preset to the GTAO fields.
pub fn apply(d: &mut AO_DESC, raw: u32) -> AoResult<()> {
    let def = crate::settings::default_desc();
    if let Some(&(slices, steps, thickness, denoise, resolution)) = raw.checked_sub(FIRST_GTAO).and_then(|i| GTAO_TUNED.get(i as usize)) {
        // Checked before anything is written: a refused preset changes nothing.
        if !(d.m_WorldRadius.is_finite() && d.m_WorldRadius > 0.0) {
            return Err(AoError::invalid_argument(format!("a GTAO preset needs a finite m_WorldRadius > 0, not {}", d.m_WorldRadius)));
        }
        d.m_Technique = AO_TECHNIQUE::AO_TECHNIQUE_GTAO as u32;
        d.m_SliceCount = slices;
        d.m_StepsPerSlice = steps;
        d.m_Thickness = thickness * d.m_WorldRadius;
        d.m_FalloffRange = def.m_FalloffRange;
        d.m_GtaoIntensity = def.m_GtaoIntensity;
        d.m_GtaoPower = def.m_GtaoPower;
        d.m_DenoisePasses = denoise;
        d.m_GtaoResolution = resolution.raw();
        return Ok(());
    }
    let (valleys, reject, accept, recip, intensity, pow, fov_mode) = match raw {
        0 => (
            (def.m_SampleCount[0] + 1) * 8,
            def.m_RejectRadius[0],
            def.m_AcceptRadius[0],
            def.m_RecipFadeOutDist[0],
            def.m_LinearIntensity[0],
            def.m_PowIntensity[0],
            def.m_FovMode,
        ),
        1..=4 => {
            let t = TUNED[raw as usize - 1];
            (t.0, t.1, t.2, t.3, t.4, t.5, AO_FOV_MODE::AO_FOV_MODE_EXACT as u32)
        }
        v => return Err(AoError::invalid_argument(format!("preset {v} is not an AO_PRESET"))),
    };
    d.m_SampleCount[0] = valleys / 8 - 1;
    d.m_RejectRadius[0] = reject;
    d.m_AcceptRadius[0] = accept;
    d.m_RecipFadeOutDist[0] = recip;
    d.m_LinearIntensity[0] = intensity;
    d.m_PowIntensity[0] = pow;
    d.m_FovMode = fov_mode;
    Ok(())
}
