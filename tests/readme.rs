//! The README's defaults table says what AO_GetDefaultDesc gives (the one source of defaults).

use amd_ao::ffi::api::AO_GetDefaultDesc;
use amd_ao::ffi::desc::*;

fn list<T: PartialEq + Copy>(v: &[T; 3], name: impl Fn(T) -> String) -> String {
    if v[0] == v[1] && v[1] == v[2] {
        name(v[0])
    } else {
        v.iter().map(|&x| name(x)).collect::<Vec<_>>().join(", ")
    }
}

fn process(v: i32) -> String {
    match v {
        -1 => "NONE".into(),
        0 => "DEINTERLEAVE_NONE".into(),
        f => format!("DEINTERLEAVE_{}", 1 << f),
    }
}

fn expected(d: &AO_DESC, field: &str) -> Option<String> {
    let f = |x: f32| format!("{x}");
    Some(match field {
        "m_LayerProcess" => list(&d.m_LayerProcess, process),
        "m_SampleCount" => list(&d.m_SampleCount, |v| ["LOW", "MEDIUM", "HIGH", "ULTRA"][v as usize].into()),
        "m_TapType" => list(&d.m_TapType, |v| ["FIXED", "RANDOM_CB", "RANDOM_SRV"][v as usize].into()),
        "m_RejectRadius" => list(&d.m_RejectRadius, f),
        "m_AcceptRadius" => list(&d.m_AcceptRadius, f),
        "m_RecipFadeOutDist" => list(&d.m_RecipFadeOutDist, f),
        "m_LinearIntensity" => list(&d.m_LinearIntensity, f),
        "m_NormalScale" => list(&d.m_NormalScale, f),
        "m_ViewDistanceDiscard" => list(&d.m_ViewDistanceDiscard, f),
        "m_ViewDistanceFade" => list(&d.m_ViewDistanceFade, f),
        "m_PowIntensity" => list(&d.m_PowIntensity, f),
        "m_BilateralBlurRadius" => list(&d.m_BilateralBlurRadius, |v| if v < 0 { "NONE".into() } else { format!("{}", 2 << v) }),
        "m_MultiResLayerScale" => list(&d.m_MultiResLayerScale, f),
        "m_DepthUpsampleThreshold" => list(&d.m_DepthUpsampleThreshold, f),
        "m_OutputChannelsFlag" => format!("{}", d.m_OutputChannelsFlag),
        "m_NormalOption" => ["NONE", "READ_FROM_NORMAL_SRV"][d.m_NormalOption as usize].into(),
        "m_NormalDecode" => ["AMD", "UNORM", "SIGNED"][d.m_NormalDecode as usize].into(),
        "m_FovMode" => ["AMD", "EXACT"][d.m_FovMode as usize].into(),
        "m_DepthConvention" => ["STANDARD", "REVERSED"][d.m_DepthConvention as usize].into(),
        "m_Projection" => ["PERSPECTIVE", "ORTHOGRAPHIC"][d.m_Projection as usize].into(),
        "m_WorkingPrecision" => ["AMD_FP16", "FP32"][d.m_WorkingPrecision as usize].into(),
        "m_UpsampleMode" => ["POINT", "BILATERAL"][d.m_UpsampleMode as usize].into(),
        "m_Camera.m_Fov" => f(d.m_Camera.m_Fov),
        "m_Camera.m_Aspect" => f(d.m_Camera.m_Aspect),
        "m_Camera.m_NearPlane" => f(d.m_Camera.m_NearPlane),
        "m_Camera.m_FarPlane" => f(d.m_Camera.m_FarPlane),
        "m_RtvOutputFormat" => format!("{:?}", d.m_RtvOutputFormat),
        "m_SrvDepthLayout" => format!("{:?}", d.m_SrvDepthLayout),
        "m_SrvNormalLayout" => format!("{:?}", d.m_SrvNormalLayout),
        "m_RtvOutputLayoutBefore" => format!("{:?}", d.m_RtvOutputLayoutBefore),
        "m_RtvOutputLayoutAfter" => format!("{:?}", d.m_RtvOutputLayoutAfter),
        _ => return None,
    })
}

#[test]
fn readme_defaults_table_matches_ao_get_default_desc() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).expect("README.md");
    let start = readme.find("<!-- defaults -->").expect("defaults table start marker");
    let end = readme.find("<!-- /defaults -->").expect("defaults table end marker");
    let mut d: AO_DESC = unsafe { std::mem::zeroed() };
    assert_eq!(AO_GetDefaultDesc(&mut d), AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS);
    let mut rows = 0;
    for line in readme[start..end].lines().filter(|l| l.starts_with("| m_")) {
        let cols: Vec<&str> = line.split('|').map(str::trim).collect();
        let (field, value) = (cols[1], cols[2]);
        let want = expected(&d, field).unwrap_or_else(|| panic!("README names unknown field {field}"));
        assert_eq!(value, want, "README default of {field}");
        rows += 1;
    }
    assert!(rows >= 25, "the table lists {rows} fields");
    assert!(d.m_pOpaque.is_null() && d.m_pDevice == ash::vk::Device::null() && d.m_SrvSize.x == 0);
}

#[test]
fn get_default_desc_refuses_a_desc_holding_a_context_and_null() {
    let mut d: AO_DESC = unsafe { std::mem::zeroed() };
    d.m_pOpaque = 8 as *mut _; // never dereferenced: the call must refuse before
    assert_eq!(AO_GetDefaultDesc(&mut d), AO_RETURN_CODE::AO_RETURN_CODE_ALREADY_INITIALIZED);
    assert_eq!(d.m_RejectRadius[0], 0.0, "nothing written on failure");
    assert_eq!(AO_GetDefaultDesc(std::ptr::null_mut()), AO_RETURN_CODE::AO_RETURN_CODE_INVALID_POINTER);
}
