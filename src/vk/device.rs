//! The Vulkan device the context works on: the engine's (wrapped, not owned) or the embedded
//! one (created and owned). Also the device checks of AO_Initialize.

use crate::error::{AoError, AoResult, VkResultExt};
use ash::vk;
use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicU32, Ordering};

/// Validation messages (warning or error severity) seen by messengers this library installed.
pub static VALIDATION_MESSAGES: AtomicU32 = AtomicU32::new(0);

/// Environment variable: `1` enables VK_LAYER_KHRONOS_validation (with synchronization
/// validation) on the embedded instance; messages go to stderr and are counted.
pub const ENV_VALIDATION: &str = "AMD_AO_VALIDATION";
/// Environment variable: picks the embedded device, by index among the usable devices or by a
/// case-insensitive substring of its name.
pub const ENV_DEVICE: &str = "AMD_AO_DEVICE";

pub struct Gpu {
    pub entry: ash::Entry,
    pub instance: ash::Instance,
    pub physical: vk::PhysicalDevice,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub props: vk::PhysicalDeviceProperties,
    pub memory: vk::PhysicalDeviceMemoryProperties,
    pub timestamp_valid_bits: u32,
    /// True for the embedded device: the library destroys device and instance at Release.
    owned: bool,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// VK_EXT_debug_utils's command functions, when the extension is enabled on the instance
    /// (the embedded instance enables it when the loader offers it; for the engine's instance,
    /// vkGetInstanceProcAddr returns its commands only when the engine enabled it).
    pub labels: Option<ash::ext::debug_utils::Device>,
    /// Device memory the library holds (bytes of every allocation it made and has not freed).
    pub allocated: std::sync::atomic::AtomicU64,
    /// The engine's pipeline cache (m_pPipelineCache), or null.
    pub pipeline_cache: vk::PipelineCache,
    /// vkCmdPushDescriptorSetKHR (or Vulkan 1.4's vkCmdPushDescriptorSet, the same command):
    /// the engine's views are pushed with each dispatch. None when the device did not enable
    /// VK_KHR_push_descriptor (check_support refuses it).
    pub push_descriptor: Option<vk::PFN_vkCmdPushDescriptorSetKHR>,
}

impl Gpu {
    pub fn device_name(&self) -> String {
        // SAFETY: the driver fills device_name with a NUL-terminated string.
        unsafe { CStr::from_ptr(self.props.device_name.as_ptr()) }.to_string_lossy().into_owned()
    }

    pub fn is_owned(&self) -> bool {
        self.owned
    }

    /// Wraps the engine's objects. The handles were checked for NULL by the caller.
    pub fn wrap(
        instance: vk::Instance,
        physical: vk::PhysicalDevice,
        device: vk::Device,
        queue: vk::Queue,
        queue_family: u32,
        get_instance_proc_addr: Option<vk::PFN_vkGetInstanceProcAddr>,
    ) -> AoResult<Gpu> {
        let entry = load_entry(get_instance_proc_addr)?;
        // SAFETY: the handles are the engine's live objects (documented precondition).
        let instance = unsafe { ash::Instance::load(entry.static_fn(), instance) };
        let device = unsafe { ash::Device::load(instance.fp_v1_0(), device) };
        Ok(Gpu::from_parts(entry, instance, physical, device, queue, queue_family, false))
    }

    fn from_parts(
        entry: ash::Entry,
        instance: ash::Instance,
        physical: vk::PhysicalDevice,
        device: ash::Device,
        queue: vk::Queue,
        queue_family: u32,
        owned: bool,
    ) -> Gpu {
        // SAFETY: physical is a live handle of the instance.
        let (props, memory, families) = unsafe {
            (
                instance.get_physical_device_properties(physical),
                instance.get_physical_device_memory_properties(physical),
                instance.get_physical_device_queue_family_properties(physical),
            )
        };
        let timestamp_valid_bits = families.get(queue_family as usize).map(|f| f.timestamp_valid_bits).unwrap_or(0);
        // SAFETY: a live instance; the name is a valid C string.
        let has_labels = unsafe { entry.get_instance_proc_addr(instance.handle(), c"vkCmdBeginDebugUtilsLabelEXT".as_ptr()) }.is_some();
        let labels = has_labels.then(|| ash::ext::debug_utils::Device::new(&instance, &device));
        // SAFETY: a live device; the names are valid C strings. A device that did not enable the
        // extension (nor is Vulkan 1.4) answers NULL for both; both have the same signature.
        let push_descriptor = [c"vkCmdPushDescriptorSetKHR", c"vkCmdPushDescriptorSet"]
            .iter()
            .find_map(|n| unsafe { instance.get_device_proc_addr(device.handle(), n.as_ptr()) })
            .map(|f| unsafe { std::mem::transmute::<unsafe extern "system" fn(), vk::PFN_vkCmdPushDescriptorSetKHR>(f) });
        Gpu {
            entry,
            instance,
            physical,
            device,
            queue,
            queue_family,
            props,
            memory,
            timestamp_valid_bits,
            owned,
            debug: None,
            labels,
            allocated: std::sync::atomic::AtomicU64::new(0),
            pipeline_cache: vk::PipelineCache::null(),
            push_descriptor,
        }
    }

    /// Creates the embedded instance and device.
    pub fn create_embedded() -> AoResult<Gpu> {
        let entry = load_entry(None)?;
        let validation = std::env::var(ENV_VALIDATION).map(|v| v == "1").unwrap_or(false);

        let app_name = c"amd_ao";
        let app = vk::ApplicationInfo::default()
            .application_name(app_name)
            .engine_name(app_name)
            .api_version(vk::API_VERSION_1_3);
        let layer_names = [c"VK_LAYER_KHRONOS_validation".as_ptr()];
        let ext_names = [ash::ext::debug_utils::NAME.as_ptr()];
        // SAFETY: enumerating the loader's instance extensions.
        let has_debug_utils = unsafe { entry.enumerate_instance_extension_properties(None) }
            .map(|v| v.iter().any(|e| e.extension_name_as_c_str() == Ok(ash::ext::debug_utils::NAME)))
            .unwrap_or(false);
        let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
        let mut info = vk::InstanceCreateInfo::default().application_info(&app);
        if validation {
            info = info.enabled_layer_names(&layer_names).enabled_extension_names(&ext_names).push_next(&mut features);
        } else if has_debug_utils {
            // For the labels around the passes (captures show them by name).
            info = info.enabled_extension_names(&ext_names);
        }
        // SAFETY: valid create info; the instance is destroyed in Drop.
        let instance = unsafe { entry.create_instance(&info, None) }.map_err(|r| {
            if validation && r == vk::Result::ERROR_LAYER_NOT_PRESENT {
                AoError::unsupported_device(format!("{ENV_VALIDATION}=1 but VK_LAYER_KHRONOS_validation is not installed"))
            } else {
                AoError::vulkan("vkCreateInstance", r)
            }
        })?;
        let debug = if validation {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
            match create_messenger(&loader) {
                Ok(m) => Some((loader, m)),
                Err(e) => {
                    unsafe { instance.destroy_instance(None) };
                    return Err(e);
                }
            }
        } else {
            None
        };
        match Self::create_embedded_device(entry.clone(), instance.clone()) {
            Ok(mut gpu) => {
                gpu.debug = debug;
                Ok(gpu)
            }
            Err(e) => {
                // SAFETY: nothing else was created from the instance.
                unsafe {
                    if let Some((loader, m)) = debug {
                        loader.destroy_debug_utils_messenger(m, None);
                    }
                    instance.destroy_instance(None);
                }
                Err(e)
            }
        }
    }

    fn create_embedded_device(entry: ash::Entry, instance: ash::Instance) -> AoResult<Gpu> {
        // SAFETY: the instance is live.
        let physicals = unsafe { instance.enumerate_physical_devices() }.vk("vkEnumeratePhysicalDevices")?;
        let mut usable = Vec::new();
        for &p in &physicals {
            let props = unsafe { instance.get_physical_device_properties(p) };
            if props.api_version < vk::API_VERSION_1_3 {
                continue;
            }
            let families = unsafe { instance.get_physical_device_queue_family_properties(p) };
            let want = vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE;
            if let Some(f) = families.iter().position(|q| q.queue_flags.contains(want)) {
                let name = unsafe { CStr::from_ptr(props.device_name.as_ptr()) }.to_string_lossy().into_owned();
                usable.push((p, f as u32, name));
            }
        }
        if usable.is_empty() {
            return Err(AoError::new(
                crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_INVALID_DEVICE,
                "no Vulkan 1.3 device with a graphics+compute queue",
            ));
        }
        let chosen = match std::env::var(ENV_DEVICE) {
            Ok(sel) if !sel.is_empty() => {
                if let Ok(i) = sel.parse::<usize>() {
                    usable.get(i).cloned()
                } else {
                    let s = sel.to_lowercase();
                    usable.iter().find(|u| u.2.to_lowercase().contains(&s)).cloned()
                }
                .ok_or_else(|| {
                    let names: Vec<_> = usable.iter().map(|u| u.2.as_str()).collect();
                    AoError::new(
                        crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_INVALID_DEVICE,
                        format!("{ENV_DEVICE}={sel} matches none of {names:?}"),
                    )
                })?
            }
            _ => usable[0].clone(),
        };
        let (physical, family, _) = chosen;

        let mut f13 = vk::PhysicalDeviceVulkan13Features::default().dynamic_rendering(true);
        let supported = unsafe { instance.get_physical_device_features(physical) };
        let features = vk::PhysicalDeviceFeatures::default()
            .shader_storage_image_extended_formats(supported.shader_storage_image_extended_formats == vk::TRUE);
        let prio = [1.0f32];
        let queues = [vk::DeviceQueueCreateInfo::default().queue_family_index(family).queue_priorities(&prio)];
        // Without it the device is still made; check_support then names what is missing.
        let push = ash::khr::push_descriptor::NAME;
        // SAFETY: a live physical device.
        let has_push = unsafe { instance.enumerate_device_extension_properties(physical) }
            .map(|v| v.iter().any(|e| e.extension_name_as_c_str() == Ok(push)))
            .unwrap_or(false);
        let extensions = [push.as_ptr()];
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_features(&features)
            .enabled_extension_names(if has_push { &extensions } else { &[] })
            .push_next(&mut f13);
        // SAFETY: valid create info; destroyed in Drop.
        let device = crate::vk::fault::guard("vkCreateDevice", || unsafe { instance.create_device(physical, &info, None) })?;
        let queue = unsafe { device.get_device_queue(family, 0) };
        Ok(Gpu::from_parts(entry, instance, physical, device, queue, family, true))
    }

    /// The limits and features the kernel needs (`hdao-reference.md` §5).
    pub fn check_support(&self) -> AoResult<()> {
        let mut f13 = vk::PhysicalDeviceVulkan13Features::default();
        let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f13);
        // SAFETY: live physical device.
        unsafe { self.instance.get_physical_device_features2(self.physical, &mut f2) };
        let features = f2.features;
        let support = Support {
            api_version: self.props.api_version,
            limits: self.props.limits,
            storage_image_extended_formats: features.shader_storage_image_extended_formats == vk::TRUE,
            dynamic_rendering: f13.dynamic_rendering == vk::TRUE,
            r8: self.format_features(vk::Format::R8_UNORM),
            push_descriptor: self.push_descriptor.is_some(),
        };
        support.check(&self.device_name())
    }

    pub fn format_features(&self, format: vk::Format) -> vk::FormatFeatureFlags {
        // SAFETY: live physical device.
        unsafe { self.instance.get_physical_device_format_properties(self.physical, format) }.optimal_tiling_features
    }

    pub fn memory_type(&self, bits: u32, want: vk::MemoryPropertyFlags) -> AoResult<u32> {
        (0..self.memory.memory_type_count)
            .find(|&i| bits & (1 << i) != 0 && self.memory.memory_types[i as usize].property_flags.contains(want))
            .ok_or_else(|| {
                AoError::new(
                    crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_OUT_OF_DEVICE_MEMORY,
                    format!("no memory type with {want:?} in {bits:#b}"),
                )
            })
    }

    /// Allocates memory for `req` from a type with `want`, counted in `allocated`.
    pub fn allocate(&self, req: vk::MemoryRequirements, want: vk::MemoryPropertyFlags) -> AoResult<vk::DeviceMemory> {
        let t = self.memory_type(req.memory_type_bits, want)?;
        let alloc = vk::MemoryAllocateInfo::default().allocation_size(req.size).memory_type_index(t);
        // SAFETY: a valid allocate info; the caller frees it with `free`.
        let m = crate::vk::fault::guard("vkAllocateMemory", || unsafe { self.device.allocate_memory(&alloc, None) })?;
        self.allocated.fetch_add(req.size, Ordering::SeqCst);
        Ok(m)
    }

    /// Frees memory from `allocate` (`bytes`: its size); null is ignored.
    pub fn free(&self, memory: vk::DeviceMemory, bytes: u64) {
        if memory != vk::DeviceMemory::null() {
            // SAFETY: the GPU is done with it (callers wait first).
            unsafe { self.device.free_memory(memory, None) };
            self.allocated.fetch_sub(bytes, Ordering::SeqCst);
        }
    }

    /// Waits until the device is idle (Resize and Release do, see the README).
    pub fn wait_idle(&self) -> AoResult<()> {
        // SAFETY: live device; the caller's queues are externally synchronised (documented).
        unsafe { self.device.device_wait_idle() }.vk("vkDeviceWaitIdle")
    }
}

impl Drop for Gpu {
    fn drop(&mut self) {
        if !self.owned {
            return;
        }
        // SAFETY: the context destroyed every child object before dropping the Gpu.
        unsafe {
            let _ = self.device.device_wait_idle();
            self.device.destroy_device(None);
            if let Some((loader, m)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(m, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

fn load_entry(gipa: Option<vk::PFN_vkGetInstanceProcAddr>) -> AoResult<ash::Entry> {
    match gipa {
        // SAFETY: f is the engine's vkGetInstanceProcAddr (documented precondition).
        Some(f) => Ok(unsafe { ash::Entry::from_static_fn(ash::StaticFn { get_instance_proc_addr: f }) }),
        // SAFETY: loading libvulkan runs its initialisers; nothing else to uphold.
        None => unsafe { ash::Entry::load() }.map_err(|e| {
            AoError::new(
                crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_INVALID_DEVICE,
                format!("cannot load the Vulkan loader (libvulkan.so.1): {e}"),
            )
        }),
    }
}

fn create_messenger(loader: &ash::ext::debug_utils::Instance) -> AoResult<vk::DebugUtilsMessengerEXT> {
    let info = vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR)
        .message_type(vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION | vk::DebugUtilsMessageTypeFlagsEXT::GENERAL)
        .pfn_user_callback(Some(on_validation_message));
    // SAFETY: valid create info.
    crate::vk::fault::guard("vkCreateDebugUtilsMessengerEXT", || unsafe { loader.create_debug_utils_messenger(&info, None) })
}

unsafe extern "system" fn on_validation_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    _user: *mut c_void,
) -> vk::Bool32 {
    VALIDATION_MESSAGES.fetch_add(1, Ordering::SeqCst);
    let msg = if data.is_null() || (*data).p_message.is_null() {
        "(no message)".to_string()
    } else {
        CStr::from_ptr((*data).p_message).to_string_lossy().into_owned()
    };
    crate::log::emit(&format!("validation {severity:?}: {msg}"));
    vk::FALSE
}

/// What AO_Initialize checks, as plain data (so a test can hand it a device that lacks things).
#[derive(Clone, Copy)]
pub struct Support {
    pub api_version: u32,
    pub limits: vk::PhysicalDeviceLimits,
    pub storage_image_extended_formats: bool,
    pub dynamic_rendering: bool,
    pub r8: vk::FormatFeatureFlags,
    /// VK_KHR_push_descriptor is enabled on the device (its command resolves).
    pub push_descriptor: bool,
}

impl Support {
    pub fn check(&self, name: &str) -> AoResult<()> {
        let l = &self.limits;
        if self.api_version < vk::API_VERSION_1_3 {
            return Err(AoError::unsupported_device(format!("{name}: Vulkan 1.3 is required (dynamic rendering)")));
        }
        if l.max_compute_work_group_invocations < 1024
            || l.max_compute_work_group_size[0] < 32
            || l.max_compute_work_group_size[1] < 32
        {
            return Err(AoError::unsupported_device(format!(
                "{name}: 32x32 = 1024 invocations per group are needed (device: {} max, {:?})",
                l.max_compute_work_group_invocations, l.max_compute_work_group_size
            )));
        }
        if l.max_compute_shared_memory_size < 32768 {
            return Err(AoError::unsupported_device(format!(
                "{name}: 32 KiB of shared memory are needed (device: {} B)",
                l.max_compute_shared_memory_size
            )));
        }
        if l.max_push_constants_size < 128 {
            return Err(AoError::unsupported_device(format!("{name}: 128 B of push constants are needed")));
        }
        if !self.storage_image_extended_formats {
            return Err(AoError::unsupported_device(format!(
                "{name}: shaderStorageImageExtendedFormats is needed (R8 storage)"
            )));
        }
        if !self.dynamic_rendering {
            return Err(AoError::unsupported_device(format!("{name}: the dynamicRendering feature is needed")));
        }
        if !self.r8.contains(vk::FormatFeatureFlags::STORAGE_IMAGE | vk::FormatFeatureFlags::SAMPLED_IMAGE) {
            return Err(AoError::unsupported_device(format!("{name}: R8_UNORM storage + sampled images are needed")));
        }
        if !self.push_descriptor {
            return Err(AoError::unsupported_device(format!(
                "{name}: the device extension VK_KHR_push_descriptor is needed (enable it at vkCreateDevice; the engine's depth and normal views are pushed each frame)"
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffi::desc::AO_RETURN_CODE;

    fn good() -> Support {
        let mut limits = vk::PhysicalDeviceLimits::default();
        limits.max_compute_work_group_invocations = 1024;
        limits.max_compute_work_group_size = [1024, 1024, 64];
        limits.max_compute_shared_memory_size = 32768;
        limits.max_push_constants_size = 128;
        Support {
            api_version: vk::API_VERSION_1_3,
            limits,
            storage_image_extended_formats: true,
            dynamic_rendering: true,
            r8: vk::FormatFeatureFlags::STORAGE_IMAGE | vk::FormatFeatureFlags::SAMPLED_IMAGE,
            push_descriptor: true,
        }
    }

    #[test]
    fn a_device_lacking_what_the_kernel_needs_is_unsupported() {
        assert!(good().check("dev").is_ok());
        let cases: [(&str, fn(&mut Support)); 8] = [
            ("vulkan 1.2", |s| s.api_version = vk::API_VERSION_1_2),
            ("512 invocations", |s| s.limits.max_compute_work_group_invocations = 512),
            ("16 KiB shared", |s| s.limits.max_compute_shared_memory_size = 16384),
            ("group y 16", |s| s.limits.max_compute_work_group_size[1] = 16),
            ("no extended formats", |s| s.storage_image_extended_formats = false),
            ("no dynamic rendering", |s| s.dynamic_rendering = false),
            ("no r8 storage", |s| s.r8 = vk::FormatFeatureFlags::SAMPLED_IMAGE),
            ("no push descriptors", |s| s.push_descriptor = false),
        ];
        for (name, edit) in cases {
            let mut s = good();
            edit(&mut s);
            let e = s.check("dev").expect_err(name);
            assert_eq!(e.code, AO_RETURN_CODE::AO_RETURN_CODE_UNSUPPORTED_DEVICE, "{name}");
        }
    }
}
