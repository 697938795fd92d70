//! Descriptor-set layouts, pools and samplers, each freed in `Drop`.

use ash::vk;
use std::sync::Arc;

use super::{Buffer, Device};
use crate::error::{Result, VkResultExt};

pub struct DescriptorSetLayout {
    device: Arc<Device>,
    pub raw: vk::DescriptorSetLayout,
}

impl DescriptorSetLayout {
    /// `bindings`: (binding, type, stages), one descriptor each.
    pub fn new(
        device: &Arc<Device>,
        name: &str,
        bindings: &[(u32, vk::DescriptorType, vk::ShaderStageFlags)],
    ) -> Result<Self> {
        let bindings: Vec<_> = bindings
            .iter()
            .map(|&(binding, kind, stages)| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(binding)
                    .descriptor_type(kind)
                    .descriptor_count(1)
                    .stage_flags(stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: created on a live device, destroyed in Drop.
        let raw = unsafe { device.raw.create_descriptor_set_layout(&info, None) }
            .vk("vkCreateDescriptorSetLayout")?;
        device.set_name(raw, name);
        Ok(DescriptorSetLayout { device: device.clone(), raw })
    }
}

impl Drop for DescriptorSetLayout {
    fn drop(&mut self) {
        // SAFETY: pipelines created with this layout do not need it to stay alive.
        unsafe { self.device.raw.destroy_descriptor_set_layout(self.raw, None) };
    }
}

/// A pool from which a pass allocates its (few, long-lived) sets; freeing the pool frees them.
pub struct DescriptorPool {
    device: Arc<Device>,
    pub raw: vk::DescriptorPool,
}

impl DescriptorPool {
    pub fn new(
        device: &Arc<Device>,
        name: &str,
        max_sets: u32,
        sizes: &[(vk::DescriptorType, u32)],
    ) -> Result<Self> {
        let sizes: Vec<_> =
            sizes.iter().map(|&(ty, count)| vk::DescriptorPoolSize { ty, descriptor_count: count }).collect();
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(max_sets).pool_sizes(&sizes);
        // SAFETY: created on a live device, destroyed in Drop.
        let raw = unsafe { device.raw.create_descriptor_pool(&info, None) }.vk("vkCreateDescriptorPool")?;
        device.set_name(raw, name);
        Ok(DescriptorPool { device: device.clone(), raw })
    }

    pub fn allocate(&self, layout: &DescriptorSetLayout, name: &str) -> Result<vk::DescriptorSet> {
        let layouts = [layout.raw];
        let info = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.raw).set_layouts(&layouts);
        // SAFETY: the pool was sized for the sets its owner allocates.
        let set =
            unsafe { self.device.raw.allocate_descriptor_sets(&info) }.vk("vkAllocateDescriptorSets")?[0];
        self.device.set_name(set, name);
        Ok(set)
    }
}

impl Drop for DescriptorPool {
    fn drop(&mut self) {
        // SAFETY: owners wait for the GPU before dropping; sets die with the pool.
        unsafe { self.device.raw.destroy_descriptor_pool(self.raw, None) };
    }
}

/// One descriptor set with its layout and the pool it came from: what every pass needs for its
/// own bindings (each pass allocates exactly one set, written at setup).
pub struct DescriptorBindings {
    pub layout: DescriptorSetLayout,
    _pool: DescriptorPool,
    pub set: vk::DescriptorSet,
}

impl DescriptorBindings {
    /// `bindings`: (binding, type, stages), one descriptor each; the pool is sized to match.
    pub fn new(
        device: &Arc<Device>,
        name: &str,
        bindings: &[(u32, vk::DescriptorType, vk::ShaderStageFlags)],
    ) -> Result<Self> {
        let layout = DescriptorSetLayout::new(device, &format!("{name} set layout"), bindings)?;
        let mut sizes: Vec<(vk::DescriptorType, u32)> = Vec::new();
        for &(_, kind, _) in bindings {
            match sizes.iter_mut().find(|(k, _)| *k == kind) {
                Some((_, count)) => *count += 1,
                None => sizes.push((kind, 1)),
            }
        }
        let pool = DescriptorPool::new(device, &format!("{name} descriptor pool"), 1, &sizes)?;
        let set = pool.allocate(&layout, &format!("{name} set"))?;
        Ok(DescriptorBindings { layout, _pool: pool, set })
    }

    /// A set of images sampled by a fragment shader, (binding, view) each, all through
    /// `sampler`: what most passes bind. Written here, at setup.
    pub fn sampled_images(
        device: &Arc<Device>,
        name: &str,
        images: &[(u32, vk::ImageView)],
        sampler: &Sampler,
    ) -> Result<Self> {
        let layout: Vec<_> = images
            .iter()
            .map(|&(binding, _)| {
                (binding, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT)
            })
            .collect();
        let bindings = Self::new(device, name, &layout)?;
        for &(binding, view) in images {
            // SAFETY: the set was just allocated; no command buffer has bound it yet.
            unsafe { write_sampled_image(device, bindings.set, binding, view, sampler) };
        }
        Ok(bindings)
    }
}

/// Writes a uniform buffer into `set` at `binding`.
///
/// # Safety
/// No submitted command buffer that binds `set` may still be executing, and none recorded
/// before this call may be submitted after it (descriptor updates are not synchronised with
/// the GPU: write at setup, or between frames after the frame's fence).
pub unsafe fn write_uniform_buffer(device: &Device, set: vk::DescriptorSet, binding: u32, buffer: &Buffer) {
    // SAFETY: the caller upholds this function's contract.
    unsafe { write_buffer(device, set, binding, vk::DescriptorType::UNIFORM_BUFFER, buffer) };
}

/// Writes a storage buffer into `set` at `binding`.
///
/// # Safety
/// No submitted command buffer that binds `set` may still be executing, and none recorded
/// before this call may be submitted after it (descriptor updates are not synchronised with
/// the GPU: write at setup, or between frames after the frame's fence).
pub unsafe fn write_storage_buffer(device: &Device, set: vk::DescriptorSet, binding: u32, buffer: &Buffer) {
    // SAFETY: the caller upholds this function's contract.
    unsafe { write_buffer(device, set, binding, vk::DescriptorType::STORAGE_BUFFER, buffer) };
}

/// # Safety
/// As for [`write_uniform_buffer`].
unsafe fn write_buffer(
    device: &Device,
    set: vk::DescriptorSet,
    binding: u32,
    kind: vk::DescriptorType,
    buffer: &Buffer,
) {
    let info = [vk::DescriptorBufferInfo::default().buffer(buffer.raw).range(vk::WHOLE_SIZE)];
    let write = vk::WriteDescriptorSet::default()
        .dst_set(set)
        .dst_binding(binding)
        .descriptor_type(kind)
        .buffer_info(&info);
    // SAFETY: the caller guarantees the GPU is not using `set`; the info outlives the call.
    unsafe { device.raw.update_descriptor_sets(&[write], &[]) };
}

/// Writes a combined image sampler (image in SHADER_READ_ONLY_OPTIMAL) into `set` at `binding`.
///
/// # Safety
/// No submitted command buffer that binds `set` may still be executing, and none recorded
/// before this call may be submitted after it (descriptor updates are not synchronised with
/// the GPU: write at setup, or between frames after the frame's fence).
pub unsafe fn write_sampled_image(
    device: &Device,
    set: vk::DescriptorSet,
    binding: u32,
    view: vk::ImageView,
    sampler: &Sampler,
) {
    let info = [vk::DescriptorImageInfo::default()
        .image_view(view)
        .sampler(sampler.raw)
        .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)];
    let write = vk::WriteDescriptorSet::default()
        .dst_set(set)
        .dst_binding(binding)
        .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
        .image_info(&info);
    // SAFETY: the caller guarantees the GPU is not using `set`; the info outlives the call.
    unsafe { device.raw.update_descriptor_sets(&[write], &[]) };
}

/// Nearest, clamp-to-edge: ND data must never be filtered (interpolating depths across a
/// silhouette invents surfaces that are not there), and packed integers cannot be.
pub struct Sampler {
    device: Arc<Device>,
    pub raw: vk::Sampler,
}

impl Sampler {
    pub fn nearest_clamp(device: &Arc<Device>, name: &str) -> Result<Self> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(0.0);
        // SAFETY: created on a live device, destroyed in Drop.
        let raw = unsafe { device.raw.create_sampler(&info, None) }.vk("vkCreateSampler")?;
        device.set_name(raw, name);
        Ok(Sampler { device: device.clone(), raw })
    }
}

impl Drop for Sampler {
    fn drop(&mut self) {
        // SAFETY: owners wait for the GPU before dropping.
        unsafe { self.device.raw.destroy_sampler(self.raw, None) };
    }
}
