//! The exported C functions (`AO_*`). Each checks pointers, converts, calls the core, and
//! returns an AO_RETURN_CODE; none lets a panic out.
#![allow(non_snake_case)]
// These are the C entry points: raw pointers are their interface, checked for NULL here.
#![allow(clippy::not_unsafe_ptr_arg_deref)]

use super::boundary::{context, desc_ref, guard, is_live, register, unregister, verbose, NOT_LIVE};
use super::desc::*;
use crate::context::{Context, Frame, Target};
use crate::error::AoError;
use crate::passes::output::{BlendKey, OutputKey};
use crate::settings::{default_desc, Settings};
use crate::vk::device::Gpu;
use ash::vk;
use std::os::raw::c_char;

/// The readable name of a code, as AO_GetReturnCodeString gives it (kept here for callers;
/// the names live with the codes, `AO_RETURN_CODE::name`).
pub fn code_name(code: AO_RETURN_CODE) -> &'static str {
    code.name()
}

/// Fills `desc` with the defaults (the only place they live; table in the README) and sets
/// `m_pOpaque` to NULL. Any desc whose `m_pOpaque` is not a live context is new to it: a
/// zeroed one, uninitialised memory, a released desc or a copy of one. Only a desc holding a
/// live context is refused (ALREADY_INITIALIZED, nothing changes: that context would leak).
/// Returns INVALID_POINTER for a NULL desc.
#[no_mangle]
pub extern "C" fn AO_GetDefaultDesc(desc: *mut AO_DESC) -> AO_RETURN_CODE {
    guard("AO_GetDefaultDesc", false, || {
        // SAFETY: a non-NULL desc points at writable memory for an AO_DESC.
        unsafe { desc_without_context(desc, "the desc holds a context; AO_Release it first") }?;
        // SAFETY: plain write of a fully initialised value.
        unsafe { std::ptr::write(desc, default_desc()) };
        Ok(())
    })
}

/// Writes the library version. INVALID_POINTER if any pointer is NULL. Callable any time.
#[no_mangle]
pub extern "C" fn AO_GetVersion(major: *mut u32, minor: *mut u32, patch: *mut u32) -> AO_RETURN_CODE {
    guard("AO_GetVersion", false, || {
        if major.is_null() || minor.is_null() || patch.is_null() {
            return Err(AoError::invalid_pointer("a version pointer is NULL"));
        }
        // SAFETY: checked non-NULL.
        unsafe {
            *major = AO_VERSION_MAJOR;
            *minor = AO_VERSION_MINOR;
            *patch = AO_VERSION_PATCH;
        }
        Ok(())
    })
}

/// The name of a return code ("AO_RETURN_CODE_SUCCESS", ...), a static string;
/// "AO_RETURN_CODE_UNKNOWN" for values that are not codes.
#[no_mangle]
pub extern "C" fn AO_GetReturnCodeString(code: u32) -> *const c_char {
    crate::error::code_cstr(code).as_ptr()
}

/// Creates the library's context and stores it in `desc->m_pOpaque`.
/// With `m_pDevice` NULL, the context is on the process's one embedded device (its own instance
/// and device, made by the first such AO_Initialize, chosen by AMD_AO_DEVICE, shared by every
/// such context on any thread and destroyed by the last one's AO_Release) and its handles, the
/// queue and its family are written into the desc (cleared again by AO_Release). With `m_pDevice` set, `m_pInstance` and
/// `m_pPhysicalDevice` are required (INVALID_DEVICE otherwise); the library never destroys
/// the engine's objects. Creates no size-dependent resources (AO_Resize does).
/// A `m_pOpaque` that is not a live context (a released desc, a copy of one) is treated as
/// NULL; a live one is refused. Codes: INVALID_POINTER, ALREADY_INITIALIZED (the desc holds a
/// live context), INVALID_DEVICE, UNSUPPORTED_DEVICE, OUT_OF_*_MEMORY, VULKAN_CALL_FAILED.
/// On failure the desc is unchanged.
#[no_mangle]
pub extern "C" fn AO_Initialize(desc: *mut AO_DESC) -> AO_RETURN_CODE {
    guard("AO_Initialize", verbose(desc), || {
        // SAFETY: a non-NULL desc points at a live AO_DESC.
        let d = unsafe { desc_without_context(desc, "the desc already holds a context (AO_Release it first)") }?;
        let gpu = if d.m_pDevice == vk::Device::null() {
            Gpu::create_embedded()?
        } else {
            if d.m_pInstance == vk::Instance::null() || d.m_pPhysicalDevice == vk::PhysicalDevice::null() {
                return Err(AoError::new(
                    AO_RETURN_CODE::AO_RETURN_CODE_INVALID_DEVICE,
                    "m_pDevice is set but m_pInstance or m_pPhysicalDevice is NULL",
                ));
            }
            let mut gpu = Gpu::wrap(
                d.m_pInstance,
                d.m_pPhysicalDevice,
                d.m_pDevice,
                d.m_pQueue,
                d.m_QueueFamilyIndex,
                d.m_pfnGetInstanceProcAddr,
            )?;
            gpu.pipeline_cache = d.m_pPipelineCache;
            gpu
        };
        let owned = gpu.is_owned();
        let handles = (gpu.instance.handle(), gpu.physical, gpu.device.handle(), gpu.queue, gpu.queue_family);
        let ctx = Context::new(gpu, d.m_EnableVerboseLogging)?;
        ctx.log(&format!(
            "AO_Initialize: {} device {} ({})",
            if owned { "embedded" } else { "the engine's" },
            ctx.device_name(),
            if ctx.debug_labels() { "debug-utils labels on" } else { "no debug-utils labels" }
        ));
        if owned {
            d.m_pInstance = handles.0;
            d.m_pPhysicalDevice = handles.1;
            d.m_pDevice = handles.2;
            d.m_pQueue = handles.3;
            d.m_QueueFamilyIndex = handles.4;
        }
        let p = Box::into_raw(Box::new(ctx));
        register(p);
        d.m_pOpaque = p as *mut _;
        Ok(())
    })
}

/// The desc behind `desc`, refused with INVALID_POINTER when NULL and ALREADY_INITIALIZED
/// (`why`) when it holds a live context: what the two entry points that make a desc new
/// require. Only m_pOpaque is read (a pointer: any bit pattern is a valid value to compare).
///
/// # Safety
/// A non-NULL `desc` points at memory for an AO_DESC that nothing else uses for `'a`.
unsafe fn desc_without_context<'a>(desc: *mut AO_DESC, why: &str) -> Result<&'a mut AO_DESC, AoError> {
    if desc.is_null() {
        return Err(AoError::invalid_pointer("the desc pointer is NULL"));
    }
    // SAFETY: non-NULL, points at an AO_DESC's memory; a raw field read forms no reference to
    // a desc that may still be uninitialised memory.
    let opaque = unsafe { std::ptr::addr_of!((*desc).m_pOpaque).read() };
    if is_live(opaque) {
        return Err(AoError::new(AO_RETURN_CODE::AO_RETURN_CODE_ALREADY_INITIALIZED, why));
    }
    // SAFETY: as above; the callers write the whole desc (AO_GetDefaultDesc) or read a desc
    // the caller filled (AO_Initialize).
    Ok(unsafe { &mut *desc })
}

/// The boundary of the entry points that act on an initialised context with the desc's
/// settings: INVALID_POINTER, NOT_INITIALIZED and INVALID_ARGUMENT come from here.
fn with_settings(
    name: &str,
    desc: *const AO_DESC,
    f: impl FnOnce(&AO_DESC, &mut Context, Settings) -> Result<(), AoError>,
) -> AO_RETURN_CODE {
    guard(name, verbose(desc), || {
        let d = desc_ref(desc)?;
        let ctx = context(d)?;
        let s = Settings::from_desc(d)?;
        f(d, ctx, s)
    })
}

fn blend_of(d: &AO_DESC) -> Option<BlendKey> {
    // SAFETY: a non-NULL blend state points at a live struct for the call.
    unsafe { d.m_pOutputBlendState.as_ref() }.map(BlendKey::from_state)
}

/// Builds what the desc's size and configuration need (each active layer's images, the
/// pipelines of the passes its plan runs, the random-pattern buffers when a layer uses them,
/// the output pipeline for m_RtvOutputFormat + channel mask / blend state) and frees what they
/// no longer need; unchanged parts are kept. Waits for the device to be idle first.
/// m_RtvOutputFormat VK_FORMAT_UNDEFINED builds no engine output (host-memory use only).
/// Codes: INVALID_POINTER, NOT_INITIALIZED, INVALID_ARGUMENT,
/// UNSUPPORTED_FORMAT, OUT_OF_*_MEMORY, VULKAN_CALL_FAILED. On failure the context keeps
/// what it had.
#[no_mangle]
pub extern "C" fn AO_Resize(desc: *const AO_DESC) -> AO_RETURN_CODE {
    with_settings("AO_Resize", desc, |d, ctx, s| {
        let key = if d.m_RtvOutputFormat == vk::Format::UNDEFINED {
            None
        } else {
            Some(ctx.output_key(d.m_RtvOutputFormat, blend_of(d), s.channel_mask)?)
        };
        ctx.resize(&s, key).map(|_| ())
    })
}

/// Records the AO of one frame into `m_pDeviceContext` (see the README for the barriers the
/// caller provides and the layouts). With every layer off it records no pass (AMD's behaviour)
/// and only moves `m_pRtvOutputImage`, when given, from Before to After. Records nothing and returns a code when anything is
/// wrong: INVALID_POINTER (NULL desc, depth view, output view, or normal view with the normal
/// option), NOT_INITIALIZED, INVALID_DEVICE_CONTEXT (NULL command buffer), INVALID_ARGUMENT,
/// RESIZE_REQUIRED (no AO_Resize yet, or the size, the normal option, the
/// upsample mode, a layer's process / scale / sample count / tap type / blur radius, the output
/// format, mask or blend state changed since), OUT_OF_*_MEMORY.
#[no_mangle]
pub extern "C" fn AO_Render(desc: *const AO_DESC) -> AO_RETURN_CODE {
    guard("AO_Render", verbose(desc), || {
        let d = desc_ref(desc)?;
        let ctx = context(d)?;
        if d.m_pDeviceContext == vk::CommandBuffer::null() {
            return Err(AoError::new(
                AO_RETURN_CODE::AO_RETURN_CODE_INVALID_DEVICE_CONTEXT,
                "m_pDeviceContext (the command buffer) is NULL",
            ));
        }
        if d.m_pSrvDepth == vk::ImageView::null() {
            return Err(AoError::invalid_pointer("m_pSrvDepth is NULL"));
        }
        if d.m_pRtvOutputAO == vk::ImageView::null() {
            return Err(AoError::invalid_pointer("m_pRtvOutputAO is NULL"));
        }
        let s = Settings::from_desc(d)?;
        if s.config.normals && d.m_pSrvNormal == vk::ImageView::null() {
            return Err(AoError::invalid_pointer("m_NormalOption reads normals but m_pSrvNormal is NULL"));
        }
        // Checked against what AO_Resize built (RESIZE_REQUIRED when it differs).
        let key = OutputKey::new(d.m_RtvOutputFormat, blend_of(d), s.channel_mask);
        let frame = Frame {
            cmd: d.m_pDeviceContext,
            depth: d.m_pSrvDepth,
            depth_layout: d.m_SrvDepthLayout,
            normal: d.m_pSrvNormal,
            normal_layout: d.m_SrvNormalLayout,
            target: Target {
                view: d.m_pRtvOutputAO,
                image: d.m_pRtvOutputImage,
                before: d.m_RtvOutputLayoutBefore,
                after: d.m_RtvOutputLayoutAfter,
                key,
            },
        };
        ctx.capture_request = s.capture.then(|| super::serialize::desc_to_text(d));
        ctx.render(&s, &frame)
    })
}

/// Applies new settings to the low-resolution layers 1 and 2 (process, de-interleave, scale,
/// sample count, tap type, blur radius) and the upsample mode, and re-creates only their
/// resources: layer 0's images and pipelines are untouched. Waits for the device to be idle.
/// The size, the normal option and layer 0 must be as the last AO_Resize built them
/// (INVALID_ARGUMENT otherwise: call AO_Resize). Codes: INVALID_POINTER, NOT_INITIALIZED,
/// RESIZE_REQUIRED (no AO_Resize yet), INVALID_ARGUMENT, UNSUPPORTED_DEVICE, OUT_OF_*_MEMORY,
/// VULKAN_CALL_FAILED.
#[no_mangle]
pub extern "C" fn AO_ChangeLowResolution(desc: *const AO_DESC) -> AO_RETURN_CODE {
    with_settings("AO_ChangeLowResolution", desc, |_, ctx, s| ctx.change_low_resolution(&s).map(|_| ()))
}

/// Waits for the device to be idle, destroys everything the context created (the embedded
/// device too when no other context holds it; the handles AO_Initialize wrote are cleared) and sets `m_pOpaque` to NULL.
/// SUCCESS also for a desc that holds no live context (NULL, released, a copy of a released
/// desc, garbage): then it only writes NULL into `m_pOpaque` and touches nothing else, so
/// Release twice is fine. INVALID_POINTER for a NULL desc.
#[no_mangle]
pub extern "C" fn AO_Release(desc: *mut AO_DESC) -> AO_RETURN_CODE {
    guard("AO_Release", verbose(desc), || {
        if desc.is_null() {
            return Err(AoError::invalid_pointer("the desc pointer is NULL"));
        }
        // Raw field access: a garbage desc is still memory for an AO_DESC, but not a valid one.
        // SAFETY: non-NULL, points at writable memory for an AO_DESC (the caller's contract).
        let opaque = unsafe { std::ptr::addr_of!((*desc).m_pOpaque).read() };
        // Forgotten before it is freed, so no lookup can find a context being dropped.
        if !unregister(opaque) {
            if !opaque.is_null() && verbose(desc) {
                crate::log::emit(&format!("AO_Release: {NOT_LIVE}; nothing to release"));
            }
            // SAFETY: as above.
            unsafe { std::ptr::addr_of_mut!((*desc).m_pOpaque).write(std::ptr::null_mut()) };
            return Ok(());
        }
        // SAFETY: the desc holds a live context, so it is the desc AO_Initialize filled.
        let d = unsafe { &mut *desc };
        // SAFETY: m_pOpaque is the live Box AO_Initialize made; unregister succeeded, so it is
        // taken exactly once here.
        let ctx = unsafe { Box::from_raw(d.m_pOpaque as *mut Context) };
        d.m_pOpaque = std::ptr::null_mut();
        let owned = ctx.gpu.is_owned();
        drop(ctx);
        if owned {
            d.m_pInstance = vk::Instance::null();
            d.m_pPhysicalDevice = vk::PhysicalDevice::null();
            d.m_pDevice = vk::Device::null();
            d.m_pQueue = vk::Queue::null();
            d.m_QueueFamilyIndex = 0;
        }
        Ok(())
    })
}

/// The host-memory path: `depth` holds m_SrvSize.x * m_SrvSize.y hardware-depth floats (row 0
/// at the top), `normals` m_HostNormalFloats floats per pixel (4: x, y, z and one unused; 3:
/// x, y, z; decoded per m_NormalDecode; NULL unless the normal option is on), `ao_out`
/// receives one float per pixel (what the output pass writes into a R32_SFLOAT image). Runs the
/// same passes as AO_Render on the context's queue (`m_pQueue`; the embedded device has one,
/// shared by the process's embedded contexts, its submits locked by the library), through
/// staging copies, and waits for them. Resizes first when the configuration changed. The
/// buffers are only read / written during the call. Codes: as AO_Render, plus INVALID_POINTER
/// for NULL buffers or a NULL m_pQueue, INVALID_ARGUMENT for m_HostNormalFloats not 3 or 4.
#[no_mangle]
pub extern "C" fn AO_RenderHostMemory(
    desc: *const AO_DESC,
    depth: *const f32,
    normals: *const f32,
    ao_out: *mut f32,
) -> AO_RETURN_CODE {
    with_settings("AO_RenderHostMemory", desc, |d, ctx, s| {
        if depth.is_null() || ao_out.is_null() {
            return Err(AoError::invalid_pointer("depth or ao_out is NULL"));
        }
        if s.config.normals && normals.is_null() {
            return Err(AoError::invalid_pointer("the normal option is on but normals is NULL"));
        }
        let texels = s.config.width as usize * s.config.height as usize;
        // SAFETY: the caller provides buffers of the documented sizes for the call.
        let (depth, out) =
            unsafe { (std::slice::from_raw_parts(depth, texels), std::slice::from_raw_parts_mut(ao_out, texels)) };
        let normals = if s.config.normals {
            // SAFETY: as above, m_HostNormalFloats (3 or 4) floats per pixel.
            Some(unsafe { std::slice::from_raw_parts(normals, texels * s.host_normal_floats) })
        } else {
            None
        };
        ctx.capture_request = s.capture.then(|| super::serialize::desc_to_text(d));
        ctx.render_host(&s, &mut crate::context::HostBuffers { depth, normals, out }).map(|_| ())
    })
}

/// Per-pass GPU times of the newest recorded frame whose timestamps are available (call it
/// after that frame's fence signalled). NOT_READY when none is; UNSUPPORTED_DEVICE when the
/// queue family has no timestamps; INVALID_POINTER, NOT_INITIALIZED.
#[no_mangle]
pub extern "C" fn AO_GetTimings(desc: *const AO_DESC, timings: *mut AO_TIMINGS) -> AO_RETURN_CODE {
    guard("AO_GetTimings", verbose(desc), || {
        let d = desc_ref(desc)?;
        let ctx = context(d)?;
        if timings.is_null() {
            return Err(AoError::invalid_pointer("timings is NULL"));
        }
        let t = ctx.timings()?;
        // SAFETY: checked non-NULL.
        unsafe { *timings = t };
        Ok(())
    })
}

/// Copies the device name (NUL-terminated, truncated to `size`) into `name`.
/// INVALID_POINTER, NOT_INITIALIZED, INVALID_ARGUMENT for size 0.
#[no_mangle]
pub extern "C" fn AO_GetDeviceName(desc: *const AO_DESC, name: *mut c_char, size: u32) -> AO_RETURN_CODE {
    guard("AO_GetDeviceName", verbose(desc), || {
        let d = desc_ref(desc)?;
        let ctx = context(d)?;
        if name.is_null() {
            return Err(AoError::invalid_pointer("name is NULL"));
        }
        if size == 0 {
            return Err(AoError::invalid_argument("size is 0"));
        }
        let s = ctx.device_name();
        let n = s.len().min(size as usize - 1);
        // SAFETY: name holds `size` bytes (caller's contract); n + 1 <= size.
        unsafe {
            std::ptr::copy_nonoverlapping(s.as_ptr() as *const c_char, name, n);
            *name.add(n) = 0;
        }
        Ok(())
    })
}

/// Validation-layer messages (warnings and errors) seen so far by the embedded instance's
/// messenger (enabled with AMD_AO_VALIDATION=1). Tests fail when it is not 0.
#[no_mangle]
pub extern "C" fn AO_GetValidationMessageCount() -> u32 {
    crate::vk::device::VALIDATION_MESSAGES.load(std::sync::atomic::Ordering::SeqCst)
}

/// Sends the library's lines (verbose logging, and the embedded device's validation messages)
/// to `callback` with `user`, instead of stderr; NULL restores stderr. Process-wide; may be
/// called at any time from any thread. Returns SUCCESS.
#[no_mangle]
pub extern "C" fn AO_SetLogCallback(callback: AO_LOG_CALLBACK, user: *mut std::ffi::c_void) -> AO_RETURN_CODE {
    crate::log::set_callback(callback, user);
    AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS
}

/// Device memory the context holds now, in bytes: every image and buffer it allocated (the
/// layers' images and tile lists, the combine and blur images, the random patterns, the
/// host-memory path's staging buffers and images once it has run, a capture in flight).
/// Codes: INVALID_POINTER, NOT_INITIALIZED.
#[no_mangle]
pub extern "C" fn AO_GetMemoryUsage(desc: *const AO_DESC, bytes: *mut u64) -> AO_RETURN_CODE {
    guard("AO_GetMemoryUsage", verbose(desc), || {
        let d = desc_ref(desc)?;
        let ctx = context(d)?;
        // SAFETY: a non-NULL pointer to a u64 the caller owns.
        let out = unsafe { bytes.as_mut() }.ok_or_else(|| AoError::invalid_pointer("bytes is NULL"))?;
        *out = ctx.memory_usage();
        Ok(())
    })
}

/// Sets layer 0's sample count and parameters (and the FOV mode) to a named preset
/// (AO_PRESET): AMD_DEFAULT, or LOW / MEDIUM / HIGH / ULTRA, tuned against ray-traced ground
/// truth. Nothing else in the desc changes; call AO_Resize after it on an initialised desc.
/// Codes: INVALID_POINTER, INVALID_ARGUMENT (not an AO_PRESET).
#[no_mangle]
pub extern "C" fn AO_ApplyPreset(desc: *mut AO_DESC, preset: u32) -> AO_RETURN_CODE {
    guard("AO_ApplyPreset", verbose(desc), || {
        // SAFETY: a non-NULL desc points at a live AO_DESC.
        let d = unsafe { desc.as_mut() }.ok_or_else(|| AoError::invalid_pointer("the desc pointer is NULL"))?;
        crate::presets::apply(d, preset)
    })
}

/// Fills the camera from the engine's projection matrix `m` (16 floats, read as `layout`
/// says: AO_MATRIX_LAYOUT_COLUMN_MAJOR or _ROW_MAJOR, plus _CLIP_Z_MINUS_ONE_TO_ONE for GL's
/// clip z): `m_Camera` (vertical FOV, aspect, near, far; +INFINITY for an infinite far plane),
/// `m_FovMode` EXACT, `m_DepthConvention` (standard or reversed), `m_Projection` (perspective,
/// or orthographic with m_Fov the view height), and the conventions the matrix implies:
/// `m_NormalSpace` from its handedness (normals in the view space it projects) and
/// `m_ImageYDirection` as Vulkan rasterises it through a positive-height viewport (NDC y = -1
/// at row 0: a y-flipped Vulkan-style matrix is TOP_DOWN, a GL- or D3D-style one BOTTOM_UP;
/// with a negative-height viewport set TOP_DOWN after the call), and `m_ProjectionCenter` from
/// an off-centre frustum (TAA jitter, an asymmetric eye; up to 4 NDC units). A frustum further
/// off centre, a skewed, oblique, mirrored, singular or non-finite matrix, or one with its near
/// plane at or behind the camera is refused. Callable any time
/// (the fields are read at the next AO_Render). Codes: INVALID_POINTER (NULL desc or m),
/// INVALID_ARGUMENT (not an AO_MATRIX_LAYOUT, or a matrix the library cannot represent; the
/// reason is logged with verbose logging). On failure the desc is unchanged.
#[no_mangle]
pub extern "C" fn AO_SetProjection(desc: *mut AO_DESC, m: *const f32, layout: u32) -> AO_RETURN_CODE {
    guard("AO_SetProjection", verbose(desc), || {
        // SAFETY: a non-NULL desc points at a live AO_DESC.
        let d = unsafe { desc.as_mut() }.ok_or_else(|| AoError::invalid_pointer("the desc pointer is NULL"))?;
        if m.is_null() {
            return Err(AoError::invalid_pointer("the matrix pointer is NULL"));
        }
        if layout > 3 {
            return Err(AoError::invalid_argument(format!("layout {layout} is not an AO_MATRIX_LAYOUT")));
        }
        // SAFETY: a non-NULL m points at 16 floats (the caller's contract).
        let v: [f32; 16] = unsafe { std::ptr::read_unaligned(m.cast::<[f32; 16]>()) };
        let cols = glam::DMat4::from_cols_array(&v.map(f64::from));
        let row_major = layout & AO_MATRIX_LAYOUT::AO_MATRIX_LAYOUT_ROW_MAJOR as u32 != 0;
        let gl = layout & AO_MATRIX_LAYOUT::AO_MATRIX_LAYOUT_CLIP_Z_MINUS_ONE_TO_ONE as u32 != 0;
        let p = crate::projection::decompose(if row_major { cols.transpose() } else { cols }, gl, [4.0, 4.0])
            .map_err(AoError::invalid_argument)?;
        d.m_Camera = AO_CAMERA {
            m_Fov: p.fov as f32,
            m_Aspect: p.aspect as f32,
            m_NearPlane: p.near as f32,
            m_FarPlane: p.far as f32,
        };
        d.m_FovMode = AO_FOV_MODE::AO_FOV_MODE_EXACT as u32;
        d.m_DepthConvention = p.reversed as u32;
        d.m_Projection = p.ortho as u32;
        d.m_NormalSpace = p.right_handed as u32;
        d.m_ImageYDirection = p.rows_bottom_up as u32;
        // + 0.0: a centred matrix gives -0.0 (the handedness sign times 0), which reads as 0.
        d.m_ProjectionCenter = AO_FLOAT2 { x: (p.shift[0] + 0.0) as f32, y: (p.shift[1] + 0.0) as f32 };
        Ok(())
    })
}

/// Multiplies every field in view units, of both techniques, by `factor` and divides the one
/// in 1 / view units (m_RecipFadeOutDist): the camera's near and far planes (and m_Fov when
/// orthographic, where it is the view height), HDAO's m_RejectRadius, m_AcceptRadius,
/// m_NormalScale, m_ViewDistanceDiscard, m_ViewDistanceFade and m_DepthUpsampleThreshold of
/// every layer, and GTAO's m_WorldRadius and m_Thickness. So a scene in centimetres is
/// `AO_ScaleLengths(&desc, 100.0f)` after AO_GetDefaultDesc or AO_ApplyPreset (whose values
/// are for metres); the fields are read at the next AO_Render. Codes: INVALID_POINTER (NULL desc),
/// INVALID_ARGUMENT (a factor that is not finite and > 0, or that takes a field out of f32's
/// range). On failure the desc is unchanged.
#[no_mangle]
pub extern "C" fn AO_ScaleLengths(desc: *mut AO_DESC, factor: f32) -> AO_RETURN_CODE {
    guard("AO_ScaleLengths", verbose(desc), || {
        // SAFETY: a non-NULL desc points at a live AO_DESC.
        let d = unsafe { desc.as_mut() }.ok_or_else(|| AoError::invalid_pointer("the desc pointer is NULL"))?;
        crate::settings::scale_lengths(d, factor)
    })
}
