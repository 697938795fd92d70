//! Vulkan instance, validation layers with a counting debug messenger, and device enumeration.

use ash::vk;
use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Mutex;

use crate::error::{Error, Result, VkResultExt};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Counts what the validation layers reported. Tests assert both counts are zero.
#[derive(Default, Debug)]
pub struct ValidationCounters {
    errors: AtomicU32,
    warnings: AtomicU32,
    first_error: Mutex<Option<String>>,
}

impl ValidationCounters {
    pub fn errors(&self) -> u32 {
        self.errors.load(Ordering::Relaxed)
    }
    pub fn warnings(&self) -> u32 {
        self.warnings.load(Ordering::Relaxed)
    }
    pub fn first_error(&self) -> Option<String> {
        self.first_error.lock().ok().and_then(|m| m.clone())
    }
}

/// The instance and, when validation is on, the messenger that feeds `ValidationCounters`.
pub struct Instance {
    pub entry: ash::Entry,
    pub raw: ash::Instance,
    pub debug_utils: Option<ash::ext::debug_utils::Instance>,
    messenger: vk::DebugUtilsMessengerEXT,
    /// Boxed so its address, given to the layer as user data, stays fixed.
    pub counters: Box<ValidationCounters>,
    /// The window surface of `vkao view` (destroyed before the instance).
    pub surface: Option<Surface>,
}

/// A window's `VkSurfaceKHR` and the instance-level functions that query it.
pub struct Surface {
    pub loader: ash::khr::surface::Instance,
    pub raw: vk::SurfaceKHR,
}

fn messenger_create_info(user_data: *mut c_void) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::ERROR | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(debug_callback))
        .user_data(user_data)
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes back the pointer we registered, which lives as long as the messenger,
    // and a valid callback-data struct for the duration of the call.
    let counters = unsafe { &*(user as *const ValidationCounters) };
    // SAFETY: `data` is valid for the duration of the call (see above).
    let message =
        unsafe { (*data).message_as_c_str() }.map(|m| m.to_string_lossy().into_owned()).unwrap_or_default();
    let is_validation = kind.intersects(
        vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
    );
    if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) && is_validation {
        counters.errors.fetch_add(1, Ordering::Relaxed);
        if let Ok(mut first) = counters.first_error.lock() {
            first.get_or_insert_with(|| message.clone());
        }
        eprintln!("vkao: validation error: {message}");
    } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) && is_validation {
        counters.warnings.fetch_add(1, Ordering::Relaxed);
        eprintln!("vkao: validation warning: {message}");
    }
    vk::FALSE
}

impl Instance {
    pub fn new(validation: bool) -> Result<Self> {
        Self::with_extensions(validation, &[])
    }

    /// An instance that also enables `extra` instance extensions (a window system's surface
    /// extensions, for `vkao view`).
    pub fn with_extensions(validation: bool, extra: &[*const std::ffi::c_char]) -> Result<Self> {
        // SAFETY: loading the system Vulkan loader; it stays loaded for the lifetime of `entry`.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| Error::Loader(e.to_string()))?;

        if validation {
            // SAFETY: plain enumeration call.
            let layers = unsafe { entry.enumerate_instance_layer_properties() }
                .vk("vkEnumerateInstanceLayerProperties")?;
            let found = layers.iter().any(|l| l.layer_name_as_c_str().is_ok_and(|n| n == VALIDATION_LAYER));
            if !found {
                return Err(Error::ValidationUnavailable);
            }
        }

        let app_info = vk::ApplicationInfo::default()
            .application_name(c"vkao")
            .application_version(vk::make_api_version(0, 0, 1, 0))
            .engine_name(c"vkao")
            .api_version(vk::API_VERSION_1_3);

        let layer_names = [VALIDATION_LAYER.as_ptr()];
        let mut extension_names = extra.to_vec();
        if validation {
            extension_names.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        // Synchronization validation is off by default in the layer; the project treats hazards
        // as bugs, so it is always on together with validation.
        let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);

        let counters = Box::new(ValidationCounters::default());
        let user_data = &*counters as *const ValidationCounters as *mut c_void;
        // Two copies: one chained into vkCreateInstance (catches messages from instance
        // creation itself), one for the standalone messenger, whose pNext must stay null.
        let mut instance_messenger = messenger_create_info(user_data);
        let messenger_info = messenger_create_info(user_data);

        let mut create_info = vk::InstanceCreateInfo::default()
            .application_info(&app_info)
            .enabled_extension_names(&extension_names);
        if validation {
            create_info = create_info
                .enabled_layer_names(&layer_names)
                .push_next(&mut features)
                // Also catches messages from vkCreateInstance/vkDestroyInstance themselves.
                .push_next(&mut instance_messenger);
        }
        // SAFETY: every pointer in create_info refers to locals that outlive the call.
        let raw = unsafe { entry.create_instance(&create_info, None) }.vk("vkCreateInstance")?;

        let (debug_utils, messenger) = if validation {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &raw);
            // SAFETY: the counters box is owned by the returned Instance and outlives the messenger.
            let messenger = unsafe { loader.create_debug_utils_messenger(&messenger_info, None) };
            match messenger {
                Ok(m) => (Some(loader), m),
                Err(result) => {
                    // SAFETY: nothing was created from this instance yet.
                    unsafe { raw.destroy_instance(None) };
                    return Err(Error::Vulkan { call: "vkCreateDebugUtilsMessengerEXT", result });
                }
            }
        } else {
            (None, vk::DebugUtilsMessengerEXT::null())
        };

        Ok(Instance { entry, raw, debug_utils, messenger, counters, surface: None })
    }

    /// Creates the window's surface, owned by this instance from now on.
    ///
    /// # Safety
    /// The handles must describe a live window that outlives this instance, and the instance
    /// must have been created with the extensions `ash_window::enumerate_required_extensions`
    /// lists for `display`.
    pub unsafe fn create_surface(
        &mut self,
        display: raw_window_handle::RawDisplayHandle,
        window: raw_window_handle::RawWindowHandle,
    ) -> Result<()> {
        // SAFETY: the caller guarantees the handles and the enabled extensions.
        let raw = unsafe { ash_window::create_surface(&self.entry, &self.raw, display, window, None) }
            .vk("vkCreate*SurfaceKHR")?;
        self.surface =
            Some(Surface { loader: ash::khr::surface::Instance::new(&self.entry, &self.raw), raw });
        Ok(())
    }

    /// All physical devices with what vkao needs to know to choose one.
    pub fn physical_devices(&self) -> Result<Vec<(vk::PhysicalDevice, DeviceSummary)>> {
        // SAFETY: plain enumeration/query calls on a live instance.
        let devices = unsafe { self.raw.enumerate_physical_devices() }.vk("vkEnumeratePhysicalDevices")?;
        Ok(devices
            .into_iter()
            .enumerate()
            .map(|(index, pd)| {
                // SAFETY: `pd` was just enumerated from this live instance.
                let props = unsafe { self.raw.get_physical_device_properties(pd) };
                let name = props
                    .device_name_as_c_str()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_else(|_| "unknown".into());
                let summary = DeviceSummary {
                    index,
                    name,
                    device_type: device_type_name(props.device_type),
                    api_version: version_string(props.api_version),
                    rank: type_rank(props.device_type),
                    chosen: false,
                };
                (pd, summary)
            })
            .collect())
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: the Device that owns this Instance has already destroyed the logical device,
        // and with it every swapchain of the surface (each holds an Arc<Device>).
        unsafe {
            if let Some(surface) = &self.surface {
                surface.loader.destroy_surface(surface.raw, None);
            }
            if let Some(loader) = &self.debug_utils {
                loader.destroy_debug_utils_messenger(self.messenger, None);
            }
            self.raw.destroy_instance(None);
        }
    }
}

/// One line of `vkao devices`.
#[derive(Debug, Clone)]
pub struct DeviceSummary {
    pub index: usize,
    pub name: String,
    pub device_type: &'static str,
    pub api_version: String,
    /// Preference order: discrete > integrated > virtual > CPU > other. Lower is better.
    pub rank: u32,
    pub chosen: bool,
}

fn type_rank(t: vk::PhysicalDeviceType) -> u32 {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    }
}

fn device_type_name(t: vk::PhysicalDeviceType) -> &'static str {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => "discrete",
        vk::PhysicalDeviceType::INTEGRATED_GPU => "integrated",
        vk::PhysicalDeviceType::VIRTUAL_GPU => "virtual",
        vk::PhysicalDeviceType::CPU => "cpu",
        _ => "other",
    }
}

pub fn version_string(v: u32) -> String {
    format!("{}.{}.{}", vk::api_version_major(v), vk::api_version_minor(v), vk::api_version_patch(v))
}

/// Picks a device: `selector` is an index or a case-insensitive name substring; without one the
/// best-ranked device wins (ties: lowest index).
pub fn select_device(devices: &[DeviceSummary], selector: Option<&str>) -> Result<usize> {
    if devices.is_empty() {
        return Err(Error::NoDevice);
    }
    let position = match selector {
        Some(sel) => match sel.trim().parse::<usize>() {
            Ok(index) => devices.iter().position(|d| d.index == index),
            Err(_) => {
                let needle = sel.to_lowercase();
                devices.iter().position(|d| d.name.to_lowercase().contains(&needle))
            }
        }
        .ok_or_else(|| Error::DeviceNotFound(sel.to_string()))?,
        None => devices.iter().enumerate().min_by_key(|(i, d)| (d.rank, *i)).map(|(i, _)| i).unwrap(),
    };
    Ok(position)
}

/// Lists the devices, marking the one `selector` (or the default ranking) would choose.
pub fn list_devices(selector: Option<&str>) -> Result<Vec<DeviceSummary>> {
    let instance = Instance::new(false)?;
    let mut devices: Vec<DeviceSummary> = instance.physical_devices()?.into_iter().map(|(_, s)| s).collect();
    let chosen = select_device(&devices, selector)?;
    devices[chosen].chosen = true;
    Ok(devices)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(index: usize, name: &str, rank: u32) -> DeviceSummary {
        DeviceSummary {
            index,
            name: name.into(),
            device_type: "x",
            api_version: "1.3.0".into(),
            rank,
            chosen: false,
        }
    }

    #[test]
    fn ranking_prefers_discrete_then_lowest_index() {
        let devices = [summary(0, "llvmpipe", 3), summary(1, "NVIDIA H100", 0), summary(2, "Other dGPU", 0)];
        assert_eq!(select_device(&devices, None).unwrap(), 1);
        assert_eq!(select_device(&devices, Some("2")).unwrap(), 2);
        assert_eq!(select_device(&devices, Some("LLVM")).unwrap(), 0);
        assert!(matches!(select_device(&devices, Some("radeon")), Err(Error::DeviceNotFound(_))));
        assert!(matches!(select_device(&devices, Some("7")), Err(Error::DeviceNotFound(_))));
        assert!(matches!(select_device(&[], None), Err(Error::NoDevice)));
    }
}
