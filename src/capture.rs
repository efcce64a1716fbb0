//! m_EnableCapture (AMD's DebugSerialize, extended): a frame rendered with the flag set has its
//! inputs and output copied on the GPU, in the frame's own command buffer, into a host buffer
//! (`spirv/capture.comp`), and an event is set behind the copy. `AO_Render` never waits: the
//! files are written by the first later call on the context that finds the event set (the
//! next `AO_Render`, or `AO_Resize` / `AO_ChangeLowResolution` / `AO_Release`, which wait for
//! the device first; the host-memory path writes them before it returns).
//!
//! Each capture is a folder `<dir>/capture_NNNN/` (dir: `$AMD_AO_CAPTURE_DIR`, default
//! `amd_ao_capture`): `desc.txt` (every desc field, `ffi::serialize`), `depth.f32`, `ao.f32`
//! and, with normals, `normals.f32` (raw little-endian f32: width×height, normals ×4, rows top
//! down), and `depth.png` (linear view depth, near black, farthest non-sky white, sky red),
//! `ao.png` (grey) and `normals.png` (RGB = the stored texel's xyz mapped from [-1, 1]).
//! `examples/replay.rs` (through `testkit::replay`) re-runs a capture and compares.

use crate::error::{AoError, AoResult};
use crate::ffi::desc::AO_RETURN_CODE;
use crate::hdao::CameraConstants;
use crate::vk::device::Gpu;
use crate::vk::pipeline;
use crate::vk::resources::{descriptor_write, HostBuffer};
use ash::vk;
use std::path::{Path, PathBuf};

/// Environment variable: the folder captures go into (default `amd_ao_capture`).
pub const ENV_CAPTURE_DIR: &str = "AMD_AO_CAPTURE_DIR";

/// Captures a context may have in flight at once; more are refused with a log line.
const MAX_PENDING: u32 = 4;

crate::push_constants! {
    pub struct CapturePush {
        pub size: [u32; 2],
        pub pow_intensity: f32,
        pub normals: u32,
    }
}

/// One recorded capture whose data the GPU may still be writing.
struct Pending {
    buffer: HostBuffer,
    event: vk::Event,
    set: vk::DescriptorSet,
    width: u32,
    height: u32,
    normals: bool,
    desc_text: String,
    depth: DepthModel,
}

/// How the capture turns its raw depth into view z for `depth.png`: the frame's camera
/// constants, depth convention and projection.
#[derive(Clone, Copy, Debug)]
pub struct DepthModel {
    pub camera: CameraConstants,
    pub reversed: bool,
    pub ortho: bool,
}

impl DepthModel {
    /// View z of hardware depth `d`, or None for sky (as the shaders decide it).
    fn view_z(&self, d: f32) -> Option<f32> {
        let sky = if self.reversed { !(d > 0.0) } else { !(d < 1.0) };
        if sky {
            return None;
        }
        let d = d.clamp(0.0, 1.0);
        let c = &self.camera;
        Some(if self.ortho {
            c.q_times_near + c.q * d
        } else if self.reversed {
            c.q_times_near / (c.q + d)
        } else {
            c.q_times_near / (c.q - d)
        })
    }
}

/// The capture pass and the captures in flight. Created at the first capture.
pub struct Capture {
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    module: vk::ShaderModule,
    pipeline: vk::Pipeline,
    pool: vk::DescriptorPool,
    pending: Vec<Pending>,
    /// Captures written so far by this context (the folder number continues from the files
    /// already in the folder).
    pub written: Vec<PathBuf>,
}

impl Capture {
    pub fn new(gpu: &Gpu, input_layout: vk::DescriptorSetLayout) -> AoResult<Capture> {
        let mut c = Capture {
            set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            module: vk::ShaderModule::null(),
            pipeline: vk::Pipeline::null(),
            pool: vk::DescriptorPool::null(),
            pending: Vec::new(),
            written: Vec::new(),
        };
        if let Err(e) = c.create(gpu, input_layout) {
            c.destroy(gpu);
            return Err(e);
        }
        Ok(c)
    }

    fn create(&mut self, gpu: &Gpu, input_layout: vk::DescriptorSetLayout) -> AoResult<()> {
        let cs = vk::ShaderStageFlags::COMPUTE;
        let bindings = [
            vk::DescriptorSetLayoutBinding::default()
                .binding(0)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .descriptor_count(1)
                .stage_flags(cs),
            vk::DescriptorSetLayoutBinding::default()
                .binding(1)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .descriptor_count(1)
                .stage_flags(cs),
        ];
        self.set_layout = pipeline::set_layout(gpu, &bindings)?;
        let sets = [input_layout, self.set_layout];
        let ranges = [vk::PushConstantRange { stage_flags: cs, offset: 0, size: std::mem::size_of::<CapturePush>() as u32 }];
        let info = vk::PipelineLayoutCreateInfo::default().set_layouts(&sets).push_constant_ranges(&ranges);
        // SAFETY (this function): valid create infos; everything is destroyed in `destroy`.
        self.layout = crate::vk::fault::guard("vkCreatePipelineLayout", || unsafe { gpu.device.create_pipeline_layout(&info, None) })?;
        self.module = pipeline::shader_module(gpu, crate::shaders::CAPTURE_COMP)?;
        self.pipeline = pipeline::compute_pipeline(gpu, self.layout, self.module, &pipeline::Specialization::new(&[]))?;
        let sizes = [
            vk::DescriptorPoolSize { ty: vk::DescriptorType::COMBINED_IMAGE_SAMPLER, descriptor_count: MAX_PENDING },
            vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_BUFFER, descriptor_count: MAX_PENDING },
        ];
        let pool = vk::DescriptorPoolCreateInfo::default()
            .flags(vk::DescriptorPoolCreateFlags::FREE_DESCRIPTOR_SET)
            .max_sets(MAX_PENDING)
            .pool_sizes(&sizes);
        self.pool = crate::vk::fault::guard("vkCreateDescriptorPool", || unsafe { gpu.device.create_descriptor_pool(&pool, None) })?;
        Ok(())
    }

    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    /// Records the capture of the frame into `cmd`, after the frame's last compute write of
    /// `ao_view` (GENERAL); `input` is the frame's depth and normal views (pushed as set 0).
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &mut self,
        gpu: &Gpu,
        cmd: vk::CommandBuffer,
        input: &crate::passes::kernel::InputViews,
        sampler: vk::Sampler,
        ao_view: vk::ImageView,
        push: CapturePush,
        desc_text: String,
        depth: DepthModel,
    ) -> AoResult<()> {
        if self.pending.len() as u32 >= MAX_PENDING {
            return Err(AoError::new(
                AO_RETURN_CODE::AO_RETURN_CODE_FAIL,
                format!("{MAX_PENDING} captures are still in flight; this frame is not captured"),
            ));
        }
        let (w, h) = (push.size[0], push.size[1]);
        let n = w as u64 * h as u64;
        let bytes = 4 * n * if push.normals != 0 { 6 } else { 2 };
        let mut buffer = HostBuffer::new(gpu, bytes, vk::BufferUsageFlags::STORAGE_BUFFER)?;
        let d = &gpu.device;
        // SAFETY (this block): valid create infos; on failure everything made here is freed.
        let event = match crate::vk::fault::guard("vkCreateEvent", || unsafe { d.create_event(&vk::EventCreateInfo::default(), None) }) {
            Ok(e) => e,
            Err(e) => {
                buffer.destroy(gpu);
                return Err(e);
            }
        };
        let layouts = [self.set_layout];
        let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.pool).set_layouts(&layouts);
        let set = match crate::vk::fault::guard("vkAllocateDescriptorSets", || unsafe { d.allocate_descriptor_sets(&alloc) }) {
            Ok(s) => s[0],
            Err(e) => {
                unsafe { d.destroy_event(event, None) };
                buffer.destroy(gpu);
                return Err(e);
            }
        };
        let image = [vk::DescriptorImageInfo { sampler, image_view: ao_view, image_layout: vk::ImageLayout::GENERAL }];
        let buf = [vk::DescriptorBufferInfo { buffer: buffer.buffer, offset: 0, range: vk::WHOLE_SIZE }];
        let writes = [
            descriptor_write(set, 0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER).image_info(&image),
            descriptor_write(set, 1, vk::DescriptorType::STORAGE_BUFFER).buffer_info(&buf),
        ];
        // The layout's set 0 is the push-descriptor input layout. Pushed first: a failure (the
        // context checked the extension, so none is expected) leaves nothing recorded.
        if let Err(e) = input.push(gpu, cmd, self.layout) {
            self.free(gpu, Pending { buffer, event, set, width: w, height: h, normals: push.normals != 0, desc_text, depth });
            return Err(e);
        }
        // SAFETY: cmd is recording outside a render pass (the caller's contract); the set and
        // buffer live until the event is seen set (or the device is idle).
        unsafe {
            d.update_descriptor_sets(&writes, &[]);
            // The AO image's last compute write, before this read.
            let m = [vk::MemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::SHADER_WRITE)
                .dst_access_mask(vk::AccessFlags::SHADER_READ)];
            d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::COMPUTE_SHADER, vk::PipelineStageFlags::COMPUTE_SHADER,
                vk::DependencyFlags::empty(), &m, &[], &[]);
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline);
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.layout, 1, &[set], &[]);
            d.cmd_push_constants(cmd, self.layout, vk::ShaderStageFlags::COMPUTE, 0, crate::passes::kernel::push_bytes(&push));
            d.cmd_dispatch(cmd, w.div_ceil(16), h.div_ceil(16), 1);
            let m = [vk::MemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::SHADER_WRITE)
                .dst_access_mask(vk::AccessFlags::HOST_READ)];
            d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::COMPUTE_SHADER, vk::PipelineStageFlags::HOST,
                vk::DependencyFlags::empty(), &m, &[], &[]);
            d.cmd_set_event(cmd, event, vk::PipelineStageFlags::COMPUTE_SHADER);
        }
        self.pending.push(Pending { buffer, event, set, width: w, height: h, normals: push.normals != 0, desc_text, depth });
        Ok(())
    }

    /// Writes every capture whose event is set; with `idle` (the device is idle), drops the
    /// ones never submitted. Returns the lines to log.
    pub fn poll(&mut self, gpu: &Gpu, idle: bool) -> Vec<String> {
        let mut log = Vec::new();
        let mut i = 0;
        while i < self.pending.len() {
            // SAFETY: a live event of this device.
            let done = unsafe { gpu.device.get_event_status(self.pending[i].event) };
            match done {
                Ok(true) => {
                    let p = self.pending.remove(i);
                    match write_capture(&p) {
                        Ok(dir) => {
                            log.push(format!("capture written to {}", dir.display()));
                            self.written.push(dir);
                        }
                        Err(e) => log.push(format!("capture not written: {e}")),
                    }
                    self.free(gpu, p);
                }
                Ok(false) if !idle => i += 1,
                Ok(false) | Err(_) => {
                    let p = self.pending.remove(i);
                    log.push("a captured frame was never submitted (or the device failed): capture dropped".into());
                    self.free(gpu, p);
                }
            }
        }
        log
    }

    fn free(&self, gpu: &Gpu, mut p: Pending) {
        // SAFETY: the GPU is done with them (event set, or the device is idle).
        unsafe {
            let _ = gpu.device.free_descriptor_sets(self.pool, &[p.set]);
            gpu.device.destroy_event(p.event, None);
        }
        p.buffer.destroy(gpu);
    }

    /// Destroys everything (device idle), writing nothing more.
    pub fn destroy(&mut self, gpu: &Gpu) {
        for p in std::mem::take(&mut self.pending) {
            self.free(gpu, p);
        }
        // SAFETY: device idle; null handles are ignored.
        unsafe {
            gpu.device.destroy_descriptor_pool(self.pool, None);
            gpu.device.destroy_pipeline(self.pipeline, None);
            gpu.device.destroy_shader_module(self.module, None);
            gpu.device.destroy_pipeline_layout(self.layout, None);
            gpu.device.destroy_descriptor_set_layout(self.set_layout, None);
        }
        self.pool = vk::DescriptorPool::null();
        self.pipeline = vk::Pipeline::null();
        self.module = vk::ShaderModule::null();
        self.layout = vk::PipelineLayout::null();
        self.set_layout = vk::DescriptorSetLayout::null();
    }
}

fn capture_root() -> PathBuf {
    std::env::var_os(ENV_CAPTURE_DIR).map(PathBuf::from).unwrap_or_else(|| PathBuf::from("amd_ao_capture"))
}

/// The next free `capture_NNNN` folder under `root`, created.
fn next_folder(root: &Path) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(root)?;
    for n in 0..100_000u32 {
        let dir = root.join(format!("capture_{n:04}"));
        match std::fs::create_dir(&dir) {
            Ok(()) => return Ok(dir),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Err(std::io::Error::other("no free capture folder"))
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn write_capture(p: &Pending) -> Result<PathBuf, String> {
    let n = p.width as usize * p.height as usize;
    let floats = n * if p.normals { 6 } else { 2 };
    // SAFETY: the buffer is mapped, coherent, holds `floats` f32 and the GPU is done with it.
    let data = unsafe { std::slice::from_raw_parts(p.buffer.mapped as *const f32, floats) };
    let (depth, rest) = data.split_at(n);
    let (ao, normals) = rest.split_at(n);
    let dir = next_folder(&capture_root()).map_err(|e| format!("{}: {e}", capture_root().display()))?;
    let put = |name: &str, bytes: &[u8]| std::fs::write(dir.join(name), bytes).map_err(|e| format!("{name}: {e}"));
    put("desc.txt", p.desc_text.as_bytes())?;
    put("depth.f32", &f32_bytes(depth))?;
    put("ao.f32", &f32_bytes(ao))?;
    let (w, h) = (p.width, p.height);
    let grey: Vec<u8> = ao.iter().map(|&v| to_u8(v)).flat_map(|g| [g, g, g]).collect();
    put("ao.png", &png_rgb(w, h, &grey))?;
    // Linear view depth: near black, the farthest non-sky texel white, sky red.
    let z: Vec<f32> = depth
        .iter()
        .map(|&d| p.depth.view_z(d).unwrap_or(f32::INFINITY))
        .collect();
    let far = z.iter().copied().filter(|v| v.is_finite()).fold(0.0f32, f32::max).max(1e-6);
    let vis: Vec<u8> = z
        .iter()
        .flat_map(|&v| if v.is_finite() { let g = to_u8(v / far); [g, g, g] } else { [255, 0, 0] })
        .collect();
    put("depth.png", &png_rgb(w, h, &vis))?;
    if p.normals {
        put("normals.f32", &f32_bytes(normals))?;
        let rgb: Vec<u8> = normals.chunks_exact(4).flat_map(|c| [0, 1, 2].map(|k| to_u8(c[k] * 0.5 + 0.5))).collect();
        put("normals.png", &png_rgb(w, h, &rgb))?;
    }
    Ok(dir)
}

fn to_u8(v: f32) -> u8 {
    if v.is_nan() {
        0
    } else {
        (v.clamp(0.0, 1.0) * 255.0).round() as u8
    }
}

fn crc32(data: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in data {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

fn adler32(data: &[u8]) -> u32 {
    let (mut a, mut b) = (1u32, 0u32);
    for chunk in data.chunks(5552) {
        for &x in chunk {
            a += x as u32;
            b += a;
        }
        a %= 65521;
        b %= 65521;
    }
    (b << 16) | a
}

/// An 8-bit RGB PNG with stored (uncompressed) deflate blocks: no dependency, readable by
/// every viewer.
pub fn png_rgb(w: u32, h: u32, rgb: &[u8]) -> Vec<u8> {
    let mut raw = Vec::with_capacity((w as usize * 3 + 1) * h as usize);
    for row in rgb.chunks_exact(w as usize * 3).take(h as usize) {
        raw.push(0); // filter: none
        raw.extend_from_slice(row);
    }
    let mut z = vec![0x78, 0x01];
    let mut blocks = raw.chunks(65535).peekable();
    if blocks.peek().is_none() {
        z.extend_from_slice(&[1, 0, 0, 0xFF, 0xFF]);
    }
    while let Some(b) = blocks.next() {
        z.push(blocks.peek().is_none() as u8);
        let len = b.len() as u16;
        z.extend_from_slice(&len.to_le_bytes());
        z.extend_from_slice(&(!len).to_le_bytes());
        z.extend_from_slice(b);
    }
    z.extend_from_slice(&adler32(&raw).to_be_bytes());
    let mut png = vec![0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];
    let mut chunk = |kind: &[u8; 4], body: &[u8]| {
        png.extend_from_slice(&(body.len() as u32).to_be_bytes());
        let mut c = kind.to_vec();
        c.extend_from_slice(body);
        png.extend_from_slice(&c);
        png.extend_from_slice(&crc32(&c).to_be_bytes());
    };
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(&w.to_be_bytes());
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]); // 8 bit, RGB, deflate, no filter, no interlace
    chunk(b"IHDR", &ihdr);
    chunk(b"IDAT", &z);
    chunk(b"IEND", &[]);
    png
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checksums_match_their_published_check_values() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(adler32(b"Wikipedia"), 0x11E6_0398);
    }

    #[test]
    fn depth_png_reads_every_convention() {
        use crate::hdao::{Camera, FovMode};
        let cam = Camera { fov: 1.0, aspect: 1.0, near: 0.5, far: 50.0 };
        let m = |reversed, ortho| DepthModel { camera: CameraConstants::with_projection(&cam, FovMode::Exact, reversed, ortho), reversed, ortho };
        let close = |a: Option<f32>, b: f32| a.is_some_and(|a| (a - b).abs() <= 1e-3 * b);
        let q = 50.0f64 / 49.5;
        let d_std = (q * (1.0 - 0.5 / 5.0)) as f32; // z = 5
        assert!(close(m(false, false).view_z(d_std), 5.0));
        assert!(close(m(true, false).view_z(1.0 - d_std), 5.0));
        assert!(close(m(false, true).view_z(0.5), 25.25));
        assert!(close(m(true, true).view_z(0.5), 25.25));
        assert_eq!(m(false, false).view_z(1.0), None);
        assert_eq!(m(true, false).view_z(0.0), None);
        assert_eq!(m(true, true).view_z(f32::NAN), None);
    }

    #[test]
    fn png_layout() {
        let png = png_rgb(2, 1, &[255, 0, 0, 0, 255, 0]);
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&png[12..16], b"IHDR");
        assert_eq!(&png[png.len() - 8..png.len() - 4], b"IEND");
    }
}
