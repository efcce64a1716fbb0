//! AO_Resize and AO_ChangeLowResolution: the new plan is compared with the one the context
//! holds (`plan::diff`); what differs (images, pipelines, descriptor sets and passes) is built
//! beside the current state, which is swapped out only once everything exists. A failure
//! leaves the context exactly as it was: the previous plan still renders.

use super::patterns::Patterns;
use super::{Built, Context, LayerRes};
use crate::error::{AoError, AoResult};
use crate::ffi::desc::AO_RETURN_CODE;
use crate::passes::output::OutputKey;
use crate::passes::{Build, Handles};
use crate::plan::diff::{diff, Diff, Reuse};
use crate::plan::Plan;
use crate::settings::{Config, Settings, TapKind};
use crate::vk::resources::{Buffer, Image};
use ash::vk;

/// What one Resize did, for logs and tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ResizeReport {
    pub images_created: usize,
    pub images_kept: usize,
    pub pipelines_created: usize,
}

/// The images a Resize made before it swaps them in.
#[derive(Default)]
struct Fresh {
    /// Per layer of the new plan: its new images, or None where the diff keeps the old ones.
    layers: Vec<Option<LayerRes>>,
    combined: Option<Image>,
    scratch: Option<Image>,
    blur_lists: Vec<Buffer>,
}

impl Fresh {
    fn destroy(self, gpu: &crate::vk::device::Gpu) {
        for l in self.layers.into_iter().flatten() {
            l.destroy(gpu);
        }
        for mut i in self.combined.into_iter().chain(self.scratch) {
            i.destroy(gpu);
        }
        for mut b in self.blur_lists {
            b.destroy(gpu);
        }
    }
}

/// A full-size R8 image for the AO passes.
fn r8_image(gpu: &crate::vk::device::Gpu, w: u32, h: u32) -> AoResult<Image> {
    Image::new(
        gpu,
        vk::Format::R8_UNORM,
        vk::Extent2D { width: w, height: h },
        // TRANSFER_SRC: `read_stages` copies them out for the per-pass tests; TRANSFER_DST: the AO
        // pass's target is cleared to 1 every frame (the tiles the classification leaves out).
        vk::ImageUsageFlags::STORAGE
            | vk::ImageUsageFlags::SAMPLED
            | vk::ImageUsageFlags::TRANSFER_SRC
            | vk::ImageUsageFlags::TRANSFER_DST,
        vk::ImageAspectFlags::COLOR,
    )
}

/// A layer's images and tile buffer; on failure the ones made are destroyed.
fn layer_images(gpu: &crate::vk::device::Gpu, l: &crate::plan::LayerPlan) -> AoResult<LayerRes> {
    let mut pre = None;
    let mut scaled = None;
    let made = (|| -> AoResult<(Image, Buffer)> {
        if let Some(format) = l.slice_format {
            let usage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_SRC;
            let extent = vk::Extent2D { width: l.geom.slice.0, height: l.geom.slice.1 };
            let layers = l.geom.factor * l.geom.factor;
            pre = Some(Image::with_layers(gpu, format, extent, layers, usage, vk::ImageAspectFlags::COLOR)?);
        }
        if l.upsample {
            scaled = Some(r8_image(gpu, l.geom.scaled.0, l.geom.scaled.1)?);
        }
        let mut full = r8_image(gpu, l.geom.full.0, l.geom.full.1)?;
        // TRANSFER_SRC: `read_stages` copies the tile count out for the tests.
        // VERTEX_BUFFER: the tiled output pass reads the list per instance.
        let usage = vk::BufferUsageFlags::STORAGE_BUFFER
            | vk::BufferUsageFlags::INDIRECT_BUFFER
            | vk::BufferUsageFlags::VERTEX_BUFFER
            | vk::BufferUsageFlags::TRANSFER_DST
            | vk::BufferUsageFlags::TRANSFER_SRC;
        match Buffer::new(gpu, l.tile_buffer_size(), usage) {
            Ok(tiles) => Ok((full, tiles)),
            Err(e) => {
                full.destroy(gpu);
                Err(e)
            }
        }
    })();
    let made = made.and_then(|(mut full, mut tiles)| match gtao_images(gpu, l) {
        Ok(gtao) => Ok((full, tiles, gtao)),
        Err(e) => {
            full.destroy(gpu);
            tiles.destroy(gpu);
            Err(e)
        }
    });
    match made {
        Ok((full, tiles, gtao)) => Ok(LayerRes { pre, scaled, full, tiles, gtao }),
        Err(e) => {
            for mut i in pre.into_iter().chain(scaled) {
                i.destroy(gpu);
            }
            Err(e)
        }
    }
}

/// A GTAO layer's own buffers; none for HDAO.
fn gtao_images(gpu: &crate::vk::device::Gpu, l: &crate::plan::LayerPlan) -> AoResult<Option<super::GtaoRes>> {
    if !l.images.gtao {
        return Ok(None);
    }
    let (w, h) = l.geom.full;
    let pixels = w as u64 * h as u64;
    let sizes = [crate::plan::gtao_level_offsets(w, h).1 as u64, pixels, pixels, pixels];
    // TRANSFER_SRC: the tests read them back.
    let usage = vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_SRC;
    let mut made: Vec<Buffer> = Vec::new();
    for n in sizes {
        match Buffer::new(gpu, 4 * n, usage) {
            Ok(b) => made.push(b),
            Err(e) => {
                made.iter_mut().for_each(|b| b.destroy(gpu));
                return Err(e);
            }
        }
    }
    let mut it = made.into_iter();
    match (it.next(), it.next(), it.next(), it.next()) {
        (Some(z), Some(edges), Some(a), Some(b)) => Ok(Some(super::GtaoRes { z, edges, ao: [a, b] })),
        _ => Err(AoError::new(AO_RETURN_CODE::AO_RETURN_CODE_FAIL, "GTAO buffers")),
    }
}

impl Context {
    /// AO_ChangeLowResolution: layers 1 and 2 (and the upsample mode) from the settings, the
    /// rest as the last Resize built it; only what changed is re-created.
    pub fn change_low_resolution(&mut self, s: &Settings) -> AoResult<ResizeReport> {
        self.verbose = s.verbose;
        let config = s.config;
        let Some(current) = self.config() else {
            return Err(AoError::resize_required("AO_ChangeLowResolution before AO_Resize"));
        };
        if (config.width, config.height, config.normals, config.layers[0])
            != (current.width, current.height, current.normals, current.layers[0])
        {
            return Err(AoError::invalid_argument(
                "AO_ChangeLowResolution changes layers 1 and 2 only, but m_SrvSize, the normal option or layer 0 differ from the last AO_Resize: call AO_Resize",
            ));
        }
        let engine = self.engine_output();
        self.resize_config(config, engine)
    }

    /// Builds what the settings and the engine output need and keeps what is unchanged (a
    /// layer whose size, factor and normal option are the same keeps its images; pipelines are
    /// keyed by kernel and specialization). Waits for the device to be idle. On failure the
    /// context keeps what it had.
    pub fn resize(&mut self, s: &Settings, engine_output: Option<OutputKey>) -> AoResult<ResizeReport> {
        self.verbose = s.verbose;
        self.resize_config(s.config, engine_output)
    }

    fn check_plan_support(&self, plan: &Plan) -> AoResult<()> {
        let max = self.gpu.props.limits.max_image_dimension2_d;
        let (w, h) = (plan.config.width, plan.config.height);
        if w > max || h > max {
            return Err(AoError::invalid_argument(format!(
                "m_SrvSize {w}x{h} exceeds the device's maxImageDimension2D {max}"
            )));
        }
        if plan.layers.iter().any(|l| l.config.taps == TapKind::RandomSrv) {
            // SAFETY: live physical device.
            let f = unsafe {
                self.gpu.instance.get_physical_device_format_properties(self.gpu.physical, vk::Format::R8G8_SINT)
            };
            if !f.buffer_features.contains(vk::FormatFeatureFlags::UNIFORM_TEXEL_BUFFER) {
                return Err(AoError::unsupported_device("the device lacks R8G8_SINT uniform texel buffers, needed by AO_TAP_TYPE_RANDOM_SRV"));
            }
        }
        if let Some(pre_format) = plan.layers.iter().find_map(|l| l.slice_format) {
            if !self.gpu.format_features(pre_format).contains(vk::FormatFeatureFlags::STORAGE_IMAGE) {
                return Err(AoError::unsupported_device(format!(
                    "the device lacks {} storage images, needed by the pre-process of the layers this desc turns on",
                    crate::error::vk_name(pre_format)
                )));
            }
        }
        Ok(())
    }

    pub(crate) fn resize_config(&mut self, config: Config, engine_output: Option<OutputKey>) -> AoResult<ResizeReport> {
        self.settle_tap_reads(true)?;
        let mut plan = Plan::new(&config);
        crate::plan::kernels::set_tap_reads(&mut plan, self.tap_reads);
        self.check_plan_support(&plan)?;
        self.gpu.wait_idle()?;
        self.poll_captures(true);
        let d = diff(self.built.as_ref().map(|b| &b.plan), &plan);
        let report = match self.build_beside(plan, &d, engine_output) {
            Ok(r) => r,
            Err(e) => {
                // Back to exactly the pipelines the current state holds.
                self.retain_pipelines();
                return Err(e);
            }
        };
        if self.verbose {
            for line in self.plan().map(|p| p.describe()).unwrap_or_default() {
                self.log(&format!("AO_Resize {}x{}: {line}", config.width, config.height));
            }
        }
        self.log(&format!(
            "AO_Resize {}x{}: {} image(s) created, {} kept, {} pipeline(s) created, {} held",
            config.width, config.height, report.images_created, report.images_kept, report.pipelines_created, self.held_pipelines()
        ));
        Ok(report)
    }

    /// Everything the new plan needs, beside the current state; swapped in at the end. On
    /// error the current state is untouched (pipelines made meanwhile are dropped by the
    /// caller).
    fn build_beside(&mut self, plan: Plan, d: &Diff, engine_output: Option<OutputKey>) -> AoResult<ResizeReport> {
        let report = ResizeReport {
            images_created: d.images_created(&plan),
            images_kept: d.images_kept(&plan),
            pipelines_created: self.prepare_pipelines(&plan, engine_output)?,
        };
        if d.same {
            // Nothing of the plan differs: its images, sets and passes stay.
            if let Some(b) = self.built.as_mut() {
                b.engine_output = engine_output;
                // A frame recorded since may never have run: the next one takes the images
                // from UNDEFINED again, as after any Resize.
                b.initialised = false;
            }
            self.retain_pipelines();
            return Ok(report);
        }
        let fresh = self.create_images(&plan, d)?;
        let patterns = if plan.random_taps() && self.patterns.is_none() {
            match Patterns::new(&self.gpu, self.pattern_layout) {
                Ok(p) => Some(p),
                Err(e) => {
                    fresh.destroy(&self.gpu);
                    return Err(e);
                }
            }
        } else {
            None
        };
        let handles = self.handles(d, &fresh);
        let (pool, passes) = match self.build_passes(&plan, &handles) {
            Ok(m) => m,
            Err(e) => {
                fresh.destroy(&self.gpu);
                if let Some(mut p) = patterns {
                    p.destroy(&self.gpu);
                }
                return Err(e);
            }
        };
        // Nothing can fail from here: swap, moving the kept images over and destroying the
        // rest (the device is idle).
        self.swap(plan, d, fresh, patterns, pool, passes, handles, engine_output);
        Ok(report)
    }

    /// Prepares every pipeline the plan and the outputs need; returns how many were created.
    fn prepare_pipelines(&mut self, plan: &Plan, engine_output: Option<OutputKey>) -> AoResult<usize> {
        let Some(k) = self.kernels.as_mut() else {
            return Err(AoError::new(AO_RETURN_CODE::AO_RETURN_CODE_FAIL, "no kernels"));
        };
        let mut created = 0;
        for key in plan.pipelines() {
            created += k.prepare(&self.gpu, &key)? as usize;
        }
        if let Some(key) = engine_output {
            created += self.output.prepare(&self.gpu, key, plan.tiled_output)? as usize;
        }
        // The host path's output, once it has been used: its tiled pipeline too, here rather
        // than at its next frame.
        if let Some(key) = self.host.as_ref().map(|h| h.output_key()).filter(|k| self.output.has(k)) {
            created += self.output.prepare(&self.gpu, key, plan.tiled_output)? as usize;
        }
        Ok(created)
    }

    /// Keeps only the pipelines the current state uses (device idle).
    fn retain_pipelines(&mut self) {
        let keep = self.built.as_ref().map(|b| b.pipelines.clone()).unwrap_or_default();
        if let Some(k) = self.kernels.as_mut() {
            k.retain(&self.gpu, &keep);
        }
        let mut outputs: Vec<OutputKey> = self.built.as_ref().and_then(|b| b.engine_output).into_iter().collect();
        if let Some(h) = &self.host {
            outputs.push(h.output_key());
        }
        let tiled = self.built.as_ref().is_some_and(|b| b.plan.tiled_output);
        self.output.retain(&self.gpu, &outputs, tiled);
        // What was kept is exactly the state's pipelines, each prepared by its Resize.
        if let (Some(b), Some(k)) = (self.built.as_mut(), self.kernels.as_ref()) {
            b.checked = k.generation();
        }
    }

    /// The images the diff says to create; on failure the ones made are destroyed.
    fn create_images(&self, plan: &Plan, d: &Diff) -> AoResult<Fresh> {
        let gpu = &self.gpu;
        let (w, h) = (plan.config.width, plan.config.height);
        let mut fresh = Fresh::default();
        let result = (|| -> AoResult<()> {
            for (l, kept) in plan.layers.iter().zip(&d.layers) {
                fresh.layers.push(if kept.is_some() { None } else { Some(layer_images(gpu, l)?) });
            }
            if d.combined == Reuse::Create {
                fresh.combined = Some(r8_image(gpu, w, h)?);
            }
            if d.scratch == Reuse::Create {
                fresh.scratch = Some(r8_image(gpu, w, h)?);
            }
            // Each blur's block buffer (made anew at every Resize: a few KiB).
            for _ in &plan.blurs {
                let usage = vk::BufferUsageFlags::STORAGE_BUFFER
                    | vk::BufferUsageFlags::INDIRECT_BUFFER
                    | vk::BufferUsageFlags::TRANSFER_DST
                    | vk::BufferUsageFlags::TRANSFER_SRC; // read_stages copies the count out
                fresh.blur_lists.push(Buffer::new(gpu, plan.blur_list_size(), usage)?);
            }
            Ok(())
        })();
        match result {
            Ok(()) => Ok(fresh),
            Err(e) => {
                fresh.destroy(gpu);
                Err(e)
            }
        }
    }

    /// The new plan's images as the passes see them: the fresh ones and the kept old ones.
    fn handles(&self, d: &Diff, fresh: &Fresh) -> Handles {
        let old = self.built.as_ref();
        let layers = fresh
            .layers
            .iter()
            .zip(&d.layers)
            .filter_map(|(f, kept)| match (f, kept) {
                (Some(f), _) => Some(f.handles()),
                (None, Some(i)) => old.and_then(|o| o.layers.get(*i)).map(|l| l.handles()),
                (None, None) => None,
            })
            .collect();
        let pick = |reuse: Reuse, new: &Option<Image>, old: Option<&Option<Image>>| match reuse {
            Reuse::None => None,
            Reuse::Create => new.as_ref().map(super::handle),
            Reuse::Keep => old.and_then(|o| o.as_ref()).map(super::handle),
        };
        Handles {
            layers,
            combined: pick(d.combined, &fresh.combined, old.map(|o| &o.combined)),
            scratch: pick(d.scratch, &fresh.scratch, old.map(|o| &o.scratch)),
            blur_lists: fresh.blur_lists.iter().map(|b| b.buffer).collect(),
        }
    }

    /// A new descriptor pool and the passes with their sets in it.
    fn build_passes(&self, plan: &Plan, handles: &Handles) -> AoResult<(vk::DescriptorPool, Vec<Box<dyn crate::passes::Pass>>)> {
        let Some(kernels) = self.kernels.as_ref() else {
            return Err(AoError::new(AO_RETURN_CODE::AO_RETURN_CODE_FAIL, "no kernels"));
        };
        // At most 4 sets per layer (pre-process, classification, AO, upsample), 4 per blur
        // (3 at most) and the combine; each set binds at most 3 of a type.
        type T = vk::DescriptorType;
        let per_set = [(T::COMBINED_IMAGE_SAMPLER, 3), (T::STORAGE_IMAGE, 2), (T::STORAGE_BUFFER, 2)];
        let pool = crate::vk::pipeline::descriptor_pool(&self.gpu, 32, &per_set)?;
        let b = Build { gpu: &self.gpu, kernels, pool, sampler: self.sampler, plan, res: handles };
        match crate::passes::build(&b) {
            Ok(passes) => Ok((pool, passes)),
            Err(e) => {
                // SAFETY: the pool's sets were never used.
                unsafe { self.gpu.device.destroy_descriptor_pool(pool, None) };
                Err(e)
            }
        }
    }

    /// Swaps the new state in (infallible; the device is idle).
    #[allow(clippy::too_many_arguments)]
    fn swap(
        &mut self,
        plan: Plan,
        d: &Diff,
        fresh: Fresh,
        patterns: Option<Patterns>,
        pool: vk::DescriptorPool,
        passes: Vec<Box<dyn crate::passes::Pass>>,
        handles: Handles,
        engine_output: Option<OutputKey>,
    ) {
        let gpu = &self.gpu;
        let (mut old_layers, mut old_combined, mut old_scratch) = match self.built.take() {
            Some(o) => {
                for mut b in o.blur_lists {
                    b.destroy(gpu);
                }
                // SAFETY: the device is idle; the old sets are no longer used.
                unsafe { gpu.device.destroy_descriptor_pool(o.pool, None) };
                (o.layers.into_iter().map(Some).collect::<Vec<_>>(), o.combined, o.scratch)
            }
            None => (Vec::new(), None, None),
        };
        let layers: Vec<LayerRes> = fresh
            .layers
            .into_iter()
            .zip(&d.layers)
            .filter_map(|(f, kept)| f.or_else(|| kept.and_then(|i| old_layers.get_mut(i).and_then(|o| o.take()))))
            .collect();
        let pick = |reuse: Reuse, new: Option<Image>, old: &mut Option<Image>| match reuse {
            Reuse::None => None,
            Reuse::Create => new,
            Reuse::Keep => old.take(),
        };
        let combined = pick(d.combined, fresh.combined, &mut old_combined);
        let scratch = pick(d.scratch, fresh.scratch, &mut old_scratch);
        for l in old_layers.into_iter().flatten() {
            l.destroy(gpu);
        }
        for mut i in old_combined.into_iter().chain(old_scratch) {
            i.destroy(gpu);
        }
        if let Some(p) = patterns {
            self.patterns = Some(p);
        } else if !plan.random_taps() {
            if let Some(mut p) = self.patterns.take() {
                p.destroy(gpu);
            }
        }
        if let Some(v) = handles.final_view() {
            self.output.bind_ao(gpu, self.sampler, v);
        }
        self.built = Some(Built {
            pipelines: plan.pipelines(),
            checked: u64::MAX,
            plan,
            layers,
            combined,
            scratch,
            blur_lists: fresh.blur_lists,
            pool,
            passes,
            handles,
            initialised: false,
            engine_output,
        });
        self.retain_pipelines();
    }
}
