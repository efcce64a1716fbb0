//! What a frame reads from the engine: the checks before anything is recorded, and the
//! engine's depth and normal views as the kernels' pushed set 0.

use super::Context;
use crate::error::{AoError, AoResult};
use crate::passes::kernel::InputViews;
use crate::passes::Frame;
use crate::settings::Settings;
use ash::vk;

const DEPTH_LAYOUTS: [vk::ImageLayout; 5] = [
    vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL,
    vk::ImageLayout::DEPTH_READ_ONLY_OPTIMAL,
    vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
    vk::ImageLayout::READ_ONLY_OPTIMAL,
    vk::ImageLayout::GENERAL,
];
const NORMAL_LAYOUTS: [vk::ImageLayout; 3] =
    [vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL, vk::ImageLayout::READ_ONLY_OPTIMAL, vk::ImageLayout::GENERAL];
const ATTACHMENT_LAYOUTS: [vk::ImageLayout; 3] =
    [vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL, vk::ImageLayout::ATTACHMENT_OPTIMAL, vk::ImageLayout::GENERAL];

fn valid_after_layout(l: vk::ImageLayout) -> bool {
    [
        vk::ImageLayout::GENERAL,
        vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        vk::ImageLayout::ATTACHMENT_OPTIMAL,
        vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        vk::ImageLayout::READ_ONLY_OPTIMAL,
        vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        vk::ImageLayout::TRANSFER_DST_OPTIMAL,
        vk::ImageLayout::PRESENT_SRC_KHR,
    ]
    .contains(&l)
}

impl Context {
    /// Checks everything about the frame before anything is recorded. An engine frame must use
    /// the output AO_Resize built; the host path brings its own (built by `prepare_output`).
    pub(super) fn check_frame(&self, s: &Settings, f: &Frame, engine: bool) -> AoResult<()> {
        let Some(sized) = &self.built else {
            return Err(AoError::resize_required("AO_Render before AO_Resize"));
        };
        if let Some(k) = self.kernels.as_ref().filter(|k| k.generation() != sized.checked) {
            if let Some(p) = sized.pipelines.iter().find(|p| k.pipeline(p).is_none()) {
                // The plan and its pipelines disagree: an internal error, never a frame of 1.
                let e = AoError::new(
                    crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_FAIL,
                    format!("no pipeline was built for kernel number {} of this plan (an internal error)", p.kernel.index()),
                );
                crate::log::emit(&format!("AO_Render: {e}"));
                return Err(e);
            }
        }
        if sized.plan.config != s.config {
            return Err(AoError::resize_required(super::config_changes(&sized.plan.config, &s.config)));
        }
        // With every layer off nothing is drawn (AMD returns at once), so no output pipeline is
        // needed; the layouts are still checked since the image is still transitioned.
        if !sized.plan.is_empty()
            && ((engine && sized.engine_output != Some(f.target.key)) || !self.output.has(&f.target.key))
        {
            let built = if engine { sized.engine_output } else { None };
            return Err(AoError::resize_required(super::output_changes(built, f.target.key)));
        }
        if !DEPTH_LAYOUTS.contains(&f.depth_layout) {
            return Err(AoError::invalid_argument(format!(
                "m_SrvDepthLayout {} is not one of {}",
                crate::error::vk_name(f.depth_layout),
                crate::error::vk_names(&DEPTH_LAYOUTS)
            )));
        }
        if s.config.normals && !NORMAL_LAYOUTS.contains(&f.normal_layout) {
            return Err(AoError::invalid_argument(format!(
                "m_SrvNormalLayout {} is not one of {}",
                crate::error::vk_name(f.normal_layout),
                crate::error::vk_names(&NORMAL_LAYOUTS)
            )));
        }
        let t = &f.target;
        if t.image == vk::Image::null() {
            if t.before != t.after || !ATTACHMENT_LAYOUTS.contains(&t.before) {
                return Err(AoError::invalid_argument(format!(
                    "without m_pRtvOutputImage, m_RtvOutputLayoutBefore and m_RtvOutputLayoutAfter must be the same attachment layout, {} (they are {} and {})",
                    crate::error::vk_names(&ATTACHMENT_LAYOUTS), crate::error::vk_name(t.before), crate::error::vk_name(t.after)
                )));
            }
        } else if !(t.before == vk::ImageLayout::UNDEFINED || valid_after_layout(t.before)) || !valid_after_layout(t.after) {
            return Err(AoError::invalid_argument(format!(
                "m_RtvOutputLayoutBefore {} and m_RtvOutputLayoutAfter {}: After must be GENERAL, an attachment, read-only, transfer or present layout, Before one of those or UNDEFINED",
                crate::error::vk_name(t.before), crate::error::vk_name(t.after)
            )));
        }
        Ok(())
    }

    /// This frame's depth and normal views as the kernels' set 0 reads them: pushed with each
    /// dispatch, so nothing is kept per view (an engine may create new views every frame).
    /// Without normals the depth view fills the normal binding too (the kernels do not read it).
    pub(super) fn input_views(&self, s: &Settings, f: &Frame) -> InputViews {
        let (normal, normal_layout) =
            if s.config.normals { (f.normal, f.normal_layout) } else { (f.depth, f.depth_layout) };
        let info = |image_view, image_layout| vk::DescriptorImageInfo { sampler: self.sampler, image_view, image_layout };
        InputViews { depth: info(f.depth, f.depth_layout), normal: info(normal, normal_layout) }
    }
}
