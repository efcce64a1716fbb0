//! The CPU cost of recording a frame through the C entry point, as an engine pays it:
//! `AO_Render` into the engine's command buffer at 1920×1080, one layer, with new depth and
//! normal views every frame (a render graph's transient views). Only the `AO_Render` call is
//! timed; the command buffer is reset, never submitted (the cost measured is the recording).
//! Prints the median, the 90th percentile and the device.
//!
//! `cargo run --release --features testkit --example bench_record -- [frames] [--size WxH]
//! [--normals] [--layers N] [--cycle N] [--cold]` (`--cycle N`: reuse N view pairs round robin
//! instead of new ones; `--cold`: write 32 MiB between two calls, as the rest of an engine's
//! frame does to the caches).

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::testkit::engine::Engine;
use ash::vk;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let frames: usize = args.iter().find_map(|a| a.parse().ok()).unwrap_or(1000);
    let value = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let (w, h) = value("--size")
        .and_then(|s| s.split_once('x').and_then(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?))))
        .unwrap_or((1920u32, 1080u32));
    let normals = args.iter().any(|a| a == "--normals");
    let cycle: Option<usize> = value("--cycle").and_then(|s| s.parse().ok());
    if std::env::var_os("VK_ICD_FILENAMES").is_none() {
        std::env::set_var("VK_ICD_FILENAMES", "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json");
    }

    let eng = Engine::create(w, h);
    let mut desc = std::mem::MaybeUninit::<AO_DESC>::zeroed();
    // SAFETY: AO_GetDefaultDesc writes every field of a zeroed desc.
    let mut desc = unsafe {
        assert_eq!(AO_GetDefaultDesc(desc.as_mut_ptr()), AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS);
        desc.assume_init()
    };
    eng.give_to(&mut desc);
    desc.m_SrvSize = AO_UINT2 { x: w, y: h };
    let layers: usize = value("--layers").and_then(|s| s.parse().ok()).unwrap_or(1);
    for l in layers.max(1)..3 {
        desc.m_LayerProcess[l] = AO_LAYER_PROCESS::AO_LAYER_PROCESS_NONE as i32;
    }
    desc.m_RtvOutputFormat = vk::Format::R8G8B8A8_UNORM;
    if normals {
        desc.m_NormalOption = AO_NORMAL_OPTION::AO_NORMAL_OPTION_READ_FROM_NORMAL_SRV as u32;
    }
    assert_eq!(AO_Initialize(&mut desc), AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS, "AO_Initialize");
    assert_eq!(AO_Resize(&desc), AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS, "AO_Resize");

    let mut eng = eng;
    let sampled = vk::ImageUsageFlags::SAMPLED;
    let depth = eng.image(vk::Format::R32_SFLOAT, sampled, vk::ImageAspectFlags::COLOR);
    let normal = eng.image(vk::Format::R16G16B16A16_SFLOAT, sampled, vk::ImageAspectFlags::COLOR);
    let out = eng.output(vk::Format::R8G8B8A8_UNORM);
    let d = eng.device.clone();
    let view = |img: &amd_ao::testkit::engine::Img| eng.view(img);
    let pairs: Vec<(vk::ImageView, vk::ImageView)> = (0..cycle.unwrap_or(0)).map(|_| (view(&depth), view(&normal))).collect();
    let thrash = args.iter().any(|a| a == "--cold");
    let mut scratch = vec![0u8; if thrash { 32 << 20 } else { 0 }];
    let cmd = eng.begin();
    let mut times = Vec::with_capacity(frames);
    for i in 0..frames + 20 {
        let (dv, nv) = if pairs.is_empty() { (view(&depth), view(&normal)) } else { pairs[i % pairs.len()] };
        desc.m_pDeviceContext = cmd;
        desc.m_pSrvDepth = dv;
        desc.m_SrvDepthLayout = vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL;
        desc.m_pSrvNormal = nv;
        desc.m_SrvNormalLayout = vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL;
        desc.m_pRtvOutputAO = out.view;
        desc.m_pRtvOutputImage = out.image;
        desc.m_RtvOutputLayoutBefore = vk::ImageLayout::UNDEFINED;
        desc.m_RtvOutputLayoutAfter = vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL;
        // --cold: what an engine's frame does between two AO_Render calls to the caches.
        for (j, b) in scratch.iter_mut().enumerate().step_by(64) {
            *b = b.wrapping_add(j as u8);
        }
        let t = std::time::Instant::now();
        let rc = AO_Render(&desc);
        let dt = t.elapsed().as_secs_f64() * 1e6;
        assert_eq!(rc, AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS, "AO_Render (frame {i})");
        // Warm-up frames (first use of the pipelines, the allocator) are not counted.
        if i >= 20 {
            times.push(dt);
        }
        // SAFETY: the command buffer was never submitted (RESET_COMMAND_BUFFER pool); the views
        // of this frame are used by nothing else.
        unsafe {
            d.end_command_buffer(cmd).expect("vkEndCommandBuffer");
            d.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty()).expect("vkResetCommandBuffer");
            d.begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default()).expect("vkBeginCommandBuffer");
            if pairs.is_empty() {
                d.destroy_image_view(dv, None);
                d.destroy_image_view(nv, None);
            }
        }
    }
    // SAFETY: nothing was submitted; the views are unused.
    unsafe {
        let _ = d.end_command_buffer(cmd);
        for (a, b) in &pairs {
            d.destroy_image_view(*a, None);
            d.destroy_image_view(*b, None);
        }
    }
    times.sort_by(|a, b| a.total_cmp(b));
    // SAFETY: a live physical device.
    let props = unsafe { eng.instance().get_physical_device_properties(eng.physical) };
    let name = props.device_name_as_c_str().map(|c| c.to_string_lossy().into_owned()).unwrap_or_default();
    std::hint::black_box(&scratch);
    println!(
        "AO_Render CPU time, {w}x{h}, {layers} layer(s){}, {} views, {frames} frames: median {:.1} us, p90 {:.1} us, min {:.1} us (device: {name})",
        if normals { ", depth + normals" } else { ", depth only" },
        match cycle {
            Some(n) => format!("{n} view pairs round robin"),
            None => "new".into(),
        },
        percentile(&times, 0.5),
        percentile(&times, 0.9),
        times[0],
    );
    assert_eq!(AO_Release(&mut desc), AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS, "AO_Release");
    drop(eng);
}
