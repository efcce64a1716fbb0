//! Runs the library through its C entry points on the embedded device, from host memory:
//! what the tests, the demo and the benchmark share.

use crate::ffi::api::*;
use crate::ffi::desc::*;
use crate::hdao::{FovMode, LayerParams, NormalDecode};
use crate::testkit::reference::{self, AoRange, Precision, RefCamera, RefInput, TapKind};
use crate::testkit::scenes::Scene;

/// An embedded-device context (validation on when `validation`), released on drop.
pub struct HostRunner {
    pub desc: AO_DESC,
}

/// What a run asks for besides the scene.
#[derive(Clone, Copy, Debug)]
pub struct RunConfig {
    pub valleys: usize,
    pub normals: Option<NormalDecode>,
    pub fov_mode: FovMode,
    pub params: LayerParams,
}

impl RunConfig {
    pub fn new(valleys: usize, normals: Option<NormalDecode>) -> Self {
        RunConfig { valleys, normals, fov_mode: FovMode::Amd, params: crate::testkit::default_params(valleys) }
    }
}

pub fn check(code: AO_RETURN_CODE, what: &str) -> Result<(), String> {
    if code == AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS {
        Ok(())
    } else {
        Err(format!("{what}: {}", code_name(code)))
    }
}

impl HostRunner {
    /// `validation`: turn on VK_LAYER_KHRONOS_validation for the embedded instance (this sets
    /// AMD_AO_VALIDATION=1 for the process; call it before any other thread uses Vulkan).
    pub fn new(validation: bool) -> Result<HostRunner, String> {
        if validation {
            std::env::set_var(crate::vk::device::ENV_VALIDATION, "1");
        }
        let mut desc = crate::settings::default_desc();
        desc.m_RtvOutputFormat = ash::vk::Format::UNDEFINED; // host-memory use only
        // One layer: `configure` sets layer 0 and the reference models one layer (AMD's sample
        // application's set-up); the defaults turn all three on. `configure_pipeline` sets all.
        desc.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_NONE as i32;
        desc.m_LayerProcess[2] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_NONE as i32;
        desc.m_EnableVerboseLogging = std::env::var("AMD_AO_VERBOSE").is_ok_and(|v| v == "1");
        check(AO_Initialize(&mut desc), "AO_Initialize")?;
        Ok(HostRunner { desc })
    }

    pub fn device_name(&self) -> String {
        let mut buf = [0 as std::os::raw::c_char; 256];
        if AO_GetDeviceName(&self.desc, buf.as_mut_ptr(), 256) != AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS {
            return "unknown".into();
        }
        // SAFETY: NUL-terminated by AO_GetDeviceName.
        unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }.to_string_lossy().into_owned()
    }

    /// Fills the desc's per-frame fields for `scene` and `cfg`.
    pub fn configure(&mut self, scene: &Scene, cfg: &RunConfig) {
        let d = &mut self.desc;
        d.m_SrvSize = AO_UINT2 { x: scene.width, y: scene.height };
        d.m_Camera = AO_CAMERA {
            m_Fov: scene.camera.fov,
            m_Aspect: scene.camera.aspect,
            m_NearPlane: scene.camera.near,
            m_FarPlane: scene.camera.far,
        };
        d.m_FovMode = match cfg.fov_mode {
            FovMode::Amd => AO_FOV_MODE::AO_FOV_MODE_AMD as u32,
            FovMode::Exact => AO_FOV_MODE::AO_FOV_MODE_EXACT as u32,
        };
        d.m_NormalOption = cfg.normals.is_some() as u32;
        d.m_NormalDecode = cfg.normals.map(|n| n.index()).unwrap_or(0);
        d.m_SampleCount[0] = match cfg.valleys {
            8 => 0,
            16 => 1,
            24 => 2,
            _ => 3,
        };
        let p = &cfg.params;
        d.m_RejectRadius[0] = p.reject_radius;
        d.m_AcceptRadius[0] = p.accept_radius;
        d.m_RecipFadeOutDist[0] = p.recip_fade_out_dist;
        d.m_LinearIntensity[0] = p.linear_intensity;
        d.m_NormalScale[0] = p.normal_scale;
        d.m_ViewDistanceFade[0] = p.view_distance_fade;
        d.m_ViewDistanceDiscard[0] = p.view_distance_discard;
        d.m_PowIntensity[0] = p.pow_intensity;
    }

    /// The normals as the run feeds them: raw for Signed and Amd, n*0.5+0.5 for Unorm.
    pub fn normals_for(scene: &Scene, decode: NormalDecode) -> Vec<[f32; 4]> {
        match decode {
            NormalDecode::Unorm => crate::testkit::scenes::encode_normals_unorm(&scene.normals),
            _ => scene.normals.clone(),
        }
    }

    /// One frame through AO_RenderHostMemory; returns the AO and the pass timings.
    pub fn run(&mut self, scene: &Scene, cfg: &RunConfig) -> Result<(Vec<f32>, AO_TIMINGS), String> {
        self.configure(scene, cfg);
        let n = scene.width as usize * scene.height as usize;
        let mut out = vec![f32::NAN; n];
        let normals = cfg.normals.map(|dec| Self::normals_for(scene, dec));
        let nptr = normals.as_ref().map(|v| v.as_ptr() as *const f32).unwrap_or(std::ptr::null());
        check(AO_RenderHostMemory(&self.desc, scene.depth.as_ptr(), nptr, out.as_mut_ptr()), "AO_RenderHostMemory")?;
        let mut t = AO_TIMINGS::default();
        let _ = AO_GetTimings(&self.desc, &mut t);
        Ok((out, t))
    }
}

impl Drop for HostRunner {
    fn drop(&mut self) {
        let _ = AO_Release(&mut self.desc);
    }
}

/// The CPU reference of what the host path returns for `scene` and `cfg`.
pub fn reference_output(scene: &Scene, cfg: &RunConfig, precision: Precision) -> Vec<AoRange> {
    let normals = cfg.normals.map(|dec| HostRunner::normals_for(scene, dec));
    let input = RefInput {
        width: scene.width,
        height: scene.height,
        depth: &scene.depth,
        normals: normals.as_deref(),
        camera: RefCamera::new(&scene.camera, cfg.fov_mode),
        decode: cfg.normals.unwrap_or(NormalDecode::Amd),
        normal_space: crate::hdao::NormalSpace::LeftHanded,
        params: cfg.params,
        precision,
        taps: TapKind::Fixed,
    };
    reference::output_pass(&reference::hdao_layer(&input), cfg.params.pow_intensity)
}

/// Which buffer random-tap layers read (both hold the same pattern).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RandomSource {
    /// AO_TAP_TYPE_RANDOM_CB (a storage buffer).
    Cb,
    /// AO_TAP_TYPE_RANDOM_SRV (an R8G8_SINT texel buffer).
    Srv,
}

impl HostRunner {
    /// Fills the desc for `scene` and a whole pipeline: three `layers` (None = off; random
    /// layers read `random`), the normal option (raw signed normals) and the upsample mode.
    pub fn configure_pipeline(
        &mut self,
        scene: &Scene,
        layers: &[Option<crate::testkit::pipeline::LayerDesc>],
        random: RandomSource,
        normals: bool,
        upsample: crate::testkit::pipeline::Upsample,
    ) {
        use crate::testkit::pipeline::Upsample;
        self.configure(scene, &RunConfig::new(8, normals.then_some(NormalDecode::Signed)));
        let d = &mut self.desc;
        d.m_UpsampleMode = match upsample {
            Upsample::Point => AO_UPSAMPLE_MODE::AO_UPSAMPLE_MODE_POINT as u32,
            Upsample::Bilateral => AO_UPSAMPLE_MODE::AO_UPSAMPLE_MODE_BILATERAL as u32,
        };
        for i in 0..AO_LAYER_COUNT {
            let Some(Some(l)) = layers.get(i) else {
                d.m_LayerProcess[i] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_NONE as i32;
                continue;
            };
            d.m_LayerProcess[i] = l.factor.trailing_zeros() as i32;
            d.m_MultiResLayerScale[i] = l.scale;
            d.m_SampleCount[i] = (l.valleys / 8).saturating_sub(1) as u32;
            d.m_TapType[i] = match (l.taps, random) {
                (crate::testkit::reference::TapKind::Fixed, _) => AO_TAP_TYPE::AO_TAP_TYPE_FIXED as u32,
                (_, RandomSource::Cb) => AO_TAP_TYPE::AO_TAP_TYPE_RANDOM_CB as u32,
                (_, RandomSource::Srv) => AO_TAP_TYPE::AO_TAP_TYPE_RANDOM_SRV as u32,
            };
            d.m_BilateralBlurRadius[i] = l.blur_radius.map(|r| r.trailing_zeros() as i32 - 1).unwrap_or(-1);
            d.m_DepthUpsampleThreshold[i] = l.upsample_threshold;
            let p = &l.params;
            d.m_RejectRadius[i] = p.reject_radius;
            d.m_AcceptRadius[i] = p.accept_radius;
            d.m_RecipFadeOutDist[i] = p.recip_fade_out_dist;
            d.m_LinearIntensity[i] = p.linear_intensity;
            d.m_NormalScale[i] = p.normal_scale;
            d.m_ViewDistanceFade[i] = p.view_distance_fade;
            d.m_ViewDistanceDiscard[i] = p.view_distance_discard;
            d.m_PowIntensity[i] = p.pow_intensity;
        }
    }

    /// One frame of whatever the desc holds, through AO_RenderHostMemory (raw normals from the
    /// scene when the normal option is on).
    pub fn run_desc(&mut self, scene: &Scene) -> Result<(Vec<f32>, AO_TIMINGS), String> {
        let n = scene.width as usize * scene.height as usize;
        let mut out = vec![f32::NAN; n];
        let nptr = if self.desc.m_NormalOption != 0 { scene.normals.as_ptr() as *const f32 } else { std::ptr::null() };
        check(AO_RenderHostMemory(&self.desc, scene.depth.as_ptr(), nptr, out.as_mut_ptr()), "AO_RenderHostMemory")?;
        let mut t = AO_TIMINGS::default();
        let _ = AO_GetTimings(&self.desc, &mut t);
        Ok((out, t))
    }
}

impl HostRunner {
    /// One frame with every pass submitted and waited for on its own, timed by the CPU clock
    /// (`Context::render_host_profiled`).
    pub fn run_desc_profiled(&mut self, scene: &Scene) -> Result<AO_TIMINGS, String> {
        let s = crate::settings::Settings::from_desc(&self.desc).map_err(|e| e.to_string())?;
        // SAFETY: m_pOpaque is the context AO_Initialize made; this runner owns the desc.
        let ctx = unsafe { (self.desc.m_pOpaque as *mut crate::context::Context).as_mut() }.ok_or("no context")?;
        let n = scene.width as usize * scene.height as usize;
        let mut out = vec![0.0f32; n];
        let normals: Option<Vec<f32>> =
            s.config.normals.then(|| scene.normals.iter().flat_map(|n| n.iter().copied()).collect());
        let mut b = crate::context::HostBuffers { depth: &scene.depth, normals: normals.as_deref(), out: &mut out };
        ctx.render_host_profiled(&s, &mut b).map_err(|e| e.to_string())
    }
}

impl HostRunner {
    /// Switches the desc to GTAO with `g`'s values (the rest of the desc as it is).
    pub fn configure_gtao(&mut self, g: &crate::settings::GtaoParams) {
        set_gtao(&mut self.desc, g);
    }
}

/// Sets m_Technique GTAO and every GTAO field of `d` from `g`.
pub fn set_gtao(d: &mut AO_DESC, g: &crate::settings::GtaoParams) {
    d.m_Technique = AO_TECHNIQUE::AO_TECHNIQUE_GTAO as u32;
    d.m_WorldRadius = g.radius;
    d.m_Thickness = g.thickness;
    d.m_SliceCount = g.slices;
    d.m_StepsPerSlice = g.steps;
    d.m_FalloffRange = g.falloff;
    d.m_GtaoIntensity = g.intensity;
    d.m_GtaoPower = g.power;
    d.m_FrameIndex = g.frame;
    d.m_DenoisePasses = g.denoise;
    d.m_GtaoResolution = g.resolution.raw();
}

/// GTAO's defaults (`settings::default_desc`, the one source of defaults).
pub fn default_gtao() -> crate::settings::GtaoParams {
    let mut d = crate::settings::default_desc();
    d.m_Technique = AO_TECHNIQUE::AO_TECHNIQUE_GTAO as u32;
    // The defaults are valid (a unit test of settings.rs checks it).
    crate::settings::GtaoParams::from_desc(&d).unwrap_or(crate::settings::GtaoParams {
        radius: 0.8, thickness: 0.0, slices: 2, steps: 8, falloff: 0.0, intensity: 1.0, power: 1.0, frame: 0, denoise: 2, resolution: crate::settings::GtaoResolution::Auto,
    })
}

impl HostRunner {
    /// GTAO of a ground-truth scene through the host path: the library's GTAO defaults with
    /// `edit` applied, the scene's own radius as m_WorldRadius (the truth's definition), the
    /// exact projection and `normals` (raw signed) or normals from depth. Leaves the desc on HDAO.
    pub fn gtao_of(
        &mut self,
        truth: &crate::testkit::gt::GroundTruth,
        normals: bool,
        edit: impl Fn(&mut crate::settings::GtaoParams),
    ) -> Result<Vec<f32>, String> {
        let mut cfg = truth.run_config(8);
        if !normals {
            cfg.normals = None;
        }
        let mut g = default_gtao();
        g.radius = truth.radius;
        edit(&mut g);
        self.configure(&truth.scene(), &cfg);
        self.configure_gtao(&g);
        let mut out = vec![f32::NAN; truth.depth.len()];
        let nptr = if normals { truth.normals.as_ptr() as *const f32 } else { std::ptr::null() };
        let rc = AO_RenderHostMemory(&self.desc, truth.depth.as_ptr(), nptr, out.as_mut_ptr());
        self.desc.m_Technique = AO_TECHNIQUE::AO_TECHNIQUE_HDAO as u32;
        check(rc, "GTAO AO_RenderHostMemory").map(|_| out)
    }

    /// HDAO 16 valleys with the scene's normals, the ground truth's set-up.
    pub fn hdao16_of(&mut self, truth: &crate::testkit::gt::GroundTruth) -> Result<Vec<f32>, String> {
        self.run(&truth.scene(), &truth.run_config(16)).map(|r| r.0)
    }
}
