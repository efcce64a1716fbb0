//! The Vulkan device the context works on: the engine's (wrapped, not owned) or the embedded
//! one (created and owned). Also the device checks of AO_Initialize.

use crate::error::{AoError, AoResult, VkResultExt};
use ash::vk;
use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex, Weak};

/// Validation messages (warning or error severity) seen by messengers this library installed.
pub static VALIDATION_MESSAGES: AtomicU32 = AtomicU32::new(0);

/// Environment variable: `1` enables VK_LAYER_KHRONOS_validation (with synchronization
/// validation) on the embedded instance; messages go to stderr and are counted.
pub const ENV_VALIDATION: &str = "AMD_AO_VALIDATION";
/// Environment variable: picks the embedded device, by index among the usable devices or by a
/// case-insensitive substring of its name.
pub const ENV_DEVICE: &str = "AMD_AO_DEVICE";

/// The embedded instance and device: one per process, shared by every context that
/// AO_Initialize gave no engine device, created with the first and destroyed with the last.
struct Embedded {
    entry: ash::Entry,
    instance: ash::Instance,
    physical: vk::PhysicalDevice,
    device: ash::Device,
    queue: vk::Queue,
    queue_family: u32,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// vkQueueSubmit, vkQueueWaitIdle and vkDeviceWaitIdle need the queue externally
    /// synchronised, and contexts on several threads share this one.
    queue_lock: Mutex<()>,
}

/// The embedded device while a context holds it. Weak: the last context's release destroys it.
static EMBEDDED: Mutex<Weak<Embedded>> = Mutex::new(Weak::new());

impl Drop for Embedded {
    fn drop(&mut self) {
        // SAFETY: the last context destroyed every child object before it let go of the device.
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

/// How many contexts hold the embedded device now (0: none exists).
pub fn embedded_users() -> usize {
    EMBEDDED.lock().unwrap_or_else(|e| e.into_inner()).strong_count()
}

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
    /// The embedded device this context shares (None: the engine's device, never destroyed here).
    embedded: Option<Arc<Embedded>>,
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

    /// True for the embedded device (shared with the process's other host-path contexts).
    pub fn is_owned(&self) -> bool {
        self.embedded.is_some()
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
        Ok(Gpu::from_parts(entry, instance, physical, device, queue, queue_family, None))
    }

    fn from_parts(
        entry: ash::Entry,
        instance: ash::Instance,
        physical: vk::PhysicalDevice,
        device: ash::Device,
        queue: vk::Queue,
        queue_family: u32,
        embedded: Option<Arc<Embedded>>,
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
            embedded,
            labels,
            allocated: std::sync::atomic::AtomicU64::new(0),
            pipeline_cache: vk::PipelineCache::null(),
            push_descriptor,
        }
    }

    /// The process's embedded device: the one a live context holds, or a new one. The
    /// registry's lock is held while it is made, so two threads never make two.
    pub fn create_embedded() -> AoResult<Gpu> {
        let mut slot = EMBEDDED.lock().unwrap_or_else(|e| e.into_inner());
        let shared = match slot.upgrade() {
            Some(e) => e,
            None => {
                let e = Arc::new(Embedded::create()?);
                *slot = Arc::downgrade(&e);
                e
            }
        };
        drop(slot);
        let e = &shared;
        let (entry, instance, physical, device, queue, family) =
            (e.entry.clone(), e.instance.clone(), e.physical, e.device.clone(), e.queue, e.queue_family);
        Ok(Gpu::from_parts(entry, instance, physical, device, queue, family, Some(shared)))
    }

    /// The features and extensions the device offers, as `Support::check` reads them.
    pub fn support(&self) -> Support {
        Support::query(&self.instance, self.physical)
    }

    /// The limits, features and extensions the library needs (`REQUIREMENTS`).
    pub fn check_support(&self) -> AoResult<()> {
        #[allow(unused_mut)]
        let mut support = self.support();
        #[cfg(feature = "testkit")]
        support.pretend_missing();
        support.check(&self.device_name())?;
        // Offered is not enabled: the engine's device must have enabled it, so that its command
        // resolves.
        if self.push_descriptor.is_none() {
            return Err(AoError::unsupported_device(format!(
                "the device {} has VK_KHR_push_descriptor but it was not enabled at vkCreateDevice: enable it (the engine's depth and normal views are pushed each frame)",
                self.device_name()
            )));
        }
        Ok(())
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
                    format!("the device has no memory type that is {} for this resource", crate::error::memory_words(want)),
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

    /// The embedded queue's lock, held across a call that needs the queue externally
    /// synchronised (None for the engine's device: the engine synchronises, see the README).
    fn queue_guard(&self) -> Option<std::sync::MutexGuard<'_, ()>> {
        self.embedded.as_ref().map(|e| e.queue_lock.lock().unwrap_or_else(|p| p.into_inner()))
    }

    /// Submits to the context's queue (the host-memory path), under the embedded queue's lock.
    pub fn submit(&self, submits: &[vk::SubmitInfo], fence: vk::Fence) -> AoResult<()> {
        let _held = self.queue_guard();
        // SAFETY: the queue is externally synchronised: by the lock for the embedded device, by
        // the caller for the engine's (README); the submit infos are valid for the call.
        crate::vk::fault::guard("vkQueueSubmit", || unsafe { self.device.queue_submit(self.queue, submits, fence) })
    }

    /// Waits until the device is idle (Resize and Release do, see the README).
    pub fn wait_idle(&self) -> AoResult<()> {
        let _held = self.queue_guard();
        // SAFETY: live device; its queues are externally synchronised (the lock, or the caller).
        unsafe { self.device.device_wait_idle() }.vk("vkDeviceWaitIdle")
    }
}

impl Embedded {
    /// Creates the instance and device.
    fn create() -> AoResult<Embedded> {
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
        match Self::create_device(&instance) {
            Ok((physical, device, queue, queue_family)) => Ok(Embedded {
                entry,
                instance,
                physical,
                device,
                queue,
                queue_family,
                debug,
                queue_lock: Mutex::new(()),
            }),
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

    fn create_device(instance: &ash::Instance) -> AoResult<(vk::PhysicalDevice, ash::Device, vk::Queue, u32)> {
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
                "no Vulkan 1.3 device with a graphics and compute queue",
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
                    let names: Vec<_> = usable.iter().map(|u| format!("\"{}\"", u.2)).collect();
                    AoError::new(
                        crate::ffi::desc::AO_RETURN_CODE::AO_RETURN_CODE_INVALID_DEVICE,
                        format!("{ENV_DEVICE}={sel} matches none of the usable devices ({})", names.join(", ")),
                    )
                })?
            }
            _ => usable[0].clone(),
        };
        let (physical, family, name) = chosen;
        // Refused before a device exists, in the same words an engine device gets.
        let support = Support::query(instance, physical);
        support.check(&name)?;
        // Exactly what REQUIREMENTS names: features it needs are enabled, nothing more.
        let mut f13 = vk::PhysicalDeviceVulkan13Features::default();
        let mut extensions = Vec::new();
        for r in REQUIREMENTS {
            match r.kind {
                Kind::Vulkan13Feature(field) => *field(&mut f13) = vk::TRUE,
                Kind::Extension(ext) => extensions.push(ext.as_ptr()),
            }
        }
        let prio = [1.0f32];
        let queues = [vk::DeviceQueueCreateInfo::default().queue_family_index(family).queue_priorities(&prio)];
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_extension_names(&extensions)
            .push_next(&mut f13);
        // SAFETY: valid create info; destroyed in Drop.
        let device = crate::vk::fault::guard("vkCreateDevice", || unsafe { instance.create_device(physical, &info, None) })?;
        let queue = unsafe { device.get_device_queue(family, 0) };
        Ok((physical, device, queue, family))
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
    let level = if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) { "error" } else { "warning" };
    crate::log::emit(&format!("validation {level}: {msg}"));
    vk::FALSE
}

/// What kind of requirement a device feature or extension is, and how to read and enable it.
#[derive(Clone, Copy)]
pub enum Kind {
    /// A member of VkPhysicalDeviceVulkan13Features.
    Vulkan13Feature(for<'a> fn(&'a mut vk::PhysicalDeviceVulkan13Features<'static>) -> &'a mut vk::Bool32),
    /// A device extension, enabled on the embedded device.
    Extension(&'static CStr),
}

/// A device feature or extension the library needs: its Vulkan name, and what needs it.
pub struct Requirement {
    pub name: &'static str,
    pub kind: Kind,
    pub needed_by: &'static str,
}

/// Every device feature and extension the library needs (the README's list is this one), checked
/// at AO_Initialize against the physical device and enabled on the embedded device. One line
/// a requirement. (`StorageImageExtendedFormats`, which the shaders declare for their r8 and
/// r16f images, is a SPIR-V capability every Vulkan 1.0 device supports; what it needs are
/// the formats' storage support, checked per format below and at AO_Resize.)
pub static REQUIREMENTS: &[Requirement] = &[
    Requirement { name: "dynamicRendering", kind: Kind::Vulkan13Feature(|f| &mut f.dynamic_rendering), needed_by: "the output pass" },
    Requirement {
        name: "VK_KHR_push_descriptor",
        kind: Kind::Extension(ash::khr::push_descriptor::NAME),
        needed_by: "every pass that reads the engine's views (pushed each frame)",
    },
];

impl Requirement {
    fn kind_words(&self) -> &'static str {
        match self.kind {
            Kind::Vulkan13Feature(_) => "Vulkan 1.3 feature",
            Kind::Extension(_) => "device extension",
        }
    }
}

/// What AO_Initialize checks, as plain data (so a test can hand it a device that lacks things).
#[derive(Clone)]
pub struct Support {
    pub api_version: u32,
    pub limits: vk::PhysicalDeviceLimits,
    pub f13: vk::PhysicalDeviceVulkan13Features<'static>,
    pub extensions: Vec<std::ffi::CString>,
    pub r8: vk::FormatFeatureFlags,
}

#[cfg(feature = "testkit")]
static PRETEND_MISSING: Mutex<Option<&'static str>> = Mutex::new(None);

/// Test hook: AO_Initialize sees the device without requirement `name` (None: as it is).
#[cfg(feature = "testkit")]
pub fn pretend_missing(name: Option<&'static str>) {
    *PRETEND_MISSING.lock().unwrap_or_else(|e| e.into_inner()) = name;
}

impl Support {
    pub fn query(instance: &ash::Instance, physical: vk::PhysicalDevice) -> Support {
        let mut f13 = vk::PhysicalDeviceVulkan13Features::default();
        let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f13);
        // SAFETY: live physical device; the chain lives for the call.
        let (props, extensions, r8) = unsafe {
            instance.get_physical_device_features2(physical, &mut f2);
            (
                instance.get_physical_device_properties(physical),
                instance.enumerate_device_extension_properties(physical).unwrap_or_default(),
                instance.get_physical_device_format_properties(physical, vk::Format::R8_UNORM).optimal_tiling_features,
            )
        };
        let mut f13 = f13;
        f13.p_next = std::ptr::null_mut();
        let extensions = extensions.iter().filter_map(|e| e.extension_name_as_c_str().ok().map(CStr::to_owned)).collect();
        Support { api_version: props.api_version, limits: props.limits, f13, extensions, r8 }
    }

    /// Whether the device offers `r`.
    pub fn has(&self, r: &Requirement) -> bool {
        match r.kind {
            Kind::Vulkan13Feature(field) => *field(&mut self.f13.clone()) == vk::TRUE,
            Kind::Extension(ext) => self.extensions.iter().any(|e| e.as_c_str() == ext),
        }
    }

    /// Removes requirement `name` from what the device offers.
    pub fn remove(&mut self, name: &str) {
        for r in REQUIREMENTS.iter().filter(|r| r.name == name) {
            match r.kind {
                Kind::Vulkan13Feature(field) => *field(&mut self.f13) = vk::FALSE,
                Kind::Extension(ext) => self.extensions.retain(|e| e.as_c_str() != ext),
            }
        }
    }

    #[cfg(feature = "testkit")]
    fn pretend_missing(&mut self) {
        if let Some(name) = *PRETEND_MISSING.lock().unwrap_or_else(|e| e.into_inner()) {
            self.remove(name);
        }
    }

    /// Every unmet requirement, named in one line (UNSUPPORTED_DEVICE).
    pub fn check(&self, name: &str) -> AoResult<()> {
        let l = &self.limits;
        let mut lacks = Vec::new();
        if self.api_version < vk::API_VERSION_1_3 {
            let v = self.api_version;
            lacks.push(format!(
                "Vulkan 1.3 (it offers {}.{}), needed by every pass",
                vk::api_version_major(v),
                vk::api_version_minor(v)
            ));
        }
        for r in REQUIREMENTS.iter().filter(|r| !self.has(r)) {
            lacks.push(format!("{} ({}), needed by {}", r.name, r.kind_words(), r.needed_by));
        }
        let [gx, gy, _] = l.max_compute_work_group_size;
        if l.max_compute_work_group_invocations < 1024 || gx < 32 || gy < 32 {
            lacks.push(format!(
                "compute groups of 32x32 = 1024 invocations (it allows {} invocations, {gx}x{gy}), needed by the AO pass",
                l.max_compute_work_group_invocations
            ));
        }
        if l.max_compute_shared_memory_size < 32768 {
            lacks.push(format!(
                "32 KiB of compute shared memory (it has {} bytes), needed by the AO pass",
                l.max_compute_shared_memory_size
            ));
        }
        if l.max_push_constants_size < 128 {
            lacks.push(format!("128 bytes of push constants (it has {}), needed by every pass", l.max_push_constants_size));
        }
        if !self.r8.contains(vk::FormatFeatureFlags::STORAGE_IMAGE | vk::FormatFeatureFlags::SAMPLED_IMAGE) {
            lacks.push("R8_UNORM storage and sampled images, needed by the AO images".into());
        }
        if lacks.is_empty() {
            Ok(())
        } else {
            Err(AoError::unsupported_device(format!("the device {name} lacks {}", lacks.join("; and "))))
        }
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
        let mut f13 = vk::PhysicalDeviceVulkan13Features::default();
        let mut extensions = Vec::new();
        for r in REQUIREMENTS {
            match r.kind {
                Kind::Vulkan13Feature(field) => *field(&mut f13) = vk::TRUE,
                Kind::Extension(e) => extensions.push(e.to_owned()),
            }
        }
        Support {
            api_version: vk::API_VERSION_1_3,
            limits,
            f13,
            extensions,
            r8: vk::FormatFeatureFlags::STORAGE_IMAGE | vk::FormatFeatureFlags::SAMPLED_IMAGE,
        }
    }

    #[test]
    fn a_device_lacking_what_the_kernel_needs_is_unsupported() {
        assert!(good().check("dev").is_ok());
        let cases: [(&str, fn(&mut Support), &str); 7] = [
            ("vulkan 1.2", |s| s.api_version = vk::API_VERSION_1_2, "Vulkan 1.3 (it offers 1.2)"),
            ("512 invocations", |s| s.limits.max_compute_work_group_invocations = 512, "1024 invocations"),
            ("16 KiB shared", |s| s.limits.max_compute_shared_memory_size = 16384, "32 KiB"),
            ("group y 16", |s| s.limits.max_compute_work_group_size[1] = 16, "1024x16"),
            ("no dynamic rendering", |s| s.f13.dynamic_rendering = vk::FALSE,
                "lacks dynamicRendering (Vulkan 1.3 feature), needed by the output pass"),
            ("no r8 storage", |s| s.r8 = vk::FormatFeatureFlags::SAMPLED_IMAGE, "R8_UNORM storage"),
            ("no push descriptors", |s| s.extensions.clear(),
                "lacks VK_KHR_push_descriptor (device extension), needed by every pass that reads the engine's views"),
        ];
        for (name, edit, words) in cases {
            let mut s = good();
            edit(&mut s);
            let e = s.check("dev").expect_err(name);
            assert_eq!(e.code, AO_RETURN_CODE::AO_RETURN_CODE_UNSUPPORTED_DEVICE, "{name}");
            assert!(e.reason.contains(words), "{name}: {}", e.reason);
        }
    }

    #[test]
    fn every_requirement_is_checked_and_named() {
        for r in REQUIREMENTS {
            let mut s = good();
            s.remove(r.name);
            let e = s.check("dev").expect_err(r.name);
            assert!(e.reason.contains(r.name) && e.reason.contains(r.needed_by), "{}", e.reason);
        }
    }
}
