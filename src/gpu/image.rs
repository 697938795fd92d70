//! 2D images with a view and their memory. Freed in `Drop` (see the destruction rule in `gpu`).

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

use super::Device;
use crate::error::{Result, VkResultExt};

pub struct Image {
    device: Arc<Device>,
    pub raw: vk::Image,
    /// Level 0 (what render passes attach and most passes sample).
    pub view: vk::ImageView,
    /// A mip-mapped image's levels 1.. one view each (to render each from the one below), and
    /// all its levels in one view (to fetch from any level by a per-pixel lod); empty and null
    /// for an image of one level.
    pub level_views: Vec<vk::ImageView>,
    pub all_levels_view: vk::ImageView,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub aspect: vk::ImageAspectFlags,
    /// Bytes of device memory the image occupies (what the memory report counts).
    pub memory_bytes: u64,
    allocation: Option<Allocation>,
}

impl Image {
    pub fn new_2d(
        device: &Arc<Device>,
        name: &str,
        format: vk::Format,
        extent: vk::Extent2D,
        usage: vk::ImageUsageFlags,
    ) -> Result<Self> {
        Self::new_2d_levels(device, name, format, extent, usage, 1)
    }

    /// A 2D image of `levels` mip levels (level k: `extent >> k`, at least 1).
    pub fn new_2d_levels(
        device: &Arc<Device>,
        name: &str,
        format: vk::Format,
        extent: vk::Extent2D,
        usage: vk::ImageUsageFlags,
        levels: u32,
    ) -> Result<Self> {
        let aspect = if matches!(format, vk::Format::D32_SFLOAT | vk::Format::D16_UNORM) {
            vk::ImageAspectFlags::DEPTH
        } else {
            vk::ImageAspectFlags::COLOR
        };
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D { width: extent.width, height: extent.height, depth: 1 })
            .mip_levels(levels)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid create info; destroyed in Drop (the partially built value drops on error).
        let raw = unsafe { device.raw.create_image(&info, None) }.vk("vkCreateImage")?;
        // SAFETY: `raw` is the live image just created.
        let requirements = unsafe { device.raw.get_image_memory_requirements(raw) };
        let allocation = match device.allocator().allocate(&AllocationCreateDesc {
            name,
            requirements,
            location: MemoryLocation::GpuOnly,
            linear: false,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        }) {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the image was never bound to memory nor used.
                unsafe { device.raw.destroy_image(raw, None) };
                return Err(e.into());
            }
        };
        let mut image = Image {
            device: device.clone(),
            raw,
            view: vk::ImageView::null(),
            level_views: Vec::new(),
            all_levels_view: vk::ImageView::null(),
            format,
            extent,
            aspect,
            memory_bytes: requirements.size,
            allocation: None,
        };
        // SAFETY: the allocation satisfies the image's requirements and outlives it.
        let bound = unsafe { device.raw.bind_image_memory(raw, allocation.memory(), allocation.offset()) };
        image.allocation = Some(allocation);
        bound.vk("vkBindImageMemory")?;

        let view_of = |first: u32, count: u32| {
            let range = Self::range(aspect).base_mip_level(first).level_count(count);
            let view_info = vk::ImageViewCreateInfo::default()
                .image(raw)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(format)
                .subresource_range(range);
            // SAFETY: the image is live and bound; its views are destroyed before it in Drop.
            unsafe { device.raw.create_image_view(&view_info, None) }.vk("vkCreateImageView")
        };
        image.view = view_of(0, 1)?;
        device.set_name(raw, name);
        device.set_name(image.view, &format!("{name} view"));
        if levels > 1 {
            for level in 1..levels {
                let view = view_of(level, 1)?;
                image.level_views.push(view);
                device.set_name(view, &format!("{name} level {level} view"));
            }
            image.all_levels_view = view_of(0, levels)?;
            device.set_name(image.all_levels_view, &format!("{name} all levels view"));
        }
        Ok(image)
    }

    /// Mip levels (1 unless made by [`Self::new_2d_levels`]).
    pub fn levels(&self) -> u32 {
        1 + self.level_views.len() as u32
    }

    /// The view of one level (0: [`Self::view`]).
    pub fn level_view(&self, level: u32) -> vk::ImageView {
        if level == 0 {
            self.view
        } else {
            self.level_views[level as usize - 1]
        }
    }

    /// Size of one level.
    pub fn level_extent(&self, level: u32) -> vk::Extent2D {
        vk::Extent2D {
            width: (self.extent.width >> level).max(1),
            height: (self.extent.height >> level).max(1),
        }
    }

    /// One level's subresources.
    pub fn level_range(&self, level: u32) -> vk::ImageSubresourceRange {
        Self::range(self.aspect).base_mip_level(level)
    }

    pub fn range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default().aspect_mask(aspect).level_count(1).layer_count(1)
    }

    /// The whole image as a rectangle.
    pub fn rect(&self) -> vk::Rect2D {
        vk::Rect2D { offset: vk::Offset2D::default(), extent: self.extent }
    }

    /// Every level.
    pub fn full_range(&self) -> vk::ImageSubresourceRange {
        Self::range(self.aspect).level_count(self.levels())
    }

    /// Bytes of one texel (colour formats the renderer uses).
    pub fn texel_bytes(&self) -> usize {
        match self.format {
            vk::Format::R8_UNORM => 1,
            vk::Format::R16_SFLOAT => 2,
            vk::Format::R32_SFLOAT | vk::Format::R8G8B8A8_UNORM | vk::Format::D32_SFLOAT => 4,
            vk::Format::R32G32_UINT | vk::Format::R32G32_SFLOAT | vk::Format::R16G16B16A16_SFLOAT => 8,
            vk::Format::R32G32B32A32_SFLOAT | vk::Format::R32G32B32A32_UINT => 16,
            other => panic!("texel size of {other:?} not known"),
        }
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        // SAFETY: owners wait for the GPU before dropping resources it may use; a null view is a no-op.
        unsafe {
            for view in self.level_views.drain(..).chain([self.all_levels_view]) {
                self.device.raw.destroy_image_view(view, None);
            }
            self.device.raw.destroy_image_view(self.view, None);
            self.device.raw.destroy_image(self.raw, None);
        }
        if let Some(allocation) = self.allocation.take() {
            let _ = self.device.allocator().free(allocation);
        }
    }
}

impl Image {
    /// A sampled image filled with `texels` (tightly packed rows) through a staging copy,
    /// left ready for fragment-shader sampling.
    pub fn with_data(
        device: &Arc<Device>,
        name: &str,
        format: vk::Format,
        extent: vk::Extent2D,
        texels: &[u8],
    ) -> Result<Self> {
        use super::barrier::{image_barrier, transition, Use};
        use super::{Buffer, CommandContext};

        let image = Image::new_2d(
            device,
            name,
            format,
            extent,
            vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
        )?;
        assert_eq!(texels.len(), extent.width as usize * extent.height as usize * image.texel_bytes());
        let staging = Buffer::staging(device, name, texels)?;
        let commands = CommandContext::new(device, &format!("upload {name}"))?;
        commands.run_once(|cmd| {
            transition(device, cmd, &[image_barrier(&image, Use::DISCARD, Use::TRANSFER_DST)]);
            let region = vk::BufferImageCopy::default()
                .image_subresource(
                    vk::ImageSubresourceLayers::default().aspect_mask(image.aspect).layer_count(1),
                )
                .image_extent(vk::Extent3D { width: extent.width, height: extent.height, depth: 1 });
            // SAFETY: the staging buffer holds exactly the image's texels.
            unsafe {
                device.raw.cmd_copy_buffer_to_image(
                    cmd,
                    staging.raw,
                    image.raw,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &[region],
                )
            };
            transition(device, cmd, &[image_barrier(&image, Use::TRANSFER_DST, Use::FRAGMENT_SAMPLED)]);
        })?;
        Ok(image)
    }
}
