//! An AO_DESC as text, one `name = value` line per field (AMD's DebugSerialize, for
//! m_EnableCapture): value fields round-trip exactly (floats in Rust's shortest exact form,
//! `NaN` and `inf` included); handles and pointers are written for the record and not read
//! back (a replay runs on its own device and host memory).

use super::desc::*;
use ash::vk;
use std::fmt::Write;

type Get = fn(&AO_DESC, usize) -> String;
type Set = fn(&mut AO_DESC, usize, &str) -> Result<(), String>;

fn f(s: &str) -> Result<f32, String> {
    s.parse::<f32>().map_err(|e| format!("\"{s}\": {e}"))
}
fn u(s: &str) -> Result<u32, String> {
    s.parse::<u32>().map_err(|e| format!("\"{s}\": {e}"))
}
fn i(s: &str) -> Result<i32, String> {
    s.parse::<i32>().map_err(|e| format!("\"{s}\": {e}"))
}
fn b(s: &str) -> Result<bool, String> {
    s.parse::<bool>().map_err(|e| format!("\"{s}\": {e}"))
}

/// (name, per-layer, getter, setter) of every value field, in struct order.
const FIELDS: &[(&str, bool, Get, Set)] = &[
    ("m_QueueFamilyIndex", false, |d, _| d.m_QueueFamilyIndex.to_string(), |d, _, s| Ok(d.m_QueueFamilyIndex = u(s)?)),
    ("m_SrvDepthLayout", false, |d, _| d.m_SrvDepthLayout.as_raw().to_string(), |d, _, s| Ok(d.m_SrvDepthLayout = vk::ImageLayout::from_raw(i(s)?))),
    ("m_SrvNormalLayout", false, |d, _| d.m_SrvNormalLayout.as_raw().to_string(), |d, _, s| Ok(d.m_SrvNormalLayout = vk::ImageLayout::from_raw(i(s)?))),
    ("m_RtvOutputFormat", false, |d, _| d.m_RtvOutputFormat.as_raw().to_string(), |d, _, s| Ok(d.m_RtvOutputFormat = vk::Format::from_raw(i(s)?))),
    ("m_RtvOutputLayoutBefore", false, |d, _| d.m_RtvOutputLayoutBefore.as_raw().to_string(), |d, _, s| Ok(d.m_RtvOutputLayoutBefore = vk::ImageLayout::from_raw(i(s)?))),
    ("m_RtvOutputLayoutAfter", false, |d, _| d.m_RtvOutputLayoutAfter.as_raw().to_string(), |d, _, s| Ok(d.m_RtvOutputLayoutAfter = vk::ImageLayout::from_raw(i(s)?))),
    ("m_SrvSize.x", false, |d, _| d.m_SrvSize.x.to_string(), |d, _, s| Ok(d.m_SrvSize.x = u(s)?)),
    ("m_SrvSize.y", false, |d, _| d.m_SrvSize.y.to_string(), |d, _, s| Ok(d.m_SrvSize.y = u(s)?)),
    ("m_Camera.m_Fov", false, |d, _| format!("{:?}", d.m_Camera.m_Fov), |d, _, s| Ok(d.m_Camera.m_Fov = f(s)?)),
    ("m_Camera.m_Aspect", false, |d, _| format!("{:?}", d.m_Camera.m_Aspect), |d, _, s| Ok(d.m_Camera.m_Aspect = f(s)?)),
    ("m_Camera.m_NearPlane", false, |d, _| format!("{:?}", d.m_Camera.m_NearPlane), |d, _, s| Ok(d.m_Camera.m_NearPlane = f(s)?)),
    ("m_Camera.m_FarPlane", false, |d, _| format!("{:?}", d.m_Camera.m_FarPlane), |d, _, s| Ok(d.m_Camera.m_FarPlane = f(s)?)),
    ("m_NormalOption", false, |d, _| d.m_NormalOption.to_string(), |d, _, s| Ok(d.m_NormalOption = u(s)?)),
    ("m_NormalDecode", false, |d, _| d.m_NormalDecode.to_string(), |d, _, s| Ok(d.m_NormalDecode = u(s)?)),
    ("m_FovMode", false, |d, _| d.m_FovMode.to_string(), |d, _, s| Ok(d.m_FovMode = u(s)?)),
    ("m_DepthConvention", false, |d, _| d.m_DepthConvention.to_string(), |d, _, s| Ok(d.m_DepthConvention = u(s)?)),
    ("m_Projection", false, |d, _| d.m_Projection.to_string(), |d, _, s| Ok(d.m_Projection = u(s)?)),
    ("m_WorkingPrecision", false, |d, _| d.m_WorkingPrecision.to_string(), |d, _, s| Ok(d.m_WorkingPrecision = u(s)?)),
    ("m_UpsampleMode", false, |d, _| d.m_UpsampleMode.to_string(), |d, _, s| Ok(d.m_UpsampleMode = u(s)?)),
    ("m_OutputChannelsFlag", false, |d, _| d.m_OutputChannelsFlag.to_string(), |d, _, s| Ok(d.m_OutputChannelsFlag = u(s)?)),
    ("m_EnableVerboseLogging", false, |d, _| d.m_EnableVerboseLogging.to_string(), |d, _, s| Ok(d.m_EnableVerboseLogging = b(s)?)),
    ("m_EnableCapture", false, |d, _| d.m_EnableCapture.to_string(), |d, _, s| Ok(d.m_EnableCapture = b(s)?)),
    ("m_LayerProcess", true, |d, l| d.m_LayerProcess[l].to_string(), |d, l, s| Ok(d.m_LayerProcess[l] = i(s)?)),
    ("m_SampleCount", true, |d, l| d.m_SampleCount[l].to_string(), |d, l, s| Ok(d.m_SampleCount[l] = u(s)?)),
    ("m_TapType", true, |d, l| d.m_TapType[l].to_string(), |d, l, s| Ok(d.m_TapType[l] = u(s)?)),
    ("m_RejectRadius", true, |d, l| format!("{:?}", d.m_RejectRadius[l]), |d, l, s| Ok(d.m_RejectRadius[l] = f(s)?)),
    ("m_AcceptRadius", true, |d, l| format!("{:?}", d.m_AcceptRadius[l]), |d, l, s| Ok(d.m_AcceptRadius[l] = f(s)?)),
    ("m_RecipFadeOutDist", true, |d, l| format!("{:?}", d.m_RecipFadeOutDist[l]), |d, l, s| Ok(d.m_RecipFadeOutDist[l] = f(s)?)),
    ("m_LinearIntensity", true, |d, l| format!("{:?}", d.m_LinearIntensity[l]), |d, l, s| Ok(d.m_LinearIntensity[l] = f(s)?)),
    ("m_NormalScale", true, |d, l| format!("{:?}", d.m_NormalScale[l]), |d, l, s| Ok(d.m_NormalScale[l] = f(s)?)),
    ("m_ViewDistanceDiscard", true, |d, l| format!("{:?}", d.m_ViewDistanceDiscard[l]), |d, l, s| Ok(d.m_ViewDistanceDiscard[l] = f(s)?)),
    ("m_ViewDistanceFade", true, |d, l| format!("{:?}", d.m_ViewDistanceFade[l]), |d, l, s| Ok(d.m_ViewDistanceFade[l] = f(s)?)),
    ("m_PowIntensity", true, |d, l| format!("{:?}", d.m_PowIntensity[l]), |d, l, s| Ok(d.m_PowIntensity[l] = f(s)?)),
    ("m_BilateralBlurRadius", true, |d, l| d.m_BilateralBlurRadius[l].to_string(), |d, l, s| Ok(d.m_BilateralBlurRadius[l] = i(s)?)),
    ("m_MultiResLayerScale", true, |d, l| format!("{:?}", d.m_MultiResLayerScale[l]), |d, l, s| Ok(d.m_MultiResLayerScale[l] = f(s)?)),
    ("m_DepthUpsampleThreshold", true, |d, l| format!("{:?}", d.m_DepthUpsampleThreshold[l]), |d, l, s| Ok(d.m_DepthUpsampleThreshold[l] = f(s)?)),
    ("m_Technique", false, |d, _| d.m_Technique.to_string(), |d, _, s| Ok(d.m_Technique = u(s)?)),
    ("m_WorldRadius", false, |d, _| format!("{:?}", d.m_WorldRadius), |d, _, s| Ok(d.m_WorldRadius = f(s)?)),
    ("m_Thickness", false, |d, _| format!("{:?}", d.m_Thickness), |d, _, s| Ok(d.m_Thickness = f(s)?)),
    ("m_SliceCount", false, |d, _| d.m_SliceCount.to_string(), |d, _, s| Ok(d.m_SliceCount = u(s)?)),
    ("m_StepsPerSlice", false, |d, _| d.m_StepsPerSlice.to_string(), |d, _, s| Ok(d.m_StepsPerSlice = u(s)?)),
    ("m_FalloffRange", false, |d, _| format!("{:?}", d.m_FalloffRange), |d, _, s| Ok(d.m_FalloffRange = f(s)?)),
    ("m_GtaoIntensity", false, |d, _| format!("{:?}", d.m_GtaoIntensity), |d, _, s| Ok(d.m_GtaoIntensity = f(s)?)),
    ("m_GtaoPower", false, |d, _| format!("{:?}", d.m_GtaoPower), |d, _, s| Ok(d.m_GtaoPower = f(s)?)),
    ("m_FrameIndex", false, |d, _| d.m_FrameIndex.to_string(), |d, _, s| Ok(d.m_FrameIndex = u(s)?)),
    ("m_DenoisePasses", false, |d, _| d.m_DenoisePasses.to_string(), |d, _, s| Ok(d.m_DenoisePasses = u(s)?)),
    ("m_SrvDepthExtent.x", false, |d, _| d.m_SrvDepthExtent.x.to_string(), |d, _, s| Ok(d.m_SrvDepthExtent.x = u(s)?)),
    ("m_SrvDepthExtent.y", false, |d, _| d.m_SrvDepthExtent.y.to_string(), |d, _, s| Ok(d.m_SrvDepthExtent.y = u(s)?)),
    ("m_RtvOutputExtent.x", false, |d, _| d.m_RtvOutputExtent.x.to_string(), |d, _, s| Ok(d.m_RtvOutputExtent.x = u(s)?)),
    ("m_RtvOutputExtent.y", false, |d, _| d.m_RtvOutputExtent.y.to_string(), |d, _, s| Ok(d.m_RtvOutputExtent.y = u(s)?)),
    ("m_HostNormalFloats", false, |d, _| d.m_HostNormalFloats.to_string(), |d, _, s| Ok(d.m_HostNormalFloats = u(s)?)),
    ("m_NormalSpace", false, |d, _| d.m_NormalSpace.to_string(), |d, _, s| Ok(d.m_NormalSpace = u(s)?)),
    ("m_ImageYDirection", false, |d, _| d.m_ImageYDirection.to_string(), |d, _, s| Ok(d.m_ImageYDirection = u(s)?)),
    ("m_ProjectionCenter.x", false, |d, _| format!("{:?}", d.m_ProjectionCenter.x), |d, _, s| Ok(d.m_ProjectionCenter.x = f(s)?)),
    ("m_ProjectionCenter.y", false, |d, _| format!("{:?}", d.m_ProjectionCenter.y), |d, _, s| Ok(d.m_ProjectionCenter.y = f(s)?)),
    ("m_GtaoResolution", false, |d, _| d.m_GtaoResolution.to_string(), |d, _, s| Ok(d.m_GtaoResolution = u(s)?)),
];

/// Every field of `d`: handles as `# name = 0x...` comments, value fields as `name = value`.
pub fn desc_to_text(d: &AO_DESC) -> String {
    let mut t = String::from("# amd_ao AO_DESC (m_EnableCapture); value fields are read back by examples/replay.rs\n");
    let handles: [(&str, u64); 12] = [
        ("m_pInstance", vk::Handle::as_raw(d.m_pInstance)),
        ("m_pPhysicalDevice", vk::Handle::as_raw(d.m_pPhysicalDevice)),
        ("m_pDevice", vk::Handle::as_raw(d.m_pDevice)),
        ("m_pQueue", vk::Handle::as_raw(d.m_pQueue)),
        ("m_pfnGetInstanceProcAddr", d.m_pfnGetInstanceProcAddr.map(|p| p as usize as u64).unwrap_or(0)),
        ("m_pPipelineCache", vk::Handle::as_raw(d.m_pPipelineCache)),
        ("m_pDeviceContext", vk::Handle::as_raw(d.m_pDeviceContext)),
        ("m_pSrvDepth", vk::Handle::as_raw(d.m_pSrvDepth)),
        ("m_pSrvNormal", vk::Handle::as_raw(d.m_pSrvNormal)),
        ("m_pRtvOutputAO", vk::Handle::as_raw(d.m_pRtvOutputAO)),
        ("m_pRtvOutputImage", vk::Handle::as_raw(d.m_pRtvOutputImage)),
        ("m_pOutputBlendState", d.m_pOutputBlendState as usize as u64),
    ];
    for (name, v) in handles {
        let _ = writeln!(t, "# {name} = {v:#x}");
    }
    for &(name, layered, get, _) in FIELDS {
        if layered {
            for l in 0..AO_LAYER_COUNT {
                let _ = writeln!(t, "{name}[{l}] = {}", get(d, l));
            }
        } else {
            let _ = writeln!(t, "{name} = {}", get(d, 0));
        }
    }
    t
}

/// Sets the value fields named in `text` (as [`desc_to_text`] writes them) on `d`; comments,
/// blank lines and handles are skipped. An unknown name or a bad value is an error.
pub fn apply_text(d: &mut AO_DESC, text: &str) -> Result<(), String> {
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (key, value) = line.split_once('=').ok_or_else(|| format!("line {}: no '='", n + 1))?;
        let (key, value) = (key.trim(), value.trim());
        let (name, layer) = match key.split_once('[') {
            Some((name, rest)) => {
                let l = rest.trim_end_matches(']').parse::<usize>().map_err(|e| format!("line {}: {e}", n + 1))?;
                if l >= AO_LAYER_COUNT {
                    return Err(format!("line {}: layer {l} out of range", n + 1));
                }
                (name, Some(l))
            }
            None => (key, None),
        };
        let Some(&(_, layered, _, set)) = FIELDS.iter().find(|e| e.0 == name) else {
            return Err(format!("line {}: unknown field {name}", n + 1));
        };
        if layered != layer.is_some() {
            return Err(format!("line {}: {name} {} a layer index", n + 1, if layered { "needs" } else { "takes no" }));
        }
        set(d, layer.unwrap_or(0), value).map_err(|e| format!("line {}: {name}: {e}", n + 1))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_fields_round_trip_exactly() {
        let mut d = crate::settings::default_desc();
        d.m_Camera.m_Fov = 1.234_567_9;
        d.m_Camera.m_NearPlane = f32::MIN_POSITIVE / 8.0; // a denormal
        d.m_RejectRadius[2] = f32::NAN;
        d.m_AcceptRadius[1] = f32::INFINITY;
        d.m_LayerProcess[1] = -1;
        d.m_SrvSize = AO_UINT2 { x: 4097, y: 3 };
        d.m_EnableCapture = true;
        d.m_RtvOutputFormat = vk::Format::R16G16B16A16_SFLOAT;
        (d.m_Technique, d.m_WorldRadius, d.m_Thickness, d.m_FrameIndex) = (1, 0.3, 0.07, 7);
        let text = desc_to_text(&d);
        let mut back = crate::settings::default_desc();
        apply_text(&mut back, &text).expect("parses");
        assert_eq!(desc_to_text(&back), text);
        assert_eq!(back.m_Camera.m_NearPlane.to_bits(), d.m_Camera.m_NearPlane.to_bits());
        assert!(back.m_RejectRadius[2].is_nan() && back.m_AcceptRadius[1] == f32::INFINITY);
        assert_eq!((back.m_SrvSize.x, back.m_SrvSize.y, back.m_LayerProcess[1]), (4097, 3, -1));
        // A captured GTAO frame replays as GTAO.
        assert_eq!((back.m_Technique, back.m_WorldRadius, back.m_Thickness, back.m_FrameIndex), (1, 0.3, 0.07, 7));
        // Every value field is written: one line per field (and per layer).
        let lines = text.lines().filter(|l| !l.starts_with('#')).count();
        let want: usize = FIELDS.iter().map(|f| if f.1 { AO_LAYER_COUNT } else { 1 }).sum();
        assert_eq!(lines, want);
    }

    #[test]
    fn bad_text_is_refused() {
        let mut d = crate::settings::default_desc();
        assert!(apply_text(&mut d, "m_Nope = 1").is_err());
        assert!(apply_text(&mut d, "m_RejectRadius = 1").is_err());
        assert!(apply_text(&mut d, "m_RejectRadius[3] = 1").is_err());
        assert!(apply_text(&mut d, "m_Camera.m_Fov = fast").is_err());
        assert!(apply_text(&mut d, "m_SrvSize.x").is_err());
    }
}
