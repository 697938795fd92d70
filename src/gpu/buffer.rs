//! Buffers with their memory. Freed in `Drop` (see the destruction rule in `gpu`).

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

use super::{CommandContext, Device};
use crate::error::{Result, VkResultExt};

pub struct Buffer {
    device: Arc<Device>,
    pub raw: vk::Buffer,
    pub size: u64,
    allocation: Option<Allocation>,
}

impl Buffer {
    pub fn new(
        device: &Arc<Device>,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Self> {
        let info = vk::BufferCreateInfo::default()
            .size(size.max(4))
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid create info; the buffer is destroyed in Drop or below on failure.
        let raw = unsafe { device.raw.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
        // SAFETY: `raw` is the live buffer just created.
        let requirements = unsafe { device.raw.get_buffer_memory_requirements(raw) };
        let allocation = device.allocator().allocate(&AllocationCreateDesc {
            name,
            requirements,
            location,
            linear: true,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        });
        let allocation = match allocation {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the buffer was never bound to memory nor used.
                unsafe { device.raw.destroy_buffer(raw, None) };
                return Err(e.into());
            }
        };
        // SAFETY: the allocation satisfies the buffer's requirements and outlives it.
        let bound = unsafe { device.raw.bind_buffer_memory(raw, allocation.memory(), allocation.offset()) };
        let buffer = Buffer { device: device.clone(), raw, size, allocation: Some(allocation) };
        bound.vk("vkBindBufferMemory")?;
        device.set_name(raw, name);
        Ok(buffer)
    }

    /// A host-visible copy source holding `data`, for uploads to device-local memory.
    pub fn staging(device: &Arc<Device>, name: &str, data: &[u8]) -> Result<Self> {
        let mut staging = Buffer::new(
            device,
            &format!("{name} (staging)"),
            data.len() as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        // SAFETY: the buffer was just created; no command buffer has used it yet.
        unsafe { staging.write(0, data) };
        Ok(staging)
    }

    /// A device-local buffer filled with `data` through a staging copy (one-shot submission).
    pub fn with_data(
        device: &Arc<Device>,
        name: &str,
        data: &[u8],
        usage: vk::BufferUsageFlags,
    ) -> Result<Self> {
        let staging = Buffer::staging(device, name, data)?;
        let buffer = Buffer::new(
            device,
            name,
            data.len() as u64,
            usage | vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        let commands = CommandContext::new(device, &format!("upload {name}"))?;
        commands.run_once(|cmd| {
            let region = vk::BufferCopy::default().size(data.len() as u64);
            // SAFETY: both buffers are at least data.len() bytes; the submission is waited on.
            unsafe { device.raw.cmd_copy_buffer(cmd, staging.raw, buffer.raw, &[region]) };
        })?;
        Ok(buffer)
    }

    /// Host-visible bytes (CpuToGpu / GpuToCpu buffers only).
    pub fn mapped(&self) -> &[u8] {
        let allocation = self.allocation.as_ref().expect("live buffer");
        let slice = allocation.mapped_slice().expect("buffer is not host-visible");
        &slice[..self.size as usize]
    }

    /// Copies `data` into the mapped memory at `offset`.
    ///
    /// # Safety
    /// No submitted command buffer that reads or writes this buffer may still be executing:
    /// the host write would race with the GPU (call it at setup or after the frame's fence).
    pub unsafe fn write(&mut self, offset: usize, data: &[u8]) {
        let allocation = self.allocation.as_mut().expect("live buffer");
        let slice = allocation.mapped_slice_mut().expect("buffer is not host-visible");
        slice[offset..offset + data.len()].copy_from_slice(data);
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: owners wait for the GPU before dropping resources it may use.
        unsafe { self.device.raw.destroy_buffer(self.raw, None) };
        if let Some(allocation) = self.allocation.take() {
            let _ = self.device.allocator().free(allocation);
        }
    }
}
