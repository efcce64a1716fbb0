//! What AO_Render records, counted at the Vulkan API: the test hands the library its own
//! `m_pfnGetInstanceProcAddr`, which passes every function through but wraps
//! vkCmdDispatch, vkCmdDispatchIndirect, vkCmdPipelineBarrier, vkCmdDraw and vkCmdDrawIndirect
//! (the tiled output pass of one fused layer) in counters. For a
//! set of descs the counts of one frame are checked against the numbers the passes need;
//! anything the desc leaves off (normals, random taps, blur, layers 1-2, upsample) must add
//! nothing. The frame goes through the host-memory path on the engine's device (its upload and
//! readback add 3 barriers, no dispatch). Also: AO_Render builds no pipeline (vkCreate*Pipelines
//! counted too), and an engine frame with new views pushes them with each dispatch and
//! allocates or writes no descriptor set (vkCmdPushDescriptorSetKHR, vkAllocateDescriptorSets
//! and vkUpdateDescriptorSets counted).

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::testkit::engine::Engine;
use amd_ao::testkit::pipeline::{self, default_layer, LayerDesc, Upsample};
use amd_ao::testkit::reference::TapKind;
use amd_ao::testkit::runner::{HostRunner, RandomSource};
use amd_ao::testkit::scenes::{self, SceneKind};
use ash::vk;
use std::ffi::{c_char, CStr};
use std::sync::atomic::{AtomicU32, AtomicUsize, Ordering};
use std::sync::Mutex;

static GPU: Mutex<()> = Mutex::new(());

static REAL_GIPA: AtomicUsize = AtomicUsize::new(0);
static REAL_GDPA: AtomicUsize = AtomicUsize::new(0);
static REAL_DISPATCH: AtomicUsize = AtomicUsize::new(0);
static REAL_DISPATCH_INDIRECT: AtomicUsize = AtomicUsize::new(0);
static REAL_BARRIER: AtomicUsize = AtomicUsize::new(0);
static REAL_DRAW: AtomicUsize = AtomicUsize::new(0);
static REAL_DRAW_INDIRECT: AtomicUsize = AtomicUsize::new(0);
static REAL_COMPUTE_PIPELINES: AtomicUsize = AtomicUsize::new(0);
static REAL_GRAPHICS_PIPELINES: AtomicUsize = AtomicUsize::new(0);
static REAL_PUSH_DESCRIPTORS: AtomicUsize = AtomicUsize::new(0);
static REAL_ALLOCATE_SETS: AtomicUsize = AtomicUsize::new(0);
static REAL_UPDATE_SETS: AtomicUsize = AtomicUsize::new(0);

static DISPATCHES: AtomicU32 = AtomicU32::new(0);
static INDIRECT: AtomicU32 = AtomicU32::new(0);
static BARRIERS: AtomicU32 = AtomicU32::new(0);
static DRAWS: AtomicU32 = AtomicU32::new(0);
static DRAWS_INDIRECT: AtomicU32 = AtomicU32::new(0);
static PIPELINES: AtomicU32 = AtomicU32::new(0);
/// vkCmdPushDescriptorSetKHR calls, and descriptor sets allocated or written.
static PUSHES: AtomicU32 = AtomicU32::new(0);
static SETS_ALLOCATED: AtomicU32 = AtomicU32::new(0);
static SETS_WRITTEN: AtomicU32 = AtomicU32::new(0);
/// Pipelines created with a cache other than the desc's m_pPipelineCache.
static UNCACHED: AtomicU32 = AtomicU32::new(0);
static CACHE: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

macro_rules! real {
    ($slot:ident, $ty:ty) => {
        // SAFETY: the slot holds the driver's function of this type (stored below).
        unsafe { std::mem::transmute::<usize, $ty>($slot.load(Ordering::SeqCst)) }
    };
}

unsafe extern "system" fn dispatch(cmd: vk::CommandBuffer, x: u32, y: u32, z: u32) {
    DISPATCHES.fetch_add(1, Ordering::SeqCst);
    real!(REAL_DISPATCH, vk::PFN_vkCmdDispatch)(cmd, x, y, z)
}

unsafe extern "system" fn dispatch_indirect(cmd: vk::CommandBuffer, buffer: vk::Buffer, offset: vk::DeviceSize) {
    INDIRECT.fetch_add(1, Ordering::SeqCst);
    real!(REAL_DISPATCH_INDIRECT, vk::PFN_vkCmdDispatchIndirect)(cmd, buffer, offset)
}

#[allow(clippy::too_many_arguments)]
unsafe extern "system" fn barrier(
    cmd: vk::CommandBuffer,
    src: vk::PipelineStageFlags,
    dst: vk::PipelineStageFlags,
    flags: vk::DependencyFlags,
    nm: u32,
    m: *const vk::MemoryBarrier<'_>,
    nb: u32,
    b: *const vk::BufferMemoryBarrier<'_>,
    ni: u32,
    i: *const vk::ImageMemoryBarrier<'_>,
) {
    BARRIERS.fetch_add(1, Ordering::SeqCst);
    real!(REAL_BARRIER, vk::PFN_vkCmdPipelineBarrier)(cmd, src, dst, flags, nm, m, nb, b, ni, i)
}

unsafe extern "system" fn draw(cmd: vk::CommandBuffer, vertices: u32, instances: u32, first_vertex: u32, first_instance: u32) {
    DRAWS.fetch_add(1, Ordering::SeqCst);
    real!(REAL_DRAW, vk::PFN_vkCmdDraw)(cmd, vertices, instances, first_vertex, first_instance)
}

unsafe extern "system" fn draw_indirect(cmd: vk::CommandBuffer, buffer: vk::Buffer, offset: vk::DeviceSize, count: u32, stride: u32) {
    DRAWS_INDIRECT.fetch_add(1, Ordering::SeqCst);
    real!(REAL_DRAW_INDIRECT, vk::PFN_vkCmdDrawIndirect)(cmd, buffer, offset, count, stride)
}

unsafe extern "system" fn push_descriptors(
    cmd: vk::CommandBuffer,
    bind_point: vk::PipelineBindPoint,
    layout: vk::PipelineLayout,
    set: u32,
    n: u32,
    writes: *const vk::WriteDescriptorSet<'_>,
) {
    PUSHES.fetch_add(1, Ordering::SeqCst);
    real!(REAL_PUSH_DESCRIPTORS, vk::PFN_vkCmdPushDescriptorSetKHR)(cmd, bind_point, layout, set, n, writes)
}

unsafe extern "system" fn allocate_sets(
    device: vk::Device,
    info: *const vk::DescriptorSetAllocateInfo<'_>,
    out: *mut vk::DescriptorSet,
) -> vk::Result {
    SETS_ALLOCATED.fetch_add((*info).descriptor_set_count, Ordering::SeqCst);
    real!(REAL_ALLOCATE_SETS, vk::PFN_vkAllocateDescriptorSets)(device, info, out)
}

unsafe extern "system" fn update_sets(
    device: vk::Device,
    nw: u32,
    w: *const vk::WriteDescriptorSet<'_>,
    nc: u32,
    c: *const vk::CopyDescriptorSet<'_>,
) {
    SETS_WRITTEN.fetch_add(nw + nc, Ordering::SeqCst);
    real!(REAL_UPDATE_SETS, vk::PFN_vkUpdateDescriptorSets)(device, nw, w, nc, c)
}

/// vkCreateComputePipelines and vkCreateGraphicsPipelines: count the pipelines and those made
/// without the desc's cache, then call the driver's.
macro_rules! pipelines_hook {
    ($name:ident, $info:ty, $slot:ident, $pfn:ty) => {
        unsafe extern "system" fn $name(
            device: vk::Device,
            cache: vk::PipelineCache,
            n: u32,
            infos: *const $info,
            alloc: *const vk::AllocationCallbacks<'_>,
            out: *mut vk::Pipeline,
        ) -> vk::Result {
            PIPELINES.fetch_add(n, Ordering::SeqCst);
            if ash::vk::Handle::as_raw(cache) != CACHE.load(Ordering::SeqCst) {
                UNCACHED.fetch_add(n, Ordering::SeqCst);
            }
            real!($slot, $pfn)(device, cache, n, infos, alloc, out)
        }
    };
}
pipelines_hook!(compute_pipelines, vk::ComputePipelineCreateInfo<'_>, REAL_COMPUTE_PIPELINES,
    vk::PFN_vkCreateComputePipelines);
pipelines_hook!(graphics_pipelines, vk::GraphicsPipelineCreateInfo<'_>, REAL_GRAPHICS_PIPELINES,
    vk::PFN_vkCreateGraphicsPipelines);

unsafe extern "system" fn gdpa(device: vk::Device, name: *const c_char) -> vk::PFN_vkVoidFunction {
    let real = real!(REAL_GDPA, vk::PFN_vkGetDeviceProcAddr)(device, name);
    let wrap = |slot: &AtomicUsize, ours: usize| -> vk::PFN_vkVoidFunction {
        slot.store(real.map(|f| f as usize).unwrap_or(0), Ordering::SeqCst);
        // SAFETY: `ours` is one of the wrappers above, of the same signature as `name`.
        real.map(|_| unsafe { std::mem::transmute::<usize, unsafe extern "system" fn()>(ours) })
    };
    match CStr::from_ptr(name).to_bytes() {
        b"vkCmdDispatch" => wrap(&REAL_DISPATCH, dispatch as *const () as usize),
        b"vkCmdDispatchIndirect" => wrap(&REAL_DISPATCH_INDIRECT, dispatch_indirect as *const () as usize),
        b"vkCmdPipelineBarrier" => wrap(&REAL_BARRIER, barrier as *const () as usize),
        b"vkCmdDraw" => wrap(&REAL_DRAW, draw as *const () as usize),
        b"vkCmdDrawIndirect" => wrap(&REAL_DRAW_INDIRECT, draw_indirect as *const () as usize),
        b"vkCreateComputePipelines" => wrap(&REAL_COMPUTE_PIPELINES, compute_pipelines as *const () as usize),
        b"vkCreateGraphicsPipelines" => wrap(&REAL_GRAPHICS_PIPELINES, graphics_pipelines as *const () as usize),
        b"vkCmdPushDescriptorSetKHR" => wrap(&REAL_PUSH_DESCRIPTORS, push_descriptors as *const () as usize),
        b"vkAllocateDescriptorSets" => wrap(&REAL_ALLOCATE_SETS, allocate_sets as *const () as usize),
        b"vkUpdateDescriptorSets" => wrap(&REAL_UPDATE_SETS, update_sets as *const () as usize),
        _ => real,
    }
}

unsafe extern "system" fn gipa(instance: vk::Instance, name: *const c_char) -> vk::PFN_vkVoidFunction {
    let real = real!(REAL_GIPA, vk::PFN_vkGetInstanceProcAddr)(instance, name);
    if CStr::from_ptr(name).to_bytes() == b"vkGetDeviceProcAddr" {
        REAL_GDPA.store(real.map(|f| f as usize).unwrap_or(0), Ordering::SeqCst);
        // SAFETY: gdpa has vkGetDeviceProcAddr's signature.
        return real.map(|_| std::mem::transmute::<usize, unsafe extern "system" fn()>(gdpa as *const () as usize));
    }
    real
}

#[derive(Debug, PartialEq, Clone, Copy)]
struct Counts {
    dispatches: u32,
    indirect: u32,
    barriers: u32,
    draws: u32,
    /// The tiled output pass: a clear to 1, then one instance a listed tile.
    draws_indirect: u32,
}

fn take() -> Counts {
    Counts {
        dispatches: DISPATCHES.swap(0, Ordering::SeqCst),
        indirect: INDIRECT.swap(0, Ordering::SeqCst),
        barriers: BARRIERS.swap(0, Ordering::SeqCst),
        draws: DRAWS.swap(0, Ordering::SeqCst),
        draws_indirect: DRAWS_INDIRECT.swap(0, Ordering::SeqCst),
    }
}

/// Pushes, sets allocated and sets written since the last call.
fn descriptor_counts() -> (u32, u32, u32) {
    (PUSHES.swap(0, Ordering::SeqCst), SETS_ALLOCATED.swap(0, Ordering::SeqCst), SETS_WRITTEN.swap(0, Ordering::SeqCst))
}

fn layers_with(mut v: Vec<Option<LayerDesc>>, f: impl Fn(&mut LayerDesc)) -> Vec<Option<LayerDesc>> {
    v.iter_mut().flatten().for_each(f);
    v
}

#[test]
fn each_desc_records_exactly_the_passes_it_needs() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    // The engine's own device, handed to the library with the counting proc-addr hook.
    let eng = Engine::create(96, 64);
    REAL_GIPA.store(eng.entry().static_fn().get_instance_proc_addr as usize, Ordering::SeqCst);
    // The engine's pipeline cache: every pipeline the library creates must go through it.
    // SAFETY: a live device.
    let cache = unsafe { eng.device.create_pipeline_cache(&vk::PipelineCacheCreateInfo::default(), None) }.expect("cache");
    CACHE.store(ash::vk::Handle::as_raw(cache), Ordering::SeqCst);
    let mut r = HostRunner::new(false).expect("runner");
    let _ = AO_Release(&mut r.desc); // the runner's embedded context: replaced by the engine's
    let d = &mut r.desc;
    eng.give_to(d);
    d.m_pPipelineCache = cache;
    // SAFETY: gipa has vkGetInstanceProcAddr's signature.
    d.m_pfnGetInstanceProcAddr = Some(unsafe { std::mem::transmute::<usize, vk::PFN_vkGetInstanceProcAddr>(gipa as *const () as usize) });
    assert_eq!(AO_Initialize(d), AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS);
    let scene = scenes::render(SceneKind::Room, 96, 64);
    let one = |f: u32, scale: f32, taps: TapKind, normals: bool| vec![Some(default_layer(scale, f, 8, taps, normals)), None, None];
    // The host path: upload barrier, post-upload barrier, readback barrier; and, since it gives
    // the library its output image, the transition after the output draw.
    const HOST: u32 = 3 + 1;
    // Every frame: the library's images, the tile lists' reuse, the lists and slices before
    // the classification, the lists before the AO pass, the AO before what follows, and the
    // barrier before the output draw.
    const FRAME: u32 = 6;
    #[allow(clippy::type_complexity)]
    let cases: Vec<(&str, Vec<Option<LayerDesc>>, bool, Upsample, Counts)> = vec![
        // One fused layer: classification + AO (indirect), the output over the listed tiles
        // (a clear to 1 and one indirect draw).
        ("one fused layer", one(1, 1.0, TapKind::Fixed, false), false, Upsample::Point,
            Counts { dispatches: 1, indirect: 1, barriers: HOST + FRAME, draws: 0, draws_indirect: 1 }),
        ("with normals", one(1, 1.0, TapKind::Fixed, true), true, Upsample::Point,
            Counts { dispatches: 1, indirect: 1, barriers: HOST + FRAME, draws: 0, draws_indirect: 1 }),
        ("random taps", one(1, 1.0, TapKind::Random, false), false, Upsample::Point,
            Counts { dispatches: 1, indirect: 1, barriers: HOST + FRAME, draws: 0, draws_indirect: 1 }),
        // De-interleaved at scale 1: no pre-process pass either.
        ("de-interleaved 4x4", one(4, 1.0, TapKind::Fixed, false), false, Upsample::Point,
            Counts { dispatches: 1, indirect: 1, barriers: HOST + FRAME, draws: 1, draws_indirect: 0 }),
        // Scaled: pre-process, classification, AO, upsample (+ its barrier).
        ("scale 0.5", one(2, 0.5, TapKind::Fixed, false), false, Upsample::Point,
            Counts { dispatches: 3, indirect: 1, barriers: HOST + FRAME + 1, draws: 1, draws_indirect: 0 }),
        // A blur of radius 4 on one layer: combine (+1 barrier), the blur's block flags and
        // list (+2 barriers), its two directions over the listed blocks (indirect, +2).
        ("one layer, blur 4", layers_with(one(1, 1.0, TapKind::Fixed, false), |l| l.blur_radius = Some(4)), false, Upsample::Point,
            Counts { dispatches: 1 + 1 + 2, indirect: 1 + 2, barriers: HOST + FRAME + 5, draws: 1, draws_indirect: 0 }),
        // AMD v1.0: 3 classifications, 3 AO, 2 pre-processes, 2 upsamples (+1 barrier), the
        // combine (+1).
        ("AMD v1.0", pipeline::amd_v1_layers(8, TapKind::Fixed, false), false, Upsample::Point,
            Counts { dispatches: 3 + 2 + 2 + 1, indirect: 3, barriers: HOST + FRAME + 2, draws: 1, draws_indirect: 0 }),
        ("AMD v1.0, bilateral upsample, blur after the combine", layers_with(pipeline::amd_v1_layers(8, TapKind::Fixed, false), |l| l.blur_radius = Some(2)), false, Upsample::Bilateral,
            Counts { dispatches: 3 + 2 + 2 + 1 + 2, indirect: 3 + 2, barriers: HOST + FRAME + 6, draws: 1, draws_indirect: 0 }),
        // AMD v2.0 with a blur on layer 1 only: 2 classifications, 2 AO, the blur (flags and
        // list +2 dispatches, H+V indirect, +4 barriers), combine (+1).
        ("AMD v2.0, blur on layer 1", {
            let mut v = pipeline::amd_v2_layers(8, TapKind::Fixed, false);
            if let Some(Some(l)) = v.get_mut(1) {
                l.blur_radius = Some(8);
            }
            v
        }, false, Upsample::Point, Counts { dispatches: 2 + 2 + 1, indirect: 2 + 2, barriers: HOST + FRAME + 5, draws: 1, draws_indirect: 0 }),
    ];
    let mut report = Vec::new();
    for (name, layers, normals, upsample, want) in &cases {
        r.configure_pipeline(&scene, layers, RandomSource::Cb, *normals, *upsample);
        let (_, _) = r.run_desc(&scene).expect("first frame");
        take();
        let pipelines_before = PIPELINES.load(Ordering::SeqCst);
        let (ao, _) = r.run_desc(&scene).expect("frame");
        let got = take();
        assert!(ao.iter().all(|v| (0.0..=1.0).contains(v)));
        assert_eq!(PIPELINES.load(Ordering::SeqCst), pipelines_before, "{name}: a frame built a pipeline");
        report.push(format!("{name}: {got:?}"));
        assert_eq!(got, *want, "{name}");
    }
    // GTAO, with HDAO's three layers and a blur still set in the desc: they cost nothing. The
    // depth pre-filter, which writes every level and classifies the tiles (direct), the GTAO
    // pass and its 2 denoiser passes (indirect), the tiled output; its Resize builds five
    // pipelines: GTAO's four (pre-filter, the horizon pass's classic and bitmask kinds, denoiser)
    // and the output's tiled variant (the HDAO desc before it had two layers and drew untiled).
    for (name, normals) in [("GTAO", false), ("GTAO with normals", true)] {
        r.configure_pipeline(&scene, &layers_with(pipeline::amd_v1_layers(8, TapKind::Fixed, false), |l| l.blur_radius = Some(4)),
            RandomSource::Cb, normals, Upsample::Point);
        let mut g = amd_ao::testkit::runner::default_gtao();
        g.thickness = if normals { 0.0 } else { 0.25 };
        r.configure_gtao(&g);
        let pipelines_before = PIPELINES.load(Ordering::SeqCst);
        r.run_desc(&scene).expect("first GTAO frame");
        if !normals {
            assert_eq!(PIPELINES.load(Ordering::SeqCst), pipelines_before + 5, "{name}: the Resize to GTAO builds GTAO's four and the tiled output");
        }
        take();
        let (ao, _) = r.run_desc(&scene).expect("GTAO frame");
        assert!(ao.iter().all(|v| (0.0..=1.0).contains(v)) && ao.iter().any(|&v| v < 0.9), "{name}: AO in range and not white");
        let got = take();
        report.push(format!("{name}: {got:?}"));
        // Barriers beyond an HDAO frame's: one after each denoiser pass.
        assert_eq!(got, Counts { dispatches: 1, indirect: 3, barriers: HOST + FRAME + 2, draws: 0, draws_indirect: 1 }, "{name}");
    }
    // GTAO at half resolution: the same, and the upsample (indirect, one barrier after it); its
    // Resize builds the grid's horizon pass (both kinds) and denoiser (their own
    // specializations) and the upsample.
    let mut g = amd_ao::testkit::runner::default_gtao();
    g.resolution = amd_ao::settings::GtaoResolution::Half;
    r.configure_gtao(&g);
    let pipelines_before = PIPELINES.load(Ordering::SeqCst);
    r.run_desc(&scene).expect("first half-resolution GTAO frame");
    assert_eq!(PIPELINES.load(Ordering::SeqCst), pipelines_before + 4, "GTAO at half resolution: the grid's horizon pass (classic and bitmask), denoiser and the upsample");
    take();
    let (ao, _) = r.run_desc(&scene).expect("half-resolution GTAO frame");
    assert!(ao.iter().any(|&v| v < 0.9), "half-resolution GTAO: not white");
    let got = take();
    report.push(format!("GTAO half resolution: {got:?}"));
    assert_eq!(got, Counts { dispatches: 1, indirect: 4, barriers: HOST + FRAME + 3, draws: 0, draws_indirect: 1 }, "GTAO half resolution");
    r.desc.m_Technique = AO_TECHNIQUE::AO_TECHNIQUE_HDAO as u32;
    // Every layer off: the host path writes 1 and records nothing.
    let d = &mut r.desc;
    d.m_LayerProcess = [AO_LAYER_PROCESS::AO_LAYER_PROCESS_NONE as i32; 3];
    r.run_desc(&scene).expect("no layer");
    assert_eq!(take(), Counts { dispatches: 0, indirect: 0, barriers: 0, draws: 0, draws_indirect: 0 }, "every layer off");
    for l in &report {
        eprintln!("{l}");
    }
    assert!(PIPELINES.load(Ordering::SeqCst) > 10, "pipelines were created");
    assert_eq!(UNCACHED.load(Ordering::SeqCst), 0, "pipelines created without the engine's m_pPipelineCache");
    assert_eq!(AO_Release(&mut r.desc), AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS);
    // SAFETY: the context is released; nothing else uses the cache. The engine's device goes
    // with `eng`.
    unsafe { eng.device.destroy_pipeline_cache(cache, None) };
    drop(eng);
}

/// The engine path with a new depth view every frame: each compute dispatch pushes the views
/// (one vkCmdPushDescriptorSetKHR each), and no frame allocates or writes a descriptor set, so
/// nothing is kept or grows per view.
#[test]
fn engine_frames_push_their_views_and_allocate_no_set() {
    let _g = GPU.lock().unwrap_or_else(|e| e.into_inner());
    let (w, h) = (96, 64);
    let mut eng = Engine::create(w, h);
    REAL_GIPA.store(eng.entry().static_fn().get_instance_proc_addr as usize, Ordering::SeqCst);
    let mut desc = amd_ao::settings::default_desc();
    eng.give_to(&mut desc);
    desc.m_SrvSize = AO_UINT2 { x: w, y: h };
    desc.m_RtvOutputFormat = vk::Format::R8G8B8A8_UNORM;
    desc.m_LayerProcess[1] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_NONE as i32;
    desc.m_LayerProcess[2] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_NONE as i32;
    // SAFETY: gipa has vkGetInstanceProcAddr's signature.
    desc.m_pfnGetInstanceProcAddr = Some(unsafe { std::mem::transmute::<usize, vk::PFN_vkGetInstanceProcAddr>(gipa as *const () as usize) });
    assert_eq!(AO_Initialize(&mut desc), AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS);
    assert_eq!(AO_Resize(&desc), AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS);
    let scene = scenes::render(SceneKind::Room, w, h);
    let depth = eng.depth_image(vk::Format::R32_SFLOAT, &scene.depth);
    let out = eng.output(vk::Format::R8G8B8A8_UNORM);
    let first = eng.render_frame(&mut desc, &depth, &out, vk::ImageLayout::UNDEFINED, None, "the first frame");
    take();
    assert!(descriptor_counts().0 > 0, "the first frame pushed no descriptor");
    for frame in 1..=20 {
        let view = eng.view(&depth);
        let got = eng.render_frame(&mut desc, &amd_ao::testkit::engine::Img { view, ..depth }, &out,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL, None, "a frame with a new view");
        eng.destroy_view(view);
        let (c, (pushes, allocated, written)) = (take(), descriptor_counts());
        assert_eq!(pushes, c.dispatches + c.indirect, "frame {frame}: one push per compute dispatch ({c:?})");
        assert!(pushes >= 2, "frame {frame}: {pushes} pushes: the classification and the AO pass each push the views");
        assert_eq!((allocated, written), (0, 0), "frame {frame}: descriptor sets allocated / written while recording");
        assert!(got == first, "frame {frame}: the AO with a new view differs from the first frame's");
    }
    assert_eq!(AO_Release(&mut desc), AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS);
    drop(eng);
}
