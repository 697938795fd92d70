//! Physical-device choice, the logical device with its one graphics queue, and the allocator.
//!
//! Required (checked, with a clear error when missing): Vulkan 1.3, dynamic rendering,
//! synchronization2, independent blend (per-attachment write masks), a graphics queue with
//! timestamp support, and the render-target formats of `renderer::targets`. Optional: pipeline-statistics queries (fragment-shader invocations).

use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::ffi::CString;
use std::mem::ManuallyDrop;
use std::sync::{Mutex, MutexGuard};

use super::instance::{select_device, version_string, Instance, Surface, ValidationCounters};
use crate::error::{Error, Result, VkResultExt};

#[derive(Debug, Clone)]
pub struct DeviceOptions {
    /// Enables `VK_LAYER_KHRONOS_validation` with synchronization validation.
    pub validation: bool,
    /// An index or a name substring, as listed by `vkao devices`.
    pub device: Option<String>,
    /// Leave `depthClamp` unused even where the device has it, as on a device without it
    /// (the distant billboards then keep their far side: tests compare the two).
    pub no_depth_clamp: bool,
}

impl Default for DeviceOptions {
    fn default() -> Self {
        DeviceOptions { validation: cfg!(debug_assertions), device: None, no_depth_clamp: false }
    }
}

/// What vkao reports about the device it runs on (frame.json, bench JSON, the timing table).
#[derive(Debug, Clone, serde::Serialize)]
pub struct DeviceInfo {
    pub name: String,
    pub driver: String,
    pub api_version: String,
    pub device_type: &'static str,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period_ns: f32,
    pub timestamp_valid_bits: u32,
    pub pipeline_statistics: bool,
    /// Exact occlusion-query counts (`occlusionQueryPrecise`): the samples each pass wrote.
    pub occlusion_query_precise: bool,
    /// Framebuffer logic ops: the union of occluders (`--distant-accumulation bitmask`) ORs
    /// visibility bitmasks with them.
    pub logic_op: bool,
    /// Depth clamping (`depthClamp`): the distant pass's billboards at reduced resolution
    /// follow a surfel's plane in depth, which can run past the near and far planes.
    pub depth_clamp: bool,
    pub device_local_bytes: u64,
    pub max_image_dimension_2d: u32,
    pub validation: bool,
}

impl DeviceInfo {
    /// Stands in for a device in files written by the CPU reference.
    pub fn cpu_reference() -> Self {
        DeviceInfo {
            name: "vkao CPU reference (ray tracer)".into(),
            driver: format!("vkao {}", env!("CARGO_PKG_VERSION")),
            api_version: "n/a".into(),
            device_type: "cpu",
            timestamp_period_ns: 0.0,
            timestamp_valid_bits: 0,
            pipeline_statistics: false,
            occlusion_query_precise: false,
            logic_op: false,
            depth_clamp: false,
            device_local_bytes: 0,
            max_image_dimension_2d: 0,
            validation: false,
        }
    }
}

/// Formats the renderer's targets need, with the usage each must support.
pub const REQUIRED_FORMATS: &[(vk::Format, vk::FormatFeatureFlags, &str)] = &[
    (
        vk::Format::R32G32B32A32_UINT,
        vk::FormatFeatureFlags::from_raw(
            vk::FormatFeatureFlags::COLOR_ATTACHMENT.as_raw()
                | vk::FormatFeatureFlags::SAMPLED_IMAGE.as_raw(),
        ),
        "R32G32B32A32_UINT colour attachment + sampled (ND layers)",
    ),
    (
        vk::Format::R8G8B8A8_UNORM,
        vk::FormatFeatureFlags::COLOR_ATTACHMENT,
        "R8G8B8A8_UNORM colour attachment (albedo)",
    ),
    (
        vk::Format::R32_SFLOAT,
        vk::FormatFeatureFlags::from_raw(
            vk::FormatFeatureFlags::COLOR_ATTACHMENT.as_raw()
                | vk::FormatFeatureFlags::COLOR_ATTACHMENT_BLEND.as_raw(),
        ),
        "R32_SFLOAT colour attachment with blending (distant AO accumulation)",
    ),
    (vk::Format::D32_SFLOAT, vk::FormatFeatureFlags::DEPTH_STENCIL_ATTACHMENT, "D32_SFLOAT depth attachment"),
];

pub struct Device {
    pub raw: ash::Device,
    pub physical: vk::PhysicalDevice,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub info: DeviceInfo,
    debug_utils: Option<ash::ext::debug_utils::Device>,
    /// `VK_KHR_swapchain`'s functions, on a device made for a window (`new_presenting`).
    swapchain_loader: Option<ash::khr::swapchain::Device>,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    /// Declared last: dropped after the logical device is gone.
    instance: Instance,
}

impl Device {
    pub fn new(options: &DeviceOptions) -> Result<std::sync::Arc<Self>> {
        Self::create(options, None)
    }

    /// A device that can also present to a window: the instance enables the window system's
    /// surface extensions, the queue must be able to present to the window's surface, and the
    /// device enables `VK_KHR_swapchain`.
    ///
    /// # Safety
    /// The handles must describe a live window that outlives the returned device.
    pub unsafe fn new_presenting(
        options: &DeviceOptions,
        display: raw_window_handle::RawDisplayHandle,
        window: raw_window_handle::RawWindowHandle,
    ) -> Result<std::sync::Arc<Self>> {
        Self::create(options, Some((display, window)))
    }

    fn create(
        options: &DeviceOptions,
        window: Option<(raw_window_handle::RawDisplayHandle, raw_window_handle::RawWindowHandle)>,
    ) -> Result<std::sync::Arc<Self>> {
        let surface_extensions = match window {
            Some((display, _)) => ash_window::enumerate_required_extensions(display)
                .vk("ash_window::enumerate_required_extensions (this window system has no Vulkan surface)")?,
            None => &[],
        };
        let mut instance = Instance::with_extensions(options.validation, surface_extensions)?;
        if let Some((display, window)) = window {
            // SAFETY: `new_presenting`'s caller guarantees the window outlives the device (and
            // so the instance); the instance enabled the extensions listed for `display`.
            unsafe { instance.create_surface(display, window)? };
        }
        let candidates = instance.physical_devices()?;
        let summaries: Vec<_> = candidates.iter().map(|(_, s)| s.clone()).collect();
        let chosen = select_device(&summaries, options.device.as_deref())?;
        let physical = candidates[chosen].0;
        let name = summaries[chosen].name.clone();
        let raw_instance = &instance.raw;

        // SAFETY: queries on a live instance and one of its physical devices.
        let props = unsafe { raw_instance.get_physical_device_properties(physical) };
        let missing = |what: &str| Error::MissingFeature { device: name.clone(), missing: what.to_string() };
        if props.api_version < vk::API_VERSION_1_3 {
            return Err(missing(&format!("Vulkan 1.3 (it offers {})", version_string(props.api_version))));
        }

        let mut features13 = vk::PhysicalDeviceVulkan13Features::default();
        let mut features2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut features13);
        // SAFETY: `physical` was enumerated from this instance; the chain lives on the stack.
        unsafe { raw_instance.get_physical_device_features2(physical, &mut features2) };
        let pipeline_statistics = features2.features.pipeline_statistics_query == vk::TRUE;
        let logic_op = features2.features.logic_op == vk::TRUE;
        let depth_clamp = features2.features.depth_clamp == vk::TRUE && !options.no_depth_clamp;
        let occlusion_query_precise = features2.features.occlusion_query_precise == vk::TRUE;
        // The front ND pass writes half of the ND texel and all of albedo: per-attachment write
        // masks need independentBlend (universal on desktop GPUs and in lavapipe).
        if features2.features.independent_blend != vk::TRUE {
            return Err(missing("independentBlend"));
        }
        if features13.dynamic_rendering != vk::TRUE {
            return Err(missing("dynamicRendering"));
        }
        if features13.synchronization2 != vk::TRUE {
            return Err(missing("synchronization2"));
        }

        // SAFETY: queries of a physical device enumerated from this live instance.
        let families = unsafe { raw_instance.get_physical_device_queue_family_properties(physical) };
        let presents = |family: usize| match &instance.surface {
            None => true,
            // SAFETY: a query on a live surface of this instance and one of its devices.
            Some(surface) => unsafe {
                surface.loader.get_physical_device_surface_support(physical, family as u32, surface.raw)
            }
            .unwrap_or(false),
        };
        let graphics = families
            .iter()
            .enumerate()
            .position(|(family, f)| f.queue_flags.contains(vk::QueueFlags::GRAPHICS) && presents(family))
            .ok_or_else(|| match instance.surface {
                None => missing("a graphics queue"),
                Some(_) => missing("a graphics queue that can present to the window"),
            })?;
        let timestamp_valid_bits = families[graphics].timestamp_valid_bits;
        if timestamp_valid_bits == 0 || props.limits.timestamp_period <= 0.0 {
            return Err(missing("timestamp queries on its graphics queue (per-pass GPU timing needs them)"));
        }
        for (format, needed, what) in REQUIRED_FORMATS {
            // SAFETY: as above.
            let fp = unsafe { raw_instance.get_physical_device_format_properties(physical, *format) };
            if !fp.optimal_tiling_features.contains(*needed) {
                return Err(missing(what));
            }
        }

        let mut driver_props = vk::PhysicalDeviceDriverProperties::default();
        let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver_props);
        // SAFETY: as above; the chain lives on the stack.
        unsafe { raw_instance.get_physical_device_properties2(physical, &mut props2) };
        let driver = format!(
            "{} {}",
            driver_props.driver_name_as_c_str().map(|c| c.to_string_lossy().into_owned()).unwrap_or_default(),
            driver_props.driver_info_as_c_str().map(|c| c.to_string_lossy().into_owned()).unwrap_or_default()
        )
        .trim()
        .to_string();

        // SAFETY: as above.
        let memory = unsafe { raw_instance.get_physical_device_memory_properties(physical) };
        let device_local_bytes = memory.memory_heaps[..memory.memory_heap_count as usize]
            .iter()
            .filter(|h| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
            .map(|h| h.size)
            .max()
            .unwrap_or(0);

        let priorities = [1.0f32];
        let queue_infos = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(graphics as u32)
            .queue_priorities(&priorities)];
        let mut enable13 =
            vk::PhysicalDeviceVulkan13Features::default().dynamic_rendering(true).synchronization2(true);
        let enable10 = vk::PhysicalDeviceFeatures::default()
            .pipeline_statistics_query(pipeline_statistics)
            .occlusion_query_precise(occlusion_query_precise)
            .logic_op(logic_op)
            .depth_clamp(depth_clamp)
            .independent_blend(true);
        let mut device_extensions = Vec::new();
        if instance.surface.is_some() {
            // SAFETY: an enumeration query on a device of this live instance.
            let offered = unsafe { raw_instance.enumerate_device_extension_properties(physical) }
                .vk("vkEnumerateDeviceExtensionProperties")?;
            if !offered.iter().any(|e| e.extension_name_as_c_str() == Ok(ash::khr::swapchain::NAME)) {
                return Err(missing("VK_KHR_swapchain (it cannot present to a window)"));
            }
            device_extensions.push(ash::khr::swapchain::NAME.as_ptr());
        }
        let create_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_infos)
            .enabled_extension_names(&device_extensions)
            .enabled_features(&enable10)
            .push_next(&mut enable13);
        // SAFETY: create_info only points at locals that outlive the call.
        let raw = unsafe { raw_instance.create_device(physical, &create_info, None) }.vk("vkCreateDevice")?;
        // SAFETY: the device was created with one queue of family `graphics`.
        let queue = unsafe { raw.get_device_queue(graphics as u32, 0) };

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: raw_instance.clone(),
            device: raw.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: nothing has been created from this device yet.
                unsafe { raw.destroy_device(None) };
                return Err(e.into());
            }
        };
        let debug_utils = options.validation.then(|| ash::ext::debug_utils::Device::new(raw_instance, &raw));
        let swapchain_loader =
            instance.surface.is_some().then(|| ash::khr::swapchain::Device::new(raw_instance, &raw));

        let info = DeviceInfo {
            name,
            driver,
            api_version: version_string(props.api_version),
            device_type: summaries[chosen].device_type,
            timestamp_period_ns: props.limits.timestamp_period,
            timestamp_valid_bits,
            pipeline_statistics,
            occlusion_query_precise,
            logic_op,
            depth_clamp,
            device_local_bytes,
            max_image_dimension_2d: props.limits.max_image_dimension2_d,
            validation: options.validation,
        };
        let device = Device {
            raw,
            physical,
            queue,
            queue_family: graphics as u32,
            info,
            debug_utils,
            swapchain_loader,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            instance,
        };
        device.set_name(device.queue, "graphics queue");
        Ok(std::sync::Arc::new(device))
    }

    pub fn allocator(&self) -> MutexGuard<'_, Allocator> {
        // A poisoned lock only means another thread panicked mid-allocation; the allocator's
        // bookkeeping is still the best we have, and freeing must go on.
        self.allocator.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The window surface and the swapchain functions, on a device made by `new_presenting`.
    pub fn presentation(&self) -> Option<(&Surface, &ash::khr::swapchain::Device)> {
        self.instance.surface.as_ref().zip(self.swapchain_loader.as_ref())
    }

    /// Counts from the validation messenger; `None` when validation is off.
    pub fn validation(&self) -> Option<&ValidationCounters> {
        self.instance.debug_utils.as_ref().map(|_| &*self.instance.counters)
    }

    /// Names an object for validation messages and captures (RenderDoc, Nsight).
    pub fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        let Some(utils) = &self.debug_utils else { return };
        let Ok(name) = CString::new(name) else { return };
        let info = vk::DebugUtilsObjectNameInfoEXT::default().object_handle(handle).object_name(&name);
        // SAFETY: the handle belongs to this device; naming failures are not worth an error.
        let _ = unsafe { utils.set_debug_utils_object_name(&info) };
    }

    /// Opens a debug label region in `cmd` (shows as a group in captures).
    pub fn begin_label(&self, cmd: vk::CommandBuffer, name: &str) {
        let Some(utils) = &self.debug_utils else { return };
        let Ok(name) = CString::new(name) else { return };
        let label = vk::DebugUtilsLabelEXT::default().label_name(&name).color([0.3, 0.6, 1.0, 1.0]);
        // SAFETY: cmd is in the recording state (callers record between begin and end).
        unsafe { utils.cmd_begin_debug_utils_label(cmd, &label) };
    }

    pub fn end_label(&self, cmd: vk::CommandBuffer) {
        if let Some(utils) = &self.debug_utils {
            // SAFETY: paired with begin_label on the same command buffer.
            unsafe { utils.cmd_end_debug_utils_label(cmd) };
        }
    }

    pub fn wait_idle(&self) -> Result<()> {
        // SAFETY: plain wait on a live device.
        unsafe { self.raw.device_wait_idle() }.vk("vkDeviceWaitIdle")
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        // SAFETY: every child object holds an Arc<Device>, so when this runs none is alive.
        unsafe {
            let _ = self.raw.device_wait_idle();
            ManuallyDrop::drop(&mut self.allocator);
            self.raw.destroy_device(None);
        }
    }
}
