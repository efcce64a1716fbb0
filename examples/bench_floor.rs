//! The floor benchmark: the library's fused full-resolution HDAO pass against the
//! floors of the same device in the same run: a bandwidth floor (read each pixel's depth, write
//! one R8 texel), a compute floor (the same valley loop on positions synthesised from the
//! invocation id: no memory traffic), a naive kernel (every tap fetched from the depth image, no
//! shared memory), and bench-only variants of the fused kernel (group size, apron, fp32 tile,
//! sky test, image loads) that test what keeps it from its floor. The library's kernel is the
//! committed `spirv/hdao_comp.spv` (`amd_ao::shaders::HDAO_COMP`), dispatched by this harness
//! with the library's push constants; its output is checked equal to the library's own AO image.
//!
//! Every variant is a pre-recorded command buffer with one dispatch, submitted on its own and
//! waited for with a fence, timed by the CPU clock (llvmpipe's timestamps land a pass late);
//! variants are interleaved round by round, in an order rotated each round, after warm-up
//! rounds (llvmpipe compiles at first dispatch), and the medians are reported.
//!
//! `cargo run --release --features testkit --example bench_floor -- [--size WxH]... [--rounds N]
//! [--valleys 8|16|24|32] [--quick]`

use amd_ao::error::AoResult;
use amd_ao::hdao::{CameraConstants, FovMode, NormalDecode};
use amd_ao::passes::hdao::HdaoPush;
use amd_ao::passes::kernel::{Binding, Groups, Kernel, Res, SpecKey};
use amd_ao::testkit::pipeline::{self as pl, default_layer, Upsample};
use amd_ao::testkit::reference::TapKind;
use amd_ao::testkit::runner::{HostRunner, RandomSource, RunConfig};
use amd_ao::testkit::scenes::{self, Scene, SceneKind};
use amd_ao::testkit::tradeoff::median;
use amd_ao::vk::device::{Gpu, VALIDATION_MESSAGES};
use amd_ao::vk::pipeline;
use amd_ao::vk::resources::{color_barrier, HostBuffer, Image};
use ash::vk;
use std::time::Instant;


/// A benchmark-only kernel from benches/shaders (its build.sh), by the stem of its name.
macro_rules! bench_spv {
    ($stem:literal) => {
        include_bytes!(concat!("../benches/shaders/bench_", $stem, "_comp.spv")) as &[u8]
    };
}

fn fail(what: &str) -> ! {
    eprintln!("bench_floor: {what}");
    std::process::exit(1)
}

fn ok<T>(r: AoResult<T>) -> T {
    r.unwrap_or_else(|e| fail(&e.to_string()))
}

fn vk_ok<T>(r: Result<T, vk::Result>, what: &str) -> T {
    r.unwrap_or_else(|e| fail(&format!("{what}: {e:?}")))
}

/// What a row is: the rows the ratios are taken against are tagged.
#[derive(Clone, Copy, PartialEq)]
enum Role {
    Overhead,
    Bandwidth,
    Compute,
    Library,
    LibraryFp32,
    Naive,
    NaiveF16,
    Variant,
}

struct Variant {
    name: String,
    role: Role,
    /// None: the empty submission (one barrier, no dispatch).
    kernel: Option<Kernel>,
    /// The library's kernel runs over a tile list (every tile listed here, as the library's
    /// classification lists every tile of a frame without sky).
    tiles: Option<HostBuffer>,
    cmd: vk::CommandBuffer,
    samples: Vec<f64>,
    output: Vec<u8>,
}

/// A variant's kernel: SPIR-V, input layout, specialization, group size.
type KernelDesc<'a> = (&'a [u8], Input, SpecKey, u32);

/// Which set-0 layout a kernel reads depth through.
#[derive(Clone, Copy)]
enum Input {
    Sampled,
    StorageImage,
}

/// The device objects of one size: the depth (R32F, GENERAL, sampled and storage), the R8
/// output every variant writes, and its read-back buffer.
struct Harness {
    gpu: Gpu,
    sampler: vk::Sampler,
    layouts: [vk::DescriptorSetLayout; 2],
    input_pool: vk::DescriptorPool,
    input_sets: [vk::DescriptorSet; 2],
    depth: Image,
    out: Image,
    readback: HostBuffer,
    pool: vk::CommandPool,
    readback_cmd: vk::CommandBuffer,
    fence: vk::Fence,
    extent: vk::Extent2D,
}

impl Harness {
    fn new(scene: &Scene) -> Harness {
        let gpu = ok(Gpu::create_embedded());
        let d = gpu.device.clone();
        let extent = vk::Extent2D { width: scene.width, height: scene.height };
        let texels = extent.width as u64 * extent.height as u64;
        let cs = vk::ShaderStageFlags::COMPUTE;
        // The kernels only texelFetch; nearest filtering and max_lod 0 are the defaults.
        let clamp = vk::SamplerAddressMode::CLAMP_TO_EDGE;
        let sampler_info = vk::SamplerCreateInfo::default().address_mode_u(clamp).address_mode_v(clamp).address_mode_w(clamp);
        // SAFETY: valid create infos; everything is destroyed in `destroy`.
        let sampler = vk_ok(unsafe { d.create_sampler(&sampler_info, None) }, "vkCreateSampler");
        let binding = |b: u32, ty: vk::DescriptorType| {
            vk::DescriptorSetLayoutBinding::default().binding(b).descriptor_type(ty).descriptor_count(1).stage_flags(cs)
        };
        let sampled = [binding(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER), binding(1, vk::DescriptorType::COMBINED_IMAGE_SAMPLER)];
        let storage = [binding(0, vk::DescriptorType::STORAGE_IMAGE), binding(1, vk::DescriptorType::COMBINED_IMAGE_SAMPLER)];
        let layouts = [ok(pipeline::set_layout(&gpu, &sampled)), ok(pipeline::set_layout(&gpu, &storage))];
        let sizes = [
            vk::DescriptorPoolSize { ty: vk::DescriptorType::COMBINED_IMAGE_SAMPLER, descriptor_count: 3 },
            vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_IMAGE, descriptor_count: 1 },
        ];
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(2).pool_sizes(&sizes);
        let input_pool = vk_ok(unsafe { d.create_descriptor_pool(&info, None) }, "vkCreateDescriptorPool");
        let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(input_pool).set_layouts(&layouts);
        let sets = vk_ok(unsafe { d.allocate_descriptor_sets(&alloc) }, "vkAllocateDescriptorSets");
        let input_sets = [sets[0], sets[1]];

        let color = vk::ImageAspectFlags::COLOR;
        let depth_usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_DST;
        let depth = ok(Image::new(&gpu, vk::Format::R32_SFLOAT, extent, depth_usage, color));
        let out_usage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC;
        let out = ok(Image::new(&gpu, vk::Format::R8_UNORM, extent, out_usage, color));
        let readback = ok(HostBuffer::new(&gpu, texels, vk::BufferUsageFlags::TRANSFER_DST));
        let mut upload = ok(HostBuffer::new(&gpu, texels * 4, vk::BufferUsageFlags::TRANSFER_SRC));

        let g = vk::ImageLayout::GENERAL;
        let info = |img: vk::ImageView, layout| [vk::DescriptorImageInfo { sampler, image_view: img, image_layout: layout }];
        let (i0, i1) = (info(depth.view, g), info(depth.view, g));
        let writes = [
            vk::WriteDescriptorSet::default().dst_set(input_sets[0]).dst_binding(0)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER).image_info(&i0),
            // The normal binding: depth-only kernels never read it, but it must be valid.
            vk::WriteDescriptorSet::default().dst_set(input_sets[0]).dst_binding(1)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER).image_info(&i1),
            vk::WriteDescriptorSet::default().dst_set(input_sets[1]).dst_binding(0)
                .descriptor_type(vk::DescriptorType::STORAGE_IMAGE).image_info(&i0),
            vk::WriteDescriptorSet::default().dst_set(input_sets[1]).dst_binding(1)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER).image_info(&i1),
        ];
        // SAFETY: the sets are new and unused.
        unsafe { d.update_descriptor_sets(&writes, &[]) };

        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(gpu.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        let pool = vk_ok(unsafe { d.create_command_pool(&pool_info, None) }, "vkCreateCommandPool");
        let fence = vk_ok(unsafe { d.create_fence(&vk::FenceCreateInfo::default(), None) }, "vkCreateFence");
        let mut h = Harness {
            gpu,
            sampler,
            layouts,
            input_pool,
            input_sets,
            depth,
            out,
            readback,
            pool,
            readback_cmd: vk::CommandBuffer::null(),
            fence,
            extent,
        };

        // Upload the depth and put both images in GENERAL, once.
        // SAFETY: the buffer is mapped, coherent and holds `texels` floats.
        unsafe { std::ptr::copy_nonoverlapping(scene.depth.as_ptr(), upload.mapped as *mut f32, texels as usize) };
        let cmd = h.command_buffer();
        let region = h.region();
        let (di, oi) = (h.depth.image, h.out.image);
        // SAFETY: cmd is new; the images are ours.
        unsafe {
            h.begin(cmd);
            let ud = vk::ImageLayout::UNDEFINED;
            let dst = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
            let pre = [
                color_barrier(di, ud, dst, vk::AccessFlags::empty(), vk::AccessFlags::TRANSFER_WRITE),
                color_barrier(oi, ud, g, vk::AccessFlags::empty(), vk::AccessFlags::SHADER_WRITE),
            ];
            d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, vk::PipelineStageFlags::TRANSFER | vk::PipelineStageFlags::COMPUTE_SHADER,
                vk::DependencyFlags::empty(), &[], &[], &pre);
            d.cmd_copy_buffer_to_image(cmd, upload.buffer, di, dst, &[region]);
            let post = [color_barrier(di, dst, g, vk::AccessFlags::TRANSFER_WRITE, vk::AccessFlags::SHADER_READ)];
            d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::COMPUTE_SHADER,
                vk::DependencyFlags::empty(), &[], &[], &post);
            vk_ok(d.end_command_buffer(cmd), "vkEndCommandBuffer");
        }
        h.submit(cmd);
        upload.destroy(&h.gpu);

        // The read-back: the output image to the host buffer.
        let rb = h.command_buffer();
        // SAFETY: rb is new.
        unsafe {
            h.begin(rb);
            let m = [vk::MemoryBarrier::default().src_access_mask(vk::AccessFlags::SHADER_WRITE).dst_access_mask(vk::AccessFlags::TRANSFER_READ)];
            d.cmd_pipeline_barrier(rb, vk::PipelineStageFlags::COMPUTE_SHADER, vk::PipelineStageFlags::TRANSFER,
                vk::DependencyFlags::empty(), &m, &[], &[]);
            d.cmd_copy_image_to_buffer(rb, oi, g, h.readback.buffer, &[region]);
            let m = [vk::MemoryBarrier::default().src_access_mask(vk::AccessFlags::TRANSFER_WRITE).dst_access_mask(vk::AccessFlags::HOST_READ)];
            d.cmd_pipeline_barrier(rb, vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::HOST,
                vk::DependencyFlags::empty(), &m, &[], &[]);
            vk_ok(d.end_command_buffer(rb), "vkEndCommandBuffer");
        }
        h.readback_cmd = rb;
        h
    }

    fn region(&self) -> vk::BufferImageCopy {
        let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
        vk::BufferImageCopy::default().image_subresource(layers).image_extent(self.extent.into())
    }

    fn command_buffer(&self) -> vk::CommandBuffer {
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: a live pool.
        vk_ok(unsafe { self.gpu.device.allocate_command_buffers(&alloc) }, "vkAllocateCommandBuffers")[0]
    }

    /// # Safety
    /// `cmd` is from this harness's pool and not pending.
    unsafe fn begin(&self, cmd: vk::CommandBuffer) {
        vk_ok(self.gpu.device.begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default()), "vkBeginCommandBuffer");
    }

    /// Submits `cmd` alone and waits for it; returns the wall time in ms.
    fn submit(&self, cmd: vk::CommandBuffer) -> f64 {
        let d = &self.gpu.device;
        let cmds = [cmd];
        let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
        let t = Instant::now();
        // SAFETY: cmd is executable and not pending (every submit is waited for).
        unsafe {
            vk_ok(d.queue_submit(self.gpu.queue, &submit, self.fence), "vkQueueSubmit");
            vk_ok(d.wait_for_fences(&[self.fence], true, u64::MAX), "vkWaitForFences");
            let ms = t.elapsed().as_secs_f64() * 1e3;
            vk_ok(d.reset_fences(&[self.fence]), "vkResetFences");
            ms
        }
    }

    /// A variant: its kernel (None: an empty submission) and its pre-recorded command buffer.
    fn variant(&self, name: String, role: Role, kernel: Option<KernelDesc>, push: &HdaoPush) -> Variant {
        let d = &self.gpu.device;
        let cmd = self.command_buffer();
        let mut made = None;
        let mut tiles = None;
        // SAFETY: cmd is new; the objects are live until `destroy`.
        unsafe {
            self.begin(cmd);
            // The previous submission's dispatch or read-back of the output image comes first.
            let g = vk::ImageLayout::GENERAL;
            let b = [color_barrier(self.out.image, g, g, vk::AccessFlags::SHADER_WRITE, vk::AccessFlags::SHADER_WRITE)];
            d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::COMPUTE_SHADER, vk::DependencyFlags::empty(), &[], &[], &b);
            if let Some((spv, input, spec, local)) = kernel {
                let layout = self.layouts[input as usize];
                let size = std::mem::size_of::<HdaoPush>() as u32;
                let groups = [self.extent.width.div_ceil(local), self.extent.height.div_ceil(local)];
                if role == Role::Library {
                    // The library's kernel: set 1 = (AO image, tile list), one group per listed tile.
                    let n = groups[0] * groups[1];
                    let buf = ok(HostBuffer::new(&self.gpu, 16 + 4 * n as u64, vk::BufferUsageFlags::STORAGE_BUFFER));
                    let mut words = vec![n, 1, 1, 0];
                    words.extend((0..n).map(|i| (i % groups[0]) | ((i / groups[0]) << 10)));
                    std::ptr::copy_nonoverlapping(words.as_ptr() as *const u8, buf.mapped, words.len() * 4);
                    let mut k = ok(Kernel::new(&self.gpu, "bench", spv, layout, &[Binding::Storage, Binding::Buffer], None, size));
                    ok(k.prepare(&self.gpu, &spec));
                    let own = ok(k.own_set_with(&self.gpu, self.sampler, &[Res::View(self.out.view), Res::Buffer(buf.buffer)]));
                    ok(k.dispatch(&self.gpu, cmd, &spec, self.input_sets[input as usize], own, None, push.bytes(), Groups::Direct([n, 1])));
                    made = Some(k);
                    tiles = Some(buf);
                } else {
                    let mut k = ok(Kernel::new(&self.gpu, "bench", spv, layout, &[Binding::Storage], None, size));
                    ok(k.prepare(&self.gpu, &spec));
                    let own = ok(k.own_set(&self.gpu, self.sampler, &[self.out.view]));
                    ok(k.dispatch(&self.gpu, cmd, &spec, self.input_sets[input as usize], own, None, push.bytes(), Groups::Direct(groups)));
                    made = Some(k);
                }
            }
            vk_ok(d.end_command_buffer(cmd), "vkEndCommandBuffer");
        }
        Variant { name, role, kernel: made, tiles, cmd, samples: Vec::new(), output: Vec::new() }
    }

    /// Runs `v` once and reads its output back.
    fn output(&self, v: &Variant) -> Vec<u8> {
        self.submit(v.cmd);
        self.submit(self.readback_cmd);
        let n = self.readback.size as usize;
        // SAFETY: mapped, coherent, `size` bytes, written by the copy we waited for.
        unsafe { std::slice::from_raw_parts(self.readback.mapped as *const u8, n) }.to_vec()
    }

    fn destroy(mut self, variants: Vec<Variant>) {
        ok(self.gpu.wait_idle());
        let d = self.gpu.device.clone();
        for mut v in variants {
            if let Some(k) = v.kernel.as_mut() {
                k.destroy(&self.gpu);
            }
            if let Some(b) = v.tiles.as_mut() {
                b.destroy(&self.gpu);
            }
        }
        // SAFETY: the device is idle; every object is ours.
        unsafe {
            d.destroy_fence(self.fence, None);
            d.destroy_command_pool(self.pool, None);
            d.destroy_descriptor_pool(self.input_pool, None);
            for l in self.layouts {
                d.destroy_descriptor_set_layout(l, None);
            }
            d.destroy_sampler(self.sampler, None);
        }
        self.readback.destroy(&self.gpu);
        self.out.destroy(&self.gpu);
        self.depth.destroy(&self.gpu);
    }
}

fn max_diff(a: &[u8], b: &[u8]) -> (u8, usize) {
    let mut worst = 0u8;
    let mut count = 0usize;
    for (&x, &y) in a.iter().zip(b) {
        let d = x.abs_diff(y);
        worst = worst.max(d);
        count += (d != 0) as usize;
    }
    (worst, count)
}

struct Args {
    sizes: Vec<(u32, u32)>,
    rounds: usize,
    valleys: usize,
    quick: bool,
}

fn parse_args() -> Args {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut a = Args { sizes: Vec::new(), rounds: 9, valleys: 16, quick: false };
    let mut i = 0;
    while i < args.len() {
        let next = args.get(i + 1).map(String::as_str).unwrap_or("");
        match args[i].as_str() {
            "--size" => {
                let wh = next.split_once('x').and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)));
                a.sizes.push(wh.unwrap_or_else(|| fail(&format!("--size {next}: expected WxH"))));
                i += 1;
            }
            "--rounds" => {
                a.rounds = next.parse().unwrap_or_else(|_| fail(&format!("--rounds {next}")));
                i += 1;
            }
            "--valleys" => {
                a.valleys = next.parse().unwrap_or(0);
                if ![8, 16, 24, 32].contains(&a.valleys) {
                    fail(&format!("--valleys {next}: 8, 16, 24 or 32"));
                }
                i += 1;
            }
            "--quick" => a.quick = true,
            other => fail(&format!("unknown argument {other}")),
        }
        i += 1;
    }
    if a.sizes.is_empty() {
        a.sizes = if a.quick { vec![(640, 360)] } else { vec![(1920, 1080)] };
    }
    if a.quick {
        a.rounds = a.rounds.min(3);
    }
    a
}

fn main() {
    let args = parse_args();
    for &(w, h) in &args.sizes {
        run_size(w, h, &args);
    }
}

fn run_size(w: u32, h: u32, args: &Args) {
    let valleys = args.valleys;
    let scene = scenes::render(SceneKind::Room, w, h);
    let cfg = RunConfig::new(valleys, None);
    let cam = CameraConstants::new(&scene.camera, FovMode::Amd);
    let push = HdaoPush::new(w, h, &cam, &cfg.params, NormalDecode::Amd.index());
    // The taps' largest offset: the apron they need (hdao.comp's tile has 16).
    let apron = amd_ao::hdao::taps(valleys).iter().flat_map(|t| [t[0].abs(), t[1].abs()]).max().unwrap_or(16) as u32;

    let harness = Harness::new(&scene);
    let device = harness.gpu.device_name();
    let v = valleys as u32;
    let lib_spec: SpecKey = vec![(0, v), (1, 0), (2, 0)];
    let lib_fp32: SpecKey = vec![(0, v), (1, 0), (2, 0), (12, 1)];
    let one: SpecKey = vec![(0, v)];
    let var = |l: u32, a: u32| -> SpecKey { vec![(0, v), (3, l), (4, a)] };
    use Input::{Sampled as S, StorageImage as I};
    let mut rows: Vec<(String, Role, Option<KernelDesc>)> = vec![
        ("empty submission (one barrier)".into(), Role::Overhead, None),
        ("bandwidth floor (1 depth read + 1 R8 write per pixel)".into(), Role::Bandwidth, Some((bench_spv!("bandwidth"), S, one.clone(), 32))),
        ("compute floor (valley loop, synthetic positions)".into(), Role::Compute, Some((bench_spv!("compute"), S, one.clone(), 32))),
        ("**amd_ao fused AO pass** (hdao_comp.spv)".into(), Role::Library, Some((amd_ao::shaders::HDAO_COMP, S, lib_spec, 32))),
        ("amd_ao fused AO pass, m_WorkingPrecision FP32 (hdao_comp.spv)".into(), Role::LibraryFp32, Some((amd_ao::shaders::HDAO_COMP, S, lib_fp32, 32))),
        ("naive (taps from the depth image, fp32 xy)".into(), Role::Naive, Some((bench_spv!("naive"), S, one.clone(), 32))),
        ("naive, xy rounded to fp16 as in the tile".into(), Role::NaiveF16, Some((bench_spv!("naive_f16"), S, one.clone(), 32))),
        ("variant: group 32, apron 16 (tile by loop: control)".into(), Role::Variant, Some((bench_spv!("hdao"), S, var(32, 16), 32))),
        (format!("variant: group 32, apron {apron}"), Role::Variant, Some((bench_spv!("hdao"), S, var(32, apron), 32))),
        ("variant: group 16, apron 16".into(), Role::Variant, Some((bench_spv!("hdao"), S, var(16, 16), 16))),
        (format!("variant: group 16, apron {apron}"), Role::Variant, Some((bench_spv!("hdao"), S, var(16, apron), 16))),
        ("variant: group 32, apron 16, sky from the tile".into(), Role::Variant, Some((bench_spv!("hdao_sky"), S, var(32, 16), 32))),
        ("variant: group 32, apron 16, imageLoad depth".into(), Role::Variant, Some((bench_spv!("hdao_image"), I, var(32, 16), 32))),
        (format!("variant: group 32, apron {apron}, sky from the tile"), Role::Variant, Some((bench_spv!("hdao_sky"), S, var(32, apron), 32))),
    ];
    // The fp32 tile (12 B a texel) fits 32 KiB only with the smaller apron.
    if (32 + 2 * apron).pow(2) * 12 <= 32768 {
        rows.push((format!("variant: group 32, apron {apron}, fp32 xyz tile"), Role::Variant, Some((bench_spv!("hdao_vec3"), S, var(32, apron), 32))));
    }
    rows.push(("variant: group 32, apron 16, one uvec2 array (packed xy, z bits)".into(), Role::Variant, Some((bench_spv!("hdao_packed"), S, var(32, 16), 32))));
    // Timing only: without the barrier the taps read cells not filled yet (its output differs);
    // against the row above it tells the barrier's cost from the shared loads'.
    rows.push((
        "variant: group 32, apron 16, one uvec2 array, no barrier (timing only, wrong output)".into(),
        Role::Variant,
        Some((bench_spv!("hdao_packed_nobarrier"), S, var(32, 16), 32)),
    ));
    rows.push(("variant: group 32, apron 16, 2D fill".into(), Role::Variant, Some((bench_spv!("hdao_fill2d"), S, var(32, 16), 32))));
    rows.push((format!("variant: group 32, apron {apron}, 2D fill"), Role::Variant, Some((bench_spv!("hdao_fill2d"), S, var(32, apron), 32))));
    rows.push(("variant: group 32, apron 16, z-only tile (xy per tap)".into(), Role::Variant, Some((bench_spv!("hdao_z"), S, var(32, 16), 32))));
    rows.push((format!("variant: group 32, apron {apron}, z-only tile, 2D fill, sky from the tile"), Role::Variant, Some((bench_spv!("hdao_z_sky"), S, var(32, apron), 32))));
    rows.push((format!("variant: group 16, apron {apron}, z-only tile, 2D fill, sky from the tile"), Role::Variant, Some((bench_spv!("hdao_z_sky"), S, var(16, apron), 16))));
    rows.push(("variant: group 16, apron 16, fp32 xyz tile".into(), Role::Variant, Some((bench_spv!("hdao_vec3"), S, var(16, 16), 16))));
    let mut variants: Vec<Variant> = rows.into_iter().map(|(n, r, k)| harness.variant(n, r, k, &push)).collect();

    // The library itself (its own device), for the output check and the cross-check time.
    let mut runner = HostRunner::new(false).unwrap_or_else(|e| fail(&e));
    runner.run(&scene, &cfg).unwrap_or_else(|e| fail(&e));
    // SAFETY: m_pOpaque is the context AO_Initialize made; the runner owns the desc.
    let ctx = unsafe { (runner.desc.m_pOpaque as *mut amd_ao::context::Context).as_mut() }.unwrap_or_else(|| fail("no context"));
    let stages = ok(ctx.read_stages());
    let lib_ao: Vec<u8> = stages
        .get(amd_ao::context::StageKind::Full, 0)
        .unwrap_or_else(|| fail("no AO image"))
        .iter()
        .map(|&f| (f * 255.0).round() as u8)
        .collect();

    // Outputs (this also compiles every pipeline: warm-up 1).
    for v in variants.iter_mut() {
        v.output = harness.output(v);
    }
    let lib_out = variants.iter().find(|v| v.role == Role::Library).map(|v| v.output.clone()).unwrap_or_default();
    let (lib_vs_ctx, _) = max_diff(&lib_out, &lib_ao);
    if lib_vs_ctx != 0 || lib_out.len() != lib_ao.len() {
        fail(&format!("the harness's dispatch of hdao_comp.spv differs from the library's AO image by {lib_vs_ctx}/255"));
    }

    let warm = 2;
    let mut lib_profiled: Vec<f64> = Vec::new();
    let total = warm + args.rounds;
    for round in 0..total {
        let n = variants.len() + 1;
        for j in 0..n {
            let i = (j + round) % n; // rotated order
            if i == variants.len() {
                let t = runner.run_desc_profiled(&scene).unwrap_or_else(|e| fail(&e));
                if round >= warm {
                    lib_profiled.push(t.m_AoPassMs as f64);
                }
                continue;
            }
            let ms = harness.submit(variants[i].cmd);
            if round >= warm {
                variants[i].samples.push(ms);
            }
        }
        eprint!("\r{w}x{h}: round {}/{total}", round + 1);
    }
    eprintln!();

    let med = |r: Role| variants.iter().find(|v| v.role == r).map(|v| median(&v.samples)).unwrap_or(f64::NAN);
    let (bw, cp, lib, naive) = (med(Role::Bandwidth), med(Role::Compute), med(Role::Library), med(Role::Naive));
    let floor = bw.max(cp);
    let out_of = |r: Role| variants.iter().find(|v| v.role == r).map(|v| v.output.clone()).unwrap_or_default();
    let (naive_out, naive16_out) = (out_of(Role::Naive), out_of(Role::NaiveF16));

    println!();
    println!("## Floors, {w}x{h}, {valleys} valleys, fixed taps, depth only (room scene)");
    println!();
    println!("Device: {device}. Median of {} interleaved rounds after {warm} warm-up rounds; each pass its own submission + fence wait, CPU clock.", args.rounds);
    println!();
    println!("| pass | median ms | / max(floors) | vs amd_ao | output vs amd_ao; vs naive fp32 (max diff /255, texels differing) |");
    println!("|---|---|---|---|---|");
    for v in &variants {
        let m = median(&v.samples);
        let diff = match v.role {
            Role::Library => "equal to the library's AO image".to_string(),
            Role::LibraryFp32 | Role::Naive | Role::NaiveF16 | Role::Variant => {
                let (d, c) = max_diff(&v.output, &lib_out);
                let (e, f) = max_diff(&v.output, &out_of(Role::Naive));
                format!("{d}, {c}; {e}, {f}")
            }
            _ => String::new(),
        };
        let ratio = if v.role == Role::Overhead { String::new() } else { format!("{:.2}", m / floor) };
        let vs = if v.role == Role::Overhead { String::new() } else { format!("{:.2}x", m / lib) };
        println!("| {} | {m:.2} | {ratio} | {vs} | {diff} |", v.name);
    }
    let lp = median(&lib_profiled);
    println!("| amd_ao AO pass through AO_RenderHostMemory (profiled, cross-check) | {lp:.2} | {:.2} | {:.2}x | |", lp / floor, lp / lib);
    println!();
    let (naive16, lib32) = (med(Role::NaiveF16), med(Role::LibraryFp32));
    println!("amd_ao fused pass / max(floors) = {:.2} (bandwidth floor {bw:.2} ms, compute floor {cp:.2} ms).", lib / floor);
    println!("Speed-up over the naive kernel of the same output (target >= 1.5x): AMD's precision {:.2}x (naive with fp16 xy / fused), FP32 working precision {:.2}x (naive fp32 / fused FP32); the fused pass in AMD's precision against the naive fp32 kernel (not the same output): {:.2}x.", naive16 / lib, naive / lib32, naive / lib);
    let (nd, nc) = max_diff(&naive_out, &lib_out);
    let (hd, hc) = max_diff(&naive16_out, &lib_out);
    println!("Naive vs amd_ao output: max difference {nd}/255 over {nc} of {} texels (fp32 xy in the naive kernel, fp16 in the tile); with xy rounded to fp16: {hd}/255 over {hc} texels.", naive_out.len());
    if std::env::var(amd_ao::vk::device::ENV_VALIDATION).is_ok_and(|v| v == "1") {
        println!("Validation messages: {}", VALIDATION_MESSAGES.load(std::sync::atomic::Ordering::SeqCst));
    }
    if hd > 1 || naive16_out.len() != lib_out.len() {
        fail(&format!("the naive kernel (fp16 xy) differs from amd_ao by {hd}/255 (> 1/255)"));
    }
    drop(runner);
    harness.destroy(variants);
    per_pass(&scene, valleys, args.rounds, bw, cp);
}

/// Every pass of the library against the floors of the same run: profiled frames (each pass
/// submitted on its own, CPU clock) of three set-ups, interleaved round by round.
fn per_pass(scene: &Scene, valleys: usize, rounds: usize, bw: f64, cp: f64) {
    let mut v1 = pl::amd_v1_layers(valleys, TapKind::Fixed, false);
    for l in v1.iter_mut().flatten() {
        l.blur_radius = Some(4);
    }
    let setups: Vec<(&str, Vec<Option<pl::LayerDesc>>, f64)> = vec![
        ("one layer (fused)", vec![Some(default_layer(1.0, 1, valleys, TapKind::Fixed, false)), None, None], 1.0),
        ("de-interleaved 4x4", vec![Some(default_layer(1.0, 4, valleys, TapKind::Fixed, false)), None, None], 1.0),
        // The AO of v1.0's layers covers 1 + 1/16 + 1/64 of the full-resolution pixels.
        ("AMD v1.0 + blur 4", v1, 1.0 + 1.0 / 16.0 + 1.0 / 64.0),
    ];
    let mut runs: Vec<(HostRunner, Vec<amd_ao::ffi::desc::AO_TIMINGS>)> = setups
        .iter()
        .map(|(_, layers, _)| {
            let mut r = HostRunner::new(false).unwrap_or_else(|e| fail(&e));
            r.configure_pipeline(scene, layers, RandomSource::Cb, false, Upsample::Point);
            (r, Vec::new())
        })
        .collect();
    for round in 0..rounds + 2 {
        for (r, t) in runs.iter_mut() {
            let p = r.run_desc_profiled(scene).unwrap_or_else(|e| fail(&e));
            if round >= 2 {
                t.push(p);
            }
        }
    }
    let med = |t: &[amd_ao::ffi::desc::AO_TIMINGS], f: &dyn Fn(&amd_ao::ffi::desc::AO_TIMINGS) -> f32| {
        median(&t.iter().map(|x| f(x) as f64).collect::<Vec<_>>())
    };
    println!();
    println!("## Every pass against the floors, {}x{}, {valleys} valleys, fixed taps, depth only", scene.width, scene.height);
    println!();
    println!("Profiled frames of the library (each pass submitted on its own, CPU clock), median of {rounds} interleaved rounds, in the same run as the floors above (bandwidth floor {bw:.2} ms: one depth read and one R8 write per full-resolution pixel; compute floor {cp:.2} ms: the valley loop of every full-resolution pixel). AO: classification + AO passes, against the compute floor times the pixels the AO covers; every other pass against the bandwidth floor.");
    println!();
    println!("| set-up | pass | median ms | / floor |");
    println!("|---|---|---|---|");
    for ((name, _, cover), (_, t)) in setups.iter().zip(&runs) {
        let rows: [(&str, f64, f64); 6] = [
            ("pre-process", med(t, &|x| x.m_PreprocessMs), bw),
            ("AO (classification + AO)", med(t, &|x| x.m_AoPassMs), cp * cover),
            ("upsample", med(t, &|x| x.m_UpsampleMs), bw),
            ("blur (flags, list, both directions)", med(t, &|x| x.m_BlurMs), bw),
            ("combine", med(t, &|x| x.m_CombineMs), bw),
            ("output", med(t, &|x| x.m_OutputPassMs), bw),
        ];
        for (pass, ms, floor) in rows {
            if ms > 0.0 {
                println!("| {name} | {pass} | {ms:.2} | {:.2} |", ms / floor);
            }
        }
    }
}
