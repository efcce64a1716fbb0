//! Where HDAO's AO passes read their taps (`AMD_AO_KERNEL`, the shaders' TILE_READS): the
//! shared tile (AMD's design) or each tap's texels directly. Both give the same bits; which is
//! faster depends on the device (on llvmpipe, on the host CPU: a shared load was 4-5x dearer on
//! one VM than on another). `auto` times both on a small fixed image, once per physical device
//! for the process: at AO_Initialize on the embedded device, at the first AO_Resize on an
//! engine's (AO_Initialize leaves the engine's queue alone: the README's threading rule).

use crate::error::{AoResult, VkResultExt};
use crate::hdao::{Camera, CameraConstants, FovMode, NormalDecode};
use crate::passes::hdao::HdaoPush;
use crate::passes::kernel::{Groups, Kernels, Res};
pub use crate::plan::kernels::TapReads;
use crate::plan::{KernelId, SpecKey};
use crate::vk::device::Gpu;
use crate::vk::resources::{color_barrier, Buffer, Image};
use ash::vk;
use std::sync::Mutex;
use std::time::Instant;

/// The environment variable that forces a choice: `tile`, `direct` or `auto` (the default).
pub const ENV_KERNEL: &str = "AMD_AO_KERNEL";

/// The choice and how it was made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Choice {
    /// Set by AMD_AO_KERNEL.
    Forced(TapReads),
    /// Timed by this context: the least of a few timed dispatches of each (µs), and what
    /// the calibration took (ms, pipelines and the first, compiling, dispatches included).
    /// `setup_ms`: of `cost_ms`, what came before the timed dispatches (resources, the two
    /// pipelines and their first, compiling, dispatch).
    Calibrated { reads: TapReads, tile_us: f64, direct_us: f64, cost_ms: f64, setup_ms: f64, gpu_clock: bool },
    /// Timed by an earlier context on the same physical device (its times, µs).
    Cached { reads: TapReads, tile_us: f64, direct_us: f64 },
    /// Not timed (no queue, e.g. an engine device given without one): the tile.
    Untimed,
}

impl Choice {
    pub fn reads(&self) -> TapReads {
        match *self {
            Choice::Forced(r) | Choice::Cached { reads: r, .. } | Choice::Calibrated { reads: r, .. } => r,
            Choice::Untimed => TapReads::Tile,
        }
    }

    /// The verbose log line.
    pub fn describe(&self) -> String {
        match *self {
            Choice::Forced(r) => format!("AO kernel: {} ({ENV_KERNEL})", r.name()),
            Choice::Cached { reads, tile_us, direct_us } => {
                format!("AO kernel: {} (calibrated earlier on this device: tile {tile_us:.0} us, direct {direct_us:.0} us)", reads.name())
            }
            Choice::Calibrated { reads, tile_us, direct_us, cost_ms, setup_ms, gpu_clock } => format!(
                "AO kernel: {} (calibration: tile {tile_us:.0} us, direct {direct_us:.0} us, tile/direct {:.2}, {} clock; took {cost_ms:.1} ms, {setup_ms:.1} of them pipelines, compiling and set-up)",
                reads.name(),
                tile_us / direct_us.max(1e-9),
                if gpu_clock { "GPU" } else { "CPU" }
            ),
            Choice::Untimed => "AO kernel: tile (no queue to calibrate on)".into(),
        }
    }
}

/// What the environment forces, if anything (an unknown value is logged and means `auto`).
pub fn forced() -> Option<TapReads> {
    match std::env::var(ENV_KERNEL).ok()?.trim() {
        "tile" => Some(TapReads::Tile),
        "direct" => Some(TapReads::Direct),
        "auto" | "" => None,
        other => {
            crate::log::emit(&format!("{ENV_KERNEL}={other:?} is not tile, direct or auto: auto"));
            None
        }
    }
}

/// A physical device, across instances (the embedded device is made anew at every
/// AO_Initialize): its ids, driver version and pipeline-cache UUID.
type DeviceKey = (u32, u32, u32, [u8; vk::UUID_SIZE]);

fn device_key(gpu: &Gpu) -> DeviceKey {
    let p = &gpu.props;
    (p.vendor_id, p.device_id, p.driver_version, p.pipeline_cache_uuid)
}

/// Per physical device: the choice and the times it was made from (µs).
static CHOSEN: Mutex<Vec<(DeviceKey, TapReads, f64, f64)>> = Mutex::new(Vec::new());

/// The calibration image: 4x4 tiles of 32x32 (its depth is 64 KiB, what one
/// vkCmdUpdateBuffer may write).
const SIZE: u32 = 128;
/// Timed dispatches of each kernel (the least counts).
const ROUNDS: usize = 3;

/// The choice for `gpu`: forced, cached, or (`may_submit`) timed now with the fused kernel (16
/// valleys, depth only) on a fixed image; what it made, its two pipelines included, is
/// destroyed before it returns. None: it needs a submission that `may_submit` does not allow
/// (an engine's queue at AO_Initialize, which the threading rule leaves to the engine).
pub fn choose(gpu: &Gpu, kernels: &mut Kernels, sampler: vk::Sampler, may_submit: bool) -> AoResult<Option<Choice>> {
    if let Some(r) = forced() {
        return Ok(Some(Choice::Forced(r)));
    }
    let key = device_key(gpu);
    let cached = CHOSEN.lock().unwrap_or_else(|e| e.into_inner()).iter().find(|c| c.0 == key).copied();
    if let Some((_, reads, tile_us, direct_us)) = cached {
        return Ok(Some(Choice::Cached { reads, tile_us, direct_us }));
    }
    if gpu.queue == vk::Queue::null() {
        return Ok(Some(Choice::Untimed));
    }
    if !may_submit {
        return Ok(None);
    }
    let start = Instant::now();
    let mut bench = Bench::default();
    let timed = bench.run(gpu, kernels, sampler);
    bench.destroy(gpu, kernels);
    let (tile_us, direct_us, gpu_clock, setup) = timed?;
    let setup_ms = (setup - start).as_secs_f64() * 1e3;
    let reads = if direct_us < tile_us { TapReads::Direct } else { TapReads::Tile };
    CHOSEN.lock().unwrap_or_else(|e| e.into_inner()).push((key, reads, tile_us, direct_us));
    Ok(Some(Choice::Calibrated { reads, tile_us, direct_us, cost_ms: start.elapsed().as_secs_f64() * 1e3, setup_ms, gpu_clock }))
}

/// The fused kernel's specialization for the calibration: 16 valleys, depth only, fixed taps.
fn spec(reads: TapReads) -> SpecKey {
    let mut k = vec![(0, 16), (1, 0), (2, 0)];
    if reads == TapReads::Direct {
        k.push((14, 0));
    }
    k
}

/// What the calibration makes (null until made; `destroy` frees what exists).
#[derive(Default)]
struct Bench {
    depth: Option<Image>,
    out: Option<Image>,
    tiles: Option<Buffer>,
    staging: Option<Buffer>,
    cmd_pool: vk::CommandPool,
    fence: vk::Fence,
    queries: vk::QueryPool,
}

impl Bench {
    /// Times both kernels: (tile µs, direct µs, whether GPU timestamps measured them, when the
    /// set-up ended).
    fn run(&mut self, gpu: &Gpu, kernels: &mut Kernels, sampler: vk::Sampler) -> AoResult<(f64, f64, bool, Instant)> {
        let d = &gpu.device;
        let extent = vk::Extent2D { width: SIZE, height: SIZE };
        let color = vk::ImageAspectFlags::COLOR;
        let depth = self.depth.insert(Image::new(gpu, vk::Format::R32_SFLOAT, extent, vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST, color)?);
        let (depth_image, depth_view) = (depth.image, depth.view);
        let out = self.out.insert(Image::new(gpu, vk::Format::R8_UNORM, extent, vk::ImageUsageFlags::STORAGE, color)?);
        let (out_image, out_view) = (out.image, out.view);
        let groups = (SIZE / 32) * (SIZE / 32);
        // The tile list: the indirect arguments, then every tile (x | y << 10).
        let mut list: Vec<u32> = vec![groups, 1, 1, 0];
        list.extend((0..groups).map(|i| (i % (SIZE / 32)) | ((i / (SIZE / 32)) << 10)));
        let list_bytes: Vec<u8> = list.iter().flat_map(|v| v.to_le_bytes()).collect();
        let usage = vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_DST;
        let tiles = self.tiles.insert(Buffer::new(gpu, list_bytes.len() as u64, usage)?).buffer;
        let depth_bytes = calibration_depth();
        let staging = self.staging.insert(Buffer::new(gpu, depth_bytes.len() as u64, vk::BufferUsageFlags::TRANSFER_SRC | vk::BufferUsageFlags::TRANSFER_DST)?).buffer;

        for reads in [TapReads::Tile, TapReads::Direct] {
            kernels.prepare(gpu, &crate::plan::PipelineKey::new(KernelId::Fused, spec(reads)))?;
        }
        // Depth only: the normal binding is never read; the depth view fills it. Pushed with
        // each dispatch, as a frame's input views are.
        let info = vk::DescriptorImageInfo { sampler, image_view: depth_view, image_layout: vk::ImageLayout::GENERAL };
        let input = crate::passes::kernel::InputViews { depth: info, normal: info };
        let fused = kernels.get(KernelId::Fused);
        let own = fused.own_set_with(gpu, sampler, &[Res::View(out_view), Res::Buffer(tiles)])?;

        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(gpu.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: a valid create info; destroyed in `destroy`.
        self.cmd_pool = crate::vk::fault::guard("vkCreateCommandPool", || unsafe { d.create_command_pool(&info, None) })?;
        let alloc = vk::CommandBufferAllocateInfo::default().command_pool(self.cmd_pool).level(vk::CommandBufferLevel::PRIMARY).command_buffer_count(1);
        // SAFETY: a valid allocate info from the live pool.
        let cmd = crate::vk::fault::guard("vkAllocateCommandBuffers", || unsafe { d.allocate_command_buffers(&alloc) })?[0];
        // SAFETY: a valid create info; destroyed in `destroy`.
        self.fence = crate::vk::fault::guard("vkCreateFence", || unsafe { d.create_fence(&vk::FenceCreateInfo::default(), None) })?;
        if gpu.timestamp_valid_bits > 0 {
            let qi = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(2);
            // SAFETY: a valid create info. A failure only means the CPU clock times it.
            self.queries = unsafe { d.create_query_pool(&qi, None) }.unwrap_or(vk::QueryPool::null());
        }

        let camera = Camera { fov: std::f32::consts::FRAC_PI_4, aspect: 1.0, near: 0.1, far: 1000.0 };
        let push = HdaoPush::new(SIZE, SIZE, &CameraConstants::new(&camera, FovMode::Amd), &crate::settings::default_layer_params(16), NormalDecode::Amd.index());
        let dispatch = |reads: TapReads| fused.dispatch(gpu, cmd, &spec(reads), input, own, None, push.bytes(), Groups::Direct([groups, 1]));

        // Set-up, and one dispatch of each (llvmpipe compiles a pipeline at its first use).
        self.submit(gpu, cmd, |_| {
            let to_dst = color_barrier(depth_image, vk::ImageLayout::UNDEFINED, vk::ImageLayout::TRANSFER_DST_OPTIMAL, vk::AccessFlags::empty(), vk::AccessFlags::TRANSFER_WRITE);
            let to_general = [
                color_barrier(depth_image, vk::ImageLayout::TRANSFER_DST_OPTIMAL, vk::ImageLayout::GENERAL, vk::AccessFlags::TRANSFER_WRITE, vk::AccessFlags::SHADER_READ),
                color_barrier(out_image, vk::ImageLayout::UNDEFINED, vk::ImageLayout::GENERAL, vk::AccessFlags::empty(), vk::AccessFlags::SHADER_WRITE),
            ];
            let staged = [written(staging, vk::AccessFlags::TRANSFER_READ)];
            let list_ready = written(tiles, vk::AccessFlags::SHADER_READ);
            let region = vk::BufferImageCopy::default()
                .image_subresource(vk::ImageSubresourceLayers { aspect_mask: color, mip_level: 0, base_array_layer: 0, layer_count: 1 })
                .image_extent(vk::Extent3D { width: SIZE, height: SIZE, depth: 1 });
            // SAFETY: cmd is recording; the images and buffers are live and in the layouts named.
            unsafe {
                d.cmd_update_buffer(cmd, staging, 0, &depth_bytes);
                d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::TRANSFER, vk::DependencyFlags::empty(), &[], &staged, &[to_dst]);
                d.cmd_copy_buffer_to_image(cmd, staging, depth_image, vk::ImageLayout::TRANSFER_DST_OPTIMAL, &[region]);
                d.cmd_update_buffer(cmd, tiles, 0, &list_bytes);
                d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::COMPUTE_SHADER, vk::DependencyFlags::empty(), &[], &[list_ready], &to_general);
            }
            dispatch(TapReads::Tile)?;
            write_after_write(d, cmd);
            dispatch(TapReads::Direct)
        })?;

        let setup = Instant::now();
        let (mut gpu_best, mut cpu_best) = ([f64::INFINITY; 2], [f64::INFINITY; 2]);
        let mut gpu_clock = self.queries != vk::QueryPool::null();
        for _ in 0..ROUNDS {
            for (i, reads) in [TapReads::Tile, TapReads::Direct].into_iter().enumerate() {
                let queries = self.queries;
                let cpu = Instant::now();
                self.submit(gpu, cmd, |cmd| {
                    write_after_write(d, cmd);
                    // SAFETY: cmd is recording outside a render pass; the pool has 2 queries.
                    unsafe {
                        if queries != vk::QueryPool::null() {
                            d.cmd_reset_query_pool(cmd, queries, 0, 2);
                            d.cmd_write_timestamp(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, queries, 0);
                        }
                    }
                    dispatch(reads)?;
                    // SAFETY: as above.
                    unsafe {
                        if queries != vk::QueryPool::null() {
                            d.cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, queries, 1);
                        }
                    }
                    Ok(())
                })?;
                let cpu_us = cpu.elapsed().as_secs_f64() * 1e6;
                let mut t = [0u64; 2];
                if gpu_clock {
                    // SAFETY: both queries were written by the submission just waited for.
                    match unsafe { d.get_query_pool_results(self.queries, 0, &mut t, vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT) } {
                        Ok(()) if t[1] > t[0] => gpu_best[i] = gpu_best[i].min((t[1] - t[0]) as f64 * gpu.props.limits.timestamp_period as f64 / 1e3),
                        _ => gpu_clock = false,
                    }
                }
                cpu_best[i] = cpu_best[i].min(cpu_us);
            }
        }
        // A timestamp interval shorter than a tenth of the submission's wall time did not
        // enclose the work: llvmpipe writes a timestamp when it reaches it, not when the work
        // before it is done. The CPU clock around submit and wait times it then.
        // On a CPU device (llvmpipe) timestamps are that clock anyway, and do not enclose the
        // work: the CPU clock times it there.
        gpu_clock &= gpu.props.device_type != vk::PhysicalDeviceType::CPU && (0..2).all(|i| gpu_best[i] * 10.0 >= cpu_best[i]);
        let best = if gpu_clock { gpu_best } else { cpu_best };
        Ok((best[0], best[1], gpu_clock, setup))
    }

    /// Records `record` into `cmd`, submits it and waits.
    fn submit(&self, gpu: &Gpu, cmd: vk::CommandBuffer, record: impl FnOnce(vk::CommandBuffer) -> AoResult<()>) -> AoResult<()> {
        let d = &gpu.device;
        // SAFETY: the buffer is ours and idle (every submit is waited for).
        unsafe {
            d.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty()).vk("vkResetCommandBuffer")?;
            let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            d.begin_command_buffer(cmd, &begin).vk("vkBeginCommandBuffer")?;
        }
        let recorded = record(cmd);
        // SAFETY: recording; ended even when recording failed, so the buffer can be reset.
        let ended = unsafe { d.end_command_buffer(cmd) }.vk("vkEndCommandBuffer");
        recorded?;
        ended?;
        let cmds = [cmd];
        let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
        // SAFETY: the queue is the library's (embedded device, AO_Initialize) or held by the
        // caller as for any AO_Resize (engine device); the fence is unsignalled.
        crate::vk::fault::guard("vkQueueSubmit", || unsafe { d.queue_submit(gpu.queue, &submit, self.fence) })?;
        // SAFETY: the fence was just submitted.
        let waited = unsafe { d.wait_for_fences(&[self.fence], true, u64::MAX) }.vk("vkWaitForFences");
        // SAFETY: the fence is signalled or its submit failed; nothing waits on it.
        unsafe { d.reset_fences(&[self.fence]) }.vk("vkResetFences")?;
        waited
    }

    /// Frees what was made (the device is idle: every submission was waited for, or none ran).
    fn destroy(mut self, gpu: &Gpu, kernels: &mut Kernels) {
        let d = &gpu.device;
        // A failed wait leaves the GPU's state unknown: wait for the device before freeing.
        let _ = gpu.wait_idle();
        // SAFETY: nothing uses these any more; null handles are ignored.
        unsafe {
            d.destroy_query_pool(self.queries, None);
            d.destroy_fence(self.fence, None);
            d.destroy_command_pool(self.cmd_pool, None);
        }
        if let Err(e) = kernels.get(KernelId::Fused).reset_sets(gpu) {
            crate::log::emit(&format!("calibration: {e}"));
        }
        // Its pipelines go too: a Resize builds what its plan needs, and counts it, as without
        // the calibration (an engine device calibrates before its first plan's pipelines).
        kernels.retain(gpu, &[]);
        for i in self.depth.iter_mut().chain(self.out.iter_mut()) {
            i.destroy(gpu);
        }
        for b in self.tiles.iter_mut().chain(self.staging.iter_mut()) {
            b.destroy(gpu);
        }
    }
}

/// The calibration's hardware depth (the calibration camera's): floor rows rising from 3 to 7
/// view units with 16-pixel steps of 0.5 in a checkerboard, so that valleys pass and fail as on
/// a scene.
fn calibration_depth() -> Vec<u8> {
    let (near, far) = (0.1f64, 1000.0f64);
    let q = far / (far - near);
    (0..SIZE * SIZE)
        .flat_map(|i| {
            let (x, y) = (i % SIZE, i / SIZE);
            let z = 3.0 + 4.0 * y as f64 / SIZE as f64 + 0.5 * (((x / 16) + (y / 16)) % 2) as f64;
            ((q * (1.0 - near / z)) as f32).to_le_bytes()
        })
        .collect()
}

/// The whole of `buffer`, written by a transfer, made visible to `next`.
fn written(buffer: vk::Buffer, next: vk::AccessFlags) -> vk::BufferMemoryBarrier<'static> {
    vk::BufferMemoryBarrier::default()
        .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
        .dst_access_mask(next)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(buffer)
        .offset(0)
        .size(vk::WHOLE_SIZE)
}

/// Orders a dispatch's AO writes after the previous one's.
fn write_after_write(d: &ash::Device, cmd: vk::CommandBuffer) {
    let b = [vk::MemoryBarrier::default().src_access_mask(vk::AccessFlags::SHADER_WRITE).dst_access_mask(vk::AccessFlags::SHADER_WRITE)];
    let cs = vk::PipelineStageFlags::COMPUTE_SHADER;
    // SAFETY: cmd is recording outside a render pass.
    unsafe { d.cmd_pipeline_barrier(cmd, cs, cs, vk::DependencyFlags::empty(), &b, &[], &[]) };
}

