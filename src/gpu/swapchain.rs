//! The window's swapchain: its images, present mode and the semaphores that order
//! acquire → frame → present. Recreated (with the old one handed over) when the window's size
//! changes or the presentation engine reports it out of date.

use ash::vk;
use std::sync::Arc;

use super::Device;
use crate::error::{Error, Result, VkResultExt};

/// Formats the view image can be copied to as is (UNORM, so the bytes are the picture's: the
/// frame is already sRGB-encoded by the combine pass). Preferred in this order.
const UNORM_FORMATS: [vk::Format; 2] = [vk::Format::B8G8R8A8_UNORM, vk::Format::R8G8B8A8_UNORM];

pub struct Swapchain {
    device: Arc<Device>,
    raw: vk::SwapchainKHR,
    pub images: Vec<vk::Image>,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub present_mode: vk::PresentModeKHR,
    /// Screenshots copy from the swapchain image itself (the presented pixels).
    pub can_read_back: bool,
    /// Signalled by the acquire, waited on by the frame's submission. One suffices: the viewer
    /// waits for each frame's submission before acquiring the next image.
    pub image_available: vk::Semaphore,
    /// Per image: signalled by the frame, waited on by its present. Per image because nothing
    /// says when the presentation engine is done with a present's semaphore, except that the
    /// same image is acquired again.
    pub render_finished: Vec<vk::Semaphore>,
}

/// A present mode as `--present-mode` spells it.
pub fn present_mode_name(mode: vk::PresentModeKHR) -> &'static str {
    match mode {
        vk::PresentModeKHR::FIFO => "fifo",
        vk::PresentModeKHR::MAILBOX => "mailbox",
        vk::PresentModeKHR::IMMEDIATE => "immediate",
        vk::PresentModeKHR::FIFO_RELAXED => "fifo_relaxed",
        _ => "other",
    }
}

/// The present mode to use for `wanted`, and a note when the surface does not offer it (FIFO,
/// which every surface supports, is used instead).
pub fn choose_present_mode(
    device: &Device,
    wanted: vk::PresentModeKHR,
) -> Result<(vk::PresentModeKHR, Option<String>)> {
    let (surface, _) =
        device.presentation().ok_or_else(|| Error::invalid("swapchain", "the device has no window"))?;
    // SAFETY: a query on the device's live surface.
    let offered =
        unsafe { surface.loader.get_physical_device_surface_present_modes(device.physical, surface.raw) }
            .vk("vkGetPhysicalDeviceSurfacePresentModesKHR")?;
    if offered.contains(&wanted) {
        return Ok((wanted, None));
    }
    let names: Vec<_> = offered.iter().map(|m| present_mode_name(*m)).collect();
    let note = format!(
        "present mode {} is not offered by '{}' for this window (it offers {}); using fifo",
        present_mode_name(wanted),
        device.info.name,
        names.join(", ")
    );
    Ok((vk::PresentModeKHR::FIFO, Some(note)))
}

impl Swapchain {
    /// A swapchain for the window's current size (`wanted` where the surface lets the
    /// application choose). `None` while the window has no area (minimised on some systems).
    /// `old` is retired: it must not be in use by the GPU.
    pub fn new(
        device: &Arc<Device>,
        wanted: vk::Extent2D,
        present_mode: vk::PresentModeKHR,
        old: Option<Swapchain>,
    ) -> Result<Option<Self>> {
        let (surface, loader) =
            device.presentation().ok_or_else(|| Error::invalid("swapchain", "the device has no window"))?;
        // SAFETY: queries on the device's live surface.
        let (caps, formats) = unsafe {
            (
                surface
                    .loader
                    .get_physical_device_surface_capabilities(device.physical, surface.raw)
                    .vk("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?,
                surface
                    .loader
                    .get_physical_device_surface_formats(device.physical, surface.raw)
                    .vk("vkGetPhysicalDeviceSurfaceFormatsKHR")?,
            )
        };
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: wanted.width.clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: wanted.height.clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        if extent.width == 0 || extent.height == 0 {
            return Ok(None);
        }
        let format = UNORM_FORMATS
            .iter()
            .find_map(|f| {
                formats.iter().find(|s| s.format == *f && s.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR)
            })
            .copied()
            .ok_or_else(|| Error::MissingFeature {
                device: device.info.name.clone(),
                missing: "a B8G8R8A8_UNORM or R8G8B8A8_UNORM swapchain format for this window".into(),
            })?;
        if !caps.supported_usage_flags.contains(vk::ImageUsageFlags::TRANSFER_DST) {
            return Err(Error::MissingFeature {
                device: device.info.name.clone(),
                missing: "swapchain images that can be copied to (TRANSFER_DST)".into(),
            });
        }
        let can_read_back = caps.supported_usage_flags.contains(vk::ImageUsageFlags::TRANSFER_SRC);
        let mut usage = vk::ImageUsageFlags::TRANSFER_DST;
        if can_read_back {
            usage |= vk::ImageUsageFlags::TRANSFER_SRC;
        }
        let mut image_count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            image_count = image_count.min(caps.max_image_count);
        }
        let composite_alpha = [
            vk::CompositeAlphaFlagsKHR::OPAQUE,
            vk::CompositeAlphaFlagsKHR::INHERIT,
            vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED,
            vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED,
        ]
        .into_iter()
        .find(|a| caps.supported_composite_alpha.contains(*a))
        .unwrap_or(vk::CompositeAlphaFlagsKHR::OPAQUE);
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface.raw)
            .min_image_count(image_count)
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(usage)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(composite_alpha)
            .present_mode(present_mode)
            .clipped(true)
            .old_swapchain(old.as_ref().map_or(vk::SwapchainKHR::null(), |o| o.raw));
        // SAFETY: the surface is live; `old` is not in use (the caller's contract) and is
        // destroyed below, after the new swapchain took over its images' presentation.
        let raw = unsafe { loader.create_swapchain(&info, None) }.vk("vkCreateSwapchainKHR")?;
        drop(old);
        let mut swapchain = Swapchain {
            device: device.clone(),
            raw,
            images: Vec::new(),
            format: format.format,
            extent,
            present_mode,
            can_read_back,
            image_available: vk::Semaphore::null(),
            render_finished: Vec::new(),
        };
        // SAFETY: `raw` is live; the semaphores are destroyed in Drop (also on an early return).
        unsafe {
            swapchain.images = loader.get_swapchain_images(raw).vk("vkGetSwapchainImagesKHR")?;
            let info = vk::SemaphoreCreateInfo::default();
            swapchain.image_available = device.raw.create_semaphore(&info, None).vk("vkCreateSemaphore")?;
            for _ in 0..swapchain.images.len() {
                let semaphore = device.raw.create_semaphore(&info, None).vk("vkCreateSemaphore")?;
                swapchain.render_finished.push(semaphore);
            }
        }
        device.set_name(raw, "swapchain");
        for (index, image) in swapchain.images.iter().enumerate() {
            device.set_name(*image, &format!("swapchain image {index}"));
        }
        Ok(Some(swapchain))
    }

    /// The next image to draw into, signalling `image_available`; `None` when the swapchain
    /// is out of date (recreate it). A suboptimal swapchain still returns its image.
    pub fn acquire(&self) -> Result<Option<(u32, bool)>> {
        let (_, loader) = self.device.presentation().expect("a swapchain exists only on a presenting device");
        // SAFETY: the swapchain and semaphore are live; the semaphore is unsignalled (the
        // previous frame's submission, which waited on it, has finished).
        match unsafe {
            loader.acquire_next_image(self.raw, u64::MAX, self.image_available, vk::Fence::null())
        } {
            Ok((index, suboptimal)) => Ok(Some((index, suboptimal))),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(None),
            Err(result) => Err(Error::Vulkan { call: "vkAcquireNextImageKHR", result }),
        }
    }

    /// Presents image `index` once `render_finished[index]` is signalled. Returns whether the
    /// swapchain should be recreated (out of date or suboptimal).
    pub fn present(&self, index: u32) -> Result<bool> {
        let (_, loader) = self.device.presentation().expect("a swapchain exists only on a presenting device");
        let waits = [self.render_finished[index as usize]];
        let swapchains = [self.raw];
        let indices = [index];
        let info = vk::PresentInfoKHR::default()
            .wait_semaphores(&waits)
            .swapchains(&swapchains)
            .image_indices(&indices);
        // SAFETY: the image was acquired and its frame submitted with `waits` to signal.
        match unsafe { loader.queue_present(self.device.queue, &info) } {
            Ok(suboptimal) => Ok(suboptimal),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(true),
            Err(result) => Err(Error::Vulkan { call: "vkQueuePresentKHR", result }),
        }
    }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        // A present's semaphore wait has no fence; idling the device is the portable way to
        // know the presentation engine is done with the semaphores before destroying them.
        let _ = self.device.wait_idle();
        let (_, loader) = self.device.presentation().expect("a swapchain exists only on a presenting device");
        // SAFETY: the device is idle; nothing else holds these objects.
        unsafe {
            for semaphore in self.render_finished.drain(..) {
                self.device.raw.destroy_semaphore(semaphore, None);
            }
            self.device.raw.destroy_semaphore(self.image_available, None);
            if self.raw != vk::SwapchainKHR::null() {
                loader.destroy_swapchain(self.raw, None);
            }
        }
    }
}
