//! What a Resize rebuilds: the new plan compared with the one the context holds. Pure, so the
//! comparison is unit-tested without a device; the context builds exactly what it lists.

use super::{PipelineKey, Plan};

/// What happens to one of the plan's full-size images (the combined AO, the blur scratch).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reuse {
    /// Not needed by the new plan.
    None,
    /// Needed and the old one fits: kept.
    Keep,
    /// Needed and made anew.
    Create,
}

/// The comparison of an old plan (if any) with a new one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diff {
    /// Per layer of the new plan: the old plan's position of the layer whose images it keeps
    /// (same index, same image key), or None: its images are made anew.
    pub layers: Vec<Option<usize>>,
    /// Old plan positions whose images the new plan does not keep.
    pub layers_dropped: Vec<usize>,
    pub combined: Reuse,
    pub scratch: Reuse,
    /// Pipelines the new plan needs that the old one did not have.
    pub pipelines_added: Vec<PipelineKey>,
    /// Pipelines of the old plan the new one does not use.
    pub pipelines_dropped: Vec<PipelineKey>,
    /// Nothing differs: the descriptor sets and passes stay as they are.
    pub same: bool,
}

impl Diff {
    /// Images the Resize creates (each layer: full, and its pre-processed and scaled ones).
    pub fn images_created(&self, new: &Plan) -> usize {
        self.images_where(new, Reuse::Create)
    }

    /// Images the Resize keeps.
    pub fn images_kept(&self, new: &Plan) -> usize {
        self.images_where(new, Reuse::Keep)
    }

    fn images_where(&self, new: &Plan, want: Reuse) -> usize {
        let layers: usize = new
            .layers
            .iter()
            .zip(&self.layers)
            .filter(|(_, kept)| kept.is_some() == (want == Reuse::Keep))
            .map(|(l, _)| 1 + l.preprocess as usize + l.upsample as usize)
            .sum();
        layers + (self.combined == want) as usize + (self.scratch == want) as usize
    }
}

pub fn diff(old: Option<&Plan>, new: &Plan) -> Diff {
    let old_layers = old.map(|o| o.layers.as_slice()).unwrap_or(&[]);
    let layers: Vec<Option<usize>> = new
        .layers
        .iter()
        .map(|l| old_layers.iter().position(|o| o.index == l.index && o.images == l.images))
        .collect();
    let layers_dropped = (0..old_layers.len()).filter(|i| !layers.contains(&Some(*i))).collect();
    let same_size = old.is_some_and(|o| (o.config.width, o.config.height) == (new.config.width, new.config.height));
    let reuse = |needed: bool, had: bool| match (needed, had && same_size) {
        (false, _) => Reuse::None,
        (true, true) => Reuse::Keep,
        (true, false) => Reuse::Create,
    };
    let old_pipelines = old.map(|o| o.pipelines()).unwrap_or_default();
    let new_pipelines = new.pipelines();
    Diff {
        combined: reuse(new.combine, old.is_some_and(|o| o.combine)),
        scratch: reuse(new.any_blur(), old.is_some_and(|o| o.any_blur())),
        pipelines_added: new_pipelines.iter().filter(|k| !old_pipelines.contains(k)).cloned().collect(),
        pipelines_dropped: old_pipelines.iter().filter(|k| !new_pipelines.contains(k)).cloned().collect(),
        same: old == Some(new),
        layers,
        layers_dropped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::KernelId;
    use crate::settings::{Config, LayerConfig, TapKind, UpsampleMode, WorkingPrecision};

    fn layer(factor: u32, scale: f32, blur: Option<u32>) -> Option<LayerConfig> {
        Some(LayerConfig { factor, scale, valleys: 16, taps: TapKind::Fixed, blur })
    }

    fn config() -> Config {
        Config {
            width: 640,
            height: 360,
            normals: false,
            layers: [layer(1, 1.0, None), layer(1, 0.5, None), None],
            upsample: UpsampleMode::Point,
            reversed: false,
            ortho: false,
            precision: WorkingPrecision::AmdFp16,
            gtao: false,
            gtao_half: false,
        }
    }

    #[test]
    fn the_same_plan_rebuilds_nothing() {
        let p = Plan::new(&config());
        let d = diff(Some(&p), &p);
        assert!(d.same);
        assert_eq!(d.layers, [Some(0), Some(1)]);
        assert!(d.layers_dropped.is_empty() && d.pipelines_added.is_empty() && d.pipelines_dropped.is_empty());
        assert_eq!((d.combined, d.scratch), (Reuse::Keep, Reuse::None));
        assert_eq!(d.images_created(&p), 0);
        assert_eq!(d.images_kept(&p), 1 + 3 + 1, "layer 0 full; layer 1 pre, scaled, full; the combined");
    }

    #[test]
    fn the_first_resize_builds_everything() {
        let p = Plan::new(&config());
        let d = diff(None, &p);
        assert!(!d.same);
        assert_eq!(d.layers, [None, None]);
        assert_eq!(d.pipelines_added, p.pipelines());
        assert_eq!(d.images_created(&p), 5);
    }

    #[test]
    fn a_layer_1_change_rebuilds_only_layer_1() {
        let old = Plan::new(&config());
        let mut c = config();
        c.layers[1] = layer(4, 0.5, None);
        let new = Plan::new(&c);
        let d = diff(Some(&old), &new);
        assert_eq!(d.layers, [Some(0), None], "layer 0 keeps its images");
        assert_eq!(d.layers_dropped, [1]);
        assert_eq!(d.combined, Reuse::Keep);
        assert!(d.pipelines_added.iter().all(|k| !matches!(k.kernel, KernelId::Fused | KernelId::Classify)));
        assert!(!d.pipelines_dropped.contains(&old.layers[0].ao), "layer 0's AO pipeline stays");
        assert!(d.pipelines_added.contains(&new.layers[1].ao) && d.pipelines_dropped.contains(&old.layers[1].ao));
        assert_eq!(d.images_created(&new), 3);
    }

    #[test]
    fn the_normal_option_changes_every_layer_and_its_kernels() {
        let old = Plan::new(&config());
        let mut c = config();
        c.normals = true;
        let new = Plan::new(&c);
        let d = diff(Some(&old), &new);
        assert_eq!(d.layers, [None, None], "the normal option is part of every layer's image key");
        assert_eq!(d.layers_dropped, [0, 1]);
        assert_eq!(new.layers[1].pre.as_ref().map(|p| p.0.kernel), Some(KernelId::PreNormals));
        assert_eq!(new.layers[1].slice_format, Some(ash::vk::Format::R16G16B16A16_SFLOAT));
        // The AO and classification pipelines all change (constant 1); the upsample and the
        // combine do not read normals and are kept.
        for l in &new.layers {
            assert!(d.pipelines_added.contains(&l.ao) && d.pipelines_added.contains(&l.classify.0));
        }
        assert!(!d.pipelines_added.iter().any(|k| matches!(k.kernel, KernelId::Upsample | KernelId::Combine)));
        assert_eq!(d.combined, Reuse::Keep, "the combined image does not depend on normals");
    }

    #[test]
    fn a_new_size_rebuilds_every_image() {
        let old = Plan::new(&config());
        let mut c = config();
        c.width = 800;
        let new = Plan::new(&c);
        let d = diff(Some(&old), &new);
        assert_eq!(d.layers, [None, None]);
        assert_eq!(d.combined, Reuse::Create);
    }

    #[test]
    fn a_blur_adds_the_scratch_and_its_pipelines() {
        let old = Plan::new(&config());
        let mut c = config();
        c.layers[0] = layer(1, 1.0, Some(4));
        c.layers[1] = layer(1, 0.5, Some(4));
        let new = Plan::new(&c);
        let d = diff(Some(&old), &new);
        assert_eq!(d.layers, [Some(0), Some(1)], "a blur changes no layer's images");
        assert_eq!(d.scratch, Reuse::Create);
        let kinds: Vec<KernelId> = d.pipelines_added.iter().map(|k| k.kernel).collect();
        assert_eq!(kinds, [KernelId::Blur, KernelId::Blur, KernelId::BlurFlags, KernelId::BlurList]);
    }
}
