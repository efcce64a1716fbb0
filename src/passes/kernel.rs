//! What every compute pass shares: its module, its set layouts (set 0 = the engine's input
//! images, pushed with each dispatch, set 1 = the pass's own images, set 2 = the random
//! patterns for the random-tap variants), its pipeline layout, the pipelines built for the
//! specializations a plan needs, and a pool for its set-1 descriptor sets (rewritten at each
//! Resize, with the device idle).

use crate::error::{AoError, AoResult, VkResultExt};
use crate::vk::device::Gpu;
use crate::vk::pipeline::{self, Specialization};
use ash::vk;

/// One binding of a pass's own set (set 1).
#[derive(Clone, Copy)]
pub enum Binding {
    Sampled,
    Storage,
    /// A storage buffer (the tile list).
    Buffer,
}

/// What a binding of a pass's own set is given.
#[derive(Clone, Copy)]
pub enum Res {
    View(vk::ImageView),
    Buffer(vk::Buffer),
}

/// Set 0 of the library's kernels: the engine's depth and normal views of this frame. They are
/// pushed with each dispatch (VK_KHR_push_descriptor), never written into a set that outlives
/// the frame, so a view the engine creates and destroys every frame needs nothing kept.
#[derive(Clone, Copy, Debug)]
pub struct InputViews {
    pub depth: vk::DescriptorImageInfo,
    pub normal: vk::DescriptorImageInfo,
}

impl InputViews {
    /// Pushes the two views as set 0 of `layout` (whose set 0 is the push-descriptor input layout).
    pub fn push(&self, gpu: &Gpu, cmd: vk::CommandBuffer, layout: vk::PipelineLayout) -> AoResult<()> {
        let (depth, normal) = ([self.depth], [self.normal]);
        let ty = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
        let writes = [
            vk::WriteDescriptorSet::default().dst_binding(0).descriptor_type(ty).image_info(&depth),
            vk::WriteDescriptorSet::default().dst_binding(1).descriptor_type(ty).image_info(&normal),
        ];
        pipeline::push_descriptors(gpu, cmd, layout, 0, &writes)
    }
}

/// Set 0 of a dispatch: the engine's views pushed (the library's passes), or a set bound as it
/// is (a benchmark with its own, ordinary set-0 layout).
#[derive(Clone, Copy, Debug)]
pub enum Input {
    Push(InputViews),
    Set(vk::DescriptorSet),
}

impl From<InputViews> for Input {
    fn from(v: InputViews) -> Input {
        Input::Push(v)
    }
}

impl From<vk::DescriptorSet> for Input {
    fn from(s: vk::DescriptorSet) -> Input {
        Input::Set(s)
    }
}

pub use crate::plan::SpecKey;
use crate::plan::KernelId;
use std::cell::Cell;

/// What a pass declares of one of its kernels; the context builds each once at Initialize.
pub struct KernelDesc {
    pub id: KernelId,
    pub name: &'static str,
    pub spv: &'static [u8],
    /// Its own set's bindings (set 1).
    pub bindings: &'static [Binding],
    /// Reads the random patterns (set 2).
    pub random: bool,
    /// Bytes of its push-constant block.
    pub push: u32,
}

/// Every compute kernel, indexed by [`KernelId`].
pub struct Kernels {
    list: Vec<Kernel>,
    /// Bumped whenever a pipeline is destroyed: a state that checked its pipelines at this
    /// value still has them all.
    generation: u64,
}

impl Kernels {
    /// Builds the kernels the passes declare (each id once, in [`KernelId::ALL`] order); on
    /// failure the ones made so far are destroyed.
    pub fn new(
        gpu: &Gpu,
        descs: &[&KernelDesc],
        input_layout: vk::DescriptorSetLayout,
        pattern_layout: vk::DescriptorSetLayout,
    ) -> AoResult<Kernels> {
        let mut list: Vec<Kernel> = Vec::with_capacity(KernelId::COUNT);
        for id in KernelId::ALL {
            let made = match descs.iter().find(|d| d.id == id) {
                Some(d) => Kernel::new(gpu, d.name, d.spv, input_layout, d.bindings, d.random.then_some(pattern_layout), d.push),
                None => Err(AoError::new(crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_FAIL, format!("no pass declares kernel number {} (an internal error)", id.index()))),
            };
            match made {
                Ok(k) => list.push(k),
                Err(e) => {
                    for mut k in list {
                        k.destroy(gpu);
                    }
                    return Err(e);
                }
            }
        }
        Ok(Kernels { list, generation: 0 })
    }

    pub fn get(&self, id: KernelId) -> &Kernel {
        &self.list[id.index()]
    }

    pub fn get_mut(&mut self, id: KernelId) -> &mut Kernel {
        &mut self.list[id.index()]
    }

    /// The pipeline of `key`, if built.
    pub fn pipeline(&self, key: &crate::plan::PipelineKey) -> Option<vk::Pipeline> {
        self.get(key.kernel).pipeline(&key.spec)
    }

    /// Builds the pipeline of `key` unless it exists; returns whether one was created.
    pub fn prepare(&mut self, gpu: &Gpu, key: &crate::plan::PipelineKey) -> AoResult<bool> {
        self.get_mut(key.kernel).prepare(gpu, &key.spec)
    }

    /// Destroys every pipeline not in `keep` (device idle).
    pub fn retain(&mut self, gpu: &Gpu, keep: &[crate::plan::PipelineKey]) {
        let before = self.pipeline_count();
        for (id, k) in KernelId::ALL.iter().zip(self.list.iter_mut()) {
            let specs: Vec<SpecKey> = keep.iter().filter(|p| p.kernel == *id).map(|p| p.spec.clone()).collect();
            k.retain(gpu, &specs);
        }
        if self.pipeline_count() != before {
            self.generation += 1;
        }
    }

    pub fn generation(&self) -> u64 {
        self.generation
    }

    pub fn pipeline_count(&self) -> usize {
        self.list.iter().map(|k| k.pipeline_count()).sum()
    }

    pub fn destroy(&mut self, gpu: &Gpu) {
        for k in &mut self.list {
            k.destroy(gpu);
        }
        self.list.clear();
    }
}

pub struct Kernel {
    pub name: &'static str,
    own_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    module: vk::ShaderModule,
    /// For `own_set` / `own_set_with` only, made at their first use (the library's passes
    /// allocate their sets from the pool of the state a Resize builds).
    pool: Cell<vk::DescriptorPool>,
    bindings: Vec<Binding>,
    pipelines: Vec<(SpecKey, vk::Pipeline)>,
    push_size: u32,
}

/// Sets of one kernel's pool (per layer, per blur direction): at most this many per Resize.
const SETS_PER_KERNEL: u32 = 8;

impl Kernel {
    /// `shared` are the set layouts before set 1 (the input set) and after it (patterns).
    pub fn new(
        gpu: &Gpu,
        name: &'static str,
        spv: &[u8],
        input_layout: vk::DescriptorSetLayout,
        bindings: &[Binding],
        pattern_layout: Option<vk::DescriptorSetLayout>,
        push_size: u32,
    ) -> AoResult<Kernel> {
        let mut k = Kernel {
            name,
            own_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            module: vk::ShaderModule::null(),
            pool: Cell::new(vk::DescriptorPool::null()),
            bindings: bindings.to_vec(),
            pipelines: Vec::new(),
            push_size,
        };
        if let Err(e) = k.create(gpu, spv, input_layout, pattern_layout) {
            k.destroy(gpu);
            return Err(e);
        }
        Ok(k)
    }

    fn create(
        &mut self,
        gpu: &Gpu,
        spv: &[u8],
        input_layout: vk::DescriptorSetLayout,
        pattern_layout: Option<vk::DescriptorSetLayout>,
    ) -> AoResult<()> {
        let cs = vk::ShaderStageFlags::COMPUTE;
        let bindings: Vec<_> = self
            .bindings
            .iter()
            .enumerate()
            .map(|(i, b)| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(i as u32)
                    .descriptor_type(match b {
                        Binding::Sampled => vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                        Binding::Storage => vk::DescriptorType::STORAGE_IMAGE,
                        Binding::Buffer => vk::DescriptorType::STORAGE_BUFFER,
                    })
                    .descriptor_count(1)
                    .stage_flags(cs)
            })
            .collect();
        self.own_layout = pipeline::set_layout(gpu, &bindings)?;
        let mut sets = vec![input_layout, self.own_layout];
        sets.extend(pattern_layout);
        let ranges = [vk::PushConstantRange { stage_flags: cs, offset: 0, size: self.push_size }];
        let info = vk::PipelineLayoutCreateInfo::default().set_layouts(&sets).push_constant_ranges(&ranges);
        // SAFETY: valid create infos.
        self.layout = crate::vk::fault::guard("vkCreatePipelineLayout", || unsafe { gpu.device.create_pipeline_layout(&info, None) })?;
        self.module = pipeline::shader_module(gpu, spv)?;
        Ok(())
    }

    pub fn layout(&self) -> vk::PipelineLayout {
        self.layout
    }

    pub fn pipeline(&self, spec: &SpecKey) -> Option<vk::Pipeline> {
        self.pipelines.iter().find(|(k, _)| k == spec).map(|(_, p)| *p)
    }

    pub fn has(&self, spec: &SpecKey) -> bool {
        self.pipelines.iter().any(|(k, _)| k == spec)
    }

    /// Builds the pipeline for `spec` unless it exists; returns whether one was created.
    pub fn prepare(&mut self, gpu: &Gpu, spec: &SpecKey) -> AoResult<bool> {
        if self.has(spec) {
            return Ok(false);
        }
        let p = pipeline::compute_pipeline(gpu, self.layout, self.module, &Specialization::new(spec))?;
        self.pipelines.push((spec.clone(), p));
        Ok(true)
    }

    /// Destroys the pipelines whose key is not in `keep` (device idle).
    pub fn retain(&mut self, gpu: &Gpu, keep: &[SpecKey]) {
        self.pipelines.retain(|(k, p)| {
            let kept = keep.contains(k);
            if !kept {
                // SAFETY: device idle (Resize waited).
                unsafe { gpu.device.destroy_pipeline(*p, None) };
            }
            kept
        });
    }

    pub fn pipeline_count(&self) -> usize {
        self.pipelines.len()
    }

    /// Frees every set `own_set` / `own_set_with` made (device idle).
    pub fn reset_sets(&self, gpu: &Gpu) -> AoResult<()> {
        if self.pool.get() == vk::DescriptorPool::null() {
            return Ok(());
        }
        // SAFETY: no set of the pool is in use (device idle).
        unsafe { gpu.device.reset_descriptor_pool(self.pool.get(), vk::DescriptorPoolResetFlags::empty()) }
            .vk("vkResetDescriptorPool")
    }

    /// The kernel's own pool, made at first use: SETS_PER_KERNEL sets of its bindings.
    fn own_pool(&self, gpu: &Gpu) -> AoResult<vk::DescriptorPool> {
        if self.pool.get() == vk::DescriptorPool::null() {
            let count = |f: fn(&Binding) -> bool| self.bindings.iter().filter(|b| f(b)).count() as u32;
            let per_set = [
                (vk::DescriptorType::STORAGE_BUFFER, count(|b| matches!(b, Binding::Buffer))),
                (vk::DescriptorType::COMBINED_IMAGE_SAMPLER, count(|b| matches!(b, Binding::Sampled))),
                (vk::DescriptorType::STORAGE_IMAGE, count(|b| matches!(b, Binding::Storage))),
            ];
            self.pool.set(pipeline::descriptor_pool(gpu, SETS_PER_KERNEL, &per_set)?);
        }
        Ok(self.pool.get())
    }

    /// A set-1 descriptor set with one image per binding (sampled ones with `sampler`, in
    /// GENERAL layout: the library keeps its own images in GENERAL).
    pub fn own_set(&self, gpu: &Gpu, sampler: vk::Sampler, views: &[vk::ImageView]) -> AoResult<vk::DescriptorSet> {
        let res: Vec<Res> = views.iter().map(|&v| Res::View(v)).collect();
        self.own_set_with(gpu, sampler, &res)
    }

    /// A set-1 descriptor set with one image or buffer per binding, from the kernel's own pool.
    pub fn own_set_with(&self, gpu: &Gpu, sampler: vk::Sampler, res: &[Res]) -> AoResult<vk::DescriptorSet> {
        let pool = self.own_pool(gpu)?;
        self.set_in(gpu, pool, sampler, res)
    }

    /// A set-1 descriptor set with one image or buffer per binding, allocated from `pool`.
    pub fn set_in(&self, gpu: &Gpu, pool: vk::DescriptorPool, sampler: vk::Sampler, res: &[Res]) -> AoResult<vk::DescriptorSet> {
        let fits = res.len() == self.bindings.len()
            && res.iter().zip(&self.bindings).all(|(r, b)| matches!((r, b), (Res::Buffer(_), Binding::Buffer) | (Res::View(_), Binding::Sampled | Binding::Storage)));
        if !fits {
            return Err(AoError::new(
                crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_FAIL,
                format!("{}: {} resources do not fit its {} bindings", self.name, res.len(), self.bindings.len()),
            ));
        }
        let layouts = [self.own_layout];
        let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(pool).set_layouts(&layouts);
        // SAFETY: a valid allocate info; a pool that is full answers an error, mapped here.
        let set = crate::vk::fault::guard("vkAllocateDescriptorSets", || unsafe { gpu.device.allocate_descriptor_sets(&alloc) })?[0];
        let images: Vec<[vk::DescriptorImageInfo; 1]> = res
            .iter()
            .zip(&self.bindings)
            .map(|(r, b)| {
                [vk::DescriptorImageInfo {
                    sampler: if matches!(b, Binding::Sampled) { sampler } else { vk::Sampler::null() },
                    image_view: if let Res::View(v) = r { *v } else { vk::ImageView::null() },
                    image_layout: vk::ImageLayout::GENERAL,
                }]
            })
            .collect();
        let buffers: Vec<[vk::DescriptorBufferInfo; 1]> = res
            .iter()
            .map(|r| {
                [vk::DescriptorBufferInfo {
                    buffer: if let Res::Buffer(b) = r { *b } else { vk::Buffer::null() },
                    offset: 0,
                    range: vk::WHOLE_SIZE,
                }]
            })
            .collect();
        let writes: Vec<_> = self
            .bindings
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let w = vk::WriteDescriptorSet::default().dst_set(set).dst_binding(i as u32);
                match b {
                    Binding::Sampled => w.descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER).image_info(&images[i]),
                    Binding::Storage => w.descriptor_type(vk::DescriptorType::STORAGE_IMAGE).image_info(&images[i]),
                    Binding::Buffer => w.descriptor_type(vk::DescriptorType::STORAGE_BUFFER).buffer_info(&buffers[i]),
                }
            })
            .collect();
        // SAFETY: the set is new.
        unsafe { gpu.device.update_descriptor_sets(&writes, &[]) };
        Ok(set)
    }

    /// Binds the pipeline for `spec` (which the plan built) and the sets, pushes, dispatches.
    #[allow(clippy::too_many_arguments)]
    pub fn dispatch(
        &self,
        gpu: &Gpu,
        cmd: vk::CommandBuffer,
        spec: &SpecKey,
        input: impl Into<Input>,
        own: vk::DescriptorSet,
        patterns: Option<vk::DescriptorSet>,
        push: &[u8],
        groups: Groups,
    ) -> AoResult<()> {
        self.bind(gpu, cmd, spec, input.into(), own, patterns, push)?;
        match groups {
            // SAFETY: cmd is recording outside a render pass, with the pipeline and sets bound.
            Groups::Direct([x, y]) => unsafe { gpu.device.cmd_dispatch(cmd, x.max(1), y.max(1), 1) },
            // SAFETY: as above; `args` holds the 3 group counts at offset 0 (written by the
            // classification before a barrier).
            Groups::Indirect(args) => unsafe { gpu.device.cmd_dispatch_indirect(cmd, args, 0) },
        }
        Ok(())
    }

    /// Binds the pipeline for `spec` (an error when the plan did not build it), pushes or binds
    /// the input set, binds the own set (and the pattern set of a random-taps kernel) and pushes
    /// `push`. The input is pushed with every dispatch: the kernels' pipeline layouts differ in
    /// their push-constant ranges, so a set pushed for one is not kept for the next.
    #[allow(clippy::too_many_arguments)]
    fn bind(
        &self,
        gpu: &Gpu,
        cmd: vk::CommandBuffer,
        spec: &SpecKey,
        input: Input,
        own: vk::DescriptorSet,
        patterns: Option<vk::DescriptorSet>,
        push: &[u8],
    ) -> AoResult<()> {
        let pipeline = self.pipeline_for(spec)?;
        // Set 0 bound (a benchmark's own layout), or pushed and the binding starting at set 1.
        let (first, bound) = match input {
            Input::Set(s) => (0, Some(s)),
            Input::Push(_) => (1, None),
        };
        let mut sets = [vk::DescriptorSet::null(); 3];
        let mut n = 0;
        for s in bound.into_iter().chain([own]).chain(patterns) {
            sets[n] = s;
            n += 1;
        }
        let sets = &sets[..n];
        let d = &gpu.device;
        // SAFETY: cmd is recording outside a render pass; the objects are live.
        unsafe { d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, pipeline) };
        if let Input::Push(views) = input {
            views.push(gpu, cmd, self.layout)?;
        }
        // SAFETY: as above.
        unsafe {
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.layout, first, sets, &[]);
            d.cmd_push_constants(cmd, self.layout, vk::ShaderStageFlags::COMPUTE, 0, push);
        }
        Ok(())
    }

    /// The pipeline Resize built for `spec`. Missing, the frame would silently keep the clear's
    /// 1: an internal error instead, logged (the boundary logs it with verbose logging; this
    /// line is emitted always, since it means a plan and its pipelines disagree).
    fn pipeline_for(&self, spec: &SpecKey) -> AoResult<vk::Pipeline> {
        match self.pipeline(spec) {
            Some(p) => Ok(p),
            None => {
                let e = AoError::new(
                    crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_FAIL,
                    format!("no {} pipeline was built for this plan (an internal error: the plan and its pipelines disagree)", self.name),
                );
                crate::log::emit(&format!("AO_Render: {e}"));
                Err(e)
            }
        }
    }

    pub fn destroy(&mut self, gpu: &Gpu) {
        self.retain(gpu, &[]);
        // SAFETY: device idle; null handles are ignored.
        unsafe {
            gpu.device.destroy_descriptor_pool(self.pool.get(), None);
            gpu.device.destroy_shader_module(self.module, None);
            gpu.device.destroy_pipeline_layout(self.layout, None);
            gpu.device.destroy_descriptor_set_layout(self.own_layout, None);
        }
        self.pool.set(vk::DescriptorPool::null());
        self.module = vk::ShaderModule::null();
        self.layout = vk::PipelineLayout::null();
        self.own_layout = vk::DescriptorSetLayout::null();
    }
}

/// A push-constant block: `#[repr(C)]`, made of 4-byte scalars, arrays of them and other
/// blocks, with no padding, so that all its bytes are initialised.
///
/// # Safety
/// Implement it only through [`push_constants!`](crate::push_constants), which lays the struct
/// out `#[repr(C)]` and fails to compile when its size is not the sum of its fields' sizes
/// (padding) or a field is not itself a [`PushField`].
pub unsafe trait PushConstants: PushField {}

/// A type that may be a field of a push-constant block: all its bytes are initialised.
///
/// # Safety
/// Only for types without padding whose every bit pattern is initialised data.
pub unsafe trait PushField: Copy + 'static {}

// SAFETY: 4-byte scalars and arrays of them have no padding.
unsafe impl PushField for u32 {}
unsafe impl PushField for f32 {}
unsafe impl<const N: usize> PushField for [u32; N] {}
unsafe impl<const N: usize> PushField for [f32; N] {}

/// Declares a push-constant struct (`#[repr(C)]`) and proves at compile time that it has no
/// padding: its size must equal the sum of its fields' sizes, and every field must be a
/// [`PushField`]. Every push block is plain data, so each derives Clone, Copy, Debug, Default and
/// PartialEq.
#[macro_export]
macro_rules! push_constants {
    ($(#[$m:meta])* pub struct $name:ident { $($(#[$fm:meta])* pub $field:ident : $ty:ty),* $(,)? }) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        #[repr(C)]
        pub struct $name { $($(#[$fm])* pub $field: $ty),* }
        const _: () = {
            assert!(
                ::std::mem::size_of::<$name>() == 0 $(+ ::std::mem::size_of::<$ty>())*,
                concat!(stringify!($name), " has padding")
            );
            const fn field<T: $crate::passes::kernel::PushField>() {}
            $(field::<$ty>();)*
        };
        // SAFETY: repr(C), every field a PushField, and no padding (both checked above).
        unsafe impl $crate::passes::kernel::PushField for $name {}
        // SAFETY: as above.
        unsafe impl $crate::passes::kernel::PushConstants for $name {}
    };
}

/// How many workgroups a dispatch runs: counted on the host, or read by the GPU from a buffer
/// an earlier kernel wrote (vkCmdDispatchIndirect).
#[derive(Clone, Copy, Debug)]
pub enum Groups {
    Direct([u32; 2]),
    Indirect(vk::Buffer),
}

/// The bytes of a push-constant block.
pub fn push_bytes<T: PushConstants>(v: &T) -> &[u8] {
    // SAFETY: `T: PushConstants` is repr(C) without padding (checked at compile time by
    // `push_constants!`), so all `size_of::<T>()` bytes behind the reference are initialised.
    unsafe { std::slice::from_raw_parts(v as *const T as *const u8, std::mem::size_of::<T>()) }
}

/// A unit test that the push-constant struct `$t` has the member offsets (its `$field`s, in
/// the GLSL block's order) and the size of the "Push" block in the SPIR-V `$spv`.
/// With `each KERNELS` first, every kernel of the table (`KernelDesc`s sharing one block).
macro_rules! push_block_test {
    (each $kernels:expr, $t:ty, $size:expr, [$($field:ident),+ $(,)?]) => {
        #[cfg(test)]
        #[test]
        fn push_block_matches_the_shaders() {
            let rust: Vec<u32> = vec![$(std::mem::offset_of!($t, $field) as u32),+];
            for k in $kernels {
                assert_eq!(crate::passes::kernel::tests::push_offsets(k.spv), rust, "{}", k.name);
            }
            assert_eq!(std::mem::size_of::<$t>(), $size);
        }
    };
    ($spv:expr, $t:ty, $size:expr, [$($field:ident),+ $(,)?]) => {
        #[cfg(test)]
        #[test]
        fn push_block_matches_the_shader() {
            let rust: Vec<u32> = vec![$(std::mem::offset_of!($t, $field) as u32),+];
            assert_eq!(crate::passes::kernel::tests::push_offsets($spv), rust);
            assert_eq!(std::mem::size_of::<$t>(), $size);
        }
    };
}
pub(crate) use push_block_test;

#[cfg(test)]
pub(crate) mod tests {
    /// Member offsets of the block named "Push" in a SPIR-V module.
    pub(crate) fn push_offsets(spv: &[u8]) -> Vec<u32> {
        let words: Vec<u32> =
            spv.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        let mut i = 5;
        let mut push_id = None;
        let mut offsets = std::collections::BTreeMap::new();
        while i < words.len() {
            let op = words[i] & 0xffff;
            let len = (words[i] >> 16) as usize;
            if op == 5 {
                let bytes: Vec<u8> = words[i + 2..i + len].iter().flat_map(|w| w.to_le_bytes()).collect();
                let name: String = bytes.iter().take_while(|&&b| b != 0).map(|&b| b as char).collect();
                if name == "Push" {
                    push_id = Some(words[i + 1]);
                }
            }
            if op == 72 && words[i + 3] == 35 {
                offsets.entry(words[i + 1]).or_insert_with(Vec::new).push((words[i + 2], words[i + 4]));
            }
            i += len.max(1);
        }
        let mut got = offsets.remove(&push_id.expect("a Push block")).expect("its offsets");
        got.sort();
        got.into_iter().map(|(_, o)| o).collect()
    }
}
